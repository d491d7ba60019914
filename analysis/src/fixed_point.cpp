#include "saunter/analysis/fixed_point.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/model/slope_trig.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/LU>

namespace saunter::analysis {

void NewtonOptions::validate() const {
  require_option(period >= 1, "period", std::to_string(period), "must be >= 1");
  require_option(std::isfinite(tolerance) && tolerance > 0.0, "tolerance", format_g(tolerance), "must be finite and > 0");
  require_option(max_iterations >= 1, "max_iterations", std::to_string(max_iterations), "must be >= 1");
  require_option(min_damping > 0.0 && min_damping <= 1.0, "min_damping", format_g(min_damping), "must be in (0, 1]");
}

std::string to_string(FixedPointStatus s) {
  switch (s) {
    case FixedPointStatus::converged: return "converged";
    case FixedPointStatus::not_converged: return "not_converged";
    case FixedPointStatus::fell: return "fell";
    case FixedPointStatus::singular: return "singular";
  }
  return "unknown";
}

FixedPoint find_fixed_point(StepMap& map, const StateVector& guess, double slope, Controller& ctl,
                            const NewtonOptions& opt) {
  opt.validate();
  if (guess.size() != map.model().section_dim())
    throw std::invalid_argument("guess has " + std::to_string(guess.size()) + " values; model " +
                                map.model().name() + " has a " + std::to_string(map.model().section_dim()) +
                                "-value section state");
  FixedPoint fp;
  fp.period = opt.period;
  StateVector s = guess;
  PeriodicMapResult cur = periodic_map(map, s, slope, ctl, opt.period, opt.stop);
  const auto stopped = [&] {
    fp.status = FixedPointStatus::not_converged;
    fp.state = s;
    fp.message = "stopped";
    return fp;
  };
  if (cur.stopped) return stopped();
  if (!cur.walked()) {
    fp.status = FixedPointStatus::fell;
    fp.state = s;
    fp.message = "the guess falls at step " + std::to_string(cur.fell_at) + " (" + std::string(to_string(cur.reason)) + ")";
    return fp;
  }
  const Eigen::Index d = s.size();
  double res = (cur.end - s).cwiseAbs().maxCoeff();
  for (int it = 0; it < opt.max_iterations && !(res < opt.tolerance); ++it) {
    fp.iterations = it + 1;
    const Eigen::MatrixXd G = Eigen::MatrixXd(cur.dF_ds) - Eigen::MatrixXd::Identity(d, d);
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(G);
    if (!lu.isInvertible()) {
      fp.status = FixedPointStatus::singular;
      fp.message = "D P^k - I is singular";
      break;
    }
    const StateVector step = lu.solve(Eigen::VectorXd(s - cur.end));
    // Backtracking on the residual; a trial point that falls counts as a failed trial.
    double lambda = 1.0;
    bool accepted = false;
    bool any_walked = false;
    while (lambda >= opt.min_damping) {
      const StateVector trial = s + lambda * step;
      if (!map.model().invalid_start(trial, slope)) {
        PeriodicMapResult tr = periodic_map(map, trial, slope, ctl, opt.period, opt.stop);
        if (tr.stopped) return stopped();
        if (tr.walked()) {
          any_walked = true;
          const double tres = (tr.end - trial).cwiseAbs().maxCoeff();
          if (tres < (1.0 - 1e-4 * lambda) * res || tres < opt.tolerance) {
            s = trial, cur = std::move(tr), res = tres, accepted = true;
            break;
          }
        }
      }
      lambda *= 0.5;
    }
    if (!accepted) {
      fp.status = any_walked ? FixedPointStatus::not_converged : FixedPointStatus::fell;
      fp.message = any_walked ? "line search could not reduce the residual" : "every Newton trial point falls";
      break;
    }
  }
  fp.state = s;
  fp.residual = res;
  fp.orbit = cur.points;
  fp.step_periods = cur.step_periods;
  fp.gait_period = cur.gait_period;
  fp.jacobian = cur.dF_ds;
  fp.dslope = cur.dF_dslope;
  fp.floquet = floquet(cur.dF_ds);
  if (res < opt.tolerance) {
    fp.status = FixedPointStatus::converged;
    fp.message.clear();
  } else if (fp.message.empty()) {
    fp.status = FixedPointStatus::not_converged;
    fp.message = "no convergence in " + std::to_string(opt.max_iterations) + " iterations";
  }
  return fp;
}

}  // namespace saunter::analysis
