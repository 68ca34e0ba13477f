// The compiled core's boundary: the kernel table, batched evaluation, the
// integration methods, their problems and statistics, and the control of a
// long call (work shared between threads, interruption). Nothing here
// touches Python; the bindings (bindings.cpp) validate every argument and
// provide the interruption check.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <deque>
#include <functional>
#include <string>
#include <vector>

namespace scarapid {

struct Isa;

// ---- kernels ----------------------------------------------------------------
struct KernelInfo {
  std::string name;
  int index;  // position in its tables: generated/scarapid_lanes.inc, or its module's
  int n_in, n_out;
  std::vector<int> nnz_in, nnz_out;
  int stiff = -1;  // index of the (f, df/dx, df/dt) companion of a right-hand side
  // the tables of the module built at run time that holds the kernel, scalar first; null: the built-in ones
  const Isa* const* isas = nullptr;
  int n_isas = 0;
};
constexpr int MAX_IN = 8, MAX_OUT = 16;

// every kernel: the built-in ones, then those of the modules added since (addresses never move)
const std::deque<KernelInfo>& kernels();
const KernelInfo* find_kernel(const std::string& name);  // nullptr if unknown

// One strided operand of a batched call: element i starts at ptr + i*stride
// (stride 0 broadcasts one value to every point).
struct Operand {
  const double* ptr;
  std::size_t stride;
};

// ---- integration ------------------------------------------------------------
enum class Method : int { RK4 = 0, AB4 = 1, DOPRI5 = 2, RODAS4 = 3 };
enum Status : int { OK = 0, DIVERGED = 1, MAX_STEPS = 2, STEP_UNDERFLOW = 3, INTERRUPTED = 4 };

// Step-size control of the adaptive methods: h_new = h * clamp(SAFETY * err^(-1/q), MIN_FACTOR, MAX_FACTOR),
// q the order of the embedded pair plus one; no growth right after a rejected step.
struct Dopri5Control {
  static constexpr double SAFETY = 0.9, MIN_FACTOR = 0.2, MAX_FACTOR = 10.0, EXPONENT = 0.2;
};
struct Rodas4Control {
  static constexpr double SAFETY = 0.9, MIN_FACTOR = 0.2, MAX_FACTOR = 6.0, EXPONENT = 0.25;
  // a singular iteration matrix halves the step (counted as a rejection)
  static constexpr double SINGULAR_FACTOR = 0.5;
};

struct Stats {
  int status = OK;
  long n_steps = 0, n_rejected = 0, n_feval = 0, n_jac = 0;
  long fail_step = -1;  // index of the step that failed (1-based count of steps taken)
  double fail_time = 0.0;
  static constexpr int WIDTH = 7;
  static constexpr const char* FIELDS[WIDTH] = {"status",     "n_steps",   "n_rejected", "n_feval",
                                                "n_jac",      "fail_step", "fail_time"};
  // inline: a module built at run time writes its rows without the core's symbols
  void write(double* row) const {
    row[0] = status;
    row[1] = double(n_steps);
    row[2] = double(n_rejected);
    row[3] = double(n_feval);
    row[4] = double(n_jac);
    row[5] = double(fail_step);
    row[6] = fail_time;
  }
};

struct SimProblem {
  Method method = Method::DOPRI5;
  const KernelInfo* rhs = nullptr;
  // the jump map x+ = g(t, x-, u, p) of a hybrid system (a digital controller's sample update),
  // applied at the start of every segment (t0 and each breakpoint), or null
  const KernelInfo* jump = nullptr;
  int nx = 0, nu = 0, np = 0;
  // fixed step: n_steps steps of h from t0, a row every out_every steps,
  // segment s + 1 starts at step switch_steps[s]
  double t0 = 0.0, h = 0.0;
  long n_steps = 0, out_every = 1;
  std::vector<long> switch_steps;
  // adaptive: output times (integration spans [front, back]) and breakpoints strictly inside
  std::vector<double> timepts, breaks;
  double rtol = 1e-8, atol = 1e-10, h0 = 0.0, hmax = 0.0;
  long max_steps = 1;
  double div_bound = 1e8;
  std::size_t n_rows = 0;  // output rows per run
};

// Runs i = 0 .. B-1: x0 + i*sx0, u + i*su (n_segments * nu values), p + i*sp;
// states to X + i*n_rows*nx, statistics to stats + i*Stats::WIDTH.
struct SimBatch {
  std::size_t B = 0;
  Operand x0{}, u{}, p{};
  double* X = nullptr;
  double* stats = nullptr;
};

// ---- control of a long call -------------------------------------------------
// Work items are handed out by ``take``; the calling thread calls ``poll``,
// which at most every CHECK_INTERVAL runs ``check`` (the bindings: reacquire
// the GIL and look for a pending signal) and cancels the call when it says so.
class Control {
 public:
  static constexpr std::chrono::milliseconds CHECK_INTERVAL{20};
  explicit Control(std::function<bool()> check) : check_(std::move(check)) {}
  // next work item, or n (none left, or cancelled)
  std::size_t take(std::size_t n, std::size_t chunk = 1) {
    if (cancelled()) return n;
    std::size_t i = next_.fetch_add(chunk, std::memory_order_relaxed);
    return i < n ? i : n;
  }
  bool cancelled() const { return cancelled_.load(std::memory_order_relaxed); }
  // true if the call is cancelled; only the calling thread runs the check
  bool poll(bool caller) {
    if (caller && check_) {
      auto now = std::chrono::steady_clock::now();
      if (now >= next_check_) {
        next_check_ = now + CHECK_INTERVAL;
        if (check_()) cancelled_.store(true, std::memory_order_relaxed);
      }
    }
    return cancelled();
  }

