#include "kernel.hpp"

#include <map>
#include <memory>
#include <stdexcept>

namespace scarapid {

Kernel::Kernel(const scarapid_fn* f) : fn(f) {
  for (int i = 0; i < f->n_in; ++i) nnz_in.push_back(f->shape_in[2 * i] * f->shape_in[2 * i + 1]);
  for (int i = 0; i < f->n_out; ++i) nnz_out.push_back(f->shape_out[2 * i] * f->shape_out[2 * i + 1]);
  f->work(&sz_arg, &sz_res, &sz_iw, &sz_w);
}

namespace {
const std::map<std::string, std::unique_ptr<Kernel>>& registry() {
  static const auto table = [] {
    std::map<std::string, std::unique_ptr<Kernel>> t;
    for (int i = 0; i < scarapid_n_functions; ++i)
      t.emplace(scarapid_functions[i].name, std::make_unique<Kernel>(&scarapid_functions[i]));
    return t;
  }();
  return table;
}
}  // namespace

const Kernel& kernel(const std::string& name) {
  auto it = registry().find(name);
  if (it == registry().end()) throw std::out_of_range("no generated function named '" + name + "'");
  return *it->second;
}

std::vector<const Kernel*> all_kernels() {
  std::vector<const Kernel*> out;
  for (auto& kv : registry()) out.push_back(kv.second.get());
  return out;
}

Work::Work(const Kernel& kern)
    : k(&kern), arg(kern.sz_arg > kern.fn->n_in ? kern.sz_arg : kern.fn->n_in, nullptr),
      res(kern.sz_res > kern.fn->n_out ? kern.sz_res : kern.fn->n_out, nullptr),
      iw(kern.sz_iw > 0 ? kern.sz_iw : 1), w(kern.sz_w > 0 ? kern.sz_w : 1) {}

}  // namespace scarapid
