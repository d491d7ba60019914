#pragma once
/// Shared event bookkeeping of both integrators: the three swing-phase events and their directions.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include <boost/math/tools/toms748_solve.hpp>

#include "saunter/model/fall_reason.hpp"

namespace saunter::sim::detail {

/// Event 0: heel strike (guard decreasing through 0); 1: stance leg turns back (rate increasing
/// through 0); 2: hip height minus threshold decreasing through 0.
inline constexpr int kEventCount = 3;
inline constexpr std::array<int, kEventCount> kEventDirection{-1, +1, -1};
inline constexpr std::array<FallReason, kEventCount> kEventReason{
    FallReason::none, FallReason::walked_backward, FallReason::hip_too_low};

/// A value and its time derivative along the flow (forward mode), for the events' rates. The
/// events are sums and a cosine of the state, so their exact rates cost a sine beside the cosine;
/// a central difference along the flow cost two more evaluations of every event. T is double or
/// the ensemble's SIMD pack.
template <class T>
struct FlowDual {
  T v, d;
  friend FlowDual operator+(const FlowDual& a, const FlowDual& b) { return {a.v + b.v, a.d + b.d}; }
  friend FlowDual operator+(const FlowDual& a, double b) { return {a.v + b, a.d}; }
  friend FlowDual operator+(double a, const FlowDual& b) { return {a + b.v, b.d}; }
  friend FlowDual operator-(const FlowDual& a, const FlowDual& b) { return {a.v - b.v, a.d - b.d}; }
  friend FlowDual operator-(const FlowDual& a, const T& b) { return {a.v - b, a.d}; }
  friend FlowDual operator*(double a, const FlowDual& b) { return {a * b.v, a * b.d}; }
  friend FlowDual operator*(const FlowDual& a, double b) { return {a.v * b, a.d * b}; }
  friend FlowDual operator*(const FlowDual& a, const FlowDual& b) { return {a.v * b.v, a.d * b.v + a.v * b.d}; }
  friend FlowDual cos(const FlowDual& a) {
    using std::cos, std::sin;
    return {cos(a.v), -sin(a.v) * a.d};
  }
  friend FlowDual sin(const FlowDual& a) {
    using std::cos, std::sin;
    return {sin(a.v), cos(a.v) * a.d};
  }
};

/// A state x moving at dx/dt = f, as the models' event kernels take it (x[i], X::Scalar).
template <class T>
struct FlowState {
  using Scalar = FlowDual<T>;
  const T* x;
  const T* f;
  Scalar operator[](int i) const { return {x[i], f[i]}; }
};

/// The three events of `model` at x and their exact rates along dx/dt = f (T: double, or a SIMD
/// pack of lanes), in kEventCount order; hip_min is the hip-height threshold.
template <class T, class Model>
std::array<FlowDual<T>, kEventCount> flow_events(const Model& model, const T* x, const T* f, const T& hip_min) {
  const FlowState<T> s{x, f};
  return {model.guard_t(s), model.backward_t(s), model.hip_height_t(s) - hip_min};
}

/// Whether event i crossed zero between two consecutive values in its direction. A value exactly
/// zero at the start does not count (the step starts on the heel-strike guard).
inline bool crossed(int i, double before, double after) {
  return kEventDirection[i] < 0 ? (before > 0.0 && after <= 0.0) : (before < 0.0 && after >= 0.0);
}

/// Narrows [a, b] to the first sub-interval where event i crosses in its direction, sampling
/// g(t) (event i on a step's dense output); false if the samples show no crossing. Shared by the
/// scalar and the ensemble integrators so that both look for grazing heel strikes alike.
template <class G>
bool bracket_inside(int i, double& a, double& b, double& ga, double& gb, G&& g) {
  constexpr int kSamples = 16;
  const double t0 = a, h = (b - a) / kSamples;
  double g_prev = ga;
  for (int k = 1; k <= kSamples; ++k) {
    const double tk = k == kSamples ? b : t0 + k * h;
    const double gk = k == kSamples ? gb : g(tk);
    if (crossed(i, g_prev, gk)) {
      a = tk - h, b = tk, ga = g_prev, gb = gk;
      return true;
    }
    g_prev = gk;
  }
  return false;
}

/// Root of g in [a, b] (g(a) = g0, g(b) = g1 of opposite signs or g1 = 0) by Alefeld-Potra-Shi
/// (TOMS 748), to a few ulps of t.
template <class G>
double locate_event(double a, double b, double g0, double g1, G&& g) {
  if (g1 == 0.0) return b;
  auto tol = [](double lo, double hi) { return std::abs(hi - lo) <= 4e-16 * std::max(1.0, std::abs(hi)); };
  std::uintmax_t iters = 60;
  const auto r = boost::math::tools::toms748_solve(g, a, b, g0, g1, tol, iters);
  return 0.5 * (r.first + r.second);
}

}  // namespace saunter::sim::detail