 private:
  std::function<bool()> check_;
  std::atomic<std::size_t> next_{0};
  std::atomic<bool> cancelled_{false};
  std::chrono::steady_clock::time_point next_check_ = std::chrono::steady_clock::now() + CHECK_INTERVAL;
};

// Run body(caller) on n_threads threads (the calling thread is one of them,
// with caller = true) until it returns; while waiting for the others the
// calling thread keeps polling.
void run_threads(int n_threads, Control& ctl, const std::function<void(bool)>& body);

// ---- the instruction sets ---------------------------------------------------
struct Isa {
  const char* name;
  int width;  // points per SIMD evaluation
  // evaluate kernel k at points [b, e); output j of point i at out[j] + i * nnz_out[j],
  // component c at offset c, or at order[j][c] where order and order[j] are given
  void (*eval)(const KernelInfo& k, std::size_t b, std::size_t e, const Operand* in, double* const* out,
               const int* const* order);
  // integrate runs taken from ctl until none is left or the call is cancelled
  void (*simulate)(const SimProblem& pb, const SimBatch& io, Control& ctl, bool caller);
};
const Isa& isa_scalar();  // double: one point at a time
// every instruction set this CPU can run, narrowest first (the scalar one first)
std::vector<const Isa*> supported_isas();
const Isa& active_isa();
void set_active_isa(const std::string& name);  // throws std::invalid_argument
const Isa* find_isa(const std::string& name);  // one this CPU supports, or nullptr
// the table of kernel k for the instruction set ``want``: the built-in one, or its module's table of that
// name (its scalar table when the module has none)
const Isa& table_for(const KernelInfo& k, const Isa& want);

// ---- modules built at run time ------------------------------------------------
// A family compiled at run time (scarapid._runtime) is a shared library built from these same headers
// (module.cpp, isa_impl.hpp) with the entry point ``extern "C" const scarapid::Module* scarapid_module()``:
// its kernels, as indices into its own tables, and those tables (scalar first). Its layout and its
// compiler's C++ ABI must be the core's: ``abi`` is module_abi() as the module was compiled, checked before
// anything else is read.
struct ModuleKernel {
  const char* name;
  int n_in, n_out;
  const int* nnz_in;
  const int* nnz_out;
  int stiff;  // index of the companion (f, df/dx, df/dt), or -1
};
struct Module {
  const char* abi;
  int n_kernels;
  const ModuleKernel* kernels;
  int n_isas;
  const Isa* const* isas;
};
// What both sides must agree on: this header's version, the structures' sizes, the C++ library's ABI.
inline std::string module_abi() {
  std::string s = "scarapid-module 1; sizes " + std::to_string(sizeof(KernelInfo)) + " " +
                  std::to_string(sizeof(SimProblem)) + " " + std::to_string(sizeof(SimBatch)) + " " +
                  std::to_string(sizeof(Control)) + " " + std::to_string(sizeof(Isa)) + " " +
                  std::to_string(sizeof(Module));
#if defined(_GLIBCXX_USE_CXX11_ABI)
  s += "; libstdc++ cxx11=" + std::to_string(_GLIBCXX_USE_CXX11_ABI);
#elif defined(_LIBCPP_VERSION)
  s += "; libc++ " + std::to_string(_LIBCPP_ABI_VERSION);
#endif
#if defined(__GXX_ABI_VERSION)
  s += "; gxx-abi " + std::to_string(__GXX_ABI_VERSION);
#endif
  return s;
}
// Add a module's kernels to the table; their names. Throws std::invalid_argument (another ABI, a name the
// table already holds, a malformed entry) and adds nothing then.
std::vector<std::string> add_module(const Module& m);
// Make kernels unreachable by name (a module that failed its check); their entries stay, unused.
void remove_kernels(const std::vector<std::string>& names);

}  // namespace scarapid
