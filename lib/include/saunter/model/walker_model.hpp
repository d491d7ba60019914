#pragma once
/// The generic walker-model interface. Everything above lib/model (simulation, analysis, learning)
/// works through this interface only, so it makes no assumption on the section dimension.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "saunter/model/parameter_direction.hpp"
#include "saunter/model/state_vector.hpp"

namespace saunter {


/// Result of the impact (reset) map at a heel strike, legs already swapped.
struct ImpactResult {
  StateVector post;          ///< full state just after impact and leg swap
  double step_length = 0.0;  ///< distance along the slope from the step's first contact to the new one
  double energy_loss = 0.0;  ///< kinetic energy lost in the impact (>= 0)
};

/// An axis-aligned box of section states (lo <= s <= hi componentwise).
struct SectionBox {
  StateVector lo, hi;
};

/// A hybrid walker: continuous swing dynamics with hip torque, a heel-strike guard, an impact map
/// with the leg swap, energy and fall conditions. Instances are immutable and shared across threads.
///
/// Full state x: generalised coordinates then their rates (state_dim() entries). Section state s:
/// the state just after heel strike with the coordinates fixed by the guard removed (section_dim()).
class WalkerModel {
 public:
  virtual ~WalkerModel() = default;

  /// Model id as used on the command line ("arc-foot", "compass-gait", "simplest", "rimless").
  virtual std::string name() const = 0;
  virtual int state_dim() const = 0;
  virtual int section_dim() const = 0;
  /// Column names of the full and section states (the project's vocabulary, e.g. theta1, dtheta1).
  virtual std::vector<std::string> state_names() const = 0;
  virtual std::vector<std::string> section_names() const = 0;
  /// Whether a hip torque acts on the model (false: only the passive controller is allowed).
  virtual bool has_actuator() const = 0;

  /// Full state at the start of a step from a section state (the guard fixes the missing coordinate).
  virtual StateVector section_to_state(const StateVector& s, double slope) const = 0;
  /// Section coordinates of a full state on the section.
  virtual StateVector state_to_section(const StateVector& x) const = 0;
  /// Why a section state cannot start a step, or nothing if it can.
  virtual std::optional<std::string> invalid_start(const StateVector& s, double slope) const = 0;

  /// Swing-phase vector field dx/dt = f(x, u) at slope `slope` [rad] with hip torque u.
  virtual void dynamics(const StateVector& x, double u, double slope, StateVector& dxdt) const = 0;
  /// Heel-strike guard: zero at touchdown, decreasing through zero at an admissible heel strike.
  virtual double heel_strike_guard(const StateVector& x) const = 0;
  /// Whether a guard crossing at x is a heel strike (after mid-swing, swing leg in front).
  virtual bool heel_strike_admissible(const StateVector& x) const = 0;
  /// Stance-leg rate; an upward zero crossing while backward_admissible() means walking backward.
  virtual double backward_guard(const StateVector& x) const = 0;
  virtual bool backward_admissible(const StateVector& x, double slope) const = 0;
  /// Hip height above the slope along its normal (the hip-drop fall condition).
  virtual double hip_height(const StateVector& x) const = 0;
  /// Relative hip joint rate (swing minus stance), so that u * hip_rate is the actuator power.
  virtual double hip_rate(const StateVector& x) const = 0;

  /// Impact map at heel strike; `step_start` is the full state at the start of the step.
  virtual ImpactResult impact(const StateVector& pre, const StateVector& step_start,
                              double slope) const = 0;
  /// Kinetic and total mechanical energy; the potential is measured from the step's first contact
  /// point, so it is constant along a passive step.
  virtual double kinetic_energy(const StateVector& x) const = 0;
  virtual double energy(const StateVector& x, double slope) const = 0;
  /// Gradient of energy() in the full state (exact, automatic differentiation).
  virtual StateVector energy_gradient(const StateVector& x, double slope) const = 0;
  /// Hip position in the slope frame relative to the step's first stance contact.
  virtual SlopePoint hip_position(const StateVector& x, const StateVector& step_start) const = 0;

  // Exact Jacobians (forward-mode automatic differentiation of the model's kernels).
  /// df/dx (state_dim square), df/du and df/dslope of the swing-phase vector field.
  virtual void dynamics_jacobian(const StateVector& x, double u, double slope, StateMatrix& dfdx,
                                 StateVector& dfdu, StateVector& dfdslope) const = 0;
  /// d(post-impact state)/d(pre-impact state), legs swapped (state_dim square).
  virtual StateMatrix impact_jacobian(const StateVector& pre) const = 0;
  /// d(full state)/d(section state) (state_dim x section_dim) and its converse projection.
  virtual StateMatrix section_to_state_jacobian(const StateVector& s, double slope) const = 0;
  virtual StateMatrix state_to_section_jacobian(const StateVector& x) const = 0;
  /// Gradient of hip_rate().
  virtual StateVector hip_rate_gradient(const StateVector& x) const = 0;
  /// Gradient of heel_strike_guard().
  virtual StateVector heel_strike_guard_gradient(const StateVector& x) const = 0;

  // Derivatives along a direction d of the model's parameters (the second parameter of a
  // two-parameter study), exact (automatic differentiation with the parameters lifted to dual
  // numbers). state_to_section() never depends on parameters. A model without parameters keeps
  // these defaults, which throw std::invalid_argument naming the parameter and the allowed names.
  /// Names a ParameterDirection may move (empty: none).
  virtual std::vector<std::string> parameter_names() const { return {}; }
  /// The same model with its parameters moved by t along d; throws std::invalid_argument naming
  /// the parameter if a name is unknown or the moved parameters are not valid.
  virtual std::shared_ptr<const WalkerModel> moved_along(const ParameterDirection& d, double t) const;
  /// d/dt of the swing-phase vector field f(x, u, slope) at fixed x, u, slope.
  virtual StateVector dynamics_parameter_derivative(const StateVector& x, double u, double slope,
                                                    const ParameterDirection& d) const;
  /// d/dt of the post-impact state (legs swapped) at a fixed pre-impact state.
  virtual StateVector impact_parameter_derivative(const StateVector& pre, const ParameterDirection& d) const;
  /// d/dt of section_to_state(s, slope) at fixed s.
  virtual StateVector section_to_state_parameter_derivative(const StateVector& s, double slope,
                                                            const ParameterDirection& d) const;
  /// d/dt of heel_strike_guard(x) at fixed x.
  virtual double heel_strike_guard_parameter_derivative(const StateVector& x, const ParameterDirection& d) const;

  /// Default bound on the duration of one step [s, or scaled time for scaled models].
  virtual double default_t_max() const = 0;
  /// Default hip-height threshold of the fall condition.
  virtual double default_min_hip_height() const = 0;
  /// Where gaits of this model can plausibly be (the default box of the fixed-point search).
  virtual SectionBox plausible_section_box(double slope) const = 0;
  /// Model parameters as JSON (for meta.json and `saunter models`).
  virtual nlohmann::json parameters_json() const = 0;
};

using ModelPtr = std::shared_ptr<const WalkerModel>;

}  // namespace saunter
