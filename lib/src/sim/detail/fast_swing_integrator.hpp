#pragma once
/// The fast swing-phase integrator: DOP853 on a fixed-size state [x, work, effort], events located
/// on its 7th-order dense output. Instantiated once per model (the model's .cpp calls
/// make_fast_swing_integrator<Model>), so the vector field is inlined and nothing is allocated.
/// With Sens, the state also carries the variational equations [Phi, Phi_u, Phi_slope] (an
/// augmented fixed-size state, Jacobians of the vector field by automatic differentiation); with
/// Param too, Phi_p, the sensitivity to a direction of the model's parameters (a separate
/// instantiation: the other two pay nothing for it).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <type_traits>

#include "saunter/control/controller.hpp"
#include "saunter/model/detail/autodiff.hpp"
#include "saunter/model/slope_trig.hpp"
#include "dop853.hpp"
#include "event_crossing.hpp"
#include "saunter/sim/swing_integrator.hpp"

namespace saunter::sim::detail {

/// DOP853's options on both fast paths (this scalar one and the SIMD ensemble), for `opt` and the
/// swing phase's time limit t_max.
inline Dop853Options fast_path_dop853_options(const IntegratorOptions& opt, double t_max) {
  Dop853Options d;
  d.rtol = opt.rtol;
  d.atol = opt.atol;
  d.max_steps = opt.max_steps;
  // An event is seen only if it changes sign across a step, so no step may span a whole
  // excursion of an event function; t_max/50 is far below the shortest one of a swing phase.
  d.h_max = t_max / 50.0;
  // Lund stabilisation, dopri5's default (dop853.f's is 0): on the arc-foot gait it removes the
  // ~4 rejected attempts of a walking step for one more accepted step, 212 evaluations instead of
  // 244 (0.02-0.08 and other safety factors take more; docs/performance.md).
  d.beta = 0.04;
  return d;
}

// The model's constants lifted along a parameter direction (Param only: other models need none).
template <class Model, bool Param>
struct LiftedConstantsOf {
  using type = char;
};
template <class Model>
struct LiftedConstantsOf<Model, true> {
  using type = typename Model::LiftedConstants;
};

template <class Model, bool Sens, bool Param = false>
class FastSwingIntegrator final : public SwingIntegrator {
  static_assert(Sens || !Param, "parameter sensitivities come with the variational equations");
  static constexpr int n = Model::kStateDim;
  static constexpr int kPhi = n + 2;  // offset of Phi (column-major), then Phi_u, Phi_slope, Phi_p
  static constexpr int kPhiP = kPhi + n * n + 2 * n;
  // x, actuator work and effort quadratures, and with Sens the variational state.
  static constexpr int N = n + 2 + (Sens ? n * n + 2 * n : 0) + (Param ? n : 0);
  using Stepper = Dop853<N>;
  using Vec = typename Stepper::Vec;
  // A passive walker: x alone, its zero quadratures counted in the norm's dimension only (Dop853's
  // NormDim), so the step-size control is the full state's, to the rounding of the norm's sums, with
  // a third less stage arithmetic.
  using PassiveStepper = Dop853<n, n + 2>;

 public:
  FastSwingIntegrator(const Model& model, const IntegratorOptions& opt, const ParameterDirection* direction = nullptr)
      : model_(model), opt_(opt) {
    opt_.validate();
    if constexpr (Param) lifted_ = model_.lifted_constants(*direction);
    else (void)direction;
    t_max_ = opt_.t_max.value_or(model_.default_t_max());
    hip_min_ = opt_.min_hip_height.value_or(model_.default_min_hip_height());
    dop_ = fast_path_dop853_options(opt_, t_max_);
  }

  std::string name() const override { return "fast"; }

  SwingResult integrate(const StateVector& x0, double slope, const Controller& ctl,
                        const Sampling* sampling) override {
    // A passive loop skips the controller's virtual call and the state copy it needs, at every one
    // of the ~240 evaluations of a step; u = 0 keeps the arithmetic, and so every result, the same.
    if constexpr (!Sens) {
      if (ctl.is_passive()) return run<true>(x0, slope, ctl, sampling);
    }
    return run<false>(x0, slope, ctl, sampling);
  }

 private:
  template <bool Passive>
  auto& stepper() {
    if constexpr (Passive) return passive_stepper_;
    else return stepper_;
  }

