/* Reference for the rk4_vs_hand_c benchmark: the Ngamsom arm (Eq. 1, relative
 * angles) under a constant torque, typed by hand, integrated with RK4. It is
 * compiled with the flags of the extension's Release build (-O3 -DNDEBUG). */
#include <math.h>

typedef struct {
  double L1, L2, Lc1, Lc2, m1, m2, I1, I2, m_p, I_p, C1, C2, g;
} arm_params;

static void rhs(const arm_params* p, const double* tau, const double* x, double* dx) {
  const double a1 = p->m1 * p->Lc1 * p->Lc1 + (p->m2 + p->m_p) * p->L1 * p->L1 + p->I1;
  const double a2 = p->m2 * p->Lc2 * p->Lc2 + p->m_p * p->L2 * p->L2 + p->I2 + p->I_p;
  const double a3 = p->L1 * (p->m2 * p->Lc2 + p->m_p * p->L2);
  const double c2 = cos(x[1]), s2 = sin(x[1]);
  const double M11 = a1 + a2 + 2 * a3 * c2, M12 = a2 + a3 * c2, M22 = a2;
  const double h1 = -a3 * (2 * x[2] * x[3] + x[3] * x[3]) * s2 + p->C1 * x[2];
  const double h2 = a3 * x[2] * x[2] * s2 + p->C2 * x[3];
  const double r1 = tau[0] - h1, r2 = tau[1] - h2, det = M11 * M22 - M12 * M12;
  dx[0] = x[2];
  dx[1] = x[3];
  dx[2] = (M22 * r1 - M12 * r2) / det;
  dx[3] = (M11 * r2 - M12 * r1) / det;
}

void hand_rk4(const double* params, const double* tau, const double* x0, double h, long n, double* x_end) {
  const arm_params* p = (const arm_params*)params;
  double x[4], k1[4], k2[4], k3[4], k4[4], xt[4];
  for (int j = 0; j < 4; ++j) x[j] = x0[j];
  for (long i = 0; i < n; ++i) {
    rhs(p, tau, x, k1);
    for (int j = 0; j < 4; ++j) xt[j] = x[j] + 0.5 * h * k1[j];
    rhs(p, tau, xt, k2);
    for (int j = 0; j < 4; ++j) xt[j] = x[j] + 0.5 * h * k2[j];
    rhs(p, tau, xt, k3);
    for (int j = 0; j < 4; ++j) xt[j] = x[j] + h * k3[j];
    rhs(p, tau, xt, k4);
    for (int j = 0; j < 4; ++j) x[j] += h / 6.0 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
  }
  for (int j = 0; j < 4; ++j) x_end[j] = x[j];
}
