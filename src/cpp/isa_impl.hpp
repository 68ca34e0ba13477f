// One instruction set's tables: every lane kernel instantiated for the number
// type SCARAPID_REAL, the batched evaluation and the lockstep integrators.
// Included once per isa_*.cpp, each compiled with its own -m flags. With SCARAPID_FAMILY the same
// tables are those of one family built at run time (scarapid._runtime): its family_lanes.hpp and its
// scarapid_lanes.inc, found on the include path of that build (module.cpp is its entry point).
#include "engine.hpp"
#ifdef SCARAPID_FAMILY
#include "family_lanes.hpp"
#else
#include "ngamsom_lanes.hpp"
#include "zhang_lanes.hpp"
#endif

#ifndef SCARAPID_REAL
#error "define SCARAPID_REAL (the number type) and SCARAPID_ISA (the table's name) before including isa_impl.hpp"
#endif

namespace scarapid {
namespace {
typedef SCARAPID_REAL Real;

const KFn<Real> TABLE[] = {
#define SCARAPID_LANE(name, n_in, n_out, nnz_in, nnz_out) &lanes::name<Real>,
#define SCARAPID_STIFF(rhs)
#include "scarapid_lanes.inc"
#undef SCARAPID_LANE
#undef SCARAPID_STIFF
};

void eval(const KernelInfo& k, std::size_t b, std::size_t e, const Operand* in, double* const* out,
          const int* const* order) {
  eval_range<Real>(TABLE, k, b, e, in, out, order);
}

void simulate(const SimProblem& pb, const SimBatch& io, Control& ctl, bool caller) {
  simulate_lanes<Real>(TABLE, pb, io, ctl, caller);
}
}  // namespace

const Isa& SCARAPID_ISA() {
  static const Isa isa{SCARAPID_ISA_NAME, lanes::width<Real>, &eval, &simulate};
  return isa;
}
}  // namespace scarapid
