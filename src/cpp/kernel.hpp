// Generic access to generated functions: per-call scratch space and batched
// evaluation. Callers (the bindings) validate shapes; nothing here touches
// Python, so every loop can run without the GIL.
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

// One strided operand of a batched call: element i starts at ptr + i*stride
// (stride 0 broadcasts a single value to every point).
struct Operand {
  const double* ptr;
  std::size_t stride;
};

// Evaluate n points; outputs are dense column-major blocks of nnz_out[j]
// doubles at out[j] + i*nnz_out[j]. Returns the number of failed calls.
long eval_batch(const Kernel& k, std::size_t n, const std::vector<Operand>& in,
                const std::vector<double*>& out, int n_threads);

// Run body(begin, end) over [0, n) split into contiguous chunks on up to
// n_threads threads (n_threads <= 0: hardware concurrency).
template <class F>
void parallel_for(std::size_t n, int n_threads, F&& body);

int resolve_threads(int n_threads, std::size_t n);

}  // namespace scarapid

#include <thread>

template <class F>
void scarapid::parallel_for(std::size_t n, int n_threads, F&& body) {
  int nt = resolve_threads(n_threads, n);
  if (nt <= 1) {
    body(std::size_t(0), n);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(nt);
  std::size_t chunk = (n + nt - 1) / nt;
  for (int t = 0; t < nt; ++t) {
    std::size_t b = t * chunk, e = b + chunk < n ? b + chunk : n;
    if (b >= e) break;
    pool.emplace_back([&body, b, e] { body(b, e); });
  }
  for (auto& th : pool) th.join();
}
