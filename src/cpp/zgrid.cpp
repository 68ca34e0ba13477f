#include "zgrid.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <atomic>
#include <mutex>

namespace scarapid {
namespace {

constexpr int N = 6;

inline double& at(double* M, int i, int j) { return M[i * N + j]; }
inline double at(const double* M, int i, int j) { return M[i * N + j]; }

double frob(const double* M, int n = N * N) {
  double s = 0;
  for (int i = 0; i < n; ++i) s += M[i] * M[i];
  return std::sqrt(s);
}

// Solve the dense system M y = b (n x n, row-major, destroyed) by Gaussian
// elimination with partial pivoting; false if a pivot vanishes.
template <int n>
bool solve_dense(double* M, double* b) {
  double invp[n];
  for (int c = 0; c < n; ++c) {
    int piv = c;
    double best = std::fabs(M[c * n + c]);
    for (int r = c + 1; r < n; ++r)
      if (std::fabs(M[r * n + c]) > best) best = std::fabs(M[r * n + c]), piv = r;
    if (best == 0.0) return false;
    if (piv != c) {
      for (int k = 0; k < n; ++k) std::swap(M[c * n + k], M[piv * n + k]);
      std::swap(b[c], b[piv]);
    }
    const double inv = invp[c] = 1.0 / M[c * n + c];
    for (int r = c + 1; r < n; ++r) {
      const double f = M[r * n + c] * inv;
      if (f == 0.0) continue;
      for (int k = c + 1; k < n; ++k) M[r * n + k] -= f * M[c * n + k];
      b[r] -= f * b[c];
    }
  }
  for (int r = n - 1; r >= 0; --r) {
    double s = b[r];
    for (int k = r + 1; k < n; ++k) s -= M[r * n + k] * b[k];
    b[r] = s * invp[r];
  }
  return true;
}

// Symmetric Lyapunov equation Ac' X + X Ac = -Q in the 21 unknowns X(i<=j).
bool lyap6(const double* Ac, const double* Q, double* X) {
  constexpr int U = N * (N + 1) / 2;
  int idx[N][N];
  for (int i = 0, u = 0; i < N; ++i)
    for (int j = i; j < N; ++j, ++u) idx[i][j] = idx[j][i] = u;
  double M[U * U] = {0}, b[U];
  for (int i = 0; i < N; ++i)
    for (int j = i; j < N; ++j) {
      const int r = idx[i][j];
      b[r] = -at(Q, i, j);
      for (int k = 0; k < N; ++k) {
        M[r * U + idx[k][j]] += at(Ac, k, i);  // (Ac' X)_ij = sum_k Ac_ki X_kj
        M[r * U + idx[i][k]] += at(Ac, k, j);  // (X Ac)_ij = sum_k X_ik Ac_kj
      }
    }
  if (!solve_dense<U>(M, b)) return false;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) at(X, i, j) = b[idx[i][j]];
  return true;
}

// S = P B B' P (6 x 6) and G = B' P (2 x 6).
void pbbp(const double* B, const double* P, double* G, double* S) {
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < N; ++j) {
      double s = 0;
      for (int i = 0; i < N; ++i) s += B[i * 2 + k] * at(P, i, j);
      G[k * N + j] = s;
    }
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) at(S, i, j) = G[i] * G[j] + G[N + i] * G[N + j];
}

// Add w * (a b' + b a')^+ (the positive part) to Z.
void add_pos_rank2(const double* a, const double* b, double w, double* Z) {
  double na = 0, nb = 0, ab = 0;
  for (int i = 0; i < N; ++i) na += a[i] * a[i], nb += b[i] * b[i], ab += a[i] * b[i];
  na = std::sqrt(na), nb = std::sqrt(nb);
  if (na == 0.0 || nb == 0.0) return;
  const double lam = ab + na * nb;  // the one non-negative eigenvalue
  double u[N], nu = 0;
  for (int i = 0; i < N; ++i) u[i] = a[i] / na + b[i] / nb, nu += u[i] * u[i];
  if (lam <= 0.0 || nu == 0.0) return;
  const double f = w * lam / nu;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) at(Z, i, j) += f * u[i] * u[j];
}

