// The basin map's two CSVs as tables (app::ResultTable): the cells and the attractors.
#include <algorithm>
#include <cmath>

#include "saunter/app/basin_job.hpp"

namespace saunter::app {

ResultTable basin_cells_table(const WalkerModel& model, const analysis::BasinMap& m) {
  const analysis::BasinGrid& g = m.grid;
  const int d = g.dim();
  std::vector<std::vector<long>> idx(static_cast<std::size_t>(d));
  std::vector<std::vector<double>> along(static_cast<std::size_t>(d));
  // The centres as columns at once (a 400 x 400 map's 160,000 states held whole as rows cost as
  // much as writing the CSV).
  const std::vector<std::string> names = model.section_names();
  std::vector<std::vector<double>> centre(names.size());
  std::vector<std::string> label, reason;
  std::vector<double> attractor, to_converge, to_fall, probability;
  const auto n = static_cast<std::size_t>(g.cell_count());
  for (int k = 0; k < d; ++k) {
    idx[static_cast<std::size_t>(k)].reserve(n);
    along[static_cast<std::size_t>(k)].reserve(n);
  }
  for (auto* v : {&attractor, &to_converge, &to_fall, &probability}) v->reserve(n);
  for (auto& col : centre) col.reserve(n);
  label.reserve(n);
  reason.reserve(n);
  for (long c = 0; c < g.cell_count(); ++c) {
    long ix[3] = {0, 0, 0};
    g.index(c, ix);
    for (int k = 0; k < d; ++k) {
      idx[static_cast<std::size_t>(k)].push_back(ix[k]);
      along[static_cast<std::size_t>(k)].push_back(g.centre(k, ix[k]));
    }
    const StateVector p = g.centre_point(c);
    for (std::size_t j = 0; j < names.size(); ++j)
      centre[j].push_back(static_cast<Eigen::Index>(j) < p.size() ? p[static_cast<Eigen::Index>(j)] : NAN);
    const analysis::CellOutcome& o = m.cells[static_cast<std::size_t>(c)];
    label.emplace_back(analysis::to_string(o.label));
    // Counts that do not apply (no attractor, no convergence, no fall) are blanks.
    attractor.push_back(o.attractor > 0 ? o.attractor : NAN);
    to_converge.push_back(o.steps_to_converge >= 0 ? o.steps_to_converge : NAN);
    to_fall.push_back(o.steps_to_fall >= 0 ? o.steps_to_fall : NAN);
    reason.emplace_back(to_string(o.fall_reason));
    probability.push_back(o.probability);
  }
  ResultTable t;
  const char* index_names[] = {"ix", "iy", "iz"};
  for (int k = 0; k < d; ++k) t.add(index_names[k], std::move(idx[static_cast<std::size_t>(k)]));
  for (std::size_t j = 0; j < names.size(); ++j) t.add(names[j], std::move(centre[j]));
  if (g.direction_mode()) {
    const auto names = g.axis_names(model);
    for (int k = 0; k < d; ++k) t.add(names[static_cast<std::size_t>(k)], std::move(along[static_cast<std::size_t>(k)]));
  }
  t.add("label", std::move(label));
  t.add("attractor", std::move(attractor));
  t.add("steps_to_converge", std::move(to_converge));
  t.add("steps_to_fall", std::move(to_fall));
  t.add("fall_reason", std::move(reason));
  t.add("probability", std::move(probability));
  return t;
}

ResultTable basin_attractors_table(const WalkerModel& model, const analysis::BasinMap& m) {
  const analysis::BasinCounts counts = analysis::count_outcomes(m);
  std::vector<long> id, period, point, cells;
  std::vector<double> step_period, gait_period, rho, fraction;
  std::vector<StateVector> state;
  std::vector<std::vector<std::complex<double>>> mu;
  for (const analysis::Attractor& a : m.attractors) {
    const long n = counts.per_attractor[static_cast<std::size_t>(a.id - 1)];
    for (std::size_t p = 0; p < a.orbit.size(); ++p) {
      id.push_back(a.id);
      period.push_back(a.period);
      point.push_back(static_cast<long>(p));
      state.push_back(a.orbit[p]);
      step_period.push_back(p < a.step_periods.size() ? a.step_periods[p] : NAN);
      gait_period.push_back(a.gait_period);
      rho.push_back(a.spectral_radius);
      mu.push_back(a.multipliers);
      cells.push_back(n);
      fraction.push_back(static_cast<double>(n) / static_cast<double>(std::max(1L, counts.total)));
    }
  }
  ResultTable t;
  t.add("attractor", std::move(id));
  t.add("period", std::move(period));
  t.add("point", std::move(point));
  t.add_states(model.section_names(), state);
  t.add("step_period", std::move(step_period));
  t.add("gait_period", std::move(gait_period));
  t.add("spectral_radius", std::move(rho));
  t.add_multipliers(mu, model.section_dim());
  t.add("cells", std::move(cells));
  t.add("fraction", std::move(fraction));
  return t;
}

}  // namespace saunter::app
