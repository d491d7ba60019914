#include "saunter/app/compare_job.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "saunter/control/passive_controller.hpp"
#include "saunter/io/csv_writer.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/output_path.hpp"

namespace saunter::app {

CompareResult run_compare(const CompareOptions& o, const RunContext& ctx) {
  CompareResult r;
  r.options = o;
  r.comparison = o.comparison;
  r.comparison.threads = ctx.threads;
  r.comparison.validate();
  check_output_path("out", o.out);
  r.model = o.model.make();
  const IntegratorOptions iopt = o.model.integrator_options();
  r.rows = analysis::compare_controllers(r.model, iopt, r.comparison);
  PassiveController passive;
  const analysis::ComparisonOptions& c = r.comparison;
  r.meta = make_run_metadata(ctx.command_line, *r.model, passive, iopt, c.seed);
  r.meta["command"] = "compare";
  r.meta["controller"] = c.controllers;
  r.meta["slope_min"] = c.slope_min;
  r.meta["slope_max"] = c.slope_max;
  r.meta["slopes"] = c.slopes;
  r.meta["basin"] = {{"cells_per_axis", c.basin_cells},
                     {"steps", c.basin_steps},
                     {"slice", "first two section coordinates, +-40% around the passive period-1 gait of each slope"}};
  r.meta["walk_steps"] = c.walk_steps;
  r.meta["convergence_tol"] = c.convergence_tol;
  return r;
}

std::map<std::string, std::pair<double, double>> CompareResult::stable_intervals() const {
  std::map<std::string, std::pair<double, double>> interval;
  for (const auto& x : rows)
    if (x.stable) {
      auto it = interval.find(x.controller);
      if (it == interval.end()) interval[x.controller] = {x.slope, x.slope};
      else it->second.first = std::min(it->second.first, x.slope), it->second.second = std::max(it->second.second, x.slope);
    }
  return interval;
}

void CompareResult::write() const {
  const auto names = model->section_names();
  std::vector<std::string> h{"controller", "resolved", "slope", "status", "gait", "stable", "spectral_radius"};
  for (const auto& n : names) h.push_back(n);
  for (const char* col : {"gait_period", "step_length", "u_rms", "cost_of_transport", "basin_fraction", "steps_a",
                          "outcome_a", "steps_b", "outcome_b"})
    h.emplace_back(col);
  CsvWriter csv(options.out, h);
  for (const auto& x : rows) {
    csv << x.controller << x.resolved << x.slope << x.status << (x.gait ? "true" : "false") << (x.stable ? "true" : "false")
        << x.spectral_radius;
    for (int i = 0; i < model->section_dim(); ++i) csv << (x.gait ? x.gait_state[i] : NAN);
    csv << x.gait_period << x.step_length << x.u_rms << x.cost_of_transport << x.basin_fraction << x.steps_a << x.outcome_a
        << x.steps_b << x.outcome_b;
    csv.end_row();
  }
  csv.commit();
  write_metadata_beside(options.out, meta);
}

nlohmann::json CompareResult::json() const {
  nlohmann::json j;
  j["model"] = model->name();
  j["rows"] = nlohmann::json::array();
  for (const auto& x : rows)
    j["rows"].push_back({{"controller", x.controller},
                         {"resolved", x.resolved},
                         {"slope", x.slope},
                         {"status", x.status},
                         {"gait", x.gait},
                         {"stable", x.stable},
                         {"spectral_radius", x.spectral_radius},
                         {"basin_fraction", x.basin_fraction},
                         {"steps_a", x.steps_a},
                         {"outcome_a", x.outcome_a},
                         {"steps_b", x.steps_b},
                         {"outcome_b", x.outcome_b},
                         {"u_rms", x.u_rms},
                         {"cost_of_transport", x.cost_of_transport}});
  j["stable_interval"] = nlohmann::json::object();
  for (const auto& [c, iv] : stable_intervals()) j["stable_interval"][c] = {iv.first, iv.second};
  return j;
}

void CompareResult::report(std::ostream& os) const {
  os << std::left << std::setw(28) << "controller" << std::setw(9) << "slope" << std::setw(8) << "stable" << std::setw(10)
     << "radius" << std::setw(10) << "basin" << std::setw(18) << "from a" << std::setw(18) << "from b" << std::setw(9)
     << "u_rms" << "CoT\n";
  auto from = [](long steps, const std::string& outcome) {
    return outcome == "converged" ? "conv. " + std::to_string(steps) : outcome;
  };
  for (const auto& x : rows) {
    std::ostringstream radius, basin, u, cot;
    radius << std::setprecision(4) << x.spectral_radius;
    basin << std::setprecision(3) << x.basin_fraction;
    u << std::setprecision(3) << x.u_rms;
    cot << std::setprecision(3) << x.cost_of_transport;
    os << std::setw(28) << x.controller.substr(0, 27) << std::setw(9) << x.slope << std::setw(8)
       << (x.status != "ok" ? "n/a" : x.stable ? "yes" : x.gait ? "no" : "no gait") << std::setw(10) << radius.str()
       << std::setw(10) << basin.str() << std::setw(18) << from(x.steps_a, x.outcome_a) << std::setw(18)
       << from(x.steps_b, x.outcome_b) << std::setw(9) << u.str() << cot.str() << "\n";
  }
  os << "stable walking on the slope grid:\n";
  const auto interval = stable_intervals();
  for (const auto& c : comparison.controllers) {
    auto it = interval.find(c);
    os << "  " << c << ": ";
    if (it == interval.end()) os << "none\n";
    else os << "[" << format_g(it->second.first) << ", " << format_g(it->second.second) << "]\n";
  }
  os << "wrote " << options.out << "\n";
}

}  // namespace saunter::app
