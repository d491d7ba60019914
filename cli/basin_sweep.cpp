// saunter basin-sweep: basin size over slope. At each slope of a grid, a basin map (direct or cell
// mapping) over the same cells; CSV of the fraction of cells in each attractor's basin and in each
// other outcome, meta.json. Interruptible (Ctrl-C) and resumable by slope.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "analysis_output.hpp"
#include "basin_common.hpp"
#include "cli_common.hpp"
#include "commands.hpp"
#include "sigint_guard.hpp"
#include "saunter/analysis/basin_sweep.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/control/make_controller.hpp"
#include "saunter/io/progress_reporter.hpp"
#include "saunter/io/run_metadata.hpp"

namespace saunter::cli {
namespace {

namespace fs = std::filesystem;
using analysis::SlopeBasins;

struct BasinSweepArgs {
  ModelOptions model;
  BasinGridArgs grid;
  double slope_min = 0.0, slope_max = 0.0;
  long slopes = 0;
  double branch_tol = 0.05;
  std::string controller = "passive";
  std::string out = "basin_sweep.csv";
  bool resume = false;
  bool json = false;
};

int run_basin_sweep(const BasinSweepArgs& a) {
  const ModelPtr model = a.model.make();
  const IntegratorOptions iopt = a.model.integrator_options();
  const analysis::BasinMethod method = a.grid.method_kind();
  const StartState start = resolve_start(a.grid.init, std::nullopt, *model, false);
  const std::unique_ptr<Controller> ctl = analysis::make_closed_loop(a.controller, model, iopt, std::nullopt);
  analysis::BasinSweepOptions opt;
  opt.grid = a.grid.grid(*model, start.section);
  opt.slope_min = a.slope_min;
  opt.slope_max = a.slope_max;
  opt.slope_count = a.slopes;
  opt.method = method;
  opt.follow = a.grid.follow();
  opt.samples = a.grid.samples;
  opt.outside_steps = a.grid.outside_steps;
  opt.depth = a.grid.depth;
  opt.depth_span = a.grid.depth_span;
  opt.threads = a.grid.threads;
  opt.branch_tol = a.branch_tol;
  try {
    opt.validate(*model);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(basin_flag_names(e.what()));
  }
  check_output_file("--out", a.out);

  const nlohmann::json params = analysis::basin_sweep_parameters(*model, *ctl, iopt, opt);
  std::vector<SlopeBasins> finished;
  if (a.resume) {
    finished = analysis::BasinSweepCheckpoint::load(a.out, *model, opt, params);
  } else if (analysis::BasinSweepCheckpoint::exists(a.out, *model)) {
    const std::string p = PartialResults::path(a.out).string();
    throw std::invalid_argument("--out " + a.out + ": an interrupted run left " + p +
                                "; add --resume to continue it, or delete " + p + "* to start over");
  }
  const long resumed = static_cast<long>(finished.size());

  nlohmann::json meta = make_run_metadata(command_line(), *model, *ctl, iopt, std::nullopt);
  meta["command"] = "basin-sweep";
  meta["method"] = to_string(method);
  meta["slope_min"] = opt.slope_min;
  meta["slope_max"] = opt.slope_max;
  meta["slope_count"] = opt.slope_count;
  meta["grid"] = opt.grid.to_json(*model);
  meta["follow"] = analysis::follow_options_json(opt.follow);
  meta["samples_per_axis"] = params["samples_per_axis"];
  meta["outside_steps"] = params["outside_steps"];
  if (params.contains("mapped_grid")) meta["mapped_grid"] = params["mapped_grid"];
  meta["branch_tol"] = opt.branch_tol;
  meta["threads"] = a.grid.threads;
  meta["base_section"] = std::vector<double>(start.section.data(), start.section.data() + start.section.size());
  meta["base_section_names"] = model->section_names();
  meta["base_source"] = start.source;
  meta["resumed_slopes"] = resumed;
  meta["fraction_of"] = opt.grid.dim() == 3 ? "volume of the 3-D box" : opt.grid.dim() == 2 ? "area of the 2-D slice"
                                                                                             : "length of the 1-D grid";

  std::vector<SlopeBasins> slopes;
  {
    nlohmann::json pmeta;
    pmeta["parameters"] = params;
    pmeta["command_line"] = command_line();
    pmeta["version"] = saunter_version();
    pmeta["out"] = a.out;
    analysis::BasinSweepCheckpoint checkpoint(a.out, *model, pmeta, finished);
    const long cells = opt.cells_per_map(*model);
    ProgressReporter progress(cells * opt.slope_count, "cells", cells * resumed);
    SigintGuard sigint;
    analysis::BasinSweepHooks hooks;
    hooks.stop = sigint.flag();
    hooks.on_slope_done = [&](const SlopeBasins& s) { checkpoint.append(s); };
    hooks.on_cells = [&](long n) { progress.advance(n); };
    slopes = analysis::basin_sweep(model, iopt, *ctl, opt, std::move(finished), hooks);
    progress.finish();
    checkpoint.close();
  }
  if (static_cast<long>(slopes.size()) != opt.slope_count) {
    std::string again = command_line();
    if (!a.resume) again += " --resume";
    std::cerr << "saunter: interrupted: " << slopes.size() << " of " << opt.slope_count << " slopes finished, kept in "
              << PartialResults::path(a.out).string() << "; to resume, run:\n  " << again << "\n";
    return kExitInterrupted;
  }
  analysis::write_basin_sweep_csv(a.out, *model, slopes);
  write_metadata_beside(a.out, meta);
  analysis::BasinSweepCheckpoint::remove(a.out, *model);

  const auto names = model->section_names();
  if (a.json) {
    nlohmann::json j;
    j["model"] = model->name();
    j["controller"] = ctl->name();
    j["method"] = to_string(method);
    j["slope_min"] = opt.slope_min;
    j["slope_max"] = opt.slope_max;
    j["slopes"] = opt.slope_count;
    j["grid"] = opt.grid.to_json(*model);
    j["resumed_slopes"] = resumed;
    nlohmann::json js = nlohmann::json::array();
    for (const SlopeBasins& s : slopes) {
      const double total = static_cast<double>(std::max(1L, s.total));
      nlohmann::json ja = nlohmann::json::array();
      for (const auto& x : s.attractors)
        ja.push_back({{"attractor", x.attractor.id},
                      {"branch", x.branch},
                      {"period", x.attractor.period},
                      {"point", section_json(x.attractor.orbit[0], names)},
                      {"spectral_radius", x.attractor.spectral_radius},
                      {"cells", x.cells},
                      {"fraction", static_cast<double>(x.cells) / total}});
      js.push_back({{"slope", s.slope},
                    {"cells", s.total},
                    {"attractors", ja},
                    {"walking", static_cast<double>(s.walking) / total},
                    {"fell", static_cast<double>(s.fell) / total},
                    {"invalid", static_cast<double>(s.invalid) / total},
                    {"outside", static_cast<double>(s.outside) / total}});
    }
    j["per_slope"] = js;
    j["out"] = a.out;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "model " << model->name() << ", controller " << ctl->name() << ", " << to_string(method) << " maps of "
            << opt.grid.cell_count() << " cells at " << opt.slope_count << " slopes in [" << opt.slope_min << ", "
            << opt.slope_max << "] rad\n";
  if (resumed > 0) std::cout << "resumed: " << resumed << " slopes were taken from the checkpoint\n";
  std::cout << "  slope        basin fractions (branch: fraction), fell\n";
  for (const SlopeBasins& s : slopes) {
    const double total = static_cast<double>(std::max(1L, s.total));
    std::ostringstream line;
    line << "  " << std::left << std::setw(12) << std::setprecision(6) << s.slope << " ";
    for (const auto& x : s.attractors)
      line << "b" << x.branch << " (period " << x.attractor.period << "): " << std::setprecision(4)
           << static_cast<double>(x.cells) / total << "  ";
    line << "fell " << std::setprecision(4) << static_cast<double>(s.fell) / total;
    std::cout << line.str() << "\n";
  }
  std::cout << "wrote " << a.out << "\n";
  return 0;
}

}  // namespace

Action add_basin_sweep(CLI::App& app) {
  auto a = std::make_shared<BasinSweepArgs>();
  a->model.add_to(app);
  a->grid.add_to(app);
  app.add_option("--slope-min", a->slope_min, "smallest slope [rad]")->required();
  app.add_option("--slope-max", a->slope_max, "largest slope [rad]")->required();
  app.add_option("--slopes", a->slopes, "number of evenly spaced slopes, both ends included")->required();
  app.add_option("--branch-tol", a->branch_tol, "attractors of neighbouring slopes closer than this are one branch")
      ->capture_default_str();
  app.add_option("--controller", a->controller, saunter::controller_forms())->capture_default_str();
  app.add_option("--out", a->out, "basin-size CSV")->capture_default_str();
  app.add_flag("--resume", a->resume, "continue an interrupted run from <out>.partial (same arguments)");
  app.add_flag("--json", a->json, "print one JSON document on stdout instead of the summary");
  return [a] { return run_basin_sweep(*a); };
}

}  // namespace saunter::cli
