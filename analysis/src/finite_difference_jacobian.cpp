#include "saunter/util/format.hpp"
#include "saunter/analysis/finite_difference_jacobian.hpp"

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "saunter/control/controller.hpp"

namespace saunter::analysis {

void FiniteDifferenceOptions::validate() const {
  if (!(std::isfinite(step) && step > 0.0))
    throw std::invalid_argument("finite-difference step must be finite and > 0, got " + format_g(step));
}

namespace {

// Adds a constant offset to another controller's torque (the per-step torque parameter u).
class OffsetController final : public Controller {
 public:
  OffsetController(Controller& base, double du) : base_(base), du_(du) {}
  std::string name() const override { return base_.name(); }
  void begin_step(const StepContext& c) override { base_.begin_step(c); }
  double torque(double t, const StateVector& x, double slope) const override { return base_.torque(t, x, slope) + du_; }
  nlohmann::json describe() const override { return base_.describe(); }
  std::unique_ptr<Controller> clone() const override { return nullptr; }

 private:
  Controller& base_;
  double du_;
};

struct Sample {
  StateVector s;
  double T;
};

}  // namespace

std::optional<StepJacobian> finite_difference_jacobian(StepMap& map, const StateVector& s, double slope,
                                                       Controller& ctl, const FiniteDifferenceOptions& opt) {
  opt.validate();
  bool fell = false;
  // The step map at (s, slope) with torque offset du.
  auto P = [&](const StateVector& si, double sl, double du) -> Sample {
    OffsetController oc(ctl, du);
    const StepResult r = map.step(si, sl, oc);
    if (!r.walked()) fell = true;
    return {r.walked() ? r.section : si, r.duration};
  };
  // Central difference of (section, period) along one direction, extrapolated if asked.
  auto derivative = [&](const std::function<Sample(double)>& along) {
    auto central = [&](double h) {
      const Sample a = along(h), b = along(-h);
      return Sample{(a.s - b.s) / (2 * h), (a.T - b.T) / (2 * h)};
    };
    const Sample d1 = central(opt.step);
    if (!opt.richardson) return d1;
    const Sample d2 = central(opt.step / 2);
    return Sample{(4.0 * d2.s - d1.s) / 3.0, (4.0 * d2.T - d1.T) / 3.0};
  };

  StepJacobian J;
  J.result = map.step(s, slope, ctl);
  if (!J.result.walked()) return std::nullopt;
  const Eigen::Index d = s.size();
  J.dP_ds.resize(d, d);
  J.dT_ds.resize(d);
  for (Eigen::Index j = 0; j < d; ++j) {
    const Sample dj = derivative([&](double h) {
      StateVector sp = s;
      sp[j] += h;
      return P(sp, slope, 0.0);
    });
    J.dP_ds.col(j) = dj.s;
    J.dT_ds[j] = dj.T;
  }
  const Sample du = derivative([&](double h) { return P(s, slope, h); });
  J.dP_du = du.s;
  J.dT_du = du.T;
  const Sample dsl = derivative([&](double h) { return P(s, slope + h, 0.0); });
  J.dP_dslope = dsl.s;
  J.dT_dslope = dsl.T;
  if (fell) return std::nullopt;
  return J;
}

}  // namespace saunter::analysis
