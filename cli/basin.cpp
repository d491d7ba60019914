// saunter basin: a basin-of-attraction map over a slice (or box) of the section state, by direct
// simulation of every cell or by simple / generalized cell mapping; cell CSV, attractor CSV,
// meta.json, PNG image. The direct method is interruptible (Ctrl-C) and resumable by rows.
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "analysis_output.hpp"
#include "basin_common.hpp"
#include "cli_common.hpp"
#include "commands.hpp"
#include "sigint_guard.hpp"
#include "saunter/analysis/basin_output.hpp"
#include "saunter/analysis/cell_mapping.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/control/make_controller.hpp"
#include "saunter/io/progress_reporter.hpp"
#include "saunter/io/run_metadata.hpp"

namespace saunter::cli {
namespace {

namespace fs = std::filesystem;
using analysis::BasinMap;
using analysis::CellLabel;

struct BasinArgs {
  ModelOptions model;
  BasinGridArgs grid;
  std::optional<double> slope;
  bool polish = false;
  std::string controller = "passive";
  std::string out = "basin.csv";
  std::string attractors;
  std::string png;
  bool no_png = false;
  int pixel = 0;
  bool resume = false;
  bool json = false;
};

std::string pct(long n, long total) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(2) << 100.0 * static_cast<double>(n) / static_cast<double>(std::max(1L, total)) << "%";
  return s.str();
}

nlohmann::json counts_json(const analysis::BasinCounts& c) {
  return {{"total", c.total},     {"converged", c.converged}, {"walking", c.walking},
          {"fell", c.fell},       {"invalid", c.invalid},     {"outside", c.outside}};
}

nlohmann::json attractors_json(const BasinMap& m, const analysis::BasinCounts& c, const std::vector<std::string>& names) {
  nlohmann::json ja = nlohmann::json::array();
  for (const auto& a : m.attractors) {
    nlohmann::json orbit = nlohmann::json::array();
    for (const auto& p : a.orbit) orbit.push_back(section_json(p, names));
    const long n = c.per_attractor[static_cast<std::size_t>(a.id - 1)];
    ja.push_back({{"id", a.id},
                  {"period", a.period},
                  {"orbit", orbit},
                  {"gait_period", a.gait_period},
                  {"spectral_radius", a.spectral_radius},
                  {"multipliers", multipliers_json(a.multipliers)},
                  {"cells", n},
                  {"fraction", static_cast<double>(n) / static_cast<double>(std::max(1L, c.total))}});
  }
  return ja;
}

int run_basin(const BasinArgs& a) {
  // Validate every input before anything runs or is written.
  const ModelPtr model = a.model.make();
  const IntegratorOptions iopt = a.model.integrator_options();
  const analysis::BasinMethod method = a.grid.method_kind();
  StartState start = resolve_start(a.grid.init, a.slope, *model, true);
  const std::unique_ptr<Controller> ctl = analysis::make_closed_loop(a.controller, model, iopt, start.slope);
  if (a.polish) {
    StepMap map(model, iopt);
    const analysis::FixedPoint fp = analysis::find_fixed_point(map, start.section, start.slope, *ctl);
    if (!fp.converged())
      throw std::invalid_argument("--polish: Newton from the --init state found no period-1 gait at slope " +
                                  std::to_string(start.slope) + " (" + fp.message + ")");
    start.section = fp.state;
    start.source += ", polished to its period-1 gait by Newton";
  }
  const analysis::BasinGrid grid = a.grid.grid(*model, start.section);
  const analysis::FollowOptions follow = a.grid.follow();
  analysis::DirectBasinOptions dopt;
  dopt.grid = grid;
  dopt.slope = start.slope;
  dopt.follow = follow;
  dopt.threads = a.grid.threads;
  analysis::CellMappingOptions copt;
  copt.grid = grid;
  copt.slope = start.slope;
  copt.method = method == analysis::BasinMethod::gcm ? analysis::CellMappingMethod::generalized
                                                     : analysis::CellMappingMethod::simple;
  copt.samples = a.grid.samples;
  copt.outside_steps = a.grid.outside_steps;
  copt.depth = a.grid.depth;
  copt.depth_span = a.grid.depth_span;
  copt.follow = follow;
  copt.threads = a.grid.threads;
  try {
    if (method == analysis::BasinMethod::direct)
      dopt.validate(*model);
    else
      copt.validate(*model);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(basin_flag_names(e.what()));
  }
  const std::string att_path = a.attractors.empty() ? sibling_path(a.out, "_attractors.csv") : a.attractors;
  const bool want_png = !a.no_png && grid.dim() <= 2;
  const std::string png_path = a.png.empty() ? sibling_path(a.out, ".png") : a.png;
  if (!a.png.empty() && grid.dim() > 2) throw std::invalid_argument("--png: a 3-axis map has no image (use a 2-D slice)");
  if (a.pixel < 0 || a.pixel > 64) throw std::invalid_argument("--pixel " + std::to_string(a.pixel) + ": must be in [0, 64] (0: automatic)");
  const int pixel = a.pixel > 0 ? a.pixel : analysis::auto_pixel(grid);
  check_output_file("--out", a.out);
  check_output_file("--attractors", att_path);
  if (want_png) check_output_file("--png", png_path);
  const auto same = [](const std::string& x, const std::string& y) {
    return fs::path(x).lexically_normal() == fs::path(y).lexically_normal();
  };
  if (same(att_path, a.out)) throw std::invalid_argument("--attractors " + att_path + ": must differ from --out");
  if (want_png && (same(png_path, a.out) || same(png_path, att_path)))
    throw std::invalid_argument("--png " + png_path + ": must differ from the CSV files");
  if (want_png) {
    const long nx = grid.axes[0].cells, ny = grid.dim() > 1 ? grid.axes[1].cells : 1;
    if (nx * pixel > 65536 || ny * pixel > 65536)
      throw std::invalid_argument("--pixel " + std::to_string(pixel) + ": the image would exceed 65536 pixels a side");
  }
  const bool direct = method == analysis::BasinMethod::direct;
  if (a.resume && !direct)
    throw std::invalid_argument("--resume: only --method direct keeps a checkpoint (a cell mapping is rerun whole)");

  const nlohmann::json params = direct ? analysis::direct_basin_parameters(*model, *ctl, iopt, dopt)
                                       : analysis::cell_mapping_parameters(*model, *ctl, iopt, copt);
  analysis::BasinPartial finished;
  if (direct) {
    if (a.resume) {
      finished = analysis::BasinCheckpoint::load(a.out, *model, grid, params);
    } else if (analysis::BasinCheckpoint::exists(a.out, *model)) {
      const std::string p = PartialResults::path(a.out).string();
      throw std::invalid_argument("--out " + a.out + ": an interrupted run left " + p +
                                  "; add --resume to continue it, or delete " + p + "* to start over");
    }
  }
  const long resumed_rows = static_cast<long>(finished.rows.size());

  nlohmann::json meta = make_run_metadata(command_line(), *model, *ctl, iopt, std::nullopt);
  meta["command"] = "basin";
  meta["method"] = to_string(method);
  meta["slope"] = start.slope;
  meta["grid"] = grid.to_json(*model);
  meta["follow"] = analysis::follow_options_json(follow);
  if (!direct) {
    meta["samples_per_axis"] = params["samples_per_axis"];
    meta["outside_steps"] = copt.outside_steps;
    meta["mapped_grid"] = params["mapped_grid"];
  }
  meta["threads"] = direct ? dopt.resolved_threads() : copt.resolved_threads();
  meta["base_section"] = std::vector<double>(start.section.data(), start.section.data() + start.section.size());
  meta["base_section_names"] = model->section_names();
  meta["base_source"] = start.source;
  meta["resumed_rows"] = resumed_rows;
  meta["cell_csv"] = fs::path(a.out).filename().string();
  meta["attractor_csv"] = fs::path(att_path).filename().string();

  const auto t0 = std::chrono::steady_clock::now();
  BasinMap m;
  {
    SigintGuard sigint;
    const long cells_done = resumed_rows * grid.row_length();
    const long to_map = direct ? grid.cell_count() : analysis::cell_mapping_grid(*model, copt).cell_count();
    ProgressReporter progress(to_map, "cells", cells_done);
    if (direct) {
      nlohmann::json pmeta;
      pmeta["parameters"] = params;
      pmeta["command_line"] = command_line();
      pmeta["version"] = saunter_version();
      pmeta["out"] = a.out;
      analysis::BasinCheckpoint checkpoint(a.out, *model, pmeta, finished);
      analysis::BasinHooks hooks;
      hooks.stop = sigint.flag();
      hooks.on_row_done = [&](long row, const std::vector<analysis::CellOutcome>& cells) {
        checkpoint.append_row(row, cells);
        progress.advance(static_cast<long>(cells.size()));
      };
      hooks.on_attractor = [&](const analysis::Attractor& att) { checkpoint.append_attractor(att); };
      m = analysis::direct_basin_map(model, iopt, *ctl, dopt, finished, hooks);
      checkpoint.close();
    } else {
      analysis::CellMappingHooks hooks;
      hooks.stop = sigint.flag();
      hooks.on_cells_mapped = [&](long n) { progress.advance(n); };
      m = analysis::cell_mapping_basin_map(model, iopt, *ctl, copt, hooks);
    }
    progress.finish();
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!m.complete()) {
    if (direct) {
      std::string again = command_line();
      if (!a.resume) again += " --resume";
      std::cerr << "saunter: interrupted: " << m.finished_rows() << " of " << grid.row_count() << " rows finished, kept in "
                << PartialResults::path(a.out).string() << "; to resume, run:\n  " << again << "\n";
    } else {
      std::cerr << "saunter: interrupted: a cell mapping keeps no checkpoint; nothing was written\n";
    }
    return kExitInterrupted;
  }

  const analysis::BasinCounts counts = count_outcomes(m);
  meta["counts"] = counts_json(counts);
  meta["attractors"] = m.attractors.size();
  if (want_png) meta["image"] = analysis::basin_image_json(*model, m, pixel, fs::path(png_path).filename().string());
  analysis::write_basin_csv(a.out, *model, m);
  write_metadata_beside(a.out, meta);
  analysis::write_attractor_csv(att_path, *model, m);
  write_metadata_beside(att_path, meta);
  if (want_png) {
    const nlohmann::json img = meta["image"];
    write_png(png_path, analysis::basin_image(m, pixel),
              {{"Software", std::string("saunter ") + saunter_version()}, {"saunter-basin", img.dump()}});
    if (meta_path_for(png_path) != meta_path_for(a.out)) write_metadata_beside(png_path, meta);
  }
  if (direct) analysis::BasinCheckpoint::remove(a.out, *model);

  const auto names = model->section_names();
  if (a.json) {
    nlohmann::json j;
    j["model"] = model->name();
    j["controller"] = ctl->name();
    j["method"] = to_string(method);
    j["slope"] = start.slope;
    j["grid"] = grid.to_json(*model);
    j["base"] = section_json(start.section, names);
    j["base_source"] = start.source;
    j["counts"] = counts_json(counts);
    j["attractors"] = attractors_json(m, counts, names);
    j["resumed_rows"] = resumed_rows;
    j["elapsed_seconds"] = elapsed;
    j["out"] = a.out;
    j["attractor_csv"] = att_path;
    j["png"] = want_png ? nlohmann::json(png_path) : nlohmann::json(nullptr);
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  const auto axis_names = grid.axis_names(*model);
  std::cout << "model " << model->name() << ", controller " << ctl->name() << ", slope " << start.slope << ", "
            << to_string(method) << " map of ";
  for (int k = 0; k < grid.dim(); ++k) {
    const auto& ax = grid.axes[static_cast<std::size_t>(k)];
    std::cout << (k ? " x " : "") << ax.cells << " " << axis_names[static_cast<std::size_t>(k)] << " in [" << ax.lo
              << ", " << ax.hi << "]";
  }
  if (direct) {
    std::cout << " (" << counts.total << " cells, up to " << follow.max_steps << " steps each)\n";
  } else {
    const analysis::BasinGrid mapped = analysis::cell_mapping_grid(*model, copt);
    std::cout << " (" << counts.total << " cells";
    if (mapped.dim() > grid.dim()) std::cout << ", the middle layer of " << mapped.cell_count() << " mapped cells";
    std::cout << ")\n";
  }
  if (resumed_rows > 0) std::cout << "resumed: " << resumed_rows << " rows were taken from the checkpoint\n";
  std::cout << "  converged " << counts.converged << " (" << pct(counts.converged, counts.total) << ")\n";
  for (const auto& att : m.attractors) {
    std::cout << "    attractor " << att.id << ": period " << att.period << " at (";
    for (Eigen::Index i = 0; i < att.orbit[0].size(); ++i) std::cout << (i ? ", " : "") << att.orbit[0][i];
    const long n = counts.per_attractor[static_cast<std::size_t>(att.id - 1)];
    std::cout << "), spectral radius " << att.spectral_radius << ", " << n << " cells (" << pct(n, counts.total) << ")\n";
  }
  std::cout << "  walking " << counts.walking << " (" << pct(counts.walking, counts.total) << ")\n";
  std::cout << "  fell " << counts.fell << " (" << pct(counts.fell, counts.total) << ")\n";
  if (counts.invalid) std::cout << "  invalid " << counts.invalid << " (" << pct(counts.invalid, counts.total) << ")\n";
  if (counts.outside) std::cout << "  outside " << counts.outside << " (" << pct(counts.outside, counts.total) << ")\n";
  std::cout << "wrote " << a.out << ", " << att_path << (want_png ? ", " + png_path : std::string()) << " in "
            << std::setprecision(3) << elapsed << " s\n";
  return 0;
}

}  // namespace

Action add_basin(CLI::App& app) {
  auto a = std::make_shared<BasinArgs>();
  a->model.add_to(app);
  a->grid.add_to(app);
  app.add_option("--slope", a->slope, "slope [rad] (default: the --init state's; required with --init v1,...)");
  app.add_flag("--polish", a->polish, "move the base to the period-1 gait found by Newton from --init");
  app.add_option("--controller", a->controller, saunter::controller_forms())->capture_default_str();
  app.add_option("--out", a->out, "cell CSV (one row per cell)")->capture_default_str();
  app.add_option("--attractors", a->attractors, "attractor CSV (default: <out stem>_attractors.csv)");
  app.add_option("--png", a->png, "image of the map (default: <out stem>.png)");
  app.add_flag("--no-png", a->no_png, "write no image");
  app.add_option("--pixel", a->pixel, "image pixels per cell (0: at least 400 pixels a side)")->capture_default_str();
  app.add_flag("--resume", a->resume, "direct method: continue an interrupted run from <out>.partial (same arguments)");
  app.add_flag("--json", a->json, "print one JSON document on stdout instead of the summary");
  return [a] { return run_basin(*a); };
}

}  // namespace saunter::cli
