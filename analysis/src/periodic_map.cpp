#include "saunter/analysis/periodic_map.hpp"

#include <stdexcept>

namespace saunter::analysis {

PeriodicMapResult periodic_map(StepMap& map, const StateVector& s, double slope, Controller& ctl, int k,
                               const std::atomic<bool>* stop) {
  if (k < 1) throw std::invalid_argument("period must be >= 1, got " + std::to_string(k));
  const Eigen::Index d = s.size();
  PeriodicMapResult r;
  r.dF_ds = StateMatrix::Identity(d, d);
  r.dF_dslope = StateVector::Zero(d);
  r.dT_ds = StateVector::Zero(d);
  StateVector x = s;
  for (int i = 0; i < k; ++i) {
    if (stop && stop->load(std::memory_order_relaxed)) {
      r.stopped = true;
      return r;
    }
    if (map.model().invalid_start(x, slope)) {
      r.reason = FallReason::walked_backward;  // the orbit left the admissible starts
      r.fell_at = i + 1;
      return r;
    }
    r.points.push_back(x);
    const StepJacobian J = map.step_with_jacobian(x, slope, ctl, i);
    if (!J.result.walked()) {
      r.reason = J.result.reason;
      r.fell_at = i + 1;
      return r;
    }
    // Chain rule: the gait period accumulates dT_i/ds_i * ds_i/ds.
    r.dT_ds += (J.dT_ds.transpose() * r.dF_ds).transpose();
    r.dT_dslope += J.dT_dslope + J.dT_ds.dot(r.dF_dslope);
    r.dF_dslope = J.dP_ds * r.dF_dslope + J.dP_dslope;
    r.dF_ds = J.dP_ds * r.dF_ds;
    r.step_periods.push_back(J.result.duration);
    r.gait_period += J.result.duration;
    x = J.result.section;
  }
  r.end = x;
  return r;
}

}  // namespace saunter::analysis
