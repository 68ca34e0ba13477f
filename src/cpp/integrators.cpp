#include "integrators.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace scarapid {

void Stats::write(double* row) const {
  row[0] = status;
  row[1] = double(n_steps);
  row[2] = double(n_rejected);
  row[3] = double(n_feval);
  row[4] = double(fail_step);
  row[5] = fail_time;
}

void check_rhs_signature(const Kernel& k, int* nx, int* nu, int* np) {
  const scarapid_fn* f = k.fn;
  std::string name = f->name;
  if (f->n_in != 3 && f->n_in != 4)
    throw std::invalid_argument(name + " is not a right-hand side f(t, x, [u], p)");
  if (k.nnz_in[0] != 1) throw std::invalid_argument(name + ": first input must be scalar time");
  *nx = k.nnz_in[1];
  *nu = f->n_in == 4 ? k.nnz_in[2] : 0;
  *np = k.nnz_in[f->n_in - 1];
  if (f->n_out < 1 || k.nnz_out[0] != *nx)
    throw std::invalid_argument(name + ": first output must have the size of x");
}

Rhs::Rhs(const Kernel& k) : w_(k) {
  check_rhs_signature(k, &nx_, &nu_, &np_);
  has_u_ = k.fn->n_in == 4;
  w_.arg[0] = &t_;
}

bool Rhs::operator()(double t, const double* x, const double* u, const double* p, double* xdot) {
  t_ = t;
  w_.arg[1] = x;
  if (has_u_) {
    w_.arg[2] = u;
    w_.arg[3] = p;
  } else {
    w_.arg[2] = p;
  }
  w_.res[0] = xdot;
  ++n_feval;
  return w_.call() == 0;
}

Jump::Jump(const Kernel& k, int nx, int nu, int np) : w_(k), out_(nx) {
  const scarapid_fn* f = k.fn;
  std::string name = f->name;
  if (f->n_in != 4 || k.nnz_in[0] != 1 || k.nnz_in[1] != nx || k.nnz_in[2] != nu || k.nnz_in[3] != np ||
      f->n_out != 1 || k.nnz_out[0] != nx)
    throw std::invalid_argument(name + " is not a jump map g(t, x, u, p) -> x of the right-hand side's sizes");
  w_.arg[0] = &t_;
  w_.res[0] = out_.data();
}

bool Jump::operator()(double t, double* x, const double* u, const double* p) {
  t_ = t;
  w_.arg[1] = x;
  w_.arg[2] = u;
  w_.arg[3] = p;
  if (w_.call() != 0) return false;
  std::copy(out_.begin(), out_.end(), x);
  return true;
}

namespace {

bool bounded(const double* x, int n, double bound) {
  for (int i = 0; i < n; ++i)
    if (!(std::fabs(x[i]) <= bound)) return false;  // also catches NaN
  return true;
}

}  // namespace

Stats integrate_fixed(Rhs& f, const FixedStepProblem& pb, const double* x0, const double* u_seg,
                      const double* p, double* x_out, Jump* jump) {
  const int nx = f.nx(), nu = f.nu();
  const double h = pb.h;
  Stats st;
  std::vector<double> x(x0, x0 + nx), xt(nx), k2(nx), k3(nx), k4(nx);
  std::vector<double> hist(4 * nx);  // ring buffer of f values for AB4
  int nh = 0, head = 0;
  std::size_t seg = 0;
  const double* u = u_seg;
  const long f0 = f.n_feval;
  auto jump_failed = [&](double t) {
    st.status = EVAL_FAILED;
    st.fail_step = st.n_steps;
    st.fail_time = t;
    st.n_feval = f.n_feval - f0;
    return st;
  };
  if (jump && !(*jump)(pb.t0, x.data(), u, p)) return jump_failed(pb.t0);
  std::copy(x.begin(), x.end(), x_out);
  long out_row = 1;
  for (long i = 0; i < pb.n_steps; ++i) {
    while (seg < pb.switch_steps.size() && pb.switch_steps[seg] == i) {
      ++seg;
      u = u_seg + seg * nu;
      nh = 0;  // u jumps: restart the multistep history
      const double ts = pb.t0 + double(i) * h;
      if (jump && !(*jump)(ts, x.data(), u, p)) return jump_failed(ts);
    }
    const double t = pb.t0 + double(i) * h;
    double* k1 = hist.data() + head * nx;
    bool ok = f(t, x.data(), u, p, k1);
    if (pb.method == 1 && nh >= 3) {
      const double* fm1 = hist.data() + ((head + 3) % 4) * nx;
      const double* fm2 = hist.data() + ((head + 2) % 4) * nx;
      const double* fm3 = hist.data() + ((head + 1) % 4) * nx;
      for (int j = 0; j < nx; ++j)
        x[j] += h / 24.0 * (55.0 * k1[j] - 59.0 * fm1[j] + 37.0 * fm2[j] - 9.0 * fm3[j]);
    } else {
      for (int j = 0; j < nx; ++j) xt[j] = x[j] + 0.5 * h * k1[j];
      ok = ok && f(t + 0.5 * h, xt.data(), u, p, k2.data());
      for (int j = 0; j < nx; ++j) xt[j] = x[j] + 0.5 * h * k2[j];
      ok = ok && f(t + 0.5 * h, xt.data(), u, p, k3.data());
      for (int j = 0; j < nx; ++j) xt[j] = x[j] + h * k3[j];
      ok = ok && f(t + h, xt.data(), u, p, k4.data());
      for (int j = 0; j < nx; ++j) x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    }
    nh = nh < 4 ? nh + 1 : 4;
    head = (head + 1) % 4;
    st.n_steps = i + 1;
    if (!ok || !bounded(x.data(), nx, pb.div_bound)) {
      st.status = ok ? DIVERGED : EVAL_FAILED;
      st.fail_step = i + 1;
      st.fail_time = pb.t0 + double(i + 1) * h;
      break;
    }
    if ((i + 1) % pb.out_every == 0) std::copy(x.begin(), x.end(), x_out + nx * out_row++);
  }
  st.n_feval = f.n_feval - f0;
  return st;
}

