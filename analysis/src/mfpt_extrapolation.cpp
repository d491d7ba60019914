#include "saunter/analysis/mfpt_extrapolation.hpp"

#include <algorithm>
#include <stdexcept>

namespace saunter::analysis {

namespace {
bool usable(double t) { return std::isfinite(t) && t >= 1.0; }
}  // namespace

MfptExtrapolation extrapolate_mfpt(double coarse, double fine, double ratio, double order, double safety) {
  if (!(ratio > 1.0) || !(order > 0.0) || !(safety >= 1.0))
    throw std::invalid_argument("extrapolate_mfpt: needs ratio > 1, order > 0 and safety >= 1");
  MfptExtrapolation e;
  if (!usable(coarse) || !usable(fine)) return e;
  const double correction = (std::log(fine) - std::log(coarse)) / (std::pow(ratio, order) - 1.0);
  e.mfpt = std::max(1.0, fine * std::exp(correction));  // a walk takes at least one step
  e.log_error = safety * std::abs(correction);
  return e;
}

double observed_mesh_order(double coarse, double middle, double fine, double ratio) {
  if (!usable(coarse) || !usable(middle) || !usable(fine) || !(ratio > 1.0)) return NAN;
  const double d1 = std::log(middle) - std::log(coarse), d2 = std::log(fine) - std::log(middle);
  if (d1 == 0.0 || d2 == 0.0 || (d1 > 0) != (d2 > 0)) return NAN;
  return std::log(d1 / d2) / std::log(ratio);
}

}  // namespace saunter::analysis
