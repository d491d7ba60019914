// saunter continue: follow a gait over a slope interval by pseudo-arclength continuation, with its
// period doublings (and the cascade above them), folds, tori and the end of walking.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <numbers>

#include "analysis_output.hpp"
#include "cli_common.hpp"
#include "commands.hpp"
#include "saunter/analysis/continuation.hpp"
#include "saunter/analysis/fixed_point_search.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/control/make_controller.hpp"
#include "saunter/util/parse_number.hpp"
#include "saunter/io/run_metadata.hpp"

namespace saunter::cli {
namespace {

struct ContinueArgs {
  ModelOptions model;
  std::optional<double> slope_min, slope_max, slope;
  std::string guess;
  int period = 1;
  int max_period = 8;
  unsigned long long seed = 1;
  double step = 2e-3;
  std::string controller = "passive";
  std::string out = "branches.csv";
  std::string special = "special_points.csv";
  bool one_direction = false;
  bool json = false;
};

// Default interval and start slope per model (docs/cli.md).
struct Range {
  double lo, hi, start;
};
Range default_range(const std::string& model) {
  constexpr double deg = std::numbers::pi / 180.0;
  if (model == "arc-foot") return {0.005, 0.2, 0.078};
  if (model == "compass-gait") return {0.5 * deg, 6.0 * deg, 3.0 * deg};
  if (model == "simplest") return {0.002, 0.0195, 0.005};
  return {0.02, 0.35, 0.1};
}

// Runs of consecutive stable points as slope intervals.
std::vector<std::pair<double, double>> stable_intervals(const analysis::Branch& b) {
  std::vector<std::pair<double, double>> out;
  bool in = false;
  for (const auto& p : b.points) {
    if (p.floquet.stable && !in) out.push_back({p.slope, p.slope}), in = true;
    if (p.floquet.stable) out.back().first = std::min(out.back().first, p.slope), out.back().second = std::max(out.back().second, p.slope);
    if (!p.floquet.stable) in = false;
  }
  return out;
}

int run_continue(const ContinueArgs& a) {
  const ModelPtr model = a.model.make();
  const IntegratorOptions iopt = a.model.integrator_options();
  const auto ctl = analysis::make_closed_loop(a.controller, model, iopt, std::nullopt);
  const Range def = default_range(model->name());
  analysis::ContinuationOptions o;
  o.slope_min = a.slope_min.value_or(def.lo);
  o.slope_max = a.slope_max.value_or(def.hi);
  check_slope(o.slope_min);
  check_slope(o.slope_max);
  if (!(o.slope_min < o.slope_max))
    throw std::invalid_argument("--slope-min must be below --slope-max (got " + std::to_string(o.slope_min) + ", " +
                                std::to_string(o.slope_max) + ")");
  const double slope0 = a.slope.value_or(std::clamp(def.start, o.slope_min, o.slope_max));
  check_slope(slope0);
  if (slope0 < o.slope_min || slope0 > o.slope_max) throw std::invalid_argument("--slope: the start slope must lie in [--slope-min, --slope-max]");
  if (a.period < 1) throw std::invalid_argument("--period " + std::to_string(a.period) + ": must be >= 1");
  if (a.max_period < a.period) throw std::invalid_argument("--max-period must be >= --period");
  if (!(a.step > 0)) throw std::invalid_argument("--step: must be > 0");
  if (a.out.empty() || a.special.empty()) throw std::invalid_argument("--out and --special: must name files");
  o.max_period = a.max_period;
  o.newton.period = a.period;
  o.initial_step = std::min(a.step, o.max_step);
  o.both_directions = !a.one_direction;
  o.validate();
  const int d = model->section_dim();

  StepMap map(model, iopt);
  std::optional<StateVector> start;
  std::string start_source;
  if (!a.guess.empty()) {
    const std::vector<double> v = parse_double_list(a.guess, "--guess");
    if (static_cast<int>(v.size()) != d)
      throw std::invalid_argument("--guess: model " + model->name() + " takes " + std::to_string(d) + " values, got " + std::to_string(v.size()));
    StateVector g(d);
    for (int i = 0; i < d; ++i) g[i] = v[static_cast<std::size_t>(i)];
    if (auto why = model->invalid_start(g, slope0)) throw std::invalid_argument("--guess: " + *why);
    start = g;
    start_source = "--guess";
  } else {
    analysis::SearchOptions so;
    so.period = a.period;
    so.seed = a.seed;
    const auto found = analysis::search_fixed_points(map, slope0, *ctl, so);
    if (!found.empty()) start = found.front().state, start_source = "search (most stable gait found)";
  }

  analysis::ContinuationResult r;
  if (start) {
    r = analysis::continue_in_slope(map, *ctl, *start, slope0, o);
  } else {
    analysis::SpecialPoint sp;
    sp.kind = analysis::SpecialKind::fall;
    sp.slope = slope0;
    sp.period = a.period;
    sp.note = "no period-" + std::to_string(a.period) + " gait found at the start slope";
    r.special.push_back(sp);
  }

  const auto names = model->section_names();
  const auto mc = multiplier_columns(d);
  std::vector<std::string> h{"branch", "period", "parent", "slope"};
  h.insert(h.end(), names.begin(), names.end());
  for (const char* c : {"gait_period", "spectral_radius", "stable"}) h.emplace_back(c);
  h.insert(h.end(), mc.begin(), mc.end());
  CsvWriter bcsv(a.out, h);
  for (const auto& b : r.branches)
    for (const auto& p : b.points) {
      bcsv << b.id << b.period << b.parent << p.slope;
      for (int i = 0; i < d; ++i) bcsv << p.state[i];
      bcsv << p.gait_period << p.floquet.spectral_radius << (p.floquet.stable ? "true" : "false");
      write_multipliers(bcsv, p.floquet.multipliers, d);
      bcsv.end_row();
    }
  std::vector<std::string> hs{"type", "branch", "period", "slope"};
  hs.insert(hs.end(), names.begin(), names.end());
  hs.emplace_back("spectral_radius");
  hs.insert(hs.end(), mc.begin(), mc.end());
  hs.emplace_back("note");
  CsvWriter scsv(a.special, hs);
  for (const auto& sp : r.special) {
    scsv << analysis::to_string(sp.kind) << sp.branch << sp.period << sp.slope;
    for (int i = 0; i < d; ++i) scsv << (sp.state.size() == d ? sp.state[i] : NAN);
    scsv << sp.floquet.spectral_radius;
    write_multipliers(scsv, sp.floquet.multipliers, d);
    scsv << sp.note;
    scsv.end_row();
  }
  bcsv.commit();
  scsv.commit();
  nlohmann::json meta = make_run_metadata(command_line(), *model, *ctl, iopt, a.guess.empty() ? std::optional<unsigned long long>(a.seed) : std::nullopt);
  meta["command"] = "continue";
  meta["slope_min"] = o.slope_min;
  meta["slope_max"] = o.slope_max;
  meta["start_slope"] = slope0;
  meta["start_source"] = start_source;
  meta["period"] = a.period;
  meta["max_period"] = a.max_period;
  meta["locate_tolerance"] = o.locate_tolerance;
  meta["cascade"] = r.cascade;
  meta["feigenbaum_ratios"] = r.feigenbaum_ratios;
  write_metadata_beside(a.out, meta);
  write_metadata_beside(a.special, meta);

  if (a.json) {
    nlohmann::json j;
    j["model"] = model->name();
    j["controller"] = ctl->name();
    j["slope_min"] = o.slope_min;
    j["slope_max"] = o.slope_max;
    j["branches"] = nlohmann::json::array();
    for (const auto& b : r.branches) {
      nlohmann::json jb{{"branch", b.id}, {"period", b.period}, {"parent", b.parent}, {"points", b.points.size()}, {"end", b.end}};
      jb["slope_range"] = {b.points.front().slope, b.points.back().slope};
      jb["stable_intervals"] = nlohmann::json::array();
      for (const auto& [lo, hi] : stable_intervals(b)) jb["stable_intervals"].push_back({lo, hi});
      j["branches"].push_back(jb);
    }
    j["special_points"] = nlohmann::json::array();
    for (const auto& sp : r.special)
      j["special_points"].push_back({{"type", analysis::to_string(sp.kind)}, {"branch", sp.branch}, {"period", sp.period},
                                     {"slope", sp.slope}, {"state", sp.state.size() == d ? section_json(sp.state, names) : nlohmann::json(nullptr)},
                                     {"multipliers", multipliers_json(sp.floquet.multipliers)}, {"note", sp.note}});
    j["cascade"] = r.cascade;
    j["feigenbaum_ratios"] = r.feigenbaum_ratios;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << std::setprecision(10) << "model " << model->name() << ", slopes [" << o.slope_min << ", " << o.slope_max
            << "] rad, start slope " << slope0 << " (" << (start_source.empty() ? "no gait" : start_source) << ")\n";
  for (const auto& b : r.branches) {
    std::cout << "branch " << b.id << ": period " << b.period << (b.parent > 0 ? " (from branch " + std::to_string(b.parent) + ")" : "")
              << ", " << b.points.size() << " points, slope " << b.points.front().slope << " .. " << b.points.back().slope
              << " (ends: " << b.end << ")\n";
    for (const auto& [lo, hi] : stable_intervals(b)) std::cout << "   stable for slope in [" << lo << ", " << hi << "]\n";
  }
  for (const auto& sp : r.special)
    std::cout << analysis::to_string(sp.kind) << " on branch " << sp.branch << " (period " << sp.period << ") at slope "
              << std::setprecision(12) << sp.slope << std::setprecision(10) << (sp.note.empty() ? "" : ": " + sp.note) << "\n";
  if (!r.cascade.empty()) {
    std::cout << "period-doubling cascade at slopes:";
    for (double c : r.cascade) std::cout << " " << std::setprecision(12) << c;
    std::cout << "\n";
  }
  if (!r.feigenbaum_ratios.empty()) {
    std::cout << "Feigenbaum ratio estimates:";
    for (double f : r.feigenbaum_ratios) std::cout << " " << std::setprecision(5) << f;
    std::cout << " (theory: 4.6692)\n";
  }
  std::cout << "wrote " << a.out << " and " << a.special << "\n";
  return 0;
}

}  // namespace

Action add_continue(CLI::App& app) {
  auto a = std::make_shared<ContinueArgs>();
  a->model.add_to(app);
  app.add_option("--slope-min", a->slope_min, "lower end of the slope interval [rad] (default per model)");
  app.add_option("--slope-max", a->slope_max, "upper end [rad]");
  app.add_option("--slope", a->slope, "start slope [rad] (default per model, clamped into the interval)");
  app.add_option("--guess", a->guess, "start guess v1,v2,... (default: the most stable gait a seeded search finds)");
  app.add_option("--period", a->period, "period of the start gait")->capture_default_str();
  app.add_option("--max-period", a->max_period, "switch branches at period doublings up to this period")->capture_default_str();
  app.add_option("--seed", a->seed, "seed of the start search")->capture_default_str();
  app.add_option("--step", a->step, "initial arclength step")->capture_default_str();
  app.add_option("--controller", a->controller, saunter::controller_forms())->capture_default_str();
  app.add_option("--out", a->out, "branches CSV")->capture_default_str();
  app.add_option("--special", a->special, "special points CSV")->capture_default_str();
  app.add_flag("--one-direction", a->one_direction, "follow increasing slope only from the start");
  app.add_flag("--json", a->json, "print one JSON document on stdout");
  return [a] { return run_continue(*a); };
}

}  // namespace saunter::cli
