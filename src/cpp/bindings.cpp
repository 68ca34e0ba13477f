// The thin binding: unpack arrays, release the GIL, call the C++ loops.
// Python (src/scarapid) validates every argument before it gets here; the
// checks below only guard memory safety.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>
#include <nanobind/stl/tuple.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "integrators.hpp"
#include "kernel.hpp"
#include "zgrid.hpp"

#ifndef SCARAPID_MANIFEST_DIGEST
#error "SCARAPID_MANIFEST_DIGEST must be defined by the build (from generated/MANIFEST.json)"
#endif

namespace nb = nanobind;
using namespace scarapid;

using In2 = nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using In1 = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Out2 = nb::ndarray<double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using Out3 = nb::ndarray<double, nb::ndim<3>, nb::c_contig, nb::device::cpu>;
using InL1 = nb::ndarray<const long long, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Out1 = nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using OutI1 = nb::ndarray<int, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

namespace {

void require(bool cond, const std::string& msg) {
  if (!cond) throw std::invalid_argument(msg);
}

// (rows, stride) of a batch operand that is either one row (broadcast) or n rows.
std::size_t batch_stride(const In2& a, std::size_t n, std::size_t width, const std::string& what) {
  require(a.shape(1) == width, what + ": expected " + std::to_string(width) + " columns, got " +
                                   std::to_string(a.shape(1)));
  require(a.shape(0) == 1 || a.shape(0) == n,
          what + ": expected 1 or " + std::to_string(n) + " rows, got " + std::to_string(a.shape(0)));
  return a.shape(0) == 1 ? 0 : width;
}

nb::list describe() {
  nb::list out;
  for (const Kernel* k : all_kernels()) {
    nb::list si, so;
    for (int i = 0; i < k->fn->n_in; ++i)
      si.append(nb::make_tuple(k->fn->shape_in[2 * i], k->fn->shape_in[2 * i + 1]));
    for (int i = 0; i < k->fn->n_out; ++i)
      so.append(nb::make_tuple(k->fn->shape_out[2 * i], k->fn->shape_out[2 * i + 1]));
    out.append(nb::make_tuple(k->name(), si, so));
  }
  return out;
}

long eval(const std::string& name, std::vector<In2> inputs, std::vector<Out2> outputs, int n_threads) {
  const Kernel& k = kernel(name);
  require(int(inputs.size()) == k.fn->n_in, name + ": wrong number of inputs");
  require(int(outputs.size()) == k.fn->n_out, name + ": wrong number of outputs");
  std::size_t n = outputs.empty() ? 0 : outputs[0].shape(0);
  std::vector<Operand> in;
  for (int j = 0; j < k.fn->n_in; ++j)
    in.push_back({inputs[j].data(), batch_stride(inputs[j], n, k.nnz_in[j], name + " input " + std::to_string(j))});
  std::vector<double*> out;
  for (int j = 0; j < k.fn->n_out; ++j) {
    require(outputs[j].shape(0) == n && outputs[j].shape(1) == std::size_t(k.nnz_out[j]),
            name + ": output buffer " + std::to_string(j) + " has the wrong shape");
    out.push_back(outputs[j].data());
  }
  nb::gil_scoped_release release;
  return eval_batch(k, n, in, out, n_threads);
}

struct BatchArgs {
  std::size_t B;
  std::size_t sx0, su, sp;
};

BatchArgs check_batch(const Kernel& k, const In2& x0, const In2& u, const In2& p, Out3& X, Out2& stats,
                      std::size_t n_rows, std::size_t n_seg) {
  int nx, nu, np;
  check_rhs_signature(k, &nx, &nu, &np);
  std::size_t B = X.shape(0);
  BatchArgs a{B, 0, 0, 0};
  a.sx0 = batch_stride(x0, B, nx, "x0");
  a.su = batch_stride(u, B, n_seg * nu, "u");
  a.sp = batch_stride(p, B, np, "p");
  require(X.shape(1) == n_rows && X.shape(2) == std::size_t(nx), "output buffer has the wrong shape");
  require(stats.shape(0) == B && stats.shape(1) == std::size_t(Stats::width), "stats buffer has the wrong shape");
  return a;
}

// Run integrate(rhs, x0_i, u_i, p_i, X_i) for every simulation i of a batch on
// n_threads threads, without the GIL; each thread has its own right-hand side.
template <class Integrate>
void run_batch(const Kernel& k, const Kernel* jk, const BatchArgs& a, const In2& x0, const In2& u, const In2& p,
               Out3& X, Out2& stats, int n_threads, Integrate integrate) {
  const double *px0 = x0.data(), *pu = u.data(), *pp = p.data();
  double *pX = X.data(), *pS = stats.data();
  const std::size_t row = X.shape(1) * X.shape(2);
  nb::gil_scoped_release release;
  parallel_for(a.B, n_threads, [&](std::size_t b, std::size_t e) {
    Rhs f(k);
    std::unique_ptr<Jump> jump;
    if (jk) jump = std::make_unique<Jump>(*jk, f.nx(), f.nu(), f.np());
    for (std::size_t i = b; i < e; ++i)
      integrate(f, jump.get(), px0 + i * a.sx0, pu + i * a.su, pp + i * a.sp, pX + i * row)
          .write(pS + i * Stats::width);
  });
}

// The jump map named ``jump`` (empty: none), checked against the right-hand side's sizes.
const Kernel* jump_kernel(const Kernel& k, const std::string& jump) {
  if (jump.empty()) return nullptr;
  const Kernel& jk = kernel(jump);
  int nx, nu, np;
  check_rhs_signature(k, &nx, &nu, &np);
  Jump probe(jk, nx, nu, np);  // throws if the sizes differ
  return &jk;
}

void simulate_fixed(const std::string& name, int method, double t0, double h, long n_steps, long out_every,
                    InL1 switch_steps, In2 x0, In2 u, In2 p, double div_bound, int n_threads, Out3 X,
                    Out2 stats, const std::string& jump) {
  const Kernel& k = kernel(name);
  const Kernel* jk = jump_kernel(k, jump);
  require(method == 0 || method == 1, "method must be 0 (rk4) or 1 (ab4)");
  require(h > 0 && n_steps >= 0 && out_every >= 1 && n_steps % out_every == 0, "bad step grid");
  FixedStepProblem pb{method, t0, h, n_steps, out_every, {}, div_bound};
  for (std::size_t i = 0; i < switch_steps.shape(0); ++i) pb.switch_steps.push_back(switch_steps(i));
  BatchArgs a = check_batch(k, x0, u, p, X, stats, n_steps / out_every + 1, pb.switch_steps.size() + 1);
  run_batch(k, jk, a, x0, u, p, X, stats, n_threads,
            [&pb](Rhs& f, Jump* jmp, const double* x, const double* uu, const double* pp, double* out) {
              return integrate_fixed(f, pb, x, uu, pp, out, jmp);
            });
}

void simulate_dopri5(const std::string& name, In1 timepts, In1 breaks, In2 x0, In2 u, In2 p, double rtol,
                     double atol, double h0, double hmax, long max_steps, double div_bound, int n_threads,
                     Out3 X, Out2 stats, const std::string& jump) {
  const Kernel& k = kernel(name);
  const Kernel* jk = jump_kernel(k, jump);
  AdaptiveProblem pb;
  pb.timepts.assign(timepts.data(), timepts.data() + timepts.shape(0));
  pb.breaks.assign(breaks.data(), breaks.data() + breaks.shape(0));
  require(pb.timepts.size() >= 2, "need at least two output times");
  require(rtol > 0 && atol > 0 && max_steps > 0 && hmax > 0, "tolerances and limits must be positive");
  pb.rtol = rtol;
  pb.atol = atol;
  pb.h0 = h0;
  pb.hmax = hmax;
  pb.max_steps = max_steps;
  pb.div_bound = div_bound;
  BatchArgs a = check_batch(k, x0, u, p, X, stats, pb.timepts.size(), pb.breaks.size() + 1);
  run_batch(k, jk, a, x0, u, p, X, stats, n_threads,
            [&pb](Rhs& f, Jump* jmp, const double* x, const double* uu, const double* pp, double* out) {
              return integrate_dopri5(f, pb, x, uu, pp, out, jmp);
            });
}

// ---- Ngamsom's Z grid (zgrid.hpp) ------------------------------------------
ZGridProblem zproblem(const In1& A, const In1& B, const In2& elems, double sign) {
  require(A.shape(0) == 36 && B.shape(0) == 12, "A must have 36 and B 12 entries (row-major 6x6, 6x2)");
  require(elems.shape(1) == 4, "elements must be rows (kind, row, col, width)");
  ZGridProblem pb;
  std::copy(A.data(), A.data() + 36, pb.A);
  std::copy(B.data(), B.data() + 12, pb.B);
  for (std::size_t j = 0; j < elems.shape(0); ++j) {
    const int kind = int(elems(j, 0)), row = int(elems(j, 1)), col = int(elems(j, 2));
    require((kind == 0 || kind == 1) && row >= 0 && row < 6 && col >= 0 && col < (kind == 0 ? 6 : 2),
            "bad uncertain element " + std::to_string(j));
    pb.elems.push_back({kind, row, col, elems(j, 3)});
  }
  pb.sign = sign;
  return pb;
}

long zgrid_surface(In1 A, In1 B, In2 elems, double sign, In1 rho, In1 eta, In1 P0, int n_threads, Out2 maxeig,
                   Out2 P, OutI1 status) {
  ZGridProblem pb = zproblem(A, B, elems, sign);
  const std::size_t nr = rho.shape(0), ne = eta.shape(0);
  require(P0.shape(0) == 36, "P0 must have 36 entries");
  require(maxeig.shape(0) == nr && maxeig.shape(1) == ne, "maxeig buffer has the wrong shape");
  require(P.shape(0) == nr && P.shape(1) == 36 && status.shape(0) == nr, "P/status buffers have the wrong shape");
  const double *pr = rho.data(), *pe = eta.data(), *pp = P0.data();
  double *pm = maxeig.data(), *pP = P.data();
  int* ps = status.data();
  nb::gil_scoped_release release;
  return zgrid(pb, pr, nr, pe, ne, pp, n_threads, pm, pP, ps);
}

int care_nk(In1 A, In1 B, double rho, In1 P_in, Out1 P_out) {
  require(A.shape(0) == 36 && B.shape(0) == 12 && P_in.shape(0) == 36 && P_out.shape(0) == 36, "bad sizes");
  return care_newton_kleinman(A.data(), B.data(), rho, P_in.data(), P_out.data());
}

void theorem1(In1 A, In1 B, In2 elems, double sign, In1 P, double rho, Out1 Z0, Out1 Z1) {
  ZGridProblem pb = zproblem(A, B, elems, sign);
  require(P.shape(0) == 36 && Z0.shape(0) == 36 && Z1.shape(0) == 36, "bad sizes");
  theorem1_z01(pb, P.data(), rho, Z0.data(), Z1.data());
}

void max_eig_jacobi(In2 Z, Out1 out) {
  require(Z.shape(1) == 36 && out.shape(0) == Z.shape(0), "bad sizes");
  double v[6];
  for (std::size_t i = 0; i < Z.shape(0); ++i) out(i) = sym6_max_eig_jacobi(Z.data() + 36 * i, v);
}

}  // namespace

