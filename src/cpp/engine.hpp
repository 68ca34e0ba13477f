// Batched evaluation and the integrators, written once over the number type R
// (double, or V<W>: W runs in the lanes of one SIMD register). Included by
// isa_*.cpp, each compiled for one instruction set.
//
// Lockstep: every lane integrates its own run with its own time, step size,
// segment and step-size decisions; the right-hand side is evaluated for all
// lanes at once. Per lane the operations are exactly those of R = double
// (the serial path), so batches agree with serial runs bit for bit. A lane
// whose run ends takes the next run of the batch at once.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "core.hpp"
#include "lanes.hpp"

namespace scarapid {

using lanes::lane;
using lanes::select;
using lanes::set_lane;
using lanes::V;

template <class R> using KFn = void (*)(const R* const*, R* const*);

// ---- evaluation -------------------------------------------------------------
// Output j of point i goes to out[j] + i * nnz_out[j]: component c at offset c,
// or at order[j][c] when order[j] is given (e.g. row-major matrices).
template <class R>
void eval_range(const KFn<R>* table, const KernelInfo& k, std::size_t b, std::size_t e, const Operand* in,
                double* const* out, const int* const* order) {
  constexpr int W = lanes::width<R>;
  const KFn<R> K = table[k.index];
  if constexpr (W == 1) {
    const double* a[MAX_IN];
    double* r[MAX_OUT];
    std::vector<double> tmp[MAX_OUT];
    for (int j = 0; j < k.n_out; ++j)
      if (order && order[j]) tmp[j].resize(k.nnz_out[j]);
    for (std::size_t i = b; i < e; ++i) {
      for (int j = 0; j < k.n_in; ++j) a[j] = in[j].ptr + i * in[j].stride;
      for (int j = 0; j < k.n_out; ++j) r[j] = tmp[j].empty() ? out[j] + i * k.nnz_out[j] : tmp[j].data();
      K(a, r);
      for (int j = 0; j < k.n_out; ++j) {
        if (tmp[j].empty()) continue;
        double* o = out[j] + i * k.nnz_out[j];
        for (int c = 0; c < k.nnz_out[j]; ++c) o[order[j][c]] = tmp[j][c];
      }
    }
  } else {
    int off_in[MAX_IN + 1] = {0}, off_out[MAX_OUT + 1] = {0};
    for (int j = 0; j < k.n_in; ++j) off_in[j + 1] = off_in[j] + k.nnz_in[j];
    for (int j = 0; j < k.n_out; ++j) off_out[j + 1] = off_out[j] + k.nnz_out[j];
    std::vector<R> bin(off_in[k.n_in]), bout(off_out[k.n_out]);
    // Lanes go through plain memory: scalar stores, then one vector load per
    // component. The stores for the next group are made before the current
    // group's kernel runs, so the loads never wait for stores in flight.
    const std::size_t tin_size = std::size_t(off_in[k.n_in]) * W;
    std::vector<double> tin(2 * tin_size + W), tout(std::size_t(off_out[k.n_out]) * W + W);
    const R* a[MAX_IN];
    R* r[MAX_OUT];
    for (int j = 0; j < k.n_in; ++j) {
      a[j] = bin.data() + off_in[j];
      if (in[j].stride == 0)
        for (int c = 0; c < k.nnz_in[j]; ++c) bin[off_in[j] + c] = R(in[j].ptr[c]);
    }
    for (int j = 0; j < k.n_out; ++j) r[j] = bout.data() + off_out[j];
    auto gather = [&](std::size_t i0, double* buf) {
      const int nl = int(std::min<std::size_t>(W, e - i0));
      for (int j = 0; j < k.n_in; ++j) {
        if (in[j].stride == 0) continue;
        const std::size_t s = in[j].stride;
        const int m = k.nnz_in[j];
        double* t = buf + std::size_t(off_in[j]) * W;
        for (int l = 0; l < W; ++l) {
          const double* src = in[j].ptr + (i0 + std::min(l, nl - 1)) * s;
          for (int c = 0; c < m; ++c) t[c * W + l] = src[c];
        }
      }
    };
    if (b < e) gather(b, tin.data());
    int cur = 0;
    for (std::size_t i0 = b; i0 < e; i0 += W) {
      const int nl = int(std::min<std::size_t>(W, e - i0));
      const double* buf = tin.data() + cur * tin_size;
      for (int j = 0; j < k.n_in; ++j) {
        if (in[j].stride == 0) continue;
        for (int c = 0; c < k.nnz_in[j]; ++c) bin[off_in[j] + c] = R::load(buf + std::size_t(off_in[j] + c) * W);
      }
      cur ^= 1;
      if (i0 + W < e) gather(i0 + W, tin.data() + cur * tin_size);
      K(a, r);
      for (int j = 0; j < k.n_out; ++j) {
        const int m = k.nnz_out[j];
        double* t = tout.data() + std::size_t(off_out[j]) * W;
        for (int c = 0; c < m; ++c) bout[off_out[j] + c].store(t + c * W);
        double* o = out[j] + i0 * m;
        if (order && order[j]) {
          const int* ord = order[j];
          for (int l = 0; l < nl; ++l)
            for (int c = 0; c < m; ++c) o[l * m + ord[c]] = t[c * W + l];
        } else {
          for (int l = 0; l < nl; ++l)
            for (int c = 0; c < m; ++c) o[l * m + c] = t[c * W + l];
        }
      }
    }
  }
}

// ---- simulation ---------------------------------------------------------------
template <class R>
class Lockstep {
  static constexpr int W = lanes::width<R>;
  typedef lanes::mask_t<R> M;

