// CasADi's own generated C, reached through generated/scarapid_registry.c:
// per-call scratch space. The compiled core evaluates the lane kernels
// (core.hpp); this is the reference they are tested against.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "registry.h"

namespace scarapid {

struct Kernel {
  const scarapid_fn* fn;
  std::vector<int> nnz_in, nnz_out;
  int sz_arg = 0, sz_res = 0, sz_iw = 0, sz_w = 0;
  explicit Kernel(const scarapid_fn* f);
  std::string name() const { return fn->name; }
};

// Look a generated function up by name; throws std::out_of_range if unknown.
const Kernel& kernel(const std::string& name);
std::vector<const Kernel*> all_kernels();

// Scratch space for one thread's calls of one kernel.
struct Work {
  const Kernel* k;
  std::vector<const double*> arg;
  std::vector<double*> res;
  std::vector<int> iw;
  std::vector<double> w;
  explicit Work(const Kernel& kern);
  int call() { return k->fn->eval(arg.data(), res.data(), iw.data(), w.data(), 0); }
};

}  // namespace scarapid
