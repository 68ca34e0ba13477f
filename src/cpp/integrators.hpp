// Fixed-step RK4 / AB4 and adaptive Dormand-Prince 5(4) over any generated
// right-hand side f(t, x, [u], p) -> xdot. The input u is piecewise constant:
// segment s holds u_seg + s*nu, and every segment boundary is a restart
// (AB4 history dropped, Dormand-Prince steps land on it exactly).
#pragma once

#include <cstddef>
#include <vector>

#include "kernel.hpp"

namespace scarapid {

enum Status { OK = 0, DIVERGED = 1, MAX_STEPS = 2, STEP_UNDERFLOW = 3, EVAL_FAILED = 4 };

struct Stats {
  int status = OK;
  long n_steps = 0, n_rejected = 0, n_feval = 0;
  long fail_step = -1;  // index of the step that failed (1-based count of steps taken)
  double fail_time = 0.0;
  static constexpr int width = 6;
  void write(double* row) const;
};

// Evaluates one rhs kernel; checks its signature on construction.
class Rhs {
 public:
  explicit Rhs(const Kernel& k);
  int nx() const { return nx_; }
  int nu() const { return nu_; }
  int np() const { return np_; }
  // returns false if the generated call reported an error
  bool operator()(double t, const double* x, const double* u, const double* p, double* xdot);
  long n_feval = 0;

 private:
  Work w_;
  bool has_u_;
  int nx_, nu_, np_;
  double t_ = 0.0;
};

// Signature check shared with the bindings: throws std::invalid_argument.
void check_rhs_signature(const Kernel& k, int* nx, int* nu, int* np);

// The jump map x+ = g(t, x-, u, p) of a hybrid system (a digital controller's sample update),
// applied at the start of every segment (t0 and each breakpoint), before integration resumes.
class Jump {
 public:
  Jump(const Kernel& k, int nx, int nu, int np);
  bool operator()(double t, double* x, const double* u, const double* p);

 private:
  Work w_;
  std::vector<double> out_;
  double t_ = 0.0;
};

struct FixedStepProblem {
  int method;  // 0 = RK4, 1 = AB4 (RK4 start, restarted at every segment)
  double t0, h;
  long n_steps, out_every;
  std::vector<long> switch_steps;  // step index at which segment s+1 starts
  double div_bound;
};

// x_out holds (n_steps / out_every + 1) rows of nx values. ``jump`` (may be null) is applied at
// the start of every segment; the first output row is the state after the jump at t0.
Stats integrate_fixed(Rhs& f, const FixedStepProblem& pb, const double* x0, const double* u_seg,
                      const double* p, double* x_out, Jump* jump = nullptr);

struct AdaptiveProblem {
  std::vector<double> timepts;  // output times, increasing; integration spans [front, back]
  std::vector<double> breaks;   // segment boundaries strictly inside (front, back), increasing
  double rtol, atol, h0, hmax;
  long max_steps;
  double div_bound;
};

// Dormand-Prince 5(4) with Hairer's step control and 4th-order dense output; ``jump`` as above.
Stats integrate_dopri5(Rhs& f, const AdaptiveProblem& pb, const double* x0, const double* u_seg,
                       const double* p, double* x_out, Jump* jump = nullptr);

}  // namespace scarapid
