#pragma once
/// Integration of one swing phase from the step start to the heel strike (or the fall).
#include <memory>
#include <optional>
#include <string>

#include "saunter/model/fall_reason.hpp"
#include "saunter/model/state_vector.hpp"
#include "saunter/model/walker_model.hpp"
#include "saunter/sim/integrator_options.hpp"

namespace saunter {

class Controller;

/// Receives trajectory samples (time since step start, full state, hip torque).
class TrajectorySink {
 public:
  virtual ~TrajectorySink() = default;
  virtual void sample(double t, const StateVector& x, double u) = 0;
};

/// Fixed-interval sampling of a swing phase; the step start and the final state are always sampled.
struct Sampling {
  double dt = 0.01;
  TrajectorySink* sink = nullptr;
};

/// First-order sensitivities of the end state x(T) of a swing phase at a fixed end time T (the
/// saltation for the event time is applied by the step map).
struct SwingSensitivity {
  StateMatrix phi;        ///< dx(T)/dx(0), state_dim square
  StateVector phi_u;      ///< dx(T)/du for a constant torque offset u added to the controller's
  StateVector phi_slope;  ///< dx(T)/dslope
  StateVector phi_param;  ///< dx(T)/dt along the integrator's parameter direction (empty without one)
  StateVector f_end;      ///< dx/dt at T
};

/// How a swing phase ended: at a heel strike (reason none) or at a fall.
struct SwingResult {
  FallReason reason = FallReason::none;
  double t = 0.0;       ///< duration [s]
  StateVector x;        ///< full state at the end (pre-impact at a heel strike)
  double work = 0.0;    ///< actuator work, integral of u * hip_rate dt [J]
  double effort = 0.0;  ///< integral of u^2 dt [N^2 m^2 s]
  long n_steps = 0;     ///< integrator steps
  long n_evals = 0;     ///< right-hand-side evaluations
  std::optional<SwingSensitivity> sensitivity;  ///< set by integrators made with sensitivities
};

/// Integrates a swing phase. Not thread-safe: each thread owns its integrator; the model it refers
/// to is shared and immutable.
class SwingIntegrator {
 public:
  virtual ~SwingIntegrator() = default;
  virtual std::string name() const = 0;
  /// x0: full state at the step start; slope [rad]; ctl: the hip torque; sampling: optional.
  virtual SwingResult integrate(const StateVector& x0, double slope, const Controller& ctl,
                                const Sampling* sampling) = 0;
};

/// The integrator `opt.kind` selects for `model`: the fast fixed-size DOP853 of a built-in model
/// or CVODES; with `sensitivities`, one that also integrates the variational equations; with
/// `direction` (the fast integrator only), the sensitivity to that direction of the model's
/// parameters too (throws std::invalid_argument naming an unknown parameter or the integrator).
std::unique_ptr<SwingIntegrator> make_swing_integrator(const ModelPtr& model, const IntegratorOptions& opt,
                                                       bool sensitivities = false,
                                                       const ParameterDirection* direction = nullptr);

}  // namespace saunter