 public:
  Lockstep(const KFn<R>* table, const SimProblem& pb, const SimBatch& io, Control& ctl, bool caller)
      : pb_(pb), io_(io), ctl_(ctl), caller_(caller), nx_(pb.nx), nu_(pb.nu), np_(pb.np),
        f_(table[pb.rhs->index]), fs_(pb.rhs->stiff >= 0 ? table[pb.rhs->stiff] : nullptr),
        fj_(pb.jump ? table[pb.jump->index] : nullptr),
        x_(nx_, R(0.0)), u_(std::max(nu_, 1), R(0.0)), p_(np_, R(0.0)) {
    for (int l = 0; l < W; ++l) run_[l] = -1;
  }

  void run() {
    switch (pb_.method) {
      case Method::RK4:
      case Method::AB4: fixed(); break;
      case Method::DOPRI5: dopri5(); break;
      case Method::RODAS4: rodas4(); break;
    }
    // an interrupted call leaves its unfinished runs marked
    for (int l = 0; l < W; ++l)
      if (run_[l] >= 0) {
        st_[l].status = INTERRUPTED;
        finish(l);
      }
  }

 private:
  const SimProblem& pb_;
  const SimBatch& io_;
  Control& ctl_;
  const bool caller_;
  const int nx_, nu_, np_;
  const KFn<R> f_, fs_, fj_;
  std::vector<R> x_, u_, p_;
  long run_[W];
  Stats st_[W];
  int seg_[W];
  long ticks_ = 0;

  bool active(int l) const { return run_[l] >= 0; }
  bool any_active() const {
    for (int l = 0; l < W; ++l)
      if (run_[l] >= 0) return true;
    return false;
  }
  double* row(int l, std::size_t r) const { return io_.X + (std::size_t(run_[l]) * pb_.n_rows + r) * nx_; }
  void put_row(int l, std::size_t r, const std::vector<R>& v) const {
    double* o = row(l, r);
    for (int j = 0; j < nx_; ++j) o[j] = lane(v[j], l);
  }
  void set_segment(int l, int s) {
    seg_[l] = s;
    const double* u = io_.u.ptr + std::size_t(run_[l]) * io_.u.stride + std::size_t(s) * nu_;
    for (int j = 0; j < nu_; ++j) set_lane(u_[j], l, u[j]);
  }
  // take the next run into lane l; false if none is left
  bool load(int l) {
    const std::size_t i = ctl_.take(io_.B);
    if (i >= io_.B) return false;
    run_[l] = long(i);
    st_[l] = Stats();
    const double* x0 = io_.x0.ptr + i * io_.x0.stride;
    const double* p = io_.p.ptr + i * io_.p.stride;
    for (int j = 0; j < nx_; ++j) set_lane(x_[j], l, x0[j]);
    for (int j = 0; j < np_; ++j) set_lane(p_[j], l, p[j]);
    set_segment(l, 0);
    return true;
  }
  // the jump map for the lanes in which[] at their times t (x unchanged elsewhere)
  void jump(const bool* which, R t) {
    if (!fj_) return;
    bool any = false;
    for (int l = 0; l < W; ++l) any = any || which[l];
    if (!any) return;
    std::vector<R> xp(nx_);
    const R* a[4] = {&t, x_.data(), u_.data(), p_.data()};
    R* r[1] = {xp.data()};
    fj_(a, r);
    const M m = lanes_where(which);
    for (int j = 0; j < nx_; ++j) x_[j] = select(m, xp[j], x_[j]);
  }
  // lanes just loaded start at time t0: the jump map, then the first output row
  void start(const bool* fresh, double t0) {
    jump(fresh, R(t0));
    for (int l = 0; l < W; ++l)
      if (fresh[l]) put_row(l, 0, x_);
  }
  void finish(int l) {
    st_[l].write(io_.stats + std::size_t(run_[l]) * Stats::WIDTH);
    run_[l] = -1;
  }
  void fail(int l, int status, double t) {
    st_[l].status = status;
    st_[l].fail_step = st_[l].n_steps;
    st_[l].fail_time = t;
    finish(l);
  }
  bool cancelled() { return (++ticks_ & 15) == 0 ? ctl_.poll(caller_) : ctl_.cancelled(); }

