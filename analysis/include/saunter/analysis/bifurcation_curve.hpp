#pragma once
/// Two-parameter continuation of one period-doubling, fold or torus curve of a period-k passive
/// gait in the plane of the slope and a direction of the model's parameters: pseudo-arclength on
/// a minimally augmented (bordered) defining system, one scalar condition per curve
/// (docs/design.md), with the codimension-two points met on the way.
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "saunter/analysis/floquet.hpp"
#include "saunter/model/parameter_direction.hpp"
#include "saunter/model/walker_model.hpp"
#include "saunter/sim/integrator_options.hpp"

namespace saunter::analysis {

/// The condition of a curve: det(J + I) = 0, det(J - I) = 0, or a complex pair mu, conj(mu) with
/// mu conj(mu) = 1 (det(J (.) J - I) = 0 on the second compound matrix, pair checked complex).
enum class CurveKind { period_doubling, fold, torus };
std::string to_string(CurveKind k);

struct CurveOptions {
  ParameterDirection direction;          ///< the second parameter (its first name is reported)
  double param_min = 0.0, param_max = 0.0;  ///< range of the reported parameter's value
  double slope_min = 0.0, slope_max = 0.0;  ///< [rad]
  int period = 1;                        ///< k of the gait
  /// Arclength steps in (section state, slope, parameter).
  double initial_step = 1e-2, min_step = 1e-6, max_step = 2e-2;
  int max_points = 1000;    ///< per direction from the start
  double tolerance = 1e-11; ///< Newton, on the max-norm of (P^k(s) - s, bordered scalar)
  /// Step of the forward differences of the bordered scalar (its gradient only: the residual is
  /// exact, so the difference slows Newton's convergence, never moves the solution).
  double difference_step = 1e-7;
  /// Step along the critical eigenvector of the central differences of the exact monodromy matrix
  /// that give the PD normal-form coefficient's second and third derivatives (error O(step^2)).
  double normal_form_step = 1e-3;
  /// Throws OptionError naming the field (ranges empty or reversed, steps not ordered).
  void validate() const;
};

struct CurvePoint {
  double slope = 0.0;  ///< [rad]
  double param = 0.0;  ///< value of the reported parameter
  StateVector state;   ///< first point of the orbit
  FloquetAnalysis floquet;
  /// How far the critical multiplier(s) are from the condition: |mu + 1|, |mu - 1| or ||mu| - 1|.
  double critical = 0.0;
  /// PD curves: the critical normal-form coefficient c of P^k (P^2k = eta - 2 c eta^3 on the centre
  /// manifold, eta along the unit critical eigenvector): c > 0 supercritical (a stable period-2k gait
  /// is born beyond), c < 0 subcritical. NaN on other curves, or where it is undefined (a second
  /// multiplier at -1 or +1).
  double pd_coefficient = std::numeric_limits<double>::quiet_NaN();
};

struct BifurcationCurve {
  int id = 0;
  CurveKind kind = CurveKind::period_doubling;
  int period = 1;
  std::vector<CurvePoint> points;  ///< in order along the curve; the start lies inside
  std::string end_first, end_last; ///< why each end stopped: "param_max", "boundary: fell (...)", ...
};

/// Points of codimension two on a curve (located by linear interpolation of their test function
/// between the two curve points it changes sign at, except the end of walking, a curve point).
enum class Codim2Kind {
  parameter_turning_point,  ///< the curve turns back in the parameter
  end_of_walking,           ///< the gait stops existing (the walker falls) on the curve
  resonance_1_2,            ///< a double -1 multiplier (PD curve: a second multiplier at -1)
  resonance_1_1,            ///< a double +1 multiplier
  fold_flip,                ///< -1 and +1 at once
  pd_torus,                 ///< a PD curve meets a torus curve (flip-Neimark-Sacker)
  fold_torus,               ///< a fold curve meets a torus curve (fold-Neimark-Sacker)
  neutral_saddle,           ///< a torus curve's pair turns real off +-1 (the curve stops being a torus)
  generalized_period_doubling,  ///< a PD curve's normal-form coefficient changes sign (its criticality)
};
std::string to_string(Codim2Kind k);

struct Codim2Point {
  Codim2Kind kind = Codim2Kind::end_of_walking;
  int curve = 0;
  double slope = 0.0, param = 0.0;
  StateVector state;
  std::string note;
};

/// Follows the curve of `kind` through (s0, slope0) at the base model's parameter value, both
/// ways; (s0, slope0) need only be near the curve (a special point of continue_in_slope): it is
/// corrected first. The passive walker. Codim-2 points found are appended to `codim2`. If the
/// start does not converge onto the curve, the curve has no points and end_first says why.
BifurcationCurve continue_bifurcation_curve(const ModelPtr& base, const IntegratorOptions& iopt, CurveKind kind,
                                            const StateVector& s0, double slope0, const CurveOptions& opt,
                                            std::vector<Codim2Point>& codim2, int id = 0);

/// Newton in (state, slope) at the parameter value `param` on the defining system of `kind`, from
/// a guess: the point of the curve at that parameter value, or nothing if it does not converge.
std::optional<CurvePoint> correct_on_curve(const ModelPtr& base, const IntegratorOptions& iopt, CurveKind kind,
                                           const CurveOptions& opt, double param, const StateVector& s,
                                           double slope);

/// The value of the reported parameter of `d` in `model` (throws naming an unknown one).
double parameter_value(const WalkerModel& model, const ParameterDirection& d);

}  // namespace saunter::analysis
