// The kernel table (built in, and the modules built at run time), the choice of instruction set at run time, statistics and threads.
#include "core.hpp"

#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace scarapid {

const Isa& isa_sse2();
const Isa& isa_avx2();
const Isa& isa_avx512();

namespace {
std::vector<int> list(std::initializer_list<int> v) { return std::vector<int>(v); }

std::deque<KernelInfo> make_table() {
  std::deque<KernelInfo> t;
#define SCARAPID_LANE(name, n_in, n_out, nnz_in, nnz_out) \
  t.push_back(KernelInfo{#name, int(t.size()), n_in, n_out, list({SCARAPID_UNPACK nnz_in}), list({SCARAPID_UNPACK nnz_out})});
#define SCARAPID_UNPACK(...) __VA_ARGS__
#define SCARAPID_STIFF(rhs)
#include "scarapid_lanes.inc"
#undef SCARAPID_LANE
#undef SCARAPID_STIFF
  std::map<std::string, int> index;
  for (const KernelInfo& k : t) {
    if (k.n_in > MAX_IN || k.n_out > MAX_OUT) throw std::logic_error(k.name + " has too many inputs or outputs");
    index[k.name] = k.index;
  }
#define SCARAPID_LANE(name, n_in, n_out, nnz_in, nnz_out)
#define SCARAPID_STIFF(rhs) t[index.at(#rhs)].stiff = index.at(#rhs "_stiff");
#include "scarapid_lanes.inc"
#undef SCARAPID_LANE
#undef SCARAPID_STIFF
#undef SCARAPID_UNPACK
  return t;
}

// The table and its index by name. Modules are added with the GIL held, and every lookup by name is
// made with it held (the bindings look kernels up before a long call releases it), so neither needs a
// lock of its own; a deque never moves the entries it holds.
std::deque<KernelInfo>& table() {
  static std::deque<KernelInfo> t = make_table();
  return t;
}

std::map<std::string, const KernelInfo*>& by_name() {
  static std::map<std::string, const KernelInfo*> m = [] {
    std::map<std::string, const KernelInfo*> out;
    for (const KernelInfo& k : table()) out[k.name] = &k;
    return out;
  }();
  return m;
}

const Isa* initial_isa() {
  const auto isas = supported_isas();
  const Isa* best = isas.back();
  if (const char* want = std::getenv("SCARAPID_ISA")) {  // for testing every table on one machine
    for (const Isa* i : isas)
      if (std::string(want) == i->name) best = i;
  }
  return best;
}

std::atomic<const Isa*>& active() {
  static std::atomic<const Isa*> a{initial_isa()};
  return a;
}
}  // namespace

const std::deque<KernelInfo>& kernels() { return table(); }

const KernelInfo* find_kernel(const std::string& name) {
  auto it = by_name().find(name);
  return it == by_name().end() ? nullptr : it->second;
}

std::vector<std::string> add_module(const Module& m) {
  const std::string abi = module_abi();
  if (m.abi == nullptr || abi != m.abi)
    throw std::invalid_argument("the module was compiled for another layout or C++ ABI (" +
                                std::string(m.abi ? m.abi : "none") + "; the core's: " + abi + ")");
  if (m.n_isas < 1 || m.isas == nullptr || std::strcmp(m.isas[0]->name, "scalar") != 0)
    throw std::invalid_argument("the module has no scalar table");
  std::vector<std::string> names;
  for (int i = 0; i < m.n_kernels; ++i) {
    const ModuleKernel& k = m.kernels[i];
    if (k.n_in < 1 || k.n_in > MAX_IN || k.n_out < 1 || k.n_out > MAX_OUT || k.stiff >= m.n_kernels)
      throw std::invalid_argument(std::string(k.name) + ": malformed module entry");
    if (by_name().count(k.name))
      throw std::invalid_argument(std::string("a kernel named ") + k.name + " is loaded already");
    names.push_back(k.name);
  }
  for (int i = 0; i < m.n_kernels; ++i) {
    const ModuleKernel& k = m.kernels[i];
    table().push_back(KernelInfo{k.name, i, k.n_in, k.n_out, std::vector<int>(k.nnz_in, k.nnz_in + k.n_in),
                                 std::vector<int>(k.nnz_out, k.nnz_out + k.n_out), k.stiff, m.isas, m.n_isas});
    by_name()[table().back().name] = &table().back();
  }
  return names;
}

void remove_kernels(const std::vector<std::string>& names) {
  for (const std::string& n : names) by_name().erase(n);
}

std::vector<const Isa*> supported_isas() {
  std::vector<const Isa*> out{&isa_scalar()};
#ifdef SCARAPID_HAVE_SSE2
  out.push_back(&isa_sse2());
#endif
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();
#ifdef SCARAPID_HAVE_AVX2
  if (__builtin_cpu_supports("avx2")) out.push_back(&isa_avx2());
#endif
#ifdef SCARAPID_HAVE_AVX512
  if (__builtin_cpu_supports("avx512f")) out.push_back(&isa_avx512());
#endif
#endif
  return out;
}

const Isa& active_isa() { return *active().load(); }

const Isa* find_isa(const std::string& name) {
  for (const Isa* i : supported_isas())
    if (name == i->name) return i;
  return nullptr;
}

const Isa& table_for(const KernelInfo& k, const Isa& want) {
  if (k.isas == nullptr) return want;
  for (int i = 0; i < k.n_isas; ++i)
    if (std::strcmp(k.isas[i]->name, want.name) == 0) return *k.isas[i];
  return *k.isas[0];
}

void set_active_isa(const std::string& name) {
  std::string names;
  for (const Isa* i : supported_isas()) {
    if (name == i->name) {
      active().store(i);
      return;
    }
    names += std::string(names.empty() ? "" : ", ") + i->name;
  }
  throw std::invalid_argument("isa must be one this CPU supports (" + names + "), got '" + name + "'");
}

void run_threads(int n_threads, Control& ctl, const std::function<void(bool)>& body) {
  if (n_threads <= 1) {
    body(true);
    return;
  }
  std::mutex mu;
  std::condition_variable cv;
  int running = n_threads - 1;
  std::vector<std::thread> pool;
  pool.reserve(n_threads - 1);
  for (int i = 1; i < n_threads; ++i)
    pool.emplace_back([&] {
      body(false);
      std::lock_guard<std::mutex> lock(mu);
      if (--running == 0) cv.notify_one();
    });
  body(true);
  {
    std::unique_lock<std::mutex> lock(mu);
    while (running > 0)
      if (!cv.wait_for(lock, Control::CHECK_INTERVAL, [&] { return running == 0; })) {
        lock.unlock();
        ctl.poll(true);
        lock.lock();
      }
  }
  for (auto& th : pool) th.join();
}

}  // namespace scarapid