  void eval(R t, const std::vector<R>& x, std::vector<R>& out) const {
    const R* a[4] = {&t, x.data(), nu_ ? u_.data() : p_.data(), p_.data()};
    R* r[1] = {out.data()};
    f_(a, r);
  }
  void eval_stiff(R t, const std::vector<R>& x, std::vector<R>& f, std::vector<R>& J, std::vector<R>& ft) const {
    const R* a[4] = {&t, x.data(), nu_ ? u_.data() : p_.data(), p_.data()};
    R* r[3] = {f.data(), J.data(), ft.data()};
    fs_(a, r);
  }
  // lanes whose state is within the divergence bound (NaN fails)
  M bounded(const std::vector<R>& x) const {
    M ok = lanes::le_m(R(0.0), R(0.0));
    for (int j = 0; j < nx_; ++j) ok = ok & lanes::le_m(lanes::detail::absv(x[j]), R(pb_.div_bound));
    return ok;
  }
  static bool lane_of(M m, int l) {
    if constexpr (W == 1) {
      (void)l;
      return m;
    } else {
      return m[l] != 0;
    }
  }
  static M lanes_where(const bool* b) {
    if constexpr (W == 1) {
      return b[0];
    } else {
      M m;
      for (int l = 0; l < W; ++l) m[l] = b[l] ? -1 : 0;
      return m;
    }
  }
  // RMS norm of v scaled by atol + rtol |ref| (per lane)
  R norm(const std::vector<R>& v, const std::vector<R>& ref) const {
    R s(0.0);
    for (int j = 0; j < nx_; ++j) {
      const R sc = R(pb_.atol) + R(pb_.rtol) * lanes::detail::absv(ref[j]);
      const R q = v[j] / sc;
      s = s + q * q;
    }
    return lanes::L::sqrt(s / R(double(nx_)));
  }

  // ---- RK4 and AB4 on the fixed step grid --------------------------------
  void fixed() {
    const int nx = nx_;
    const double h = pb_.h;
    const R hv(h), h2(0.5 * h), h6(h / 6.0), h24(h / 24.0);
    std::vector<R> k1(nx), k2(nx), k3(nx), k4(nx), xt(nx), xn(nx), f1(nx), f2(nx), f3(nx);
    long i[W];
    int nh[W];
    const bool ab4 = pb_.method == Method::AB4;
    for (;;) {
      for (int l = 0; l < W; ++l)
        while (!active(l) && load(l)) {
          i[l] = 0;
          nh[l] = 0;
          bool fresh[W] = {};
          fresh[l] = true;
          start(fresh, pb_.t0);
          if (pb_.n_steps == 0) finish(l);
        }
      if (!any_active() || cancelled()) return;
      R t(0.0);
      bool use_ab[W], need_rk = false, switched[W] = {};
      for (int l = 0; l < W; ++l) {
        use_ab[l] = false;
        if (!active(l)) continue;
        std::size_t s = std::size_t(seg_[l]);
        while (s < pb_.switch_steps.size() && pb_.switch_steps[s] == i[l]) {
          set_segment(l, int(++s));
          nh[l] = 0;  // u jumps: restart the multistep history
          switched[l] = true;
        }
        set_lane(t, l, pb_.t0 + double(i[l]) * h);
        use_ab[l] = ab4 && nh[l] >= 3;
        need_rk = need_rk || !use_ab[l];
        st_[l].n_feval += use_ab[l] ? 1 : 4;
      }
      jump(switched, t);
      eval(t, x_, k1);
      if (need_rk) {
        for (int j = 0; j < nx; ++j) xt[j] = x_[j] + h2 * k1[j];
        eval(t + h2, xt, k2);
        for (int j = 0; j < nx; ++j) xt[j] = x_[j] + h2 * k2[j];
        eval(t + h2, xt, k3);
        for (int j = 0; j < nx; ++j) xt[j] = x_[j] + hv * k3[j];
        eval(t + hv, xt, k4);
        for (int j = 0; j < nx; ++j) xn[j] = x_[j] + h6 * (k1[j] + R(2.0) * k2[j] + R(2.0) * k3[j] + k4[j]);
      }
      bool any_ab = false;
      for (int l = 0; l < W; ++l) any_ab = any_ab || use_ab[l];
      if (any_ab) {
        const M m = lanes_where(use_ab);
        for (int j = 0; j < nx; ++j) {
          const R xa = x_[j] + h24 * (R(55.0) * k1[j] - R(59.0) * f1[j] + R(37.0) * f2[j] - R(9.0) * f3[j]);
          xn[j] = need_rk ? select(m, xa, xn[j]) : xa;
        }
      }
      x_.swap(xn);
      f3.swap(f2);
      f2.swap(f1);
      f1.swap(k1);  // history: f(t_i), f(t_{i-1}), f(t_{i-2})
      const M ok = bounded(x_);
      for (int l = 0; l < W; ++l) {
        if (!active(l)) continue;
        nh[l] = std::min(nh[l] + 1, 4);
        st_[l].n_steps = ++i[l];
        if (!lane_of(ok, l)) {
          fail(l, DIVERGED, pb_.t0 + double(i[l]) * h);
          continue;
        }
        if (i[l] % pb_.out_every == 0) put_row(l, std::size_t(i[l] / pb_.out_every), x_);
        if (i[l] == pb_.n_steps) finish(l);
      }
    }
  }

