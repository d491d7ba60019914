// saunter compare: closed loops side by side over a slope grid (the seed paper's comparison).
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>

#include "cli_common.hpp"
#include "commands.hpp"
#include "saunter/analysis/controller_comparison.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/io/csv_writer.hpp"
#include "saunter/io/run_metadata.hpp"

namespace saunter::cli {
namespace {

struct CompareArgs {
  ModelOptions model;
  analysis::ComparisonOptions opt;
  std::vector<std::string> controllers;
  std::string out = "compare.csv";
  bool json = false;
};

int run_compare(CompareArgs& a) {
  if (!a.controllers.empty()) a.opt.controllers = a.controllers;
  check_slope(a.opt.slope_min);
  check_slope(a.opt.slope_max);
  a.opt.validate();
  if (a.out.empty()) throw std::invalid_argument("--out: must name a file");
  const ModelPtr model = a.model.make();
  const IntegratorOptions iopt = a.model.integrator_options();
  const auto rows = analysis::compare_controllers(model, iopt, a.opt);
  const auto names = model->section_names();
  std::vector<std::string> h{"controller", "resolved", "slope", "status", "gait", "stable", "spectral_radius"};
  for (const auto& n : names) h.push_back(n);
  for (const char* c : {"gait_period", "step_length", "u_rms", "cost_of_transport", "basin_fraction", "steps_a", "outcome_a", "steps_b", "outcome_b"})
    h.emplace_back(c);
  CsvWriter csv(a.out, h);
  for (const auto& r : rows) {
    csv << r.controller << r.resolved << r.slope << r.status << (r.gait ? "true" : "false") << (r.stable ? "true" : "false")
        << r.spectral_radius;
    for (int i = 0; i < model->section_dim(); ++i) csv << (r.gait ? r.gait_state[i] : NAN);
    csv << r.gait_period << r.step_length << r.u_rms << r.cost_of_transport << r.basin_fraction << r.steps_a << r.outcome_a
        << r.steps_b << r.outcome_b;
    csv.end_row();
  }
  csv.commit();
  PassiveController passive;
  nlohmann::json meta = make_run_metadata(command_line(), *model, passive, iopt, a.opt.seed);
  meta["command"] = "compare";
  meta["controller"] = a.opt.controllers;
  meta["slope_min"] = a.opt.slope_min;
  meta["slope_max"] = a.opt.slope_max;
  meta["slopes"] = a.opt.slopes;
  meta["basin"] = {{"cells_per_axis", a.opt.basin_cells}, {"steps", a.opt.basin_steps},
                   {"slice", "first two section coordinates, +-40% around the passive period-1 gait of each slope"}};
  meta["walk_steps"] = a.opt.walk_steps;
  meta["convergence_tol"] = a.opt.convergence_tol;
  write_metadata_beside(a.out, meta);

  // Slope interval of stable walking per controller: the slopes of the grid with a stable gait.
  std::map<std::string, std::pair<double, double>> interval;
  for (const auto& r : rows)
    if (r.stable) {
      auto it = interval.find(r.controller);
      if (it == interval.end()) interval[r.controller] = {r.slope, r.slope};
      else it->second.first = std::min(it->second.first, r.slope), it->second.second = std::max(it->second.second, r.slope);
    }
  if (a.json) {
    nlohmann::json j;
    j["model"] = model->name();
    j["rows"] = nlohmann::json::array();
    for (const auto& r : rows)
      j["rows"].push_back({{"controller", r.controller}, {"resolved", r.resolved}, {"slope", r.slope}, {"status", r.status},
                           {"gait", r.gait}, {"stable", r.stable}, {"spectral_radius", r.spectral_radius},
                           {"basin_fraction", r.basin_fraction}, {"steps_a", r.steps_a}, {"outcome_a", r.outcome_a},
                           {"steps_b", r.steps_b}, {"outcome_b", r.outcome_b}, {"u_rms", r.u_rms},
                           {"cost_of_transport", r.cost_of_transport}});
    j["stable_interval"] = nlohmann::json::object();
    for (const auto& [c, iv] : interval) j["stable_interval"][c] = {iv.first, iv.second};
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << std::left << std::setw(28) << "controller" << std::setw(9) << "slope" << std::setw(8) << "stable"
            << std::setw(10) << "radius" << std::setw(10) << "basin" << std::setw(18) << "from a" << std::setw(18)
            << "from b" << std::setw(9) << "u_rms" << "CoT\n";
  auto from = [](long steps, const std::string& outcome) {
    return outcome == "converged" ? "conv. " + std::to_string(steps) : outcome;
  };
  for (const auto& r : rows) {
    std::ostringstream radius, basin, u, cot;
    radius << std::setprecision(4) << r.spectral_radius;
    basin << std::setprecision(3) << r.basin_fraction;
    u << std::setprecision(3) << r.u_rms;
    cot << std::setprecision(3) << r.cost_of_transport;
    std::cout << std::setw(28) << r.controller.substr(0, 27) << std::setw(9) << r.slope << std::setw(8)
              << (r.status != "ok" ? "n/a" : r.stable ? "yes" : r.gait ? "no" : "no gait") << std::setw(10) << radius.str()
              << std::setw(10) << basin.str() << std::setw(18) << from(r.steps_a, r.outcome_a) << std::setw(18)
              << from(r.steps_b, r.outcome_b) << std::setw(9) << u.str() << cot.str() << "\n";
  }
  std::cout << "stable walking on the slope grid:\n";
  for (const auto& c : a.opt.controllers) {
    auto it = interval.find(c);
    std::cout << "  " << c << ": " << (it == interval.end() ? std::string("none")
                                                           : "[" + std::to_string(it->second.first) + ", " + std::to_string(it->second.second) + "]")
              << "\n";
  }
  std::cout << "wrote " << a.out << "\n";
  return 0;
}

}  // namespace

Action add_compare(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  a->model.add_to(app);
  app.add_option("--controller", a->controllers, "a controller to compare (repeat the flag; default passive)");
  app.add_option("--slope-min", a->opt.slope_min, "lowest slope [rad]")->capture_default_str();
  app.add_option("--slope-max", a->opt.slope_max, "highest slope [rad]")->capture_default_str();
  app.add_option("--slopes", a->opt.slopes, "number of slopes on the grid")->capture_default_str();
  app.add_option("--basin-cells", a->opt.basin_cells, "cells per axis of the standard basin slice (0: skip)")->capture_default_str();
  app.add_option("--basin-steps", a->opt.basin_steps, "steps per basin cell")->capture_default_str();
  app.add_option("--walk-steps", a->opt.walk_steps, "steps from Table 3 states a and b")->capture_default_str();
  app.add_option("--threads", a->opt.threads, "basin threads (0: all cores)")->capture_default_str();
  app.add_option("--seed", a->opt.seed, "seed of the fixed-point searches")->capture_default_str();
  app.add_option("--out", a->out, "CSV, one row per controller and slope")->capture_default_str();
  app.add_flag("--json", a->json, "print one JSON document on stdout");
  return [a] { return run_compare(*a); };
}

}  // namespace saunter::cli