// LDL' factorisation of mu I - Z without pivoting: true iff every pivot is
// positive, i.e. iff mu I - Z is positive definite (Sylvester). No square
// roots and one division per column: the dependency chain of a Cholesky's
// sqrt and divisions dominated the grid's run time.
bool below(const double* Z, double mu) {
  double L[N * N], D[N], inv[N];
  for (int j = 0; j < N; ++j) {
    double d = mu - at(Z, j, j);
    for (int k = 0; k < j; ++k) d -= L[j * N + k] * L[j * N + k] * D[k];
    if (!(d > 0.0)) return false;
    D[j] = d;
    inv[j] = 1.0 / d;
    for (int i = j + 1; i < N; ++i) {
      double s = -at(Z, i, j);
      for (int k = 0; k < j; ++k) s -= L[i * N + k] * L[j * N + k] * D[k];
      L[i * N + j] = s * inv[j];
    }
  }
  return true;
}

double rayleigh(const double* Z, const double* v, double* Zv) {
  double mu = 0;
  for (int i = 0; i < N; ++i) {
    double s = 0;
    for (int j = 0; j < N; ++j) s += at(Z, i, j) * v[j];
    Zv[i] = s;
    mu += v[i] * s;
  }
  return mu;
}

// Largest eigenvalue of Z from the warm-start vector v (updated in place):
// Rayleigh-quotient iteration steps, each followed by the certificate. The
// Rayleigh quotient mu never exceeds lambda_max, and an LDL' factorisation
// of (mu + delta) I - Z proves lambda_max < mu + delta, so an accepted value
// lies in [lambda_max - delta, lambda_max]. NaN if not certified in 3 steps.
double rqi_max(const double* Z, double* v, double scale) {
  double Zv[N];
  const double delta = 1e-11 * scale;
  double mu = rayleigh(Z, v, Zv);
  for (int it = 0; it < 3; ++it) {
    double M[N * N], y[N];
    std::memcpy(M, Z, sizeof M);
    for (int i = 0; i < N; ++i) at(M, i, i) -= mu, y[i] = v[i];
    if (solve_dense<N>(M, y)) {
      double ny = 0;
      for (int i = 0; i < N; ++i) ny += y[i] * y[i];
      ny = std::sqrt(ny);
      if (ny > 0.0 && std::isfinite(ny)) {
        for (int i = 0; i < N; ++i) v[i] = y[i] / ny;
        mu = rayleigh(Z, v, Zv);
      }
    }  // else mu is an eigenvalue to working precision: certify it as it is
    if (below(Z, mu + delta)) return mu;
  }
  return std::nan("");
}

}  // namespace

int care_newton_kleinman(const double* A, const double* B, double rho, const double* P_in, double* P_out) {
  double P[36], G[12], S[36], Ac[36], Q[36], Pn[36];
  std::memcpy(P, P_in, sizeof P);
  for (int it = 1; it <= 60; ++it) {
    pbbp(B, P, G, S);
    // K = 2 rho B'P = 2 rho G;  Ac = A - B K;  Q = 2I + K'K / (2 rho) = 2I + 2 rho G'G
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) {
        at(Ac, i, j) = at(A, i, j) - 2 * rho * (B[i * 2] * G[j] + B[i * 2 + 1] * G[N + j]);
        at(Q, i, j) = (i == j ? 2.0 : 0.0) + 2 * rho * at(S, i, j);
      }
    if (!lyap6(Ac, Q, Pn)) return -1;
    for (int i = 0; i < N; ++i)  // symmetrise against rounding
      for (int j = i + 1; j < N; ++j) at(Pn, i, j) = at(Pn, j, i) = 0.5 * (at(Pn, i, j) + at(Pn, j, i));
    double d = 0;
    for (int i = 0; i < 36; ++i) d += (Pn[i] - P[i]) * (Pn[i] - P[i]);
    std::memcpy(P, Pn, sizeof P);
    if (!std::isfinite(d)) return -1;
    if (std::sqrt(d) <= 1e-13 * frob(P)) {
      // residual of the CARE, relative to its terms
      pbbp(B, P, G, S);
      double res = 0, mag = 0;
      for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) {
          double ap = 0;
          for (int k = 0; k < N; ++k) ap += at(A, k, i) * at(P, k, j) + at(P, i, k) * at(A, k, j);
          const double r = ap - 2 * rho * at(S, i, j) + (i == j ? 2.0 : 0.0);
          res += r * r;
          mag += ap * ap + 4 * rho * rho * at(S, i, j) * at(S, i, j);
        }
      if (std::sqrt(res) > 1e-9 * (std::sqrt(mag) + 1.0)) return -1;
      // The stabilising solution is the unique positive definite one (Q > 0);
      // from a non-stabilising start Newton can converge to another root.
      double negP[36];
      for (int i = 0; i < 36; ++i) negP[i] = -P[i];
      if (!below(negP, 0.0)) return -1;
      std::memcpy(P_out, P, sizeof P);
      return it;
    }
  }
  return -1;
}

