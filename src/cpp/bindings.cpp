// The binding: argument checks of the hot entry points, release of the GIL,
// the calls into the core. Arrays that are already C-contiguous float64
// ndarrays are used in place; anything else goes through the package's own
// converter (scarapid._validate.real_array), so both paths give the same
// results and the same errors. Every error an argument can cause is raised
// as scarapid.ParameterError with a message naming the argument.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "core.hpp"
#include "kernel.hpp"
#include "zgrid.hpp"

#ifndef SCARAPID_MANIFEST_DIGEST
#error "SCARAPID_MANIFEST_DIGEST must be defined by the build (from generated/MANIFEST.json)"
#endif
#ifndef SCARAPID_SOURCE_HASHES
#error "SCARAPID_SOURCE_HASHES must be defined by the build (sha256 of every compiled generated/ file)"
#endif

namespace nb = nanobind;
using namespace scarapid;

using In1 = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using In2 = nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using InL1 = nb::ndarray<const long long, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Out1 = nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Out2 = nb::ndarray<double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using Out3 = nb::ndarray<double, nb::ndim<3>, nb::c_contig, nb::device::cpu>;
using OutI1 = nb::ndarray<int, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

namespace {

// ---- errors -------------------------------------------------------------------
struct ParamError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// A Python error is already set (a signal handler raised, a converter failed).
struct PythonErrorSet {};

PyObject* python_class(const char* module, const char* name) {
  nb::object cls = nb::module_::import_(module).attr(name);
  return cls.release().ptr();  // kept for the life of the process
}
PyObject* parameter_error() {
  static PyObject* cls = python_class("scarapid.errors", "ParameterError");
  return cls;
}
PyObject* real_array_fn() {
  static PyObject* fn = python_class("scarapid._validate", "real_array");
  return fn;
}

void require(bool cond, const std::string& msg) {
  if (!cond) throw ParamError(msg);
}

std::string shape_str(const npy_intp* shape, int ndim) {
  std::string s = "(";
  for (int i = 0; i < ndim; ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + (ndim == 1 ? ",)" : ")");
}

std::string float_str(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return std::to_string(v);
}

// ---- arrays ---------------------------------------------------------------------
// A float64 C-contiguous view of an argument: the caller's array itself when
// it is one (never written), else the converter's copy.
struct Arr {
  nb::object owner;
  PyArrayObject* a = nullptr;
  const double* data = nullptr;
  int ndim = 0;
  const npy_intp* shape = nullptr;
  npy_intp size = 0;
  bool original = false;  // the caller's own memory
};

bool fast(PyObject* o) {
  if (!PyArray_CheckExact(o)) return false;
  PyArrayObject* a = reinterpret_cast<PyArrayObject*>(o);
  return PyArray_TYPE(a) == NPY_DOUBLE && PyArray_ISNOTSWAPPED(a) && PyArray_IS_C_CONTIGUOUS(a) &&
         PyArray_ISALIGNED(a);
}

bool any_nonfinite(const double* v, std::size_t n);

void check_finite(const Arr& r, const char* name) {
  if (!any_nonfinite(r.data, std::size_t(r.size))) return;
  for (npy_intp i = 0; i < r.size; ++i) {
    const double v = r.data[i];
    if (v - v == 0.0) continue;  // finite
    std::string idx = "(";
    npy_intp rem = i, stride = r.size;
    for (int d = 0; d < r.ndim; ++d) {
      stride /= r.shape[d];
      idx += (d ? ", " : "") + std::to_string(rem / stride);
      rem %= stride;
    }
    idx += r.ndim == 1 ? ",)" : ")";
    throw ParamError(std::string(name) + " must be finite; entry " + idx + " is " + float_str(v));
  }
}

Arr as_real(PyObject* value, const char* name) {
  Arr r;
  if (fast(value)) {
    r.owner = nb::borrow(value);
    r.original = true;
  } else {
    PyObject* conv = PyObject_CallFunction(real_array_fn(), "Os", value, name);
    if (!conv) throw PythonErrorSet();
    r.owner = nb::steal(conv);
  }
  r.a = reinterpret_cast<PyArrayObject*>(r.owner.ptr());
  r.data = static_cast<const double*>(PyArray_DATA(r.a));
  r.ndim = PyArray_NDIM(r.a);
  r.shape = PyArray_DIMS(r.a);
  r.size = PyArray_SIZE(r.a);
  if (r.original) check_finite(r, name);
  return r;
}

// (rows, single) of an argument that is one point (width,) or a batch (n, width)
npy_intp points(const Arr& r, int width, const char* name, bool* single) {
  if (r.ndim == 1 && r.shape[0] == width) {
    *single = true;
    return 1;
  }
  if (r.ndim == 2 && r.shape[1] == width && r.shape[0] > 0) {
    *single = false;
    return r.shape[0];
  }
  throw ParamError(std::string(name) + " must have shape (" + std::to_string(width) + ",) or (n, " +
                   std::to_string(width) + ") with n >= 1, got " + shape_str(r.shape, r.ndim));
}

npy_intp same_batch(const std::vector<npy_intp>& rows, const std::vector<std::string>& names) {
  npy_intp n = 1;
  for (npy_intp k : rows) n = std::max(n, k);
  for (npy_intp k : rows)
    if (k != 1 && k != n) {
      std::string lens;
      for (std::size_t i = 0; i < rows.size(); ++i)
        lens += (i ? ", " : "") + names[i] + ": " + std::to_string(rows[i]);
      throw ParamError("batch lengths differ (" + lens + "); each must be 1 or the same n");
    }
  return n;
}

nb::object new_array(int ndim, const npy_intp* shape) {
  PyObject* o = PyArray_SimpleNew(ndim, const_cast<npy_intp*>(shape), NPY_DOUBLE);
  if (!o) throw PythonErrorSet();
  return nb::steal(o);
}
double* data_of(const nb::object& o) { return static_cast<double*>(PyArray_DATA((PyArrayObject*)o.ptr())); }

// Whether two arrays' memory overlaps. Both are contiguous blocks here (an output
// buffer must be C-contiguous, an input used in place is C-contiguous), so the
// overlap of their extents is exact: the same answer as numpy.shares_memory.
bool shares_memory(PyArrayObject* a, PyArrayObject* b) {
  const char* pa = static_cast<const char*>(PyArray_DATA(a));
  const char* pb = static_cast<const char*>(PyArray_DATA(b));
  const npy_intp na = PyArray_NBYTES(a), nb_ = PyArray_NBYTES(b);
  return na > 0 && nb_ > 0 && pa < pb + nb_ && pb < pa + na;
}

// ---- interruption -----------------------------------------------------------------
// The check a long call runs every ~20 ms on its calling thread: take the GIL
// back briefly and run any pending signal handler (Ctrl-C raises there).
bool signal_pending() {
  nb::gil_scoped_acquire gil;
  return PyErr_CheckSignals() != 0;
}

// Run fn with the GIL released when the work is long; raise what the check found.
template <class F>
void long_call(bool release, int n_threads, F fn) {
  Control ctl(release ? std::function<bool()>(signal_pending) : std::function<bool()>());
  if (release) {
    nb::gil_scoped_release nogil;
    run_threads(n_threads, ctl, [&](bool caller) { fn(ctl, caller); });
  } else {
    fn(ctl, true);
  }
  if (ctl.cancelled()) throw PythonErrorSet();
}

// ---- evaluation -----------------------------------------------------------------------
// How one output is handed back: dense (n, nnz) columns as generated, or shaped like the
// Arm methods: (n, rows) / (n,) / (n, rows, cols) in C order, without n for one point.
struct Layout {
  int rows, cols;
};

constexpr std::size_t CHUNK = 512;       // points per work item
constexpr std::size_t RELEASE_AT = 256;  // batches from this size release the GIL

struct Evaluation {
  const KernelInfo* k;
  std::vector<Operand> in;
  std::size_t n;
  std::vector<double*> out;       // final buffers
  std::vector<Layout> layout;     // empty: dense columns
  std::vector<std::size_t> first_bad;  // per output: first non-finite point (n if none)
  const Isa* isa = nullptr;       // the table to use; null: the active one for batches, scalar below its width
};

// true if any of v[0..n) is inf or NaN (a branch-free pass the compiler vectorises)
bool any_nonfinite(const double* v, std::size_t n) {
  constexpr std::uint64_t EXP = 0x7ff0000000000000ULL;
  std::uint64_t bad = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t u;
    std::memcpy(&u, v + i, sizeof u);
    bad |= (u & EXP) == EXP;
  }
  return bad != 0;
}

void run_eval(Evaluation& ev, int n_threads) {
  const KernelInfo& k = *ev.k;
  const Isa& isa = ev.isa ? *ev.isa : table_for(k, ev.n >= std::size_t(active_isa().width) ? active_isa() : isa_scalar());
  ev.first_bad.assign(k.n_out, ev.n);
  // row-major destinations of matrix outputs (the kernels write column-major)
  std::vector<std::vector<int>> orders(k.n_out);
  std::vector<const int*> order(k.n_out, nullptr);
  bool any_order = false;
  for (int j = 0; j < k.n_out && !ev.layout.empty(); ++j) {
    const Layout& L = ev.layout[j];
    if (L.cols <= 1) continue;
    for (int c = 0; c < L.rows * L.cols; ++c) orders[j].push_back((c % L.rows) * L.cols + c / L.rows);
    order[j] = orders[j].data();
    any_order = true;
  }
  std::mutex mu;
  const bool release = ev.n >= RELEASE_AT;
  const int nt = release ? std::max(1, std::min<int>(n_threads, int((ev.n + CHUNK - 1) / CHUNK))) : 1;
  long_call(release, nt, [&](Control& ctl, bool caller) {
    std::vector<std::size_t> bad(k.n_out, ev.n);
    for (;;) {
      const std::size_t b = ctl.take(ev.n, CHUNK);
      if (b >= ev.n || ctl.poll(caller)) break;
      const std::size_t e = std::min(ev.n, b + CHUNK);
      isa.eval(k, b, e, ev.in.data(), ev.out.data(), any_order ? order.data() : nullptr);
      for (int j = 0; j < k.n_out; ++j) {
        const int m = k.nnz_out[j];
        const double* o = ev.out[j] + b * m;
        if (bad[j] == ev.n && any_nonfinite(o, (e - b) * m))
          for (std::size_t i = 0; i < (e - b) * m; ++i)
            if (!(o[i] - o[i] == 0.0)) {
              bad[j] = b + i / m;
              break;
            }
      }
    }
    std::lock_guard<std::mutex> lock(mu);
    for (int j = 0; j < k.n_out; ++j) ev.first_bad[j] = std::min(ev.first_bad[j], bad[j]);
  });
}

void check_outputs(const Evaluation& ev, const std::vector<std::string>& out_names) {
  for (int j = 0; j < ev.k->n_out; ++j)
    if (ev.first_bad[j] < ev.n)
      throw ParamError(ev.k->name + ": output " + out_names[j] + " is not finite at point " +
                       std::to_string(ev.first_bad[j]) +
                       " (overflow or a value outside the function's domain); check the magnitudes of the "
                       "inputs and parameters");
}

const KernelInfo& kernel_named(const std::string& name) {
  const KernelInfo* k = find_kernel(name);
  require(k != nullptr, "no generated function '" + name + "'");
  return *k;
}

// A generated function bound to one parameter vector, called like an Arm method:
// f(*args) with each argument one point (w,) or a batch (n, w).
class Bound {
 public:
  Bound(const std::string& name, In1 p, std::vector<std::string> argnames, std::vector<std::string> outnames,
        std::vector<std::tuple<int, int>> shapes)
      : k_(&kernel_named(name)), p_(p.data(), p.data() + p.shape(0)), argnames_(std::move(argnames)),
        outnames_(std::move(outnames)) {
    const KernelInfo& k = *k_;
    require(int(argnames_.size()) == k.n_in - 1, name + ": expected " + std::to_string(k.n_in - 1) + " argument names");
    require(int(p_.size()) == k.nnz_in[k.n_in - 1], name + ": p must have " + std::to_string(k.nnz_in[k.n_in - 1]) +
                                                         " entries");
    require(int(outnames_.size()) == k.n_out && int(shapes.size()) == k.n_out, name + ": one name and shape per output");
    for (int j = 0; j < k.n_out; ++j) {
      Layout L{std::get<0>(shapes[j]), std::get<1>(shapes[j])};
      require(L.rows * L.cols == k.nnz_out[j], name + ": output shape does not match the kernel");
      layout_.push_back(L);
    }
    for (const auto& s : argnames_) argc_.push_back(s.c_str());
  }

