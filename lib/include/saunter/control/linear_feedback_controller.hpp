#pragma once
/// Per-step linear state feedback: at each heel strike u = clamp(u0 + K (s - s*), -u_max, u_max),
/// held over the step. File format: docs/control.md.
#include <filesystem>

#include "saunter/control/controller.hpp"

namespace saunter {

struct LinearFeedbackParameters {
  double u0 = 0.0;       ///< feedforward torque [N m]
  StateVector gain;      ///< K, one entry per section coordinate [N m per unit]
  StateVector s_star;    ///< the gait the feedback is about
  double u_max = 10.0;   ///< > 0
  void validate() const;
  /// Reads {"type": "linear", "u0": .., "K": [..], "s_star": [..], "u_max": ..}; throws
  /// std::invalid_argument naming the file and the problem.
  static LinearFeedbackParameters load(const std::filesystem::path& file);
  void save(const std::filesystem::path& file) const;
};

class LinearFeedbackController final : public Controller {
 public:
  explicit LinearFeedbackController(const LinearFeedbackParameters& p);
  std::string name() const override { return "linear"; }
  void begin_step(const StepContext& ctx) override;
  double torque(double, const StateVector&, double) const override { return u_; }
  void torque_gradient(double, const StateVector& x, double, StateVector& du_dx, double& du_dslope) const override {
    du_dx.setZero(x.size());
    du_dslope = 0.0;
  }
  bool step_torque_gradient(const StepContext& ctx, StateVector& du_ds, double& du_dslope) const override;
  std::optional<double> step_torque() const override { return u_; }
  nlohmann::json describe() const override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<LinearFeedbackController>(*this); }

 private:
  double law(const StateVector& s) const;
  LinearFeedbackParameters p_;
  double u_ = 0.0;
};

}  // namespace saunter
