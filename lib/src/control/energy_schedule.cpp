#include "saunter/control/energy_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <math.h>  // Boost 1.74's pchip calls isnan unqualified: it must be visible globally

#include <boost/math/interpolators/pchip.hpp>

namespace saunter {

struct EnergySchedule::Spline {
  boost::math::interpolators::pchip<std::vector<double>> f;
};

namespace {

void check_values(const std::vector<double>& v, std::size_t n, const char* what) {
  if (v.size() != n)
    throw std::invalid_argument(std::string("energy schedule: ") + what + " needs one value per slope (" +
                                std::to_string(n) + "), got " + std::to_string(v.size()));
  for (double x : v)
    if (!std::isfinite(x)) throw std::invalid_argument(std::string("energy schedule: ") + what + " must be finite");
}

}  // namespace

EnergySchedule::EnergySchedule(std::vector<double> slopes, std::vector<double> reference_energy, std::vector<double> gain)
    : slopes_(std::move(slopes)), energy_(std::move(reference_energy)), gain_(std::move(gain)) {
  if (slopes_.size() < 4) throw std::invalid_argument("energy schedule: at least 4 slopes are needed");
  for (std::size_t i = 0; i < slopes_.size(); ++i)
    if (!std::isfinite(slopes_[i]) || (i > 0 && !(slopes_[i] > slopes_[i - 1])))
      throw std::invalid_argument("energy schedule: slopes must be finite and increasing");
  check_values(energy_, slopes_.size(), "the reference energy");
  e_spline_ = std::make_shared<const Spline>(Spline{{std::vector<double>(slopes_), std::vector<double>(energy_)}});
  if (!gain_.empty()) {
    check_values(gain_, slopes_.size(), "the gain");
    for (double k : gain_)
      if (k < 0) throw std::invalid_argument("energy schedule: gains must be >= 0");
    // PCHIP keeps the interpolant within the data's range between knots: no negative gain.
    k_spline_ = std::make_shared<const Spline>(Spline{{std::vector<double>(slopes_), std::vector<double>(gain_)}});
  }
}

double EnergySchedule::reference_energy(double slope) const {
  return e_spline_->f(std::clamp(slope, slope_min(), slope_max()));
}

double EnergySchedule::reference_energy_derivative(double slope) const {
  if (slope < slope_min() || slope > slope_max()) return 0.0;
  return e_spline_->f.prime(slope);
}

double EnergySchedule::gain(double slope) const {
  if (!k_spline_) throw std::logic_error("EnergySchedule::gain: the schedule has no gains");
  return std::max(0.0, k_spline_->f(std::clamp(slope, slope_min(), slope_max())));
}

double EnergySchedule::gain_derivative(double slope) const {
  if (!k_spline_) throw std::logic_error("EnergySchedule::gain_derivative: the schedule has no gains");
  if (slope < slope_min() || slope > slope_max()) return 0.0;
  return k_spline_->f.prime(slope);
}

}  // namespace saunter