  nb::object call(nb::args args) const {
    const KernelInfo& k = *k_;
    const int na = k.n_in - 1;
    if (int(args.size()) != na)
      throw ParamError(k.name + " takes " + std::to_string(na) + " argument(s), got " + std::to_string(args.size()));
    Arr arr[MAX_IN];
    std::vector<npy_intp> rows(na);
    bool single = true;
    for (int j = 0; j < na; ++j) {
      arr[j] = as_real(args[j].ptr(), argc_[j]);
      bool one;
      rows[j] = points(arr[j], k.nnz_in[j], argc_[j], &one);
      single = single && one;
    }
    const npy_intp n = na == 1 ? rows[0] : same_batch(rows, argnames_);
    Evaluation ev{k_, {}, std::size_t(n), {}, layout_, {}};
    for (int j = 0; j < na; ++j) ev.in.push_back({arr[j].data, rows[j] == 1 ? 0 : std::size_t(k.nnz_in[j])});
    ev.in.push_back({p_.data(), 0});
    std::vector<nb::object> outs;
    for (int j = 0; j < k.n_out; ++j) {
      const Layout& L = layout_[j];
      npy_intp shape[3] = {n, L.rows, L.cols};
      int nd = L.cols > 1 ? 3 : (L.rows > 1 ? 2 : 1);
      outs.push_back(single ? new_array(nd - 1, shape + 1) : new_array(nd, shape));
      ev.out.push_back(data_of(outs.back()));
    }
    run_eval(ev, 1);
    check_outputs(ev, outnames_);
    std::vector<nb::object> res;
    for (int j = 0; j < k.n_out; ++j) {
      if (single && layout_[j].rows * layout_[j].cols == 1) {
        PyArrayObject* a = (PyArrayObject*)outs[j].ptr();
        res.push_back(nb::steal(PyArray_Scalar(PyArray_DATA(a), PyArray_DESCR(a), outs[j].ptr())));
      } else {
        res.push_back(outs[j]);
      }
    }
    if (res.size() == 1) return res[0];
    nb::list l;
    for (auto& o : res) l.append(o);
    return nb::tuple(l);
  }