  // ---- Dormand-Prince 5(4) ------------------------------------------------
  // Hairer's starting step (order q) for the lanes in start[], from k1 = f(t, x)
  void initial_step(const bool* start, const double* t, const double* span, std::vector<R>& k1,
                    std::vector<R>& k2, std::vector<R>& xt, double* h, double order) {
    const R d0 = norm(x_, x_), d1 = norm(k1, x_);
    R hh(0.0), tt(0.0);
    for (int l = 0; l < W; ++l) {
      if (!start[l]) continue;
      const double a = lane(d0, l), b = lane(d1, l);
      double v = (a < 1e-5 || b < 1e-5) ? 1e-6 : 0.01 * a / b;
      v = std::min(v, span[l]);
      set_lane(hh, l, v);
      set_lane(tt, l, t[l] + v);
      ++st_[l].n_feval;
    }
    for (int j = 0; j < nx_; ++j) xt[j] = x_[j] + hh * k1[j];
    eval(tt, xt, k2);
    for (int j = 0; j < nx_; ++j) k2[j] = (k2[j] - k1[j]) / hh;
    const R d2 = norm(k2, x_);
    for (int l = 0; l < W; ++l) {
      if (!start[l]) continue;
      const double v = lane(hh, l), dm = std::max(lane(d1, l), lane(d2, l));
      const double h1 = dm <= 1e-15 ? std::max(1e-6, v * 1e-3) : std::pow(0.01 / dm, 1.0 / order);
      h[l] = std::min(100.0 * v, h1);
    }
  }

  // the jump map at the breakpoint where a lane's next segment begins
  void segment_jumps(const bool* begin, const bool* loaded, const double* t) {
    bool which[W] = {};
    R tv(0.0);
    for (int l = 0; l < W; ++l) {
      which[l] = begin[l] && !loaded[l] && seg_[l] > 0;
      if (active(l)) set_lane(tv, l, t[l]);
    }
    jump(which, tv);
  }

  double seg_end(int l) const {
    return std::size_t(seg_[l]) < pb_.breaks.size() ? pb_.breaks[seg_[l]] : pb_.timepts.back();
  }

  // Per-lane bookkeeping before a step attempt; false if the lane stopped.
  bool pre_step(int l, double t, double& h, bool& last) {
    if (st_[l].n_steps + st_[l].n_rejected >= pb_.max_steps) {
      fail(l, MAX_STEPS, t);
      return false;
    }
    const double hmin = 16.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::fabs(t));
    if (h < hmin) {
      fail(l, STEP_UNDERFLOW, t);
      return false;
    }
    last = false;
    const double end = seg_end(l);
    if (t + 1.01 * h >= end) {
      h = end - t;
      last = true;
    }
    return true;
  }

