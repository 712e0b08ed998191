#pragma once
// Running minima and maxima over arrays of doubles, two lanes at a time with SSE2 (part of every
// x86-64; plain scalar code elsewhere). For the scans that decide, each step, whether anything
// needs doing at all: the scene's events (src/core/scene_events.cpp) and the Verlet list's
// displacement check. GCC 12 does not vectorise a min or max reduction of doubles without
// -ffinite-math-only, and the scalar chain of minsd costs ~1 ns per grain.
//
// A NaN lane makes the result unspecified: callers recheck exactly what the extremes flag.
#include <algorithm>
#include <cmath>
#include <cstddef>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace silo {

// Two lanes of doubles, and the few operations the scans use.
struct Lanes {
#if defined(__SSE2__)
  __m128d v;
  static Lanes load(const double* p) { return {_mm_loadu_pd(p)}; }
  static Lanes all(double a) { return {_mm_set1_pd(a)}; }
  friend Lanes operator+(Lanes a, Lanes b) { return {_mm_add_pd(a.v, b.v)}; }
  friend Lanes operator-(Lanes a, Lanes b) { return {_mm_sub_pd(a.v, b.v)}; }
  friend Lanes operator*(Lanes a, Lanes b) { return {_mm_mul_pd(a.v, b.v)}; }
  friend Lanes min(Lanes a, Lanes b) { return {_mm_min_pd(a.v, b.v)}; }
  friend Lanes max(Lanes a, Lanes b) { return {_mm_max_pd(a.v, b.v)}; }
  friend Lanes abs(Lanes a) { return {_mm_andnot_pd(_mm_set1_pd(-0.0), a.v)}; }
  double lowest() const { return std::min(_mm_cvtsd_f64(v), _mm_cvtsd_f64(_mm_unpackhi_pd(v, v))); }
  double highest() const { return std::max(_mm_cvtsd_f64(v), _mm_cvtsd_f64(_mm_unpackhi_pd(v, v))); }
#else
  double v[2];
  static Lanes load(const double* p) { return {{p[0], p[1]}}; }
  static Lanes all(double a) { return {{a, a}}; }
  friend Lanes operator+(Lanes a, Lanes b) { return {{a.v[0] + b.v[0], a.v[1] + b.v[1]}}; }
  friend Lanes operator-(Lanes a, Lanes b) { return {{a.v[0] - b.v[0], a.v[1] - b.v[1]}}; }
  friend Lanes operator*(Lanes a, Lanes b) { return {{a.v[0] * b.v[0], a.v[1] * b.v[1]}}; }
  friend Lanes min(Lanes a, Lanes b) { return {{std::min(a.v[0], b.v[0]), std::min(a.v[1], b.v[1])}}; }
  friend Lanes max(Lanes a, Lanes b) { return {{std::max(a.v[0], b.v[0]), std::max(a.v[1], b.v[1])}}; }
  friend Lanes abs(Lanes a) { return {{std::fabs(a.v[0]), std::fabs(a.v[1])}}; }
  double lowest() const { return std::min(v[0], v[1]); }
  double highest() const { return std::max(v[0], v[1]); }
#endif
};

// The largest (a[i] - a0[i])^2 + (b[i] - b0[i])^2 over [i0, i1), four elements an iteration:
// the farthest displacement from reference positions a0, b0. Without them (nullptr), the
// largest a[i]^2 + b[i]^2: the fastest grain's squared speed.
inline double largest_square_sum(const double* a, const double* b, std::size_t i0, std::size_t i1,
                                 const double* a0 = nullptr, const double* b0 = nullptr) {
  auto sweep = [&]<bool kRelative>() {
    Lanes largest[2] = {Lanes::all(0), Lanes::all(0)};
    std::size_t i = i0;
    for (; i + 4 <= i1; i += 4)
      for (std::size_t l = 0; l < 2; ++l) {
        Lanes u = Lanes::load(a + i + 2 * l), v = Lanes::load(b + i + 2 * l);
        if constexpr (kRelative) u = u - Lanes::load(a0 + i + 2 * l), v = v - Lanes::load(b0 + i + 2 * l);
        largest[l] = max(largest[l], u * u + v * v);
      }
    double result = max(largest[0], largest[1]).highest();
    for (; i < i1; ++i) {
      const double u = kRelative ? a[i] - a0[i] : a[i], v = kRelative ? b[i] - b0[i] : b[i];
      result = std::max(result, u * u + v * v);
    }
    return result;
  };
  return a0 ? sweep.template operator()<true>() : sweep.template operator()<false>();
}

}  // namespace silo
