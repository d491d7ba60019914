// saunter bifurcation: final-state (orbit) diagram over slope with the largest Lyapunov exponent;
// orbit CSV, optional per-slope summary CSV, meta.json; interruptible (Ctrl-C) and resumable.
#include <atomic>
#include <csignal>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "sigint_guard.hpp"
#include "commands.hpp"
#include "saunter/analysis/orbit_diagram.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/control/make_controller.hpp"
#include "saunter/io/progress_reporter.hpp"
#include "saunter/io/run_metadata.hpp"

namespace saunter::cli {
namespace {

namespace fs = std::filesystem;
using analysis::OrbitCheckpoint;
using analysis::OrbitDiagram;
using analysis::OrbitDiagramOptions;
using analysis::OrbitRegime;

struct BifurcationArgs {
  ModelOptions model;
  double slope_min = 0.0, slope_max = 0.0;
  long slopes = 0;
  long transient = 200;
  long record = 64;
  std::string init = "default";
  std::string mode = "fixed";
  int threads = 0;
  long chunks = 0;
  bool no_lyapunov = false;
  double cluster_tol = 1e-6;
  std::string controller = "passive";
  std::string out = "orbit.csv";
  std::string summary;
  bool resume = false;
  bool json = false;
};

// The library names option fields; the user typed flags.
std::string with_flag_names(std::string msg) {
  static const std::pair<const char*, const char*> names[] = {
      {"slope_min", "--slope-min"}, {"slope_max", "--slope-max"}, {"slope_count", "--slopes"},
      {"transient", "--transient"}, {"record", "--record"},       {"threads", "--threads"},
      {"chunks", "--chunks"},       {"cluster_tol", "--cluster-tol"}};
  for (const auto& [field, flag] : names)
    for (std::size_t p; (p = msg.find(std::string(field) + " = ")) != std::string::npos;)
      msg.replace(p, std::string(field).size() + 3, std::string(flag) + " ");
  if (msg.rfind("start:", 0) == 0) msg.replace(0, 6, "--init:");
  return msg;
}

analysis::OrbitStartMode parse_mode(const std::string& m) {
  if (m == "fixed" || m == "fixed_start") return analysis::OrbitStartMode::fixed_start;
  if (m == "continue" || m == "continue_from_previous") return analysis::OrbitStartMode::continue_from_previous;
  throw std::invalid_argument("--mode " + m + ": must be fixed (every slope from the start) or continue (each slope "
                              "from the previous slope's final state)");
}

void check_output(const std::string& flag, const std::string& path) {
  if (path.empty()) throw std::invalid_argument(flag + ": must name a file");
  const fs::path dir = fs::path(path).parent_path();
  std::error_code ec;
  if (!dir.empty() && !fs::is_directory(dir, ec))
    throw std::invalid_argument(flag + " " + path + ": directory " + dir.string() + " does not exist");
}

std::string regime_label(const analysis::RegimeRange& r) {
  return r.regime == OrbitRegime::periodic ? "period " + std::to_string(r.period) : to_string(r.regime);
}

std::string regime_key(const analysis::RegimeRange& r) {
  return r.regime == OrbitRegime::periodic ? "period_" + std::to_string(r.period) : to_string(r.regime);
}

int run_bifurcation(const BifurcationArgs& a) {
  // Validate every input before anything runs or is written.
  const ModelPtr model = a.model.make();
  const IntegratorOptions iopt = a.model.integrator_options();
  const StartState start = resolve_start(a.init, std::nullopt, *model, false);
  const std::unique_ptr<Controller> ctl = analysis::make_closed_loop(a.controller, model, iopt, std::nullopt);
  OrbitDiagramOptions opt;
  opt.slope_min = a.slope_min;
  opt.slope_max = a.slope_max;
  opt.slope_count = a.slopes;
  opt.transient = a.transient;
  opt.record = a.record;
  opt.start = start.section;
  opt.mode = parse_mode(a.mode);
  opt.threads = a.threads;
  opt.chunks = a.chunks;
  opt.lyapunov = !a.no_lyapunov;
  opt.cluster_tol = a.cluster_tol;
  try {
    opt.validate(*model);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(with_flag_names(e.what()));
  }
  check_output("--out", a.out);
  if (!a.summary.empty()) check_output("--summary", a.summary);
  if (!a.summary.empty() && fs::path(a.summary).lexically_normal() == fs::path(a.out).lexically_normal())
    throw std::invalid_argument("--summary " + a.summary + ": must differ from --out");

  const nlohmann::json params = analysis::orbit_diagram_parameters(*model, *ctl, iopt, opt);
  std::vector<analysis::SlopeOrbit> finished;
  if (a.resume) {
    finished = OrbitCheckpoint::load(a.out, *model, opt, params);
  } else if (OrbitCheckpoint::exists(a.out)) {
    throw std::invalid_argument("--out " + a.out + ": an interrupted run left " +
                                OrbitCheckpoint::orbit_path(a.out).string() +
                                "; add --resume to continue it, or delete " +
                                OrbitCheckpoint::orbit_path(a.out).string() + "* to start over");
  }
  const long resumed = static_cast<long>(finished.size());

  nlohmann::json meta = make_run_metadata(command_line(), *model, *ctl, iopt, std::nullopt);
  meta["command"] = "bifurcation";
  meta["slope_min"] = opt.slope_min;
  meta["slope_max"] = opt.slope_max;
  meta["slope_count"] = opt.slope_count;
  meta["transient"] = opt.transient;
  meta["record"] = opt.record;
  meta["mode"] = to_string(opt.mode);
  meta["chunks"] = params["chunks"];
  meta["threads"] = opt.resolved_threads();
  meta["lyapunov"] = opt.lyapunov;
  meta["cluster_tol"] = opt.cluster_tol;
  meta["initial_section"] = std::vector<double>(opt.start.data(), opt.start.data() + opt.start.size());
  meta["initial_section_names"] = model->section_names();
  meta["initial_source"] = start.source;
  meta["resumed_slopes"] = resumed;

  nlohmann::json pmeta;
  pmeta["parameters"] = params;
  pmeta["command_line"] = command_line();
  pmeta["version"] = saunter_version();
  pmeta["out"] = a.out;

  OrbitDiagram d;
  {
    OrbitCheckpoint checkpoint(a.out, *model, pmeta, finished);
    ProgressReporter progress(opt.slope_count, "slopes", resumed);
    SigintGuard sigint;
    analysis::OrbitDiagramHooks hooks;
    hooks.stop = &sigint_flag();
    hooks.on_slope_done = [&](const analysis::SlopeOrbit& o) {
      checkpoint.append(o);
      progress.advance();
    };
    d = analysis::orbit_diagram(model, iopt, *ctl, opt, std::move(finished), hooks);
    progress.finish();
  }
  if (!d.complete()) {
    std::string again = command_line();
    if (!a.resume) again += " --resume";
    std::cerr << "saunter: interrupted: " << d.finished() << " of " << opt.slope_count << " slopes finished, kept in "
              << OrbitCheckpoint::orbit_path(a.out).string() << "; to resume, run:\n  " << again << "\n";
    return kExitInterrupted;
  }

  analysis::write_orbit_csv(a.out, *model, d);
  write_metadata_beside(a.out, meta);
  if (!a.summary.empty()) {
    analysis::write_orbit_summary_csv(a.summary, d);
    write_metadata_beside(a.summary, meta);
  }
  OrbitCheckpoint::remove(a.out);

  const std::vector<analysis::RegimeRange> ranges = analysis::regime_ranges(d);
  std::map<std::string, long> counts;
  for (const auto& r : ranges) counts[regime_key(r)] += r.count;
  const auto names = model->section_names();
  if (a.json) {
    nlohmann::json j;
    j["model"] = model->name();
    j["controller"] = ctl->name();
    j["slope_min"] = opt.slope_min;
    j["slope_max"] = opt.slope_max;
    j["slopes"] = opt.slope_count;
    j["transient"] = opt.transient;
    j["record"] = opt.record;
    j["mode"] = to_string(opt.mode);
    j["chunks"] = params["chunks"];
    j["threads"] = opt.resolved_threads();
    j["lyapunov"] = opt.lyapunov;
    nlohmann::json s0;
    for (Eigen::Index i = 0; i < opt.start.size(); ++i) s0[names[static_cast<std::size_t>(i)]] = opt.start[i];
    j["start"] = s0;
    j["start_source"] = start.source;
    j["resumed_slopes"] = resumed;
    j["counts"] = counts;
    nlohmann::json jr = nlohmann::json::array();
    for (const auto& r : ranges)
      jr.push_back({{"regime", to_string(r.regime)},
                    {"period", r.regime == OrbitRegime::periodic ? nlohmann::json(r.period) : nlohmann::json(nullptr)},
                    {"slope_from", r.slope_from},
                    {"slope_to", r.slope_to},
                    {"slopes", r.count}});
    j["ranges"] = jr;
    j["out"] = a.out;
    j["summary"] = a.summary.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.summary);
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "model " << model->name() << ", controller " << ctl->name() << ", " << opt.slope_count
            << " slopes in [" << opt.slope_min << ", " << opt.slope_max << "] rad, " << opt.transient << " transient + "
            << opt.record << " recorded steps, " << (opt.mode == analysis::OrbitStartMode::continue_from_previous ? "continuation" : "fixed start")
            << " from " << start.source << "\n";
  if (resumed > 0) std::cout << "resumed: " << resumed << " slopes were taken from the checkpoint\n";
  constexpr std::size_t kMaxRanges = 40;
  for (std::size_t i = 0; i < ranges.size() && i < kMaxRanges; ++i) {
    const auto& r = ranges[i];
    std::ostringstream span;
    span << std::setprecision(6) << r.slope_from;
    if (r.count > 1) span << " .. " << r.slope_to;
    std::cout << "  " << std::left << std::setw(12) << regime_label(r) << std::setw(24) << span.str() << "("
              << r.count << (r.count == 1 ? " slope)" : " slopes)") << "\n";
  }
  if (ranges.size() > kMaxRanges)
    std::cout << "  ... " << ranges.size() - kMaxRanges << " more ranges (see the summary CSV)\n";
  std::cout << "totals:";
  for (const auto& [k, n] : counts) std::cout << " " << k << " " << n << ";";
  std::cout << "\nwrote " << a.out << (a.summary.empty() ? std::string() : " and " + a.summary) << "\n";
  return 0;
}

}  // namespace

Action add_bifurcation(CLI::App& app) {
  auto a = std::make_shared<BifurcationArgs>();
  a->model.add_to(app);
  app.add_option("--slope-min", a->slope_min, "smallest slope [rad]")->required();
  app.add_option("--slope-max", a->slope_max, "largest slope [rad]")->required();
  app.add_option("--slopes", a->slopes, "number of evenly spaced slopes, both ends included")->required();
  app.add_option("--transient", a->transient, "steps dropped at each slope")->capture_default_str();
  app.add_option("--record", a->record, "steps recorded after the transient (M)")->capture_default_str();
  app.add_option("--init", a->init, "start: a | b (seed Table 3) | v1,v2,... (section state) | default")
      ->capture_default_str();
  app.add_option("--mode", a->mode, "fixed (every slope from the start) | continue (from the previous slope)")
      ->capture_default_str();
  app.add_option("--threads", a->threads, "worker threads (0: all cores)")->capture_default_str();
  app.add_option("--chunks", a->chunks, "continue mode: contiguous slope chunks, each from the start (0: one per thread)")
      ->capture_default_str();
  app.add_flag("--no-lyapunov", a->no_lyapunov, "skip the Lyapunov exponent (no step-map Jacobians)");
  app.add_option("--cluster-tol", a->cluster_tol, "distance below which two section states count as one point")
      ->capture_default_str();
  app.add_option("--controller", a->controller, saunter::controller_forms())->capture_default_str();
  app.add_option("--out", a->out, "orbit CSV (one row per recorded step)")->capture_default_str();
  app.add_option("--summary", a->summary, "per-slope summary CSV");
  app.add_flag("--resume", a->resume, "continue an interrupted run from <out>.partial (same arguments)");
  app.add_flag("--json", a->json, "print one JSON document on stdout instead of the summary");
  return [a] { return run_bifurcation(*a); };
}

}  // namespace saunter::cli