  void dopri5() {
    typedef Dopri5Control C;
    constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
    constexpr double a21 = 1.0 / 5, a31 = 3.0 / 40, a32 = 9.0 / 40, a41 = 44.0 / 45, a42 = -56.0 / 15,
                     a43 = 32.0 / 9, a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                     a54 = -212.0 / 729, a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247,
                     a64 = 49.0 / 176, a65 = -5103.0 / 18656, a71 = 35.0 / 384, a73 = 500.0 / 1113,
                     a74 = 125.0 / 192, a75 = -2187.0 / 6784, a76 = 11.0 / 84;
    constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                     e6 = 22.0 / 525, e7 = -1.0 / 40;
    constexpr double d1 = -12715105075.0 / 11282082432, d3 = 87487479700.0 / 32700410799,
                     d4 = -10690763975.0 / 1880347072, d5 = 701980252875.0 / 199316789632,
                     d6 = -1453857185.0 / 822651844, d7 = 69997945.0 / 29380423;
    const int nx = nx_;
    const auto& tp = pb_.timepts;
    std::vector<R> y(nx), xt(nx), k1(nx), k2(nx), k3(nx), k4(nx), k5(nx), k6(nx), k7(nx), tmp(nx);
    std::vector<double> r2(nx), r3(nx), r4(nx), r5(nx);
    double t[W] = {}, h[W] = {};
    std::size_t next_out[W] = {};
    bool begin[W] = {}, rejected[W] = {}, last[W] = {}, acc[W] = {};
    for (;;) {
      bool any_begin = false, fresh[W] = {};
      for (int l = 0; l < W; ++l) {
        if (!active(l) && load(l)) {
          t[l] = tp.front();
          next_out[l] = 1;
          begin[l] = true;
          fresh[l] = true;
        }
        begin[l] = begin[l] && active(l);
        any_begin = any_begin || begin[l];
      }
      start(fresh, tp.front());
      segment_jumps(begin, fresh, t);
      if (!any_active() || cancelled()) return;
      if (any_begin) {  // a run or a segment begins: k1 at the (re)start, then the first step
        R tv(0.0);
        for (int l = 0; l < W; ++l)
          if (active(l)) set_lane(tv, l, t[l]);
        eval(tv, x_, tmp);
        const M m = lanes_where(begin);
        for (int j = 0; j < nx; ++j) k1[j] = select(m, tmp[j], k1[j]);
        double span[W] = {};
        bool heur[W] = {}, any_heur = false;
        for (int l = 0; l < W; ++l) {
          if (!begin[l]) continue;
          ++st_[l].n_feval;
          span[l] = seg_end(l) - t[l];
          h[l] = pb_.h0;
          heur[l] = pb_.h0 <= 0.0;
          any_heur = any_heur || heur[l];
        }
        if (any_heur) initial_step(heur, t, span, k1, k2, xt, h, 5.0);
        for (int l = 0; l < W; ++l)
          if (begin[l]) {
            h[l] = std::min({h[l], span[l], pb_.hmax});
            rejected[l] = false;
            begin[l] = false;
          }
      }
      R hv(0.0), tv(0.0);
      for (int l = 0; l < W; ++l) {
        if (!active(l) || !pre_step(l, t[l], h[l], last[l])) continue;
        set_lane(hv, l, h[l]);
        set_lane(tv, l, t[l]);
        st_[l].n_feval += 6;
      }
      if (!any_active()) continue;
      for (int j = 0; j < nx; ++j) xt[j] = x_[j] + hv * (R(a21) * k1[j]);
      eval(tv + R(c2) * hv, xt, k2);
      for (int j = 0; j < nx; ++j) xt[j] = x_[j] + hv * (R(a31) * k1[j] + R(a32) * k2[j]);
      eval(tv + R(c3) * hv, xt, k3);
      for (int j = 0; j < nx; ++j) xt[j] = x_[j] + hv * (R(a41) * k1[j] + R(a42) * k2[j] + R(a43) * k3[j]);
      eval(tv + R(c4) * hv, xt, k4);
      for (int j = 0; j < nx; ++j)
        xt[j] = x_[j] + hv * (R(a51) * k1[j] + R(a52) * k2[j] + R(a53) * k3[j] + R(a54) * k4[j]);
      eval(tv + R(c5) * hv, xt, k5);
      for (int j = 0; j < nx; ++j)
        xt[j] = x_[j] + hv * (R(a61) * k1[j] + R(a62) * k2[j] + R(a63) * k3[j] + R(a64) * k4[j] + R(a65) * k5[j]);
      eval(tv + hv, xt, k6);
      for (int j = 0; j < nx; ++j)
        y[j] = x_[j] + hv * (R(a71) * k1[j] + R(a73) * k3[j] + R(a74) * k4[j] + R(a75) * k5[j] + R(a76) * k6[j]);
      eval(tv + hv, y, k7);
      R err(0.0);
      M finite = lanes::le_m(R(0.0), R(0.0));
      for (int j = 0; j < nx; ++j) {
        const R ej =
            hv * (R(e1) * k1[j] + R(e3) * k3[j] + R(e4) * k4[j] + R(e5) * k5[j] + R(e6) * k6[j] + R(e7) * k7[j]);
        const R sc = R(pb_.atol) + R(pb_.rtol) * lanes::L::fmax(lanes::detail::absv(x_[j]), lanes::detail::absv(y[j]));
        const R q = ej / sc;
        err = err + q * q;
        finite = finite & lanes::eq_m(y[j] - y[j], R(0.0));
      }
      err = lanes::L::sqrt(err / R(double(nx)));
      const M ok = bounded(y);
      for (int l = 0; l < W; ++l) {
        acc[l] = false;
        if (!active(l)) continue;
        double e = lane(err, l);
        if (!lane_of(finite, l) || !std::isfinite(e)) e = 1e10;  // shrink; divergence shows as underflow
        if (e <= 1.0) {
          acc[l] = true;
          const double end = seg_end(l), t_new = last[l] ? end : t[l] + h[l];
          const double hl = h[l];
          bool dense_ready = false;
          while (next_out[l] < tp.size() && tp[next_out[l]] <= t_new) {
            double* o = row(l, next_out[l]);
            if (tp[next_out[l]] == t_new) {
              for (int j = 0; j < nx; ++j) o[j] = lane(y[j], l);
            } else {
              if (!dense_ready) {
                for (int j = 0; j < nx; ++j) {
                  const double xj = lane(x_[j], l), ydiff = lane(y[j], l) - xj, bspl = hl * lane(k1[j], l) - ydiff;
                  r2[j] = ydiff;
                  r3[j] = bspl;
                  r4[j] = ydiff - hl * lane(k7[j], l) - bspl;
                  r5[j] = hl * (d1 * lane(k1[j], l) + d3 * lane(k3[j], l) + d4 * lane(k4[j], l) +
                                d5 * lane(k5[j], l) + d6 * lane(k6[j], l) + d7 * lane(k7[j], l));
                }
                dense_ready = true;
              }
              const double s = (tp[next_out[l]] - t[l]) / hl, s1 = 1.0 - s;
              for (int j = 0; j < nx; ++j)
                o[j] = lane(x_[j], l) + s * (r2[j] + s1 * (r3[j] + s * (r4[j] + s1 * r5[j])));
            }
            ++next_out[l];
          }
          t[l] = t_new;
          ++st_[l].n_steps;
          if (!lane_of(ok, l)) {
            fail(l, DIVERGED, t[l]);
            continue;
          }
          double fac = C::SAFETY * std::pow(std::max(e, 1e-10), -C::EXPONENT);
          fac = std::min(rejected[l] ? 1.0 : C::MAX_FACTOR, std::max(C::MIN_FACTOR, fac));
          if (!last[l]) h[l] = std::min(h[l] * fac, pb_.hmax);
          rejected[l] = false;
          if (last[l]) {
            if (std::size_t(seg_[l]) == pb_.breaks.size()) {
              finish(l);
            } else {
              set_segment(l, seg_[l] + 1);
              begin[l] = true;  // restart at the breakpoint
            }
          }
        } else {
          ++st_[l].n_rejected;
          h[l] *= std::max(C::MIN_FACTOR, C::SAFETY * std::pow(e, -C::EXPONENT));
          rejected[l] = true;
        }
      }
      const M m = lanes_where(acc);
      for (int j = 0; j < nx; ++j) {
        x_[j] = select(m, y[j], x_[j]);
        k1[j] = select(m, k7[j], k1[j]);  // FSAL
      }
    }
  }

