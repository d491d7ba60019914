#pragma once
/// A slope schedule of energy shaping: the reference energy E_ref(slope) of the passive period-1
/// gait at each slope (and optionally a gain k(slope) tuned per slope), given on a grid and
/// interpolated by a monotone cubic (PCHIP, Boost.Math), so that E_ref and k are C^1 in the slope
/// and the closed loop's step-map Jacobian with respect to the slope exists. Outside the grid the
/// end values hold (zero slope derivative).
#include <memory>
#include <string>
#include <vector>

namespace saunter {

class EnergySchedule {
 public:
  /// `slopes` increasing [rad], at least 4; `reference_energy` [J] one per slope; `gain` [1/(J s)]
  /// one per slope, or empty (a constant gain is then given by the controller). Throws
  /// std::invalid_argument on sizes, order or non-finite values.
  EnergySchedule(std::vector<double> slopes, std::vector<double> reference_energy, std::vector<double> gain = {});

  double reference_energy(double slope) const;
  double reference_energy_derivative(double slope) const;
  bool has_gain() const { return !gain_.empty(); }
  /// k(slope), >= 0 (requires has_gain()).
  double gain(double slope) const;
  double gain_derivative(double slope) const;

  double slope_min() const { return slopes_.front(); }
  double slope_max() const { return slopes_.back(); }
  const std::vector<double>& slopes() const { return slopes_; }
  const std::vector<double>& reference_energies() const { return energy_; }
  const std::vector<double>& gains() const { return gain_; }

 private:
  struct Spline;
  std::vector<double> slopes_, energy_, gain_;
  std::shared_ptr<const Spline> e_spline_, k_spline_;
};

}  // namespace saunter
