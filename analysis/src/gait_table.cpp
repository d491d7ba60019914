#include "saunter/analysis/gait_table.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

#include "saunter/analysis/closed_loop.hpp"
#include "saunter/control/passive_controller.hpp"

namespace saunter::analysis {

void GaitTableOptions::validate() const {
  if (start_slope && !std::isfinite(*start_slope)) throw std::invalid_argument("gait table: start_slope must be finite");
  if (start_guess && !start_slope) throw std::invalid_argument("gait table: start_guess needs start_slope");
  newton.validate();
}

std::vector<double> slope_grid(double lo, double hi, int n) {
  if (n < 1) throw std::invalid_argument("slope grid: need at least 1 slope, got " + std::to_string(n));
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo <= hi))
    throw std::invalid_argument("slope grid: need finite slope_min <= slope_max, got [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "]");
  std::vector<double> s(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) s[static_cast<std::size_t>(k)] = n == 1 ? lo : lo + (hi - lo) * k / (n - 1);
  if (n > 1) s.back() = hi;
  return s;
}

namespace {

// The gait's slope tangent ds*/dslope = (I - J)^-1 dP/dslope (zero if I - J is near singular).
StateVector tangent(const FixedPoint& fp) {
  const Eigen::Index d = fp.state.size();
  const StateMatrix A = StateMatrix::Identity(d, d) - fp.jacobian;
  Eigen::FullPivLU<StateMatrix> lu(A);
  if (!lu.isInvertible() || fp.dslope.size() != d) return StateVector::Zero(d);
  return lu.solve(fp.dslope);
}

}  // namespace

std::vector<GaitTableEntry> passive_gait_table(const ModelPtr& model, const std::vector<double>& slopes,
                                               const IntegratorOptions& iopt, const GaitTableOptions& opt) {
  opt.validate();
  if (slopes.empty()) throw std::invalid_argument("gait table: the slope grid is empty");
  for (double s : slopes)
    if (!std::isfinite(s)) throw std::invalid_argument("gait table: slopes must be finite");
  const std::size_t n = slopes.size();
  std::vector<std::size_t> order(n);  // grid indices by increasing slope
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return slopes[a] < slopes[b]; });

  std::vector<GaitTableEntry> table(n);
  for (std::size_t i = 0; i < n; ++i) table[i].slope = slopes[i];

  // The seed gait: the search at the start slope, else at grid slopes ever further from it.
  const double mid = 0.5 * (slopes[order.front()] + slopes[order.back()]);
  const double start = opt.start_slope.value_or(mid);
  std::vector<double> candidates;
  if (opt.start_slope) candidates.push_back(*opt.start_slope);
  std::vector<std::size_t> by_distance = order;
  std::stable_sort(by_distance.begin(), by_distance.end(), [&](std::size_t a, std::size_t b) {
    return std::abs(slopes[a] - start) < std::abs(slopes[b] - start);
  });
  for (std::size_t i : by_distance) candidates.push_back(slopes[i]);
  StepMap map(model, iopt);
  PassiveController passive;
  NewtonOptions nopt = opt.newton;
  nopt.period = 1;
  std::optional<FixedPoint> seed;
  double seed_slope = 0.0;
  if (opt.start_guess) {
    if (opt.start_guess->size() != model->section_dim())
      throw std::invalid_argument("gait table: start_guess has " + std::to_string(opt.start_guess->size()) +
                                  " values, model " + model->name() + " has " + std::to_string(model->section_dim()));
    if (!model->invalid_start(*opt.start_guess, *opt.start_slope)) {
      FixedPoint fp = find_fixed_point(map, *opt.start_guess, *opt.start_slope, passive, nopt);
      if (fp.converged()) seed = std::move(fp), seed_slope = *opt.start_slope;
    }
  }
  for (double s : candidates) {
    if (seed) break;
    seed = passive_gait(model, s, iopt, opt.seed);
    if (seed) {
      seed_slope = s;
      break;
    }
  }
  if (!seed) return table;

  // Continue from the seed gait through the grid slopes on one side, nearest first.
  auto sweep = [&](const std::vector<std::size_t>& idx) {
    FixedPoint last = *seed;
    double last_slope = seed_slope;
    for (std::size_t i : idx) {
      const double s = slopes[i];
      FixedPoint fp;
      if (s == last_slope) {
        fp = last;
      } else {
        const StateVector predicted = last.state + tangent(last) * (s - last_slope);
        fp = find_fixed_point(map, predicted, s, passive, nopt);
        if (!fp.converged()) fp = find_fixed_point(map, last.state, s, passive, nopt);
      }
      if (!fp.converged()) continue;
      table[i].found = true;
      table[i].source_slope = s;
      table[i].gait = fp.state;
      table[i].spectral_radius = fp.floquet.spectral_radius;
      last = std::move(fp);
      last_slope = s;
    }
  };
  std::vector<std::size_t> up, down;
  for (std::size_t i : order)
    if (slopes[i] >= seed_slope) up.push_back(i);
  for (auto it = order.rbegin(); it != order.rend(); ++it)
    if (slopes[*it] < seed_slope) down.push_back(*it);
  sweep(up);
  sweep(down);

  // Slopes without a gait take the one of the nearest slope that has one.
  for (std::size_t i = 0; i < n; ++i) {
    if (table[i].found) continue;
    double best = INFINITY;
    for (std::size_t j = 0; j < n; ++j)
      if (table[j].found && std::abs(slopes[j] - slopes[i]) < best) {
        best = std::abs(slopes[j] - slopes[i]);
        table[i].source_slope = table[j].slope;
        table[i].gait = table[j].gait;
        table[i].spectral_radius = table[j].spectral_radius;
      }
  }
  return table;
}

}  // namespace saunter::analysis
