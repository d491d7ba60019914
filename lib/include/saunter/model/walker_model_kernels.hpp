#pragma once
/// Implements the WalkerModel virtuals once, from a model's scalar-generic kernels (CRTP), so each
/// model states its equations in one place and gets exact Jacobians by automatic differentiation.
///
/// Derived provides, templated on the scalar type T (double or a dual number):
///   rhs(x, u, sin_slope, cos_slope, dxdt)        swing-phase vector field
///   guard_t(x), backward_t(x), hip_height_t(x), hip_rate_t(x)
///   section_to_state_t(s, slope, x), state_to_section_t(x, s), impact_t(pre, post),
///   energy_t(x, sin_slope, cos_slope)
#include <cmath>

#include "saunter/model/detail/autodiff.hpp"
#include "saunter/model/walker_model.hpp"

namespace saunter {

template <class Derived, int N, int D>
class WalkerModelKernels : public WalkerModel {
 public:
  static constexpr int kStateDim = N;
  static constexpr int kSectionDim = D;

  int state_dim() const final { return N; }
  int section_dim() const final { return D; }

  void dynamics(const StateVector& x, double u, double slope, StateVector& dxdt) const final {
    dxdt.resize(N);
    self().rhs(x, u, std::sin(slope), std::cos(slope), dxdt);
  }
  double heel_strike_guard(const StateVector& x) const final { return self().guard_t(x); }
  double backward_guard(const StateVector& x) const final { return self().backward_t(x); }
  double hip_height(const StateVector& x) const final { return self().hip_height_t(x); }
  double hip_rate(const StateVector& x) const final { return self().hip_rate_t(x); }

  double energy(const StateVector& x, double slope) const final {
    return self().energy_t(x, std::sin(slope), std::cos(slope));
  }
  StateVector energy_gradient(const StateVector& x, double slope) const final {
    StateMatrix J;
    const double ss = std::sin(slope), cs = std::cos(slope);
    model_detail::kernel_jacobian<N, 1>([this, ss, cs](const auto& a, auto& b) { b[0] = self().energy_t(a, ss, cs); }, x, J);
    return J.row(0).transpose();
  }
  StateVector section_to_state(const StateVector& s, double slope) const final {
    StateVector x(N);
    self().section_to_state_t(s, slope, x);
    return x;
  }
  StateVector state_to_section(const StateVector& x) const final {
    StateVector s(D);
    self().state_to_section_t(x, s);
    return s;
  }

  void dynamics_jacobian(const StateVector& x, double u, double slope, StateMatrix& dfdx, StateVector& dfdu,
                         StateVector& dfdslope) const final {
    StateVector f(N);
    dfdx.resize(N, N);
    dfdu.resize(N);
    dfdslope.resize(N);
    model_detail::vector_field_jacobian(self(), x, u, std::sin(slope), std::cos(slope), f, dfdx, dfdu, dfdslope);
  }
  StateMatrix impact_jacobian(const StateVector& pre) const final {
    StateMatrix J;
    model_detail::kernel_jacobian<N, N>([this](const auto& a, auto& b) { self().impact_t(a, b); }, pre, J);
    return J;
  }
  StateMatrix section_to_state_jacobian(const StateVector& s, double slope) const final {
    StateMatrix J;
    model_detail::kernel_jacobian<D, N>([this, slope](const auto& a, auto& b) { self().section_to_state_t(a, slope, b); },
                                        s, J);
    return J;
  }
  StateMatrix state_to_section_jacobian(const StateVector& x) const final {
    StateMatrix J;
    model_detail::kernel_jacobian<N, D>([this](const auto& a, auto& b) { self().state_to_section_t(a, b); }, x, J);
    return J;
  }
  StateVector hip_rate_gradient(const StateVector& x) const final {
    StateMatrix J;
    model_detail::kernel_jacobian<N, 1>([this](const auto& a, auto& b) { b[0] = self().hip_rate_t(a); }, x, J);
    return J.row(0).transpose();
  }
  StateVector heel_strike_guard_gradient(const StateVector& x) const final {
    StateMatrix J;
    model_detail::kernel_jacobian<N, 1>([this](const auto& a, auto& b) { b[0] = self().guard_t(a); }, x, J);
    return J.row(0).transpose();
  }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

}  // namespace saunter