NB_MODULE(_core, m) {
  m.doc() = "scarapid compiled kernels (private; use the scarapid package)";
  m.attr("MANIFEST_DIGEST") = SCARAPID_MANIFEST_DIGEST;
  m.attr("STATS_WIDTH") = Stats::width;
  m.def("functions", &describe, "(name, input shapes, output shapes) of every generated function");
  m.def("eval", &eval, nb::arg("name"), nb::arg("inputs"), nb::arg("outputs"), nb::arg("n_threads") = 1,
        "Evaluate a generated function on a batch; returns the number of failed calls.");
  m.def("simulate_fixed", &simulate_fixed, "Fixed-step RK4/AB4 batch simulation.");
  m.def("simulate_dopri5", &simulate_dopri5, "Adaptive Dormand-Prince 5(4) batch simulation.");
  m.def("zgrid_surface", &zgrid_surface, "Ngamsom's max eig Z(rho, eta) surface; returns Jacobi fallbacks.");
  m.def("care_nk", &care_nk, "Newton-Kleinman CARE step chain from a warm start; returns iterations or -1.");
  m.def("theorem1_z01", &theorem1, "Z0(rho), Z1(rho) of Theorem 1 for a CARE solution P.");
  m.def("max_eig_jacobi", &max_eig_jacobi, "Largest eigenvalue of symmetric 6x6 matrices (cyclic Jacobi).");
}
