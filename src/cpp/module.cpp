// The entry point of a family built at run time (scarapid._runtime): the family's kernels, read from its
// scarapid_lanes.inc as the core reads its own, and its tables: the scalar one and, with
// SCARAPID_MODULE_SIMD (the name of an isa_*.cpp function), one SIMD table, each compiled from
// isa_impl.hpp with SCARAPID_FAMILY. The core adds them with add_module (core.hpp) after checking abi.
#include <cstring>
#include <string>

#include "core.hpp"

namespace scarapid {
const Isa& isa_scalar();
#ifdef SCARAPID_MODULE_SIMD
const Isa& SCARAPID_MODULE_SIMD();
#endif

namespace {
#define SCARAPID_UNPACK(...) __VA_ARGS__
#define SCARAPID_LANE(name, n_in, n_out, nnz_in, nnz_out) \
  const int name##_nnz_in[] = {SCARAPID_UNPACK nnz_in}, name##_nnz_out[] = {SCARAPID_UNPACK nnz_out};
#define SCARAPID_STIFF(rhs)
#include "scarapid_lanes.inc"
#undef SCARAPID_LANE

ModuleKernel KERNELS[] = {
#define SCARAPID_LANE(name, n_in, n_out, nnz_in, nnz_out) {#name, n_in, n_out, name##_nnz_in, name##_nnz_out, -1},
#include "scarapid_lanes.inc"
#undef SCARAPID_LANE
#undef SCARAPID_STIFF
#undef SCARAPID_UNPACK
};
constexpr int N_KERNELS = int(sizeof(KERNELS) / sizeof(KERNELS[0]));

int index_of(const char* name) {
  for (int i = 0; i < N_KERNELS; ++i)
    if (std::strcmp(KERNELS[i].name, name) == 0) return i;
  return -1;
}

const Module& module() {
  static const Module m = [] {
#define SCARAPID_LANE(name, n_in, n_out, nnz_in, nnz_out)
#define SCARAPID_STIFF(rhs) KERNELS[index_of(#rhs)].stiff = index_of(#rhs "_stiff");
#include "scarapid_lanes.inc"
#undef SCARAPID_LANE
#undef SCARAPID_STIFF
    static const std::string abi = module_abi();
#ifdef SCARAPID_MODULE_SIMD
    static const Isa* const isas[] = {&isa_scalar(), &SCARAPID_MODULE_SIMD()};
#else
    static const Isa* const isas[] = {&isa_scalar()};
#endif
    return Module{abi.c_str(), N_KERNELS, KERNELS, int(sizeof(isas) / sizeof(isas[0])), isas};
  }();
  return m;
}
}  // namespace
}  // namespace scarapid

extern "C" __attribute__((visibility("default"))) const scarapid::Module* scarapid_module() {
  return &scarapid::module();
}