  const std::string& name() const { return k_->name; }

 private:
  const KernelInfo* k_;
  std::vector<double> p_;
  std::vector<std::string> argnames_, outnames_;
  std::vector<const char*> argc_;
  std::vector<Layout> layout_;
};

// scarapid.evaluate: inputs (n_i, size) or (size,), outputs dense (n, nnz) columns.
nb::list evaluate(const std::string& name, nb::tuple args, std::vector<std::string> innames,
                  std::vector<std::string> outnames, nb::object out, int n_threads, const std::string& isa) {
  const KernelInfo& k = kernel_named(name);
  const Isa* table = nullptr;  // a table asked for by name (a module's check tests each of its tables)
  if (!isa.empty()) {
    const Isa* want = find_isa(isa);
    require(want != nullptr, "isa must be one this CPU supports, got '" + isa + "'");
    table = &table_for(k, *want);
    require(std::strcmp(table->name, want->name) == 0, name + " has no " + isa + " table");
  }
  require(int(args.size()) == k.n_in,
          name + " takes " + std::to_string(k.n_in) + " inputs, got " + std::to_string(args.size()));
  require(int(innames.size()) == k.n_in && int(outnames.size()) == k.n_out, name + ": one name per input and output");
  Arr arr[MAX_IN];
  std::vector<npy_intp> rows(k.n_in);
  for (int j = 0; j < k.n_in; ++j) {
    arr[j] = as_real(args[j].ptr(), innames[j].c_str());
    const Arr& a = arr[j];
    const int w = k.nnz_in[j];
    if (a.ndim == 1 && a.shape[0] == w) {
      rows[j] = 1;
    } else if (a.ndim == 2 && a.shape[1] == w && a.shape[0] > 0) {
      rows[j] = a.shape[0];
    } else {
      throw ParamError(name + ": input " + innames[j] + " must have shape (n, " + std::to_string(w) + "), got " +
                       shape_str(a.shape, a.ndim));
    }
  }
  const npy_intp n = same_batch(rows, innames);
  Evaluation ev{&k, {}, std::size_t(n), {}, {}, {}, table};
  for (int j = 0; j < k.n_in; ++j) ev.in.push_back({arr[j].data, rows[j] == 1 ? 0 : std::size_t(k.nnz_in[j])});
  nb::list result;
  if (out.is_none()) {
    for (int j = 0; j < k.n_out; ++j) {
      npy_intp shape[2] = {n, k.nnz_out[j]};
      result.append(new_array(2, shape));
      ev.out.push_back(data_of(result[j]));
    }
  } else {
    require(nb::isinstance<nb::list>(out) || nb::isinstance<nb::tuple>(out),
            "out must be a list of arrays, one per output");
    require(int(nb::len(out)) == k.n_out, name + " has " + std::to_string(k.n_out) + " outputs, got " +
                                              std::to_string(nb::len(out)) + " buffers");
    for (int j = 0; j < k.n_out; ++j) {
      nb::object o = out[j];
      const std::string nm = "out[" + std::to_string(j) + "]";
      PyObject* p = o.ptr();
      if (!PyArray_Check(p) || PyArray_TYPE((PyArrayObject*)p) != NPY_DOUBLE) {
        std::string got = std::string(Py_TYPE(p)->tp_name);
        if (PyArray_Check(p)) got += " " + nb::cast<std::string>(nb::str(o.attr("dtype")));
        throw ParamError(nm + " must be a float64 numpy array, got " + got);
      }
      PyArrayObject* a = (PyArrayObject*)p;
      npy_intp want[2] = {n, k.nnz_out[j]};
      if (PyArray_NDIM(a) != 2 || PyArray_DIM(a, 0) != n || PyArray_DIM(a, 1) != k.nnz_out[j])
        throw ParamError(nm + " must have shape " + shape_str(want, 2) + ", got " +
                         shape_str(PyArray_DIMS(a), PyArray_NDIM(a)));
      require(PyArray_IS_C_CONTIGUOUS(a) && PyArray_ISWRITEABLE(a) && PyArray_ISALIGNED(a) && PyArray_ISNOTSWAPPED(a),
              nm + " must be C-contiguous and writeable");
      for (int i = 0; i < j; ++i)
        require(!shares_memory(a, (PyArrayObject*)nb::object(out[i]).ptr()),
                nm + " shares memory with out[" + std::to_string(i) + "]; every output needs its own buffer");
      for (int i = 0; i < k.n_in; ++i)
        if (arr[i].original)
          require(!shares_memory(a, arr[i].a),
                  nm + " shares memory with input " + innames[i] + "; outputs cannot overwrite inputs");
      result.append(o);
      ev.out.push_back(static_cast<double*>(PyArray_DATA(a)));
    }
  }
  run_eval(ev, n_threads);
  check_outputs(ev, outnames);
  return result;
}

// ---- simulation -------------------------------------------------------------------------
std::size_t batch_stride(const In2& a, std::size_t n, std::size_t width, const std::string& what) {
  require(a.shape(1) == width, what + ": expected " + std::to_string(width) + " columns, got " +
                                   std::to_string(a.shape(1)));
  require(a.shape(0) == 1 || a.shape(0) == n,
          what + ": expected 1 or " + std::to_string(n) + " rows, got " + std::to_string(a.shape(0)));
  return a.shape(0) == 1 ? 0 : width;
}

void simulate(const std::string& rhs, Method method, double t0, double h, long n_steps, long out_every,
              InL1 switch_steps, In1 timepts, In1 breaks, double rtol, double atol, double h0, double hmax,
              long max_steps, double div_bound, In2 x0, In2 u, In2 p, int n_threads, Out3 X, Out2 stats,
              const std::string& jump) {
  const KernelInfo& k = kernel_named(rhs);
  require(k.n_in == 3 || k.n_in == 4, rhs + " is not a right-hand side f(t, x, [u], p)");
  require(k.nnz_in[0] == 1 && k.nnz_out[0] == k.nnz_in[1], rhs + " is not a right-hand side f(t, x, [u], p)");
  const KernelInfo* jk = nullptr;
  if (!jump.empty()) {
    jk = &kernel_named(jump);
    require(k.n_in == 4 && jk->n_in == 4 && jk->n_out == 1 && jk->nnz_in == k.nnz_in && jk->nnz_out[0] == k.nnz_in[1],
            jump + " is not a jump map g(t, x, u, p) -> x of the right-hand side's sizes");
    require(jk->isas == k.isas, jump + " and " + rhs + " are not in the same module");
  }
  require(n_threads >= 1, "n_threads must be >= 1");
  require(max_steps >= 1, "max_steps must be >= 1");
  SimProblem pb;
  pb.method = method;
  pb.rhs = &k;
  pb.jump = jk;
  pb.nx = k.nnz_in[1];
  pb.nu = k.n_in == 4 ? k.nnz_in[2] : 0;
  pb.np = k.nnz_in[k.n_in - 1];
  pb.max_steps = max_steps;
  pb.div_bound = div_bound;
  std::size_t n_seg;
  if (method == Method::RK4 || method == Method::AB4) {
    require(h > 0 && n_steps >= 0 && out_every >= 1 && n_steps % out_every == 0, "bad step grid");
    pb.t0 = t0;
    pb.h = h;
    pb.n_steps = n_steps;
    pb.out_every = out_every;
    for (std::size_t i = 0; i < switch_steps.shape(0); ++i) {
      require(switch_steps(i) > 0 && switch_steps(i) < n_steps && (i == 0 || switch_steps(i) > switch_steps(i - 1)),
              "switch steps must increase strictly inside the step grid");
      pb.switch_steps.push_back(long(switch_steps(i)));
    }
    pb.n_rows = std::size_t(n_steps / out_every) + 1;
    n_seg = pb.switch_steps.size() + 1;
  } else {
    require(method == Method::DOPRI5 || k.stiff >= 0, rhs + " has no generated Jacobian for the stiff method");
    pb.timepts.assign(timepts.data(), timepts.data() + timepts.shape(0));
    pb.breaks.assign(breaks.data(), breaks.data() + breaks.shape(0));
    require(pb.timepts.size() >= 2, "need at least two output times");
    for (std::size_t i = 1; i < pb.timepts.size(); ++i) require(pb.timepts[i] > pb.timepts[i - 1], "timepts must increase");
    for (std::size_t i = 0; i < pb.breaks.size(); ++i)
      require(pb.breaks[i] > (i ? pb.breaks[i - 1] : pb.timepts.front()) && pb.breaks[i] < pb.timepts.back(),
              "breakpoints must increase strictly inside the time span");
    require(rtol > 0 && atol > 0 && hmax > 0 && h0 >= 0, "tolerances and step bounds must be positive");
    pb.rtol = rtol;
    pb.atol = atol;
    pb.h0 = h0;
    pb.hmax = hmax;
    pb.n_rows = pb.timepts.size();
    n_seg = pb.breaks.size() + 1;
  }
  SimBatch io;
  io.B = X.shape(0);
  require(X.shape(1) == pb.n_rows && X.shape(2) == std::size_t(pb.nx), "output buffer has the wrong shape");
  require(stats.shape(0) == io.B && stats.shape(1) == std::size_t(Stats::WIDTH), "stats buffer has the wrong shape");
  io.x0 = {x0.data(), batch_stride(x0, io.B, pb.nx, "x0")};
  io.u = {u.data(), batch_stride(u, io.B, n_seg * pb.nu, "u")};
  io.p = {p.data(), batch_stride(p, io.B, pb.np, "p")};
  io.X = X.data();
  io.stats = stats.data();
  const Isa& isa = table_for(k, io.B >= 2 ? active_isa() : isa_scalar());
  const int nt = std::max(1, std::min<int>(n_threads, int((io.B + isa.width - 1) / isa.width)));
  long_call(true, nt, [&](Control& ctl, bool caller) { isa.simulate(pb, io, ctl, caller); });
}

// ---- Ngamsom's Z grid (zgrid.hpp) ------------------------------------------------------------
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
  require(nr >= 1 && ne >= 1, "rho and eta need at least one value each");
  require(n_threads >= 1, "n_threads must be >= 1");
  require(P0.shape(0) == 36, "P0 must have 36 entries");
  require(maxeig.shape(0) == nr && maxeig.shape(1) == ne, "maxeig buffer has the wrong shape");
  require(P.shape(0) == nr && P.shape(1) == 36 && status.shape(0) == nr, "P/status buffers have the wrong shape");
  const double *pr = rho.data(), *pe = eta.data(), *pp = P0.data();
  double *pm = maxeig.data(), *pP = P.data();
  int* ps = status.data();
  long fallbacks = 0;
  long_call(true, 1, [&](Control& ctl, bool) { fallbacks = zgrid(pb, pr, nr, pe, ne, pp, n_threads, ctl, pm, pP, ps); });
  return fallbacks;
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

// ---- CasADi's own C (the reference the lane kernels are tested against) --------------------
void eval_reference(const std::string& name, std::vector<In2> inputs, std::vector<Out2> outputs) {
  const Kernel& k = kernel(name);
  require(int(inputs.size()) == k.fn->n_in && int(outputs.size()) == k.fn->n_out, name + ": wrong number of arrays");
  const std::size_t n = outputs.empty() ? 0 : outputs[0].shape(0);
  for (int j = 0; j < k.fn->n_in; ++j) {
    (void)batch_stride(inputs[j], n, k.nnz_in[j], name + " input " + std::to_string(j));
  }
  for (int j = 0; j < k.fn->n_out; ++j)
    require(outputs[j].shape(0) == n && outputs[j].shape(1) == std::size_t(k.nnz_out[j]),
            name + ": output buffer " + std::to_string(j) + " has the wrong shape");
  Work w(k);
  for (std::size_t i = 0; i < n; ++i) {
    for (int j = 0; j < k.fn->n_in; ++j) w.arg[j] = inputs[j].data() + (inputs[j].shape(0) == 1 ? 0 : i * k.nnz_in[j]);
    for (int j = 0; j < k.fn->n_out; ++j) w.res[j] = outputs[j].data() + i * k.nnz_out[j];
    w.call();
  }
}

nb::list describe() {
  nb::list out;
  for (const KernelInfo& k : kernels()) {
    if (find_kernel(k.name) != &k) continue;  // removed (a module that failed its check), or replaced
    if (k.name.size() > 6 && k.name.compare(k.name.size() - 6, 6, "_stiff") == 0 &&
        find_kernel(k.name.substr(0, k.name.size() - 6)) && find_kernel(k.name.substr(0, k.name.size() - 6))->stiff == k.index)
      continue;  // a companion, not a generated function of the manifest
    out.append(nb::make_tuple(k.name, k.nnz_in, k.nnz_out, k.stiff >= 0));
  }
  return out;
}

nb::dict source_hashes() {
  nb::dict d;
  const char* text = SCARAPID_SOURCE_HASHES;  // "name=sha256,name=sha256,..."
  std::string s(text);
  std::size_t pos = 0;
  while (pos < s.size()) {
    std::size_t semi = s.find(',', pos), eq = s.find('=', pos);
    if (semi == std::string::npos) semi = s.size();
    d[nb::str(s.substr(pos, eq - pos).c_str())] = nb::str(s.substr(eq + 1, semi - eq - 1).c_str());
    pos = semi + 1;
  }
  return d;
}

}  // namespace