  // ---- RODAS4 (Hairer & Wanner), stiffly accurate, L-stable -----------------
  // Solve (1/(gamma h) I - J) per lane by LU with partial pivoting; every
  // lane's pivot choice is its own (selects), so a lane equals R = double.
  struct Lu {
    int n;
    std::vector<R> a, inv, perm;  // row-major n x n, inverse pivots, pivot rows
    explicit Lu(int n_) : n(n_), a(n_ * n_), inv(n_), perm(n_) {}
    // returns the lanes where the matrix is singular
    M factor() {
      M singular = lanes::lt_m(R(0.0), R(0.0));
      for (int c = 0; c < n; ++c) {
        R best = lanes::detail::absv(a[c * n + c]);
        R piv = R(double(c));
        for (int r = c + 1; r < n; ++r) {
          const R v = lanes::detail::absv(a[r * n + c]);
          const M m = lanes::lt_m(best, v);
          best = select(m, v, best);
          piv = select(m, R(double(r)), piv);
        }
        perm[c] = piv;
        for (int r = c + 1; r < n; ++r) {
          const M m = lanes::eq_m(piv, R(double(r)));
          if (!lanes::any(m)) continue;
          for (int k = 0; k < n; ++k) {
            const R top = a[c * n + k];
            a[c * n + k] = select(m, a[r * n + k], top);
            a[r * n + k] = select(m, top, a[r * n + k]);
          }
        }
        const M zero = lanes::eq_m(best, R(0.0));
        singular = singular | zero;
        const R d = select(zero, R(1.0), a[c * n + c]);
        inv[c] = R(1.0) / d;
        for (int r = c + 1; r < n; ++r) {
          const R f = a[r * n + c] * inv[c];
          a[r * n + c] = f;
          for (int k = c + 1; k < n; ++k) a[r * n + k] = a[r * n + k] - f * a[c * n + k];
        }
      }
      return singular;
    }
    void solve(R* b) const {
      for (int c = 0; c < n; ++c)
        for (int r = c + 1; r < n; ++r) {
          const M m = lanes::eq_m(perm[c], R(double(r)));
          if (!lanes::any(m)) continue;
          const R top = b[c];
          b[c] = select(m, b[r], top);
          b[r] = select(m, top, b[r]);
        }
      for (int r = 1; r < n; ++r) {
        R s = b[r];
        for (int k = 0; k < r; ++k) s = s - a[r * n + k] * b[k];
        b[r] = s;
      }
      for (int r = n - 1; r >= 0; --r) {
        R s = b[r];
        for (int k = r + 1; k < n; ++k) s = s - a[r * n + k] * b[k];
        b[r] = s * inv[r];
      }
    }
  };