  template <bool Passive>
  SwingResult run(const StateVector& x0, double slope, const Controller& ctl, const Sampling* sampling) {
    auto& stepper_ = stepper<Passive>();  // shadows the member: the code below serves both
    using Vec = typename std::remove_reference_t<decltype(stepper_)>::Vec;
    const SlopeTrig sl(slope);
    StateVector xs(n);  // the controller's view of the state
    StateVector dudx(n);
    // flatten: the vector field inlines its sin/cos pair (an out-of-line call cost 11% of a step).
    auto f = [&](double t, const Vec& y, Vec& dy) __attribute__((flatten)) {
      double u = 0.0;
      if constexpr (!Passive) {
        xs = y.template head<n>();
        u = ctl.torque(t, xs, slope);
      }
      if constexpr (Sens) {
        using VecN = Eigen::Matrix<double, n, 1>;
        using MatN = Eigen::Matrix<double, n, n>;
        VecN fx, fu, fs;
        MatN A;
        model_detail::vector_field_jacobian(model_, y, u, sl.s, sl.c, fx, A, fu, fs);
        double duds = 0.0;
        ctl.torque_gradient(t, xs, slope, dudx, duds);
        A.noalias() += fu * dudx.head(n).transpose();  // closed loop
        dy.template head<n>() = fx;
        Eigen::Map<MatN>(dy.data() + kPhi).noalias() = A * Eigen::Map<const MatN>(y.data() + kPhi);
        dy.template segment<n>(kPhi + n * n).noalias() = A * y.template segment<n>(kPhi + n * n) + fu;
        dy.template segment<n>(kPhi + n * n + n).noalias() = A * y.template segment<n>(kPhi + n * n + n) + fs + fu * duds;
        if constexpr (Param) {
          VecN fp;
          Model::rhs_parameter_derivative(lifted_, y, u, sl.s, sl.c, fp);
          dy.template segment<n>(kPhiP).noalias() = A * y.template segment<n>(kPhiP) + fp;
        }
      } else {
        model_.rhs(y, u, sl.s, sl.c, dy);
      }
      if constexpr (!Passive) {
        dy[n] = u * model_.hip_rate_t(y);
        dy[n + 1] = u * u;
      }
    };
    Vec y0 = Vec::Zero();
    y0.template head<n>() = x0.head(n);
    if constexpr (Sens) {
      for (int i = 0; i < n; ++i) y0[kPhi + i * n + i] = 1.0;  // Phi(0) = I
    }
    stepper_.init(f, 0.0, y0, dop_);

    SwingResult res;
    std::array<double, kEventCount> ev_prev, rate_prev;
    events_and_rates(y0, stepper_.dydt(), ev_prev, rate_prev);
    double next_sample = 0.0;
    if (sampling) emit(*sampling, ctl, slope, 0.0, y0), next_sample = sampling->dt;

    while (true) {
      const Dop853Status st = stepper_.step(f, t_max_);
      if (st != Dop853Status::ok) {
        res.reason = st == Dop853Status::non_finite ? FallReason::non_finite
                                                    : FallReason::integrator_failure;
        return finish(stepper_, res, stepper_.t(), stepper_.y(), f);
      }
      const Vec& y = stepper_.y();  // finite: Dop853::step returns non_finite otherwise
      std::array<double, kEventCount> ev, rate;
      events_and_rates(y, stepper_.dydt(), ev, rate);
      bool dense_ready = false;
      // The earliest admissible event inside this step, located on the dense output.
      double t_hit = INFINITY;
      int i_hit = -1;
      Vec y_hit;
      for (int i = 0; i < kEventCount; ++i) {
        double a = stepper_.t_prev(), b = stepper_.t(), ga = ev_prev[i], gb = ev[i];
        if (!crossed(i, ga, gb)) {
          // Same sign at both ends, but the rates say the function turned towards zero and back:
          // a brief excursion (a heel strike that grazes the ground) may hide inside the step.
          if (!(ga * rate_prev[i] < 0.0 && gb * rate[i] > 0.0)) continue;
          if (!dense_ready) stepper_.prepare_dense(f), dense_ready = true;
          if (!bracket_inside(stepper_, i, a, b, ga, gb)) continue;
        }
        if (!dense_ready) stepper_.prepare_dense(f), dense_ready = true;
        const double ti = locate(stepper_, i, a, b, ga, gb);
        const Vec yi = stepper_.dense(ti);
        if (ti < t_hit && admissible(i, yi, slope)) t_hit = ti, i_hit = i, y_hit = yi;
      }
      const double t_end = i_hit >= 0 ? t_hit : stepper_.t();
      if (sampling && next_sample < t_end) {
        if (!dense_ready) stepper_.prepare_dense(f), dense_ready = true;
        for (; next_sample < t_end; next_sample += sampling->dt)
          emit(*sampling, ctl, slope, next_sample, stepper_.dense(next_sample));
      }
      if (i_hit >= 0) {
        res.reason = kEventReason[i_hit];
        if (sampling) emit(*sampling, ctl, slope, t_hit, y_hit);
        return finish(stepper_, res, t_hit, y_hit, f);
      }
      if (stepper_.t() >= t_max_) {
        res.reason = FallReason::no_heel_strike;
        if (sampling) emit(*sampling, ctl, slope, stepper_.t(), y);
        return finish(stepper_, res, stepper_.t(), y, f);
      }
      ev_prev = ev;
      rate_prev = rate;
    }
  }