NB_MODULE(_core, m) {
  if (_import_array() < 0) throw nb::python_error();
  // Arms cached in module globals still hold their bound kernels when the interpreter exits
  nb::set_leak_warnings(false);
  nb::register_exception_translator([](const std::exception_ptr& p, void*) {
    try {
      std::rethrow_exception(p);
    } catch (const ParamError& e) {
      PyErr_SetString(parameter_error(), e.what());
    } catch (const PythonErrorSet&) {
      // the Python error indicator is already set
    }
  });

  m.doc() = "scarapid compiled kernels (private; use the scarapid package)";
  m.attr("MANIFEST_DIGEST") = SCARAPID_MANIFEST_DIGEST;
  m.attr("STATS_FIELDS") = nb::make_tuple(Stats::FIELDS[0], Stats::FIELDS[1], Stats::FIELDS[2], Stats::FIELDS[3],
                                          Stats::FIELDS[4], Stats::FIELDS[5], Stats::FIELDS[6]);
  m.attr("STATS_WIDTH") = Stats::WIDTH;
  static_assert(Stats::WIDTH == 7, "STATS_FIELDS lists every field");

  nb::enum_<Method>(m, "Method", "Integration methods of the compiled core.")
      .value("RK4", Method::RK4, "classical Runge-Kutta 4, fixed step")
      .value("AB4", Method::AB4, "Adams-Bashforth 4, started with RK4, fixed step")
      .value("DOPRI5", Method::DOPRI5, "Dormand-Prince 5(4), adaptive, dense output")
      .value("RODAS4", Method::RODAS4, "Rosenbrock RODAS 4(3), stiffly accurate, adaptive, dense output");
  nb::enum_<Status>(m, "Status", "Outcome of one simulation run.")
      .value("OK", OK)
      .value("DIVERGED", DIVERGED)
      .value("MAX_STEPS", MAX_STEPS)
      .value("STEP_UNDERFLOW", STEP_UNDERFLOW)
      .value("INTERRUPTED", INTERRUPTED);
  nb::dict control;
  control["dopri5"] = nb::make_tuple(Dopri5Control::SAFETY, Dopri5Control::MIN_FACTOR, Dopri5Control::MAX_FACTOR);
  control["rodas4"] = nb::make_tuple(Rodas4Control::SAFETY, Rodas4Control::MIN_FACTOR, Rodas4Control::MAX_FACTOR);
  m.attr("STEP_CONTROL") = control;

  m.def("functions", &describe, "(name, nnz of each input, nnz of each output, has a stiff companion) per function.");
  m.def("source_hashes", &source_hashes, "sha256 of every generated/ file compiled into this module.");
  m.def("isa", [] { return std::string(active_isa().name); }, "Instruction set of the batched kernels.");
  m.def("isas", [] {
        std::vector<std::string> names;
        for (const Isa* i : supported_isas()) names.push_back(i->name);
        return names;
      }, "Instruction sets this CPU supports, narrowest first.");
  m.def("set_isa", [](const std::string& name) {
        try {
          set_active_isa(name);
        } catch (const std::invalid_argument& e) {
          throw ParamError(e.what());
        }
      }, nb::arg("name"), "Choose the instruction set of the batched kernels (for testing).");
  m.def("lane_width", [] { return active_isa().width; }, "Points per SIMD evaluation of the active instruction set.");
  m.def("module_abi", [] { return module_abi(); },
        "Layout and C++ ABI a module built at run time must be compiled for (scarapid._runtime).");
  m.def("add_module", [](std::uintptr_t entry) {
        auto fn = reinterpret_cast<const Module* (*)()>(entry);
        require(fn != nullptr, "add_module: no entry point");
        try {
          return add_module(*fn());
        } catch (const std::invalid_argument& e) {
          throw ParamError(e.what());
        }
      }, nb::arg("entry"),
        "Add the kernels of a module built at run time, given the address of its scarapid_module(); their names.");
  m.def("remove_kernels", &remove_kernels, nb::arg("names"),
        "Make kernels of a module unreachable by name (one that failed its check).");

  nb::class_<Bound>(m, "Bound", "A generated function bound to one parameter vector, called like an Arm method.")
      .def(nb::init<const std::string&, In1, std::vector<std::string>, std::vector<std::string>,
                    std::vector<std::tuple<int, int>>>(),
           nb::arg("name"), nb::arg("p"), nb::arg("argnames"), nb::arg("outnames"), nb::arg("shapes"))
      .def("__call__", &Bound::call, nb::arg("args"), "Evaluate at one point (w,) or a batch (n, w) per argument.")
      .def_prop_ro("name", &Bound::name);
  m.def("evaluate", &evaluate, nb::arg("name"), nb::arg("args"), nb::arg("innames"), nb::arg("outnames"),
        nb::arg("out").none(), nb::arg("n_threads"), nb::arg("isa") = "",
        "Evaluate a generated function on a batch; dense (n, nnz) column-major outputs (isa: one table by name).");
  m.def("eval_reference", &eval_reference, nb::arg("name"), nb::arg("inputs"), nb::arg("outputs"),
        "CasADi's own generated C for the same function (serial; the reference of the lane kernels).");
  m.def("simulate", &simulate, nb::arg("rhs"), nb::arg("method"), nb::arg("t0"), nb::arg("h"), nb::arg("n_steps"),
        nb::arg("out_every"), nb::arg("switch_steps"), nb::arg("timepts"), nb::arg("breaks"), nb::arg("rtol"),
        nb::arg("atol"), nb::arg("h0"), nb::arg("hmax"), nb::arg("max_steps"), nb::arg("div_bound"), nb::arg("x0"),
        nb::arg("u"), nb::arg("p"), nb::arg("n_threads"), nb::arg("X"), nb::arg("stats"), nb::arg("jump") = "",
        "Integrate a batch of runs (lockstep SIMD lanes over threads, without the GIL).");
  m.def("zgrid_surface", &zgrid_surface, nb::arg("A"), nb::arg("B"), nb::arg("elems"), nb::arg("sign"),
        nb::arg("rho"), nb::arg("eta"), nb::arg("P0"), nb::arg("n_threads"), nb::arg("maxeig"), nb::arg("P"),
        nb::arg("status"), "Ngamsom's max eig Z(rho, eta) surface; returns Jacobi fallbacks.");
  m.def("care_nk", &care_nk, nb::arg("A"), nb::arg("B"), nb::arg("rho"), nb::arg("P_in"), nb::arg("P_out"),
        "Newton-Kleinman CARE step chain from a warm start; returns iterations or -1.");
  m.def("theorem1_z01", &theorem1, nb::arg("A"), nb::arg("B"), nb::arg("elems"), nb::arg("sign"), nb::arg("P"),
        nb::arg("rho"), nb::arg("Z0"), nb::arg("Z1"), "Z0(rho), Z1(rho) of Theorem 1 for a CARE solution P.");
  m.def("max_eig_jacobi", &max_eig_jacobi, nb::arg("Z"), nb::arg("out"),
        "Largest eigenvalue of symmetric 6x6 matrices (cyclic Jacobi).");
}
