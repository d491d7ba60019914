#pragma once
/// The sines and cosines of two angles at once, for the models' vector fields (two angles per
/// evaluation in the arc-foot walker's). For double: one SIMD evaluation of both angles
/// (xsimd's sincos on a 2-lane register, about 1.4 ulp), defined in sim/fast_integrator_factory.cpp
/// so that no installed header includes xsimd and the fast integrators there inline it; in a
/// Runge-Kutta stage chain it costs about 18 ns against 26 ns for two glibc calls
/// (docs/performance.md). For other scalar types (dual numbers for the Jacobians, the
/// ensemble's SIMD packs) their own sin and cos.
#include <cmath>

namespace saunter {

struct SinCosPair {
  double sa, ca, sb, cb;
};

/// sin a, cos a, sin b, cos b (any finite or non-finite inputs, as std::sin and std::cos).
SinCosPair sincos_pair(double a, double b);

template <class T>
void sincos_pair(const T& a, const T& b, T& sa, T& ca, T& sb, T& cb) {
  using std::cos, std::sin;
  sa = sin(a), ca = cos(a), sb = sin(b), cb = cos(b);
}

inline void sincos_pair(double a, double b, double& sa, double& ca, double& sb, double& cb) {
  const SinCosPair r = sincos_pair(a, b);
  sa = r.sa, ca = r.ca, sb = r.sb, cb = r.cb;
}

}  // namespace saunter
