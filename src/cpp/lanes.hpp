// The number types of the lane kernels (generated/<m>_lanes.hpp) and their
// math: double (one point) and V<W>, W doubles in one SIMD register (one
// point per lane). Every function is written once, as a template over the
// number type, so a lane of V<W> performs exactly the IEEE operations that
// double performs: results agree bit for bit between one point and a lane,
// and between CPUs (the build turns floating-point contraction off).
//
// sin and cos are musl's kernels with a branch-free two-round Cody-Waite
// reduction (good to 118 bits for |x| < 1e6); larger arguments, acos and
// atan2 are computed per lane by the C library.
#pragma once

#include <cmath>
#include <cstring>

namespace scarapid::lanes {

// GCC ignores vector_size on a typedef that depends on a template parameter,
// so each width has its own pair of types.
template <int W> struct VecTypes;
template <> struct VecTypes<2> {
  typedef double vd __attribute__((vector_size(16)));
  typedef long long vm __attribute__((vector_size(16)));
};
template <> struct VecTypes<4> {
  typedef double vd __attribute__((vector_size(32)));
  typedef long long vm __attribute__((vector_size(32)));
};
template <> struct VecTypes<8> {
  typedef double vd __attribute__((vector_size(64)));
  typedef long long vm __attribute__((vector_size(64)));
};

template <int W>
struct V {
  typedef typename VecTypes<W>::vd vd;
  typedef typename VecTypes<W>::vm vm;
  vd v;
  V() = default;
  V(double s) : v(vd{} + s) {}  // NOLINT: broadcast, as for double
  explicit V(vd x) : v(x) {}
  double lane(int i) const { return v[i]; }
  static V load(const double* p) {
    V r;
    std::memcpy(&r.v, p, sizeof(vd));
    return r;
  }
  void store(double* p) const { std::memcpy(p, &v, sizeof(vd)); }
};

template <int W> inline V<W> operator+(V<W> a, V<W> b) { return V<W>(a.v + b.v); }
template <int W> inline V<W> operator-(V<W> a, V<W> b) { return V<W>(a.v - b.v); }
template <int W> inline V<W> operator*(V<W> a, V<W> b) { return V<W>(a.v * b.v); }
template <int W> inline V<W> operator/(V<W> a, V<W> b) { return V<W>(a.v / b.v); }
template <int W> inline V<W> operator-(V<W> a) { return V<W>(-a.v); }
template <int W> inline V<W>& operator+=(V<W>& a, V<W> b) { return a = a + b; }
template <int W> inline V<W>& operator-=(V<W>& a, V<W> b) { return a = a - b; }
template <int W> inline V<W>& operator*=(V<W>& a, V<W> b) { return a = a * b; }

// ---- masks: bool for double, an integer vector (all ones / zero) for V<W> --
template <class R> struct Mask { typedef bool type; };
template <int W> struct Mask<V<W>> { typedef typename V<W>::vm type; };
template <class R> using mask_t = typename Mask<R>::type;

inline bool lt_m(double a, double b) { return a < b; }
inline bool le_m(double a, double b) { return a <= b; }
inline bool eq_m(double a, double b) { return a == b; }
inline bool ne_m(double a, double b) { return a != b; }
inline double select(bool m, double a, double b) { return m ? a : b; }
inline bool any(bool m) { return m; }
inline bool not_m(bool m) { return !m; }
inline double lane(double x, int) { return x; }
inline void set_lane(double& x, int, double v) { x = v; }
template <class R> constexpr int width = 1;
template <int W> constexpr int width<V<W>> = W;

template <int W> inline typename V<W>::vm lt_m(V<W> a, V<W> b) { return a.v < b.v; }
template <int W> inline typename V<W>::vm le_m(V<W> a, V<W> b) { return a.v <= b.v; }
template <int W> inline typename V<W>::vm eq_m(V<W> a, V<W> b) { return a.v == b.v; }
template <int W> inline typename V<W>::vm ne_m(V<W> a, V<W> b) { return a.v != b.v; }
template <int W> inline V<W> select(typename V<W>::vm m, V<W> a, V<W> b) {
  typedef typename V<W>::vm vm;
  typedef typename V<W>::vd vd;
  return V<W>((vd)(((vm)a.v & m) | ((vm)b.v & ~m)));
}
template <class M> inline bool any(M m) {
  for (int i = 0; i < int(sizeof(M) / 8); ++i)
    if (m[i]) return true;
  return false;
}
template <class M> inline M not_m(M m) { return ~m; }
template <int W> inline double lane(V<W> x, int i) { return x.v[i]; }
template <int W> inline void set_lane(V<W>& x, int i, double v) { x.v[i] = v; }
// the mask of lanes [0, n)
inline bool first_lanes(double, int n) { return n > 0; }
template <int W> inline typename V<W>::vm first_lanes(V<W>, int n) {
  typename V<W>::vm m;
  for (int i = 0; i < W; ++i) m[i] = i < n ? -1 : 0;
  return m;
}

// apply a scalar function lane by lane
template <class F> inline double per_lane(F f, double x) { return f(x); }
template <int W, class F> inline V<W> per_lane(F f, V<W> x) {
  V<W> r;
  for (int i = 0; i < W; ++i) r.v[i] = f(x.v[i]);
  return r;
}
template <class F> inline double per_lane(F f, double x, double y) { return f(x, y); }
template <int W, class F> inline V<W> per_lane(F f, V<W> x, V<W> y) {
  V<W> r;
  for (int i = 0; i < W; ++i) r.v[i] = f(x.v[i], y.v[i]);
  return r;
}

namespace detail {
// round to nearest (ties to even) for |x| < 2^51, by the same two additions for every type
template <class R> inline R rint51(R x) {
  const R big = 0x1.8p52;
  return (x + big) - big;
}
template <class R> inline R absv(R x) { return select(lt_m(x, R(0.0)), -x, x); }

constexpr double TRIG_MAX = 1.0e6;  // two-round reduction exact below 2^20 pi/2
constexpr double INVPIO2 = 6.36619772367581382433e-01;
constexpr double PIO2_1 = 1.57079632673412561417e+00;   // first 33 bits of pi/2
constexpr double PIO2_2 = 6.07710050630396597660e-11;   // next 33 bits
constexpr double PIO2_2T = 2.02226624879595063154e-21;  // pi/2 - (PIO2_1 + PIO2_2)
constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                 S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                 S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                 C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                 C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;

template <class R> inline R ksin(R x, R y) {  // musl __sin(x, y, 1), |x| <= pi/4
  const R z = x * x, w = z * z;
  const R r = R(S2) + z * (R(S3) + z * R(S4)) + z * w * (R(S5) + z * R(S6));
  const R v = z * x;
  return x - ((z * (R(0.5) * y - v * r) - y) - v * R(S1));
}
template <class R> inline R kcos(R x, R y) {  // musl __cos(x, y), |x| <= pi/4
  const R z = x * x, w = z * z;
  const R r = z * (R(C1) + z * (R(C2) + z * R(C3))) + w * w * (R(C4) + z * (R(C5) + z * R(C6)));
  const R hz = R(0.5) * z, one_hz = R(1.0) - hz;
  return one_hz + (((R(1.0) - one_hz) - hz) + (z * r - x * y));
}

// sin (cosine = false) or cos of x
template <class R> inline R sincos(R x, bool cosine) {
  const auto big = not_m(le_m(absv(x), R(TRIG_MAX)));  // also inf and NaN
  const R fn = rint51(x * R(INVPIO2));
  R r = x - fn * R(PIO2_1);
  const R t = r;
  R w = fn * R(PIO2_2);
  r = t - w;
  w = fn * R(PIO2_2T) - ((t - r) - w);
  const R y0 = r - w, y1 = (r - y0) - w;
  const R j = fn - R(4.0) * rint51(fn * R(0.25));  // quadrant in {-2, -1, 0, 1, 2}
  const auto odd = eq_m(j, R(1.0)) | eq_m(j, R(-1.0));
  const auto neg = cosine ? (eq_m(j, R(1.0)) | eq_m(j, R(2.0)) | eq_m(j, R(-2.0)))
                          : (lt_m(j, R(0.0)) | eq_m(j, R(2.0)));
  R out;
  if constexpr (width<R> == 1) {  // one point: only the polynomial it needs (the same values)
    out = (odd != cosine) ? kcos(y0, y1) : ksin(y0, y1);
  } else {
    const R s = ksin(y0, y1), c = kcos(y0, y1);
    out = cosine ? select(odd, s, c) : select(odd, c, s);
  }
  out = select(neg, -out, out);
  if (any(big)) {
    for (int i = 0; i < width<R>; ++i)
      if (!(std::fabs(lane(x, i)) <= TRIG_MAX))
        set_lane(out, i, cosine ? std::cos(lane(x, i)) : std::sin(lane(x, i)));
  }
  return out;
}
}  // namespace detail

// ---- the operations of the generated kernels (codegen/lanes.py) ------------
namespace L {
template <class R> inline R sin(R x) { return detail::sincos(x, false); }
template <class R> inline R cos(R x) { return detail::sincos(x, true); }
template <class R> inline R sqrt(R x) {
  return per_lane([](double a) { return __builtin_sqrt(a); }, x);
}
template <class R> inline R acos(R x) {
  return per_lane([](double a) { return std::acos(a); }, x);
}
template <class R> inline R atan2(R y, R x) {
  return per_lane([](double a, double b) { return std::atan2(a, b); }, y, x);
}
template <class R> inline R lt(R a, R b) { return select(lt_m(a, b), R(1.0), R(0.0)); }
template <class R> inline R le(R a, R b) { return select(le_m(a, b), R(1.0), R(0.0)); }
template <class R> inline R eq(R a, R b) { return select(eq_m(a, b), R(1.0), R(0.0)); }
template <class R> inline R ne(R a, R b) { return select(ne_m(a, b), R(1.0), R(0.0)); }
template <class R> inline R land(R a, R b) {
  return select(ne_m(a, R(0.0)) & ne_m(b, R(0.0)), R(1.0), R(0.0));
}
template <class R> inline R fabs(R x) {
  return per_lane([](double a) { return __builtin_fabs(a); }, x);
}
// casadi_sign: -1, 1, or x itself for 0 and NaN
template <class R> inline R sign(R x) {
  return select(lt_m(x, R(0.0)), R(-1.0), select(lt_m(R(0.0), x), R(1.0), x));
}
template <class R> inline R exp(R x) {
  return per_lane([](double a) { return std::exp(a); }, x);
}
template <class R> inline R tanh(R x) {
  return per_lane([](double a) { return std::tanh(a); }, x);
}
template <class R> inline R floor(R x) {
  return per_lane([](double a) { return std::floor(a); }, x);
}
template <class R> inline R lnot(R a) { return select(eq_m(a, R(0.0)), R(1.0), R(0.0)); }
template <class R> inline R if_else_zero(R c, R x) { return select(ne_m(c, R(0.0)), x, R(0.0)); }
// C99 fmin/fmax: a NaN argument yields the other one
template <class R> inline R fmin(R a, R b) {
  return select(ne_m(a, a), b, select(lt_m(b, a), b, a));
}
template <class R> inline R fmax(R a, R b) {
  return select(ne_m(a, a), b, select(lt_m(a, b), b, a));
}
}  // namespace L

}  // namespace scarapid::lanes