  // Event i alone: root finding on the dense output needs one function, and only the hip height
  // costs a cos.
  template <class V>
  double event(int i, const V& y) const {
    return i == 0 ? model_.guard_t(y) : i == 1 ? model_.backward_t(y) : model_.hip_height_t(y) - hip_min_;
  }

  template <class V>
  bool admissible(int i, const V& y, double slope) const {
    const StateVector x = y.template head<n>();
    if (i == 0) return model_.heel_strike_admissible(x);
    if (i == 1) return model_.backward_admissible(x, slope);
    return true;
  }

  // The events at y and their time derivatives along the flow (exact, forward mode): only the
  // rates' signs are used, to spot excursions hidden inside a step.
  template <class V>
  void events_and_rates(const V& y, const V& dydt, std::array<double, kEventCount>& ev,
                        std::array<double, kEventCount>& rate) const {
    const auto g = flow_events(model_, y.data(), dydt.data(), hip_min_);
    for (int i = 0; i < kEventCount; ++i) ev[i] = g[i].v, rate[i] = g[i].d;
  }

  // Narrows [a, b] to the first sub-interval where event i crosses, on the dense output.
  template <class S>
  bool bracket_inside(const S& st, int i, double& a, double& b, double& ga, double& gb) const {
    return detail::bracket_inside(i, a, b, ga, gb, [&](double t) { return event(i, st.dense(t)); });
  }

  // Root of event i in [a, b] on the dense output of the last step.
  template <class S>
  double locate(const S& st, int i, double a, double b, double g0, double g1) const {
    return locate_event(a, b, g0, g1, [&](double t) { return event(i, st.dense(t)); });
  }

  template <class V>
  void emit(const Sampling& s, const Controller& ctl, double slope, double t, const V& y) const {
    const StateVector x = y.template head<n>();
    s.sink->sample(t, x, ctl.torque(t, x, slope));
  }

  template <class S, class V, class F>
  SwingResult& finish(S& stepper_, SwingResult& res, double t, const V& y, F& f) {
    res.t = t;
    // Element by element: for a 2-state model GCC 12 takes Eigen's packet copy of a 2-vector into
    // StateVector for an out-of-bounds read (-Warray-bounds), though only 2 doubles are copied.
    res.x.resize(n);
    for (int i = 0; i < n; ++i) res.x[i] = y[i];
    if constexpr (V::RowsAtCompileTime > n) {
      res.work = y[n];
      res.effort = y[n + 1];
    }
    if constexpr (Sens) {
      SwingSensitivity sens;
      sens.phi = Eigen::Map<const Eigen::Matrix<double, n, n>>(y.data() + kPhi);
      sens.phi_u = y.template segment<n>(kPhi + n * n);
      sens.phi_slope = y.template segment<n>(kPhi + n * n + n);
      if constexpr (Param) sens.phi_param = y.template segment<n>(kPhiP);
      Vec dy;
      f(t, y, dy);
      sens.f_end = dy.template head<n>();
      res.sensitivity = sens;
    }
    res.n_steps = stepper_.n_steps();
    res.n_evals = stepper_.n_evals();
    return res;
  }

  const Model& model_;
  IntegratorOptions opt_;
  Dop853Options dop_;
  double t_max_ = 0, hip_min_ = 0;
  typename LiftedConstantsOf<Model, Param>::type lifted_{};
  Stepper stepper_;
  PassiveStepper passive_stepper_;
};

/// With `direction`, the integrator also carries the parameter sensitivity along it (implies
/// sensitivities; a model without lifted constants refuses it, naming the parameter).
template <class Model>
std::unique_ptr<SwingIntegrator> make_fast_swing_integrator(const Model& m, const IntegratorOptions& o,
                                                            bool sensitivities,
                                                            const ParameterDirection* direction = nullptr) {
  if (direction) {
    if constexpr (requires { typename Model::LiftedConstants; }) {
      return std::make_unique<FastSwingIntegrator<Model, true, true>>(m, o, direction);
    } else {
      direction->check_names(m.parameter_names(), m.name());
      throw std::invalid_argument("model " + m.name() + ": has no parameter derivatives");
    }
  }
  if (sensitivities) return std::make_unique<FastSwingIntegrator<Model, true>>(m, o);
  return std::make_unique<FastSwingIntegrator<Model, false>>(m, o);
}

}  // namespace saunter::sim::detail