  void rodas4() {
    typedef Rodas4Control C;
    constexpr double gam = 0.25, c2 = 0.386, c3 = 0.21, c4 = 0.63;
    constexpr double g1 = 0.25, g2 = -0.1043, g3 = 0.1035, g4 = -0.3620000000000023e-01;
    constexpr double a21 = 0.1544000000000000e+01, a31 = 0.9466785280815826e+00, a32 = 0.2557011698983284e+00,
                     a41 = 0.3314825187068521e+01, a42 = 0.2896124015972201e+01, a43 = 0.9986419139977817e+00,
                     a51 = 0.1221224509226641e+01, a52 = 0.6019134481288629e+01, a53 = 0.1253708332932087e+02,
                     a54 = -0.6878860361058950e+00;
    constexpr double c21 = -0.5668800000000000e+01, c31 = -0.2430093356833875e+01, c32 = -0.2063599157091915e+00,
                     c41 = -0.1073529058151375e+00, c42 = -0.9594562251023355e+01, c43 = -0.2047028614809616e+02,
                     c51 = 0.7496443313967647e+01, c52 = -0.1024680431464352e+02, c53 = -0.3399990352819905e+02,
                     c54 = 0.1170890893206160e+02, c61 = 0.8083246795921522e+01, c62 = -0.7981132988064893e+01,
                     c63 = -0.3152159432874371e+02, c64 = 0.1631930543123136e+02, c65 = -0.6058818238834054e+01;
    constexpr double d21 = 0.1012623508344586e+02, d22 = -0.7487995877610167e+01, d23 = -0.3480091861555747e+02,
                     d24 = -0.7992771707568823e+01, d25 = 0.1025137723295662e+01, d31 = -0.6762803392801253e+00,
                     d32 = 0.6087714651680015e+01, d33 = 0.1643084320892478e+02, d34 = 0.2476722511418386e+02,
                     d35 = -0.6594389125716872e+01;
    const int nx = nx_;
    const auto& tp = pb_.timepts;
    std::vector<R> f0(nx), J(nx * nx), ft(nx), y(nx), yt(nx), fy(nx), k1(nx), k2(nx), k3(nx), k4(nx), k5(nx),
        k6(nx), tmp(nx), tmpJ(nx * nx), tmpt(nx);
    Lu lu(nx);
    double t[W] = {}, h[W] = {};
    std::size_t next_out[W] = {};
    bool begin[W] = {}, rejected[W] = {}, last[W] = {}, acc[W] = {}, fresh[W] = {};
    for (;;) {
      bool loaded[W] = {};
      for (int l = 0; l < W; ++l) {
        if (!active(l) && load(l)) {
          t[l] = tp.front();
          next_out[l] = 1;
          begin[l] = true;
          loaded[l] = true;
        }
        begin[l] = begin[l] && active(l);
        if (begin[l]) fresh[l] = false;
      }
      start(loaded, tp.front());
      segment_jumps(begin, loaded, t);
      if (!any_active() || cancelled()) return;
      // f, df/dx, df/dt at (t, x) where the lane moved (not after a rejection)
      R tv(0.0);
      bool need = false, upd[W] = {};
      for (int l = 0; l < W; ++l) {
        if (!active(l)) continue;
        set_lane(tv, l, t[l]);
        upd[l] = !fresh[l];
        need = need || upd[l];
      }
      if (need) {
        eval_stiff(tv, x_, tmp, tmpJ, tmpt);
        const M m = lanes_where(upd);
        for (int j = 0; j < nx; ++j) f0[j] = select(m, tmp[j], f0[j]), ft[j] = select(m, tmpt[j], ft[j]);
        for (int j = 0; j < nx * nx; ++j) J[j] = select(m, tmpJ[j], J[j]);
        double span[W] = {};
        bool heur[W] = {}, any_heur = false;
        for (int l = 0; l < W; ++l) {
          if (!upd[l]) continue;
          ++st_[l].n_feval;
          ++st_[l].n_jac;
          fresh[l] = true;
          if (!begin[l]) continue;  // a run or a segment begins: the first step
          span[l] = seg_end(l) - t[l];
          h[l] = pb_.h0;
          heur[l] = pb_.h0 <= 0.0;
          any_heur = any_heur || heur[l];
        }
        if (any_heur) initial_step(heur, t, span, f0, k2, yt, h, 4.0);
        for (int l = 0; l < W; ++l)
          if (begin[l]) {
            h[l] = std::min({h[l], span[l], pb_.hmax});
            rejected[l] = false;
            begin[l] = false;
          }
      }
      R hv(1.0), tv2(0.0);
      for (int l = 0; l < W; ++l) {
        if (!active(l) || !pre_step(l, t[l], h[l], last[l])) continue;
        set_lane(hv, l, h[l]);
        set_lane(tv2, l, t[l]);
        st_[l].n_feval += 5;
      }
      if (!any_active()) continue;
      const R fac = R(1.0) / (R(gam) * hv), ih = R(1.0) / hv;
      for (int r = 0; r < nx; ++r)
        for (int c = 0; c < nx; ++c) {
          const R v = -J[c * nx + r];  // J is column-major
          lu.a[r * nx + c] = r == c ? v + fac : v;
        }
      const M singular = lu.factor();
      for (int j = 0; j < nx; ++j) k1[j] = f0[j] + hv * R(g1) * ft[j];
      lu.solve(k1.data());
      for (int j = 0; j < nx; ++j) yt[j] = x_[j] + R(a21) * k1[j];
      eval(tv2 + R(c2) * hv, yt, fy);
      for (int j = 0; j < nx; ++j) k2[j] = fy[j] + hv * R(g2) * ft[j] + ih * (R(c21) * k1[j]);
      lu.solve(k2.data());
      for (int j = 0; j < nx; ++j) yt[j] = x_[j] + (R(a31) * k1[j] + R(a32) * k2[j]);
      eval(tv2 + R(c3) * hv, yt, fy);
      for (int j = 0; j < nx; ++j) k3[j] = fy[j] + hv * R(g3) * ft[j] + ih * (R(c31) * k1[j] + R(c32) * k2[j]);
      lu.solve(k3.data());
      for (int j = 0; j < nx; ++j) yt[j] = x_[j] + (R(a41) * k1[j] + R(a42) * k2[j] + R(a43) * k3[j]);
      eval(tv2 + R(c4) * hv, yt, fy);
      for (int j = 0; j < nx; ++j)
        k4[j] = fy[j] + hv * R(g4) * ft[j] + ih * (R(c41) * k1[j] + R(c42) * k2[j] + R(c43) * k3[j]);
      lu.solve(k4.data());
      for (int j = 0; j < nx; ++j)
        yt[j] = x_[j] + (R(a51) * k1[j] + R(a52) * k2[j] + R(a53) * k3[j] + R(a54) * k4[j]);
      eval(tv2 + hv, yt, fy);
      for (int j = 0; j < nx; ++j)
        k5[j] = fy[j] + ih * (R(c51) * k1[j] + R(c52) * k2[j] + R(c53) * k3[j] + R(c54) * k4[j]);
      lu.solve(k5.data());
      for (int j = 0; j < nx; ++j) yt[j] = yt[j] + k5[j];
      eval(tv2 + hv, yt, fy);
      for (int j = 0; j < nx; ++j)
        k6[j] = fy[j] + ih * (R(c61) * k1[j] + R(c62) * k2[j] + R(c63) * k3[j] + R(c64) * k4[j] + R(c65) * k5[j]);
      lu.solve(k6.data());
      R err(0.0);
      M finite = lanes::le_m(R(0.0), R(0.0));
      for (int j = 0; j < nx; ++j) {
        y[j] = yt[j] + k6[j];
        const R sc = R(pb_.atol) + R(pb_.rtol) * lanes::L::fmax(lanes::detail::absv(x_[j]), lanes::detail::absv(y[j]));
        const R q = k6[j] / sc;
        err = err + q * q;
        finite = finite & lanes::eq_m(y[j] - y[j], R(0.0));
      }
      err = lanes::L::sqrt(err / R(double(nx)));
      const M ok = bounded(y);
      for (int l = 0; l < W; ++l) {
        acc[l] = false;
        if (!active(l)) continue;
        if (lane_of(singular, l)) {
          ++st_[l].n_rejected;
          h[l] *= C::SINGULAR_FACTOR;
          rejected[l] = true;
          continue;
        }
        double e = lane(err, l);
        if (!lane_of(finite, l) || !std::isfinite(e)) e = 1e10;
        if (e <= 1.0) {
          acc[l] = true;
          fresh[l] = false;
          const double end = seg_end(l), t_new = last[l] ? end : t[l] + h[l];
          while (next_out[l] < tp.size() && tp[next_out[l]] <= t_new) {
            double* o = row(l, next_out[l]);
            if (tp[next_out[l]] == t_new) {
              for (int j = 0; j < nx; ++j) o[j] = lane(y[j], l);
            } else {
              const double s = (tp[next_out[l]] - t[l]) / h[l], s1 = 1.0 - s;
              for (int j = 0; j < nx; ++j) {
                const double q1 = lane(k1[j], l), q2 = lane(k2[j], l), q3 = lane(k3[j], l), q4 = lane(k4[j], l),
                             q5 = lane(k5[j], l);
                const double e2 = d21 * q1 + d22 * q2 + d23 * q3 + d24 * q4 + d25 * q5;
                const double e3 = d31 * q1 + d32 * q2 + d33 * q3 + d34 * q4 + d35 * q5;
                o[j] = lane(x_[j], l) * s1 + s * (lane(y[j], l) + s1 * (e2 + s * e3));
              }
            }
            ++next_out[l];
          }
          t[l] = t_new;
          ++st_[l].n_steps;
          if (!lane_of(ok, l)) {
            fail(l, DIVERGED, t[l]);
            continue;
          }
          double fc = C::SAFETY * std::pow(std::max(e, 1e-10), -C::EXPONENT);
          fc = std::min(rejected[l] ? 1.0 : C::MAX_FACTOR, std::max(C::MIN_FACTOR, fc));
          if (!last[l]) h[l] = std::min(h[l] * fc, pb_.hmax);
          rejected[l] = false;
          if (last[l]) {
            if (std::size_t(seg_[l]) == pb_.breaks.size()) {
              finish(l);
            } else {
              set_segment(l, seg_[l] + 1);
              begin[l] = true;
            }
          }
        } else {
          ++st_[l].n_rejected;
          h[l] *= std::max(C::MIN_FACTOR, C::SAFETY * std::pow(e, -C::EXPONENT));
          rejected[l] = true;
        }
      }
      const M m = lanes_where(acc);
      for (int j = 0; j < nx; ++j) x_[j] = select(m, y[j], x_[j]);
    }
  }
};

template <class R>
void simulate_lanes(const KFn<R>* table, const SimProblem& pb, const SimBatch& io, Control& ctl, bool caller) {
  Lockstep<R>(table, pb, io, ctl, caller).run();
}

}  // namespace scarapid
