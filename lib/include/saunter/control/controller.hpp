#pragma once
/// The controller hook: hip torque as a function of time since the step start, the full state and
/// the slope, with a callback at each step start (where a per-step policy picks its torque).
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "saunter/model/state_vector.hpp"

namespace saunter {

/// What a controller sees at the start of a step (just after heel strike and the leg swap).
struct StepContext {
  const StateVector& section;  ///< section state
  const StateVector& state;    ///< full state
  double slope = 0.0;          ///< [rad]
  long step_index = 0;         ///< 0 for the first step of a walk
};

/// A closed loop around a walker model. torque() is called at every integrator evaluation, so it must
/// be cheap; begin_step() once per step. Controllers may keep per-step state, so each thread owns its
/// own instance (clone()).
class Controller {
 public:
  virtual ~Controller() = default;
  /// Short id, as accepted by --controller (e.g. "passive", "torque:0.5").
  virtual std::string name() const = 0;
  virtual void begin_step(const StepContext& /*ctx*/) {}
  /// Hip torque u [N m] at time t [s] since the step start, state x, slope [rad].
  virtual double torque(double t, const StateVector& x, double slope) const = 0;
  /// Gradient of torque() in the state and the slope, for the step-map sensitivities. The default
  /// uses central differences; controllers with a closed form override it.
  virtual void torque_gradient(double t, const StateVector& x, double slope, StateVector& du_dx,
                               double& du_dslope) const;
  /// For per-step controllers, whose torque is fixed in begin_step() from the section state: its
  /// gradient in the section state and the slope at that step start (the step map's chain rule).
  /// Returns false for controllers whose torque does not depend on the step start.
  virtual bool step_torque_gradient(const StepContext& /*ctx*/, StateVector& /*du_ds*/, double& /*du_dslope*/) const {
    return false;
  }
  /// True if torque() is identically zero (lets models without an actuator accept it).
  virtual bool is_passive() const { return false; }
  /// For controllers whose torque is a constant over each step once begin_step() has run (passive,
  /// constant, per-step laws and policies): that constant. nullopt for torques that vary within a
  /// step. Lets the SIMD ensemble carry the torque as one number per lane (EnsembleStepMap).
  virtual std::optional<double> step_torque() const { return std::nullopt; }
  /// Parameters for meta.json.
  virtual nlohmann::json describe() const = 0;
  virtual std::unique_ptr<Controller> clone() const = 0;
};

}  // namespace saunter