double sym6_max_eig_jacobi(const double* Zin, double* v) {
  double a[36], V[36] = {0};
  std::memcpy(a, Zin, sizeof a);
  for (int i = 0; i < N; ++i) V[i * N + i] = 1.0;
  const double scale = frob(a);
  for (int sweep = 0; sweep < 50; ++sweep) {
    double off = 0;
    for (int p = 0; p < N; ++p)
      for (int q = p + 1; q < N; ++q) off += at(a, p, q) * at(a, p, q);
    if (std::sqrt(off) <= 1e-17 * scale || off == 0.0) break;
    for (int p = 0; p < N; ++p)
      for (int q = p + 1; q < N; ++q) {
        const double apq = at(a, p, q);
        if (apq == 0.0) continue;
        const double theta = (at(a, q, q) - at(a, p, p)) / (2 * apq);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < N; ++k) {  // columns p, q
          const double akp = at(a, k, p), akq = at(a, k, q);
          at(a, k, p) = c * akp - s * akq;
          at(a, k, q) = s * akp + c * akq;
        }
        for (int k = 0; k < N; ++k) {  // rows p, q
          const double apk = at(a, p, k), aqk = at(a, q, k);
          at(a, p, k) = c * apk - s * aqk;
          at(a, q, k) = s * apk + c * aqk;
        }
        for (int k = 0; k < N; ++k) {
          const double vkp = at(V, k, p), vkq = at(V, k, q);
          at(V, k, p) = c * vkp - s * vkq;
          at(V, k, q) = s * vkp + c * vkq;
        }
      }
  }
  int best = 0;
  for (int i = 1; i < N; ++i)
    if (at(a, i, i) > at(a, best, best)) best = i;
  for (int k = 0; k < N; ++k) v[k] = at(V, k, best);
  return at(a, best, best);
}

void theorem1_z01(const ZGridProblem& pb, const double* P, double rho, double* Z0, double* Z1) {
  double G[12], S[36];
  pbbp(pb.B, P, G, S);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) {
      double ap = 0;
      for (int k = 0; k < N; ++k) ap += at(P, i, k) * at(pb.A, k, j) + at(pb.A, k, i) * at(P, k, j);
      at(Z0, i, j) = ap;
      at(Z1, i, j) = -2 * rho * at(S, i, j);
    }
  for (const Uncertain& u : pb.elems) {
    double a[N], b[N];
    for (int k = 0; k < N; ++k) a[k] = at(P, k, u.row);  // P e_i
    if (u.kind == 0) {
      // E = e_i e_k':  Psi = P e_i e_k' + e_k e_i' P
      for (int k = 0; k < N; ++k) b[k] = k == u.col ? 1.0 : 0.0;
      add_pos_rank2(a, b, u.width, Z0);
    } else {
      // E = sign e_i K_k with K = eta rho B'P:  per unit eta, b = rho (B'P)_k'
      for (int k = 0; k < N; ++k) a[k] *= pb.sign, b[k] = rho * G[u.col * N + k];
      add_pos_rank2(a, b, u.width, Z1);
    }
  }
}

