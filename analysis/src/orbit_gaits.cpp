#include <memory>

#include <Eigen/LU>

#include "detail/generic_direction.hpp"
#include "saunter/analysis/fixed_point.hpp"
#include "saunter/analysis/floquet.hpp"
#include "saunter/analysis/orbit_diagram.hpp"
#include "saunter/control/controller.hpp"

// The period-1 gait continued over an orbit diagram's slope grid, and the starts it gives.
namespace saunter::analysis {

using detail::generic_direction;

namespace {

// The gait's slope tangent ds*/dslope = (I - J)^-1 dP/dslope (zero where I - J is near singular).
StateVector gait_tangent(const FixedPoint& fp) {
  const Eigen::Index d = fp.state.size();
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(Eigen::MatrixXd(StateMatrix::Identity(d, d) - fp.jacobian));
  if (!lu.isInvertible() || fp.dslope.size() != d) return StateVector::Zero(d);
  return lu.solve(Eigen::VectorXd(fp.dslope));
}

SlopeGait to_slope_gait(const FixedPoint& fp) {
  SlopeGait g;
  g.status = fp.floquet.stable ? GaitStatus::stable : GaitStatus::unstable;
  g.state = fp.state;
  g.spectral_radius = fp.floquet.spectral_radius;
  return g;
}

}  // namespace

std::vector<SlopeGait> period_one_gaits(StepMap& map, const Controller& ctl_proto, const OrbitDiagramOptions& opt,
                                        const std::atomic<bool>* stop) {
  const long n = opt.slope_count;
  std::vector<SlopeGait> gaits(static_cast<std::size_t>(n));
  if (opt.gait_guess.size() == 0) return gaits;
  for (SlopeGait& g : gaits) g.status = GaitStatus::none;
  const WalkerModel& m = map.model();
  const std::unique_ptr<Controller> ctl = ctl_proto.clone();
  NewtonOptions nopt;
  nopt.period = 1;
  auto newton = [&](const StateVector& guess, double slope) -> std::optional<FixedPoint> {
    if (guess.size() != m.section_dim() || !guess.allFinite() || m.invalid_start(guess, slope)) return std::nullopt;
    FixedPoint fp = find_fixed_point(map, guess, slope, *ctl, nopt);
    if (!fp.converged()) return std::nullopt;
    return fp;
  };
  const std::optional<FixedPoint> seed = newton(opt.gait_guess, opt.gait_slope);
  if (!seed) return gaits;
  // Natural-parameter steps no longer than the grid spacing (the grid's own resolution), halved
  // up to four times where Newton fails, before the branch is declared ended on that side.
  const double spacing = n > 1 ? (opt.slope_max - opt.slope_min) / static_cast<double>(n - 1) : 0.0;
  const double h_max = spacing > 0.0 ? spacing : 0.002;
  auto reach = [&](const FixedPoint& from, double from_slope, double to) -> std::optional<FixedPoint> {
    const long base = std::max(1L, static_cast<long>(std::ceil(std::abs(to - from_slope) / h_max - 1e-9)));
    for (long pieces = base; pieces <= 16 * base; pieces *= 2) {
      std::optional<FixedPoint> cur = from;
      double at = from_slope;
      for (long j = 1; j <= pieces && cur; ++j) {
        const double next = j == pieces ? to : from_slope + (to - from_slope) * static_cast<double>(j) / pieces;
        std::optional<FixedPoint> fp = newton(cur->state + gait_tangent(*cur) * (next - at), next);
        if (!fp) fp = newton(cur->state, next);
        cur = std::move(fp);
        at = next;
      }
      if (cur) return cur;
      if (stop && stop->load()) break;
    }
    return std::nullopt;
  };
  auto sweep = [&](long first, long last, long dir) {
    FixedPoint at = *seed;
    double at_slope = opt.gait_slope;
    for (long i = first; i != last; i += dir) {
      if (stop && stop->load()) return;
      const double s = opt.slope(i);
      std::optional<FixedPoint> fp = s == at_slope ? std::optional<FixedPoint>(at) : reach(at, at_slope, s);
      if (!fp) return;  // the branch ends (a fold, or where the walker falls): none beyond
      gaits[static_cast<std::size_t>(i)] = to_slope_gait(*fp);
      at = std::move(*fp);
      at_slope = s;
    }
  };
  // Up from the first grid slope at or above gait_slope, down from the one below it.
  long split = 0;
  while (split < n && opt.slope(split) < opt.gait_slope) ++split;
  sweep(split, n, 1);
  sweep(split - 1, -1, -1);
  return gaits;
}

StateVector gait_start(const std::vector<SlopeGait>& gaits, long i, const WalkerModel& model,
                       const OrbitDiagramOptions& opt) {
  const double slope = opt.slope(i);
  const std::size_t n = gaits.size();
  const SlopeGait* g = nullptr;
  if (static_cast<std::size_t>(i) < n && gaits[static_cast<std::size_t>(i)].found()) {
    g = &gaits[static_cast<std::size_t>(i)];
  } else {
    double best = INFINITY;
    for (std::size_t j = 0; j < n; ++j)
      if (gaits[j].found() && std::abs(opt.slope(static_cast<long>(j)) - slope) < best)
        best = std::abs(opt.slope(static_cast<long>(j)) - slope), g = &gaits[j];
  }
  if (!g) return opt.start;
  StateVector s = g->state;
  // On an unstable gait the walk would stay for as long as rounding errors take to grow (a
  // multiplier of -1.05 needs some 280 steps to leave 1e-6): start just off it.
  if (g->status == GaitStatus::unstable) s += 1e-4 * generic_direction(s.size());
  return model.invalid_start(s, slope) ? opt.start : s;
}

}  // namespace saunter::analysis