namespace {

// Dormand-Prince 5(4) tableau (Hairer, Norsett & Wanner, dopri5).
constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
constexpr double a21 = 1.0 / 5;
constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                 a54 = -212.0 / 729;
constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                 a65 = -5103.0 / 18656;
constexpr double a71 = 35.0 / 384, a73 = 500.0 / 1113, a74 = 125.0 / 192, a75 = -2187.0 / 6784,
                 a76 = 11.0 / 84;
constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                 e6 = 22.0 / 525, e7 = -1.0 / 40;
constexpr double d1 = -12715105075.0 / 11282082432, d3 = 87487479700.0 / 32700410799,
                 d4 = -10690763975.0 / 1880347072, d5 = 701980252875.0 / 199316789632,
                 d6 = -1453857185.0 / 822651844, d7 = 69997945.0 / 29380423;

}  // namespace

Stats integrate_dopri5(Rhs& f, const AdaptiveProblem& pb, const double* x0, const double* u_seg,
                       const double* p, double* x_out, Jump* jump) {
  const int nx = f.nx(), nu = f.nu();
  Stats st;
  const long f0 = f.n_feval;
  std::vector<double> x(x0, x0 + nx), y(nx), xt(nx), k1(nx), k2(nx), k3(nx), k4(nx), k5(nx),
      k6(nx), k7(nx), r2(nx), r3(nx), r4(nx), r5(nx);
  const auto& tp = pb.timepts;
  std::size_t next_out = 1;
  const double t_end = tp.back();
  double t = tp.front();
  auto fail = [&](int status) {
    st.status = status;
    st.fail_step = st.n_steps;
    st.fail_time = t;
    st.n_feval = f.n_feval - f0;
    return st;
  };
  if (jump && !(*jump)(t, x.data(), u_seg, p)) return fail(EVAL_FAILED);
  std::copy(x.begin(), x.end(), x_out);
  auto norm = [&](const std::vector<double>& v, const std::vector<double>& ref) {
    double s = 0.0;
    for (int j = 0; j < nx; ++j) {
      double sc = pb.atol + pb.rtol * std::fabs(ref[j]);
      s += (v[j] / sc) * (v[j] / sc);
    }
    return std::sqrt(s / nx);
  };
  double h = pb.h0;
  for (std::size_t seg = 0; seg <= pb.breaks.size(); ++seg) {
    const double seg_end = seg < pb.breaks.size() ? pb.breaks[seg] : t_end;
    const double* u = u_seg + seg * nu;
    if (seg > 0 && jump && !(*jump)(t, x.data(), u, p)) return fail(EVAL_FAILED);
    if (!f(t, x.data(), u, p, k1.data())) return fail(EVAL_FAILED);
    const double span = seg_end - t;
    if (span <= 0.0) continue;
    if (pb.h0 > 0.0) {
      h = pb.h0;
    } else {  // Hairer's starting step heuristic, at the start and every restart
      double d0 = norm(x, x), d1n = norm(k1, x);
      double hh = (d0 < 1e-5 || d1n < 1e-5) ? 1e-6 : 0.01 * d0 / d1n;
      hh = std::min(hh, span);
      for (int j = 0; j < nx; ++j) xt[j] = x[j] + hh * k1[j];
      if (!f(t + hh, xt.data(), u, p, k2.data())) return fail(EVAL_FAILED);
      for (int j = 0; j < nx; ++j) k3[j] = (k2[j] - k1[j]) / hh;
      double d2 = norm(k3, x);
      double dm = std::max(d1n, d2);
      double h1 = dm <= 1e-15 ? std::max(1e-6, hh * 1e-3) : std::pow(0.01 / dm, 0.2);
      h = std::min(100.0 * hh, h1);
    }
    h = std::min({h, span, pb.hmax});
    bool rejected = false;
    while (t < seg_end) {
      if (st.n_steps + st.n_rejected >= pb.max_steps) return fail(MAX_STEPS);
      const double hmin = 16.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::fabs(t));
      if (h < hmin) return fail(STEP_UNDERFLOW);
      bool last = false;
      if (t + 1.01 * h >= seg_end) {
        h = seg_end - t;
        last = true;
      }
      bool ok = true;
      for (int j = 0; j < nx; ++j) xt[j] = x[j] + h * a21 * k1[j];
      ok = ok && f(t + c2 * h, xt.data(), u, p, k2.data());
      for (int j = 0; j < nx; ++j) xt[j] = x[j] + h * (a31 * k1[j] + a32 * k2[j]);
      ok = ok && f(t + c3 * h, xt.data(), u, p, k3.data());
      for (int j = 0; j < nx; ++j) xt[j] = x[j] + h * (a41 * k1[j] + a42 * k2[j] + a43 * k3[j]);
      ok = ok && f(t + c4 * h, xt.data(), u, p, k4.data());
      for (int j = 0; j < nx; ++j)
        xt[j] = x[j] + h * (a51 * k1[j] + a52 * k2[j] + a53 * k3[j] + a54 * k4[j]);
      ok = ok && f(t + c5 * h, xt.data(), u, p, k5.data());
      for (int j = 0; j < nx; ++j)
        xt[j] = x[j] + h * (a61 * k1[j] + a62 * k2[j] + a63 * k3[j] + a64 * k4[j] + a65 * k5[j]);
      ok = ok && f(t + h, xt.data(), u, p, k6.data());
      for (int j = 0; j < nx; ++j)
        y[j] = x[j] + h * (a71 * k1[j] + a73 * k3[j] + a74 * k4[j] + a75 * k5[j] + a76 * k6[j]);
      ok = ok && f(t + h, y.data(), u, p, k7.data());
      if (!ok) return fail(EVAL_FAILED);
      double err = 0.0;
      bool finite = true;
      for (int j = 0; j < nx; ++j) {
        double ej = h * (e1 * k1[j] + e3 * k3[j] + e4 * k4[j] + e5 * k5[j] + e6 * k6[j] + e7 * k7[j]);
        double sc = pb.atol + pb.rtol * std::max(std::fabs(x[j]), std::fabs(y[j]));
        err += (ej / sc) * (ej / sc);
        finite = finite && std::isfinite(y[j]);
      }
      err = std::sqrt(err / nx);
      if (!finite || !std::isfinite(err)) err = 1e10;  // shrink; divergence shows as underflow
      if (err <= 1.0) {
        const double t_new = last ? seg_end : t + h;
        // dense output on (t, t_new]
        bool dense_ready = false;
        while (next_out < tp.size() && tp[next_out] <= t_new) {
          double* row = x_out + nx * next_out;
          if (tp[next_out] == t_new) {
            std::copy(y.begin(), y.end(), row);
          } else {
            if (!dense_ready) {
              for (int j = 0; j < nx; ++j) {
                double ydiff = y[j] - x[j], bspl = h * k1[j] - ydiff;
                r2[j] = ydiff;
                r3[j] = bspl;
                r4[j] = ydiff - h * k7[j] - bspl;
                r5[j] = h * (d1 * k1[j] + d3 * k3[j] + d4 * k4[j] + d5 * k5[j] + d6 * k6[j] +
                             d7 * k7[j]);
              }
              dense_ready = true;
            }
            const double s = (tp[next_out] - t) / h, s1 = 1.0 - s;
            for (int j = 0; j < nx; ++j)
              row[j] = x[j] + s * (r2[j] + s1 * (r3[j] + s * (r4[j] + s1 * r5[j])));
          }
          ++next_out;
        }
        t = t_new;
        std::swap(x, y);
        std::swap(k1, k7);  // FSAL
        ++st.n_steps;
        if (!bounded(x.data(), nx, pb.div_bound)) return fail(DIVERGED);
        double fac = 0.9 * std::pow(std::max(err, 1e-10), -0.2);
        fac = std::min(rejected ? 1.0 : 10.0, std::max(0.2, fac));
        if (!last) h = std::min(h * fac, pb.hmax);
        rejected = false;
      } else {
        ++st.n_rejected;
        h *= std::max(0.2, 0.9 * std::pow(err, -0.2));
        rejected = true;
      }
    }
  }
  st.n_feval = f.n_feval - f0;
  return st;
}

}  // namespace scarapid