long zgrid(const ZGridProblem& pb, const double* rho, std::size_t n_rho, const double* eta, std::size_t n_eta,
           const double* P0, int n_threads, Control& ctl, double* maxeig, double* P, int* status) {
  const double* prev = P0;
  for (std::size_t r = 0; r < n_rho; ++r) {
    if (ctl.poll(true)) return 0;
    double* Pr = P + 36 * r;
    bool ok = false;
    if (r >= 2) {
      // Linear extrapolation in rho from the two previous solutions saves
      // Newton steps; it is not guaranteed to be stabilising, so fall back to
      // the previous solution (which is) whenever it fails.
      double Pe[36];
      const double f = (rho[r] - rho[r - 1]) / (rho[r - 1] - rho[r - 2]);
      for (int i = 0; i < 36; ++i) Pe[i] = prev[i] + f * (prev[i] - P[36 * (r - 2) + i]);
      ok = care_newton_kleinman(pb.A, pb.B, rho[r], Pe, Pr) >= 0;
    }
    if (!ok && care_newton_kleinman(pb.A, pb.B, rho[r], prev, Pr) < 0) {
      for (std::size_t q = r; q < n_rho; ++q) {
        status[q] = Z_CARE_FAILED;
        std::fill(P + 36 * q, P + 36 * (q + 1), std::nan(""));
        std::fill(maxeig + q * n_eta, maxeig + (q + 1) * n_eta, std::nan(""));
      }
      n_rho = r;
      break;
    }
    status[r] = Z_OK;
    prev = Pr;
  }
  std::vector<long> fallbacks(n_rho, 0);
  const int nt = int(std::min<std::size_t>(std::max(n_threads, 1), std::max<std::size_t>(n_rho, 1)));
  run_threads(nt, ctl, [&](bool caller) {
    double Z0[36], Z1[36], Z[36], v[N], vprev[N], Zv[N];
    for (;;) {
      const std::size_t r = ctl.take(n_rho);
      if (r >= n_rho || ctl.poll(caller)) break;
      theorem1_z01(pb, P + 36 * r, rho[r], Z0, Z1);
      const double s0 = frob(Z0), s1 = frob(Z1);
      double* out = maxeig + r * n_eta;
      for (std::size_t k = 0; k < n_eta; ++k) {
        for (int i = 0; i < 36; ++i) Z[i] = Z0[i] + eta[k] * Z1[i];
        const double scale = s0 + eta[k] * s1;
        double lam = std::nan("");
        if (k >= 2) {
          // predictor: the eigenvector extrapolated along eta; its Rayleigh
          // quotient is often certified as it is (no solve needed)
          double w[N], nw = 0;
          const double f = (eta[k] - eta[k - 1]) / (eta[k - 1] - eta[k - 2]);
          for (int i = 0; i < N; ++i) w[i] = v[i] + f * (v[i] - vprev[i]), nw += w[i] * w[i];
          nw = std::sqrt(nw);
          if (nw > 0) {
            for (int i = 0; i < N; ++i) w[i] /= nw;
            const double mu = rayleigh(Z, w, Zv);
            if (below(Z, mu + 1e-11 * scale)) {
              lam = mu;
              std::memcpy(vprev, v, sizeof v);
              std::memcpy(v, w, sizeof v);
            }
          }
        }
        if (std::isnan(lam) && k > 0) {
          double w[N];
          std::memcpy(w, v, sizeof v);
          lam = rqi_max(Z, w, scale);
          if (!std::isnan(lam)) {
            double d = 0;
            for (int i = 0; i < N; ++i) d += w[i] * v[i];
            if (d < 0)
              for (int i = 0; i < N; ++i) w[i] = -w[i];
            std::memcpy(vprev, v, sizeof v);
            std::memcpy(v, w, sizeof v);
          }
        }
        if (std::isnan(lam)) {
          std::memcpy(vprev, v, sizeof v);
          lam = sym6_max_eig_jacobi(Z, v);
          if (k) ++fallbacks[r];
          if (k == 0) std::memcpy(vprev, v, sizeof v);
        }
        out[k] = lam;
      }
    }
  });
  long total = 0;
  for (long f : fallbacks) total += f;
  return total;
}

}  // namespace scarapid
