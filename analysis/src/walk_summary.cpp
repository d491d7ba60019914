#include "saunter/util/format.hpp"
#include "saunter/analysis/walk_summary.hpp"
#include "saunter/util/option_error.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace saunter::analysis {

void WalkSummaryOptions::validate() const {
  // A change of 1 rad or more between steps is no convergence (as FollowOptions: basins).
  if (!(std::isfinite(convergence_tol) && convergence_tol > 0.0 && convergence_tol < 1.0))
    throw OptionError("convergence_tol", format_g(convergence_tol), "must be in (0, 1)");
}

WalkSummary summarize_walk(const WalkResult& walk, const StateVector& s0, const WalkSummaryOptions& opt) {
  opt.validate();
  WalkSummary s;
  s.steps_attempted = static_cast<long>(walk.steps.size());
  s.steps_walked = walk.steps_walked();
  s.fell = walk.fell();
  if (s.fell) {
    s.fall_step = walk.steps.back().step;
    s.fall_reason = walk.steps.back().result.reason;
  }
  StateVector prev = s0;
  long last_big = 0;  // last step index k whose change |s_k - s_{k-1}| was not below tol
  for (const WalkStep& ws : walk.steps) {
    const StepResult& r = ws.result;
    s.duration += r.duration;
    s.total_work += r.work;
    if (!r.walked()) break;
    s.distance += r.step_length;
    s.total_energy_loss += r.energy_loss;
    s.final_step_change = (r.section - prev).cwiseAbs().maxCoeff();
    if (!(s.final_step_change < opt.convergence_tol)) last_big = ws.step;
    prev = r.section;
  }
  if (s.steps_walked > 0) {
    s.mean_step_period = 0.0;
    for (long k = 0; k < s.steps_walked; ++k) s.mean_step_period += walk.steps[static_cast<std::size_t>(k)].result.duration;
    s.mean_step_period /= static_cast<double>(s.steps_walked);
    s.mean_step_length = s.distance / static_cast<double>(s.steps_walked);
  }
  // Converged if the last few walked steps are all below tolerance and the walk did not fall.
  if (!s.fell && s.steps_walked >= 2 && last_big < s.steps_walked) s.converged_at = last_big;
  return s;
}

}  // namespace saunter::analysis
