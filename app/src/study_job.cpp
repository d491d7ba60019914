#include "saunter/app/study_job.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <regex>
#include <ostream>
#include <set>
#include <sstream>

#include "detail/child_process.hpp"
#include "detail/csv_table.hpp"
#include "detail/gnuplot_process.hpp"
#include "saunter/app/basin_job.hpp"
#include "saunter/app/basin_sweep_job.hpp"
#include "saunter/app/bifurcation_job.hpp"
#include "saunter/app/compare_job.hpp"
#include "saunter/app/continue_job.hpp"
#include "saunter/app/plot_job.hpp"
#include "saunter/app/simulate_job.hpp"
#include "saunter/learn/trainer.hpp"
#include "saunter/util/atomic_file.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/io_error.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/output_path.hpp"

namespace saunter::app {
namespace fs = std::filesystem;
using detail::CsvTable;

namespace {

struct Controller {
  std::string label, spec;
};

std::string num(double v, int digits = 4) { return std::isfinite(v) ? format_g(v, digits) : std::string("-"); }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The shipped policy, found from the source tree the library was built from (as the tests do),
// since an installed toolkit has no data folder of its own.
fs::path default_policy() { return fs::path(SAUNTER_SOURCE_DIR) / "data/policies/arc-foot-ddpg-per.json"; }

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8 | (unsigned char)in[i + 2];
    out += {t[v >> 18 & 63], t[v >> 12 & 63], t[v >> 6 & 63], t[v & 63]};
  }
  if (i + 1 == in.size()) {
    const unsigned v = (unsigned char)in[i] << 16;
    out += {t[v >> 18 & 63], t[v >> 12 & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    const unsigned v = (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8;
    out += {t[v >> 18 & 63], t[v >> 12 & 63], t[v >> 6 & 63], '='};
  }
  return out;
}

// Replaces every <img src="REL.png"> by a data URI so that report.html stands alone.
std::string embed_images(const std::string& html, const fs::path& root) {
  std::string out;
  std::size_t pos = 0;
  const std::string key = "<img src=\"";
  for (std::size_t at; (at = html.find(key, pos)) != std::string::npos;) {
    const std::size_t start = at + key.size(), end = html.find('"', start);
    if (end == std::string::npos) break;
    out.append(html, pos, start - pos);
    const std::string src = html.substr(start, end - start);
    const fs::path file = root / src;
    if (src.size() > 4 && src.substr(src.size() - 4) == ".png" && fs::exists(file))
      out += "data:image/png;base64," + base64(slurp(file));
    else
      out += src;
    pos = end;
  }
  out.append(html, pos, std::string::npos);
  return out;
}

struct Stage {
  StudyStage info;
  fs::path dir;
  nlohmann::json identity;
};

class Pipeline {
 public:
  Pipeline(const StudyOptions& o, const RunContext& ctx, StudyResult& r, bool figures)
      : o_(o), ctx_(ctx), r_(r), figures_(figures) {}

  /// Runs `body` in <out>/<name>/ unless its stage.json records the same identity and every
  /// output named there exists. `body` returns false if a job was stopped.
  bool stage(const std::string& name, nlohmann::json identity, const std::function<bool(Stage&)>& body) {
    Stage s;
    s.info.name = name;
    s.dir = fs::path(o_.out) / name;
    identity["figures"] = figures_;
    s.identity = identity;
    const fs::path record = s.dir / "stage.json", started = s.dir / "stage.started.json";
    // The identity this folder's files were made with: finished (stage.json) or begun (stage.started.json).
    std::optional<nlohmann::json> previous;
    for (const fs::path& f : {record, started}) {
      if (previous || !fs::exists(f)) continue;
      try {
        previous = nlohmann::json::parse(slurp(f)).at("identity");
      } catch (const std::exception&) {
        // An unreadable record is no record.
      }
    }
    if (fs::exists(record)) {
      try {
        const auto j = nlohmann::json::parse(slurp(record));
        bool all = j.at("identity") == identity;
        for (const auto& f : j.at("outputs")) all = all && fs::exists(fs::path(o_.out) / f.get<std::string>());
        if (all) {
          s.info.reused = true;
          for (const auto& f : j.at("figures")) s.info.figures.push_back(f.get<std::string>());
          ctx_.note("study: " + name + ": reused (same options)");
          r_.stages.push_back(s.info);
          return true;
        }
      } catch (const std::exception&) {
        // An unreadable record is no record: the stage runs again.
      }
    }
    // Files made with other options (a checkpoint, a learning run) would be refused by the job or
    // mixed into this run's outputs: the stage starts from an empty folder. Files made with these
    // options are kept, so that a stopped job resumes from its checkpoint.
    if (previous && *previous != identity && fs::is_directory(s.dir)) {
      ctx_.note("study: " + name + ": options changed, its earlier files are removed");
      for (const auto& e : fs::directory_iterator(s.dir)) fs::remove_all(e.path());
    }
    fs::create_directories(s.dir);
    // A stale record would vouch for outputs about to change; it is written again at the end.
    fs::remove(record);
    write_file_atomically(started, nlohmann::json{{"stage", name}, {"identity", identity}}.dump(1) + "\n");
    const auto t0 = std::chrono::steady_clock::now();
    outputs_.clear();
    if (!body(s)) return false;
    s.info.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json j;
    j["stage"] = name;
    j["identity"] = identity;
    j["outputs"] = outputs_;
    j["figures"] = s.info.figures;
    write_file_atomically(record, j.dump(1) + "\n");
    fs::remove(started);
    ctx_.note("study: " + name + ": done in " + format_g(s.info.seconds, 3) + " s");
    r_.stages.push_back(s.info);
    return true;
  }

  /// Records a file of the stage (relative to out) as an output.
  std::string output(const Stage& s, const std::string& file) {
    const std::string rel = (fs::path(s.info.name) / file).string();
    outputs_.push_back(rel);
    return (s.dir / file).string();
  }

  /// The standard figure of a CSV of the stage, drawn by the plot job.
  void figure(Stage& s, const std::string& csv, const std::string& png) {
    if (!figures_) return;
    PlotOptions p;
    p.input = (s.dir / csv).string();
    p.out = output(s, png);
    run_plot(p, ctx_).write();
    s.info.figures.push_back((fs::path(s.info.name) / png).string());
  }

  RunContext job_context(const fs::path& checkpoint_of) const {
    RunContext c = ctx_;
    // A study stopped inside a resumable job left its checkpoint: going on from it is the resume.
    c.resume = fs::exists(checkpoint_of.string() + ".partial");
    c.resume_hint = "run the same study again";
    return c;
  }

  bool kept(const JobResult& r) {
    if (r.complete()) return true;
    r_.interrupted_note = r.interruption() + "; run the same study again to go on";
    return false;
  }

 private:
  const StudyOptions& o_;
  const RunContext& ctx_;
  StudyResult& r_;
  bool figures_;
  std::vector<std::string> outputs_;
};

// ---- report sections: every number is read from the stage's CSVs ----

void md_figures(std::ostream& md, const StudyStage& s, const std::string& caption) {
  for (const auto& f : s.figures) md << "![" << caption << "](" << f << ")\n\n";
}

const StudyStage* find_stage(const StudyResult& r, const std::string& name) {
  for (const auto& s : r.stages)
    if (s.name == name) return &s;
  return nullptr;
}

double numd(const CsvTable& t, std::size_t i, const std::string& c) { return t.number(i, c).value_or(NAN); }

// What the sections read from the CSVs and the claims table (section 6) judges.
struct Findings {
  // 1. stable intervals of the passive period-1 gait, the highest walking slope of the orbit diagram
  std::vector<std::pair<double, double>> passive_stable;
  double last_walk = NAN;
  // 2. per "state/controller": the step it settled at (-1: did not settle), or the fall
  std::map<std::string, long> settle;
  std::map<std::string, bool> fell;
  // 3. per "state/controller": the share of cells converging to an attractor; per controller:
  // the mean of that share over the sweep's slopes and the slopes with a non-empty basin
  std::map<std::string, double> basin_share;
  std::map<std::string, double> sweep_mean;
  std::map<std::string, std::pair<double, double>> sweep_range;
  // 4. per controller label: the stable slope range of the comparison
  std::map<std::string, std::pair<double, double>> stable_range;
  // 5. per preset
  struct Preset {
    int runs = 0, reached = 0;
    double updates = NAN, steps = NAN, best = NAN;  // medians; updates and steps are inf if not reached
  };
  std::map<std::string, Preset> learning;
  bool have_learning = false;
};

std::string label_of(const std::string& controller) { return controller.rfind("policy:", 0) == 0 ? "policy" : controller; }

// Median; with infinities kept, runs that never reached the threshold count as slower than every
// run that did (as the learning-study job reports them).
double median_of(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void section_gait(std::ostream& md, const StudyResult& r, Findings& f) {
  const fs::path root = r.options.out;
  md << "## 1. The passive gait over slope\n\n";
  const auto br = CsvTable::read(root / "continuation/branches.csv");
  const auto sp = CsvTable::read(root / "continuation/special_points.csv");
  md << "Pseudo-arclength continuation of the passive period-1 gait over slope " << num(r.options.slope_min) << " .. "
     << num(r.options.slope_max) << " rad, switching branches at period doublings up to period "
     << r.options.max_period << " (`continuation/branches.csv`, `continuation/special_points.csv`).\n\n";
  md << "| branch | period | slope range [rad] | points | stable for slope in |\n|---|---|---|---|---|\n";
  for (const auto& b : br.distinct("branch")) {
    double lo = INFINITY, hi = -INFINITY;
    long n = 0;
    std::string period, stable;
    double run_lo = NAN;  // start of the current stable run (NaN: none)
    double prev = NAN;
    for (std::size_t i = 0; i < br.size(); ++i) {
      if (br.at(i, "branch") != b) continue;
      const double s = numd(br, i, "slope");
      lo = std::min(lo, s), hi = std::max(hi, s), ++n;
      period = br.at(i, "period");
      const bool st = br.at(i, "stable") == "true";
      if (st && std::isnan(run_lo)) run_lo = s;
      if (!st && !std::isnan(run_lo)) stable += (stable.empty() ? "" : ", ") + ("[" + num(run_lo, 5) + ", " + num(prev, 5) + "]"), run_lo = NAN;
      prev = s;
    }
    if (!std::isnan(run_lo)) stable += (stable.empty() ? "" : ", ") + ("[" + num(run_lo, 5) + ", " + num(prev, 5) + "]");
    if (b == "1") {
      // The same runs again, kept as numbers for the claims table.
      double lo1 = NAN, pv = NAN;
      for (std::size_t i = 0; i < br.size(); ++i) {
        if (br.at(i, "branch") != b) continue;
        const double x = numd(br, i, "slope");
        const bool st = br.at(i, "stable") == "true";
        if (st && std::isnan(lo1)) lo1 = x;
        if (!st && !std::isnan(lo1)) f.passive_stable.emplace_back(lo1, pv), lo1 = NAN;
        pv = x;
      }
      if (!std::isnan(lo1)) f.passive_stable.emplace_back(lo1, pv);
    }
    md << "| " << b << " | " << period << " | " << num(lo, 5) << " .. " << num(hi, 5) << " | " << n << " | "
       << (stable.empty() ? "nowhere" : stable) << " |\n";
  }
  // Floquet multipliers along the period-1 branch at a few evenly spaced points.
  std::vector<std::size_t> p1;
  for (std::size_t i = 0; i < br.size(); ++i)
    if (br.at(i, "branch") == "1") p1.push_back(i);
  if (!p1.empty()) {
    md << "\nFloquet multipliers of the period-1 gait along its branch:\n\n";
    md << "| slope [rad] | theta1 | step period [s] | spectral radius | multipliers |\n|---|---|---|---|---|\n";
    const std::size_t k = std::min<std::size_t>(6, p1.size());
    for (std::size_t j = 0; j < k; ++j) {
      const std::size_t i = p1[k == 1 ? 0 : j * (p1.size() - 1) / (k - 1)];
      std::string mult;
      for (int m = 1; br.has("mult_re_" + std::to_string(m)); ++m) {
        const double re = numd(br, i, "mult_re_" + std::to_string(m)), im = numd(br, i, "mult_im_" + std::to_string(m));
        mult += (m > 1 ? ", " : "") + num(re, 3) + (im == 0 ? "" : (im > 0 ? "+" : "") + num(im, 3) + "i");
      }
      md << "| " << num(numd(br, i, "slope"), 5) << " | " << num(numd(br, i, "theta1")) << " | "
         << num(numd(br, i, "gait_period")) << " | " << num(numd(br, i, "spectral_radius")) << " | " << mult << " |\n";
    }
  }
  md << "\nSpecial points:\n\n";
  if (sp.size() == 0) md << "none found on the interval.\n";
  else md << "| type | branch | period | slope [rad] | spectral radius | note |\n|---|---|---|---|---|---|\n";
  std::vector<double> pd;
  for (std::size_t i = 0; i < sp.size(); ++i) {
    md << "| " << sp.at(i, "type") << " | " << sp.at(i, "branch") << " | " << sp.at(i, "period") << " | "
       << num(numd(sp, i, "slope"), 8) << " | " << num(numd(sp, i, "spectral_radius"), 6) << " | " << sp.at(i, "note")
       << " |\n";
    if (sp.at(i, "type") == "period_doubling") pd.push_back(numd(sp, i, "slope"));
  }
  std::sort(pd.begin(), pd.end());
  md << "\nPeriod-doubling cascade: " << pd.size() << " doublings";
  if (!pd.empty()) {
    md << " at slopes";
    for (double s : pd) md << " " << num(s, 8);
  }
  md << ".";
  if (pd.size() >= 3) {
    md << " Feigenbaum ratios (s[k+1] - s[k]) / (s[k+2] - s[k+1]):";
    for (std::size_t k = 0; k + 2 < pd.size(); ++k) md << " " << num((pd[k + 1] - pd[k]) / (pd[k + 2] - pd[k + 1]), 5);
    md << " (the universal constant: 4.6692).";
  } else {
    md << " Fewer than three doublings: no Feigenbaum ratio.";
  }
  md << "\n\n";
  if (const auto* s = find_stage(r, "continuation")) md_figures(md, *s, "continuation branches");

  const auto os = CsvTable::read(root / "orbit/orbit_summary.csv");
  md << "### Orbit diagram and Lyapunov exponent\n\n";
  md << "Final states over " << os.size() << " slopes (`orbit/orbit.csv`, `orbit/orbit_summary.csv`).\n\n";
  std::map<std::string, long> regimes;
  double last_walk = NAN, first_fall = NAN, max_lyap = -INFINITY, max_lyap_slope = NAN;
  long max_period = 0;
  for (std::size_t i = 0; i < os.size(); ++i) {
    const double s = numd(os, i, "slope");
    const bool walked = os.at(i, "status") == "walked";
    ++regimes[walked ? os.at(i, "regime") : "fell (" + os.at(i, "fall_reason") + ")"];
    if (walked) {
      last_walk = std::isnan(last_walk) ? s : std::max(last_walk, s);
      const double l = numd(os, i, "lyapunov");
      if (std::isfinite(l) && l > max_lyap) max_lyap = l, max_lyap_slope = s;
      // An unsettled slope has no period estimate (an empty field, NaN): it sets no period.
      const double period = numd(os, i, "period_estimate");
      if (std::isfinite(period)) max_period = std::max(max_period, std::lround(period));
    } else if (std::isnan(first_fall) && !std::isnan(last_walk)) {
      first_fall = s;
    }
  }
  md << "| outcome | slopes |\n|---|---|\n";
  for (const auto& [k, n] : regimes) md << "| " << k << " | " << n << " |\n";
  f.last_walk = last_walk;
  md << "\nThe end of walking: the highest slope that walks is " << num(last_walk, 5) << " rad";
  if (!std::isnan(first_fall)) md << "; the first fall above walking slopes is at " << num(first_fall, 5) << " rad";
  md << ". Longest period recorded: " << max_period << "; largest Lyapunov exponent " << num(max_lyap, 4) << " at slope "
     << num(max_lyap_slope, 5) << " rad" << (max_lyap > 0 ? " (chaotic)" : " (negative: no chaos on this grid)")
     << ".\n\n";
  if (const auto* s = find_stage(r, "orbit")) md_figures(md, *s, "orbit diagram");
}

std::vector<Controller> controllers_of(const StudyOptions& o, const std::string& policy) {
  std::vector<Controller> c{{"passive", "passive"}, {"energy-best", "energy-best"}};
  if (!policy.empty()) c.push_back({"policy", "policy:" + policy});
  (void)o;
  return c;
}

void section_walks(std::ostream& md, const StudyResult& r, const std::vector<Controller>& cs, Findings& f) {
  const fs::path root = r.options.out;
  md << "## 2. Seed Table 3 states a and b\n\n";
  md << "Walks of at most " << r.options.walk_steps << " steps from state a (slope " << num(r.options.slope_a)
     << ") and b (slope " << num(r.options.slope_b)
     << "); settled: the first step after which consecutive section states differ by less than 1e-6 (max norm).\n\n";
  md << "| state | controller | outcome | steps walked | effort (sum of integral u^2 dt) |\n|---|---|---|---|---|\n";
  for (const char* st : {"a", "b"})
    for (const auto& c : cs) {
      const auto t = CsvTable::read(root / "walks" / ("steps_" + std::string(st) + "_" + c.label + ".csv"));
      long walked = 0, settle = -1;
      std::string fall;
      double effort = 0;
      for (std::size_t i = 0; i < t.size(); ++i) {
        if (t.at(i, "status") == "walked") ++walked;
        if (!t.at(i, "fall_reason").empty()) fall = t.at(i, "fall_reason") + " at step " + t.at(i, "step");
        effort += t.number(i, "effort").value_or(0);
        if (i > 0 && settle < 0 && t.at(i, "status") == "walked") {
          double d = 0;
          for (const char* c2 : {"theta1", "dtheta1", "dtheta2"}) d = std::max(d, std::fabs(numd(t, i, c2) - numd(t, i - 1, c2)));
          if (d < 1e-6) settle = static_cast<long>(numd(t, i, "step"));
        }
      }
      f.settle[std::string(st) + "/" + c.label] = settle;
      f.fell[std::string(st) + "/" + c.label] = !fall.empty();
      const std::string outcome = !fall.empty() ? "fell: " + fall
                                  : settle >= 0 ? "settled at step " + std::to_string(settle)
                                                : "walking, not settled";
      md << "| " << st << " | " << c.label << " | " << outcome << " | " << walked << " | " << num(effort) << " |\n";
    }
  md << "\n";
  if (const auto* s = find_stage(r, "walks")) md_figures(md, *s, "walk");
}

void section_basins(std::ostream& md, const StudyResult& r, const std::vector<Controller>& cs, Findings& f) {
  const fs::path root = r.options.out;
  md << "## 3. Basins of attraction at both slopes\n\n";
  md << "Direct maps on a " << r.options.basin_cells << " x " << r.options.basin_cells
     << " grid over theta1 x dtheta1 through state a and b (dtheta2 of the state), " << r.options.basin_steps
     << " steps per cell.\n\n";
  md << "| state (slope) | controller | cells | share per label | attractors | largest attractor (period, spectral radius, share) |\n"
        "|---|---|---|---|---|---|\n";
  for (const char* st : {"a", "b"})
    for (const auto& c : cs) {
      const std::string stem = "basin_" + std::string(st) + "_" + c.label;
      const auto t = CsvTable::read(root / "basins" / (stem + ".csv"));
      const auto a = CsvTable::read(root / "basins" / (stem + "_attractors.csv"));
      std::map<std::string, long> labels;
      for (std::size_t i = 0; i < t.size(); ++i) ++labels[t.at(i, "label")];
      std::string share;
      for (const auto& [k, n] : labels) share += (share.empty() ? "" : ", ") + k + " " + num(100.0 * n / t.size(), 3) + "%";
      f.basin_share[std::string(st) + "/" + c.label] = t.size() ? static_cast<double>(labels["converged"]) / t.size() : NAN;
      std::set<std::string> ids;
      std::optional<std::size_t> best;
      for (std::size_t i = 0; i < a.size(); ++i) {
        ids.insert(a.at(i, "attractor"));
        if (!best || numd(a, i, "fraction") > numd(a, *best, "fraction")) best = i;
      }
      md << "| " << st << " (" << num(st[0] == 'a' ? r.options.slope_a : r.options.slope_b) << ") | " << c.label << " | "
         << t.size() << " | " << share << " | " << ids.size() << " | ";
      if (best)
        md << a.at(*best, "period") << ", " << num(numd(a, *best, "spectral_radius")) << ", "
           << num(100 * numd(a, *best, "fraction"), 3) << "%";
      else
        md << "-";
      md << " |\n";
    }
  md << "\n";
  if (const auto* s = find_stage(r, "basins")) md_figures(md, *s, "basin");
}

void section_compare(std::ostream& md, const StudyResult& r, Findings& f) {
  const fs::path root = r.options.out;
  const auto t = CsvTable::read(root / "compare/compare.csv");
  md << "## 4. Closed-loop stability over slope\n\n";
  md << "Each controller's period-1 gait on " << r.options.compare_slopes << " slopes in [" << num(r.options.compare_slope_min)
     << ", " << num(r.options.compare_slope_max) << "] (`compare/compare.csv`); basin share of a "
     << r.options.compare_basin_cells << " x " << r.options.compare_basin_cells << " standard slice.\n\n";
  md << "| controller | slope | assessment | spectral radius | basin share | from a | from b | walk u rms [N m] |\n"
        "|---|---|---|---|---|---|---|---|\n";
  std::map<std::string, std::pair<double, double>> range;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const std::string c = t.at(i, "controller");
    const double s = numd(t, i, "slope");
    auto outcome = [&](const char* x) {
      return t.at(i, std::string("outcome_") + x) + (t.at(i, std::string("steps_") + x) == "-1" ? "" : " " + t.at(i, std::string("steps_") + x));
    };
    md << "| " << (c.rfind("policy:", 0) == 0 ? "policy" : c) << " | " << num(s) << " | " << t.at(i, "assessment") << " | "
       << num(numd(t, i, "spectral_radius")) << " | " << num(numd(t, i, "basin_fraction"), 3) << " | " << outcome("a")
       << " | " << outcome("b") << " | " << num(numd(t, i, "walk_u_rms")) << " |\n";
    if (t.at(i, "assessment") == "stable") {
      auto [it, fresh] = range.try_emplace(c, s, s);
      if (!fresh) it->second = {std::min(it->second.first, s), std::max(it->second.second, s)};
    }
  }
  md << "\nStable slope range on the grid (a stable gait with a non-empty basin):\n\n";
  for (const auto& c : t.distinct("controller")) {
    const auto it = range.find(c);
    md << "- " << label_of(c) << ": "
       << (it == range.end() ? "none" : "[" + num(it->second.first) + ", " + num(it->second.second) + "] rad") << "\n";
    if (it != range.end()) f.stable_range[label_of(c)] = it->second;
  }
  md << "\n";
  if (const auto* s = find_stage(r, "compare")) md_figures(md, *s, "comparison");
}

void section_sweep(std::ostream& md, const StudyResult& r, const std::vector<Controller>& cs, Findings& f) {
  const fs::path root = r.options.out;
  const StudyOptions& o = r.options;
  md << "### Basin size over slope\n\n";
  md << "Direct basin maps of each controller on a " << o.sweep_cells << " x " << o.sweep_cells
     << " grid of the standard slice (theta1 x dtheta1 through the default state) at " << o.sweep_slopes
     << " slopes in [" << num(o.sweep_slope_min) << ", " << num(o.sweep_slope_max) << "] rad, " << o.sweep_steps
     << " steps per cell (`basin_sweep/sweep_<controller>.csv`): the share of the slice that converges to an "
        "attractor.\n\n";
  std::vector<std::string> slopes;  // as written, in order
  std::map<std::string, std::map<std::string, double>> share;  // controller -> slope -> converged share
  std::map<std::string, std::map<std::string, long>> attractors;
  for (const auto& c : cs) {
    const auto t = CsvTable::read(root / "basin_sweep" / ("sweep_" + c.label + ".csv"));
    for (std::size_t i = 0; i < t.size(); ++i) {
      const std::string s = t.at(i, "slope");
      if (std::find(slopes.begin(), slopes.end(), s) == slopes.end()) slopes.push_back(s);
      auto& x = share[c.label][s];
      if (t.at(i, "outcome") == "converged") x += numd(t, i, "fraction"), ++attractors[c.label][s];
    }
    std::vector<double> v;
    double lo = NAN, hi = NAN;
    for (const auto& [s, x] : share[c.label]) {
      v.push_back(x);
      const double sl = std::stod(s);
      if (x > 0) lo = std::isnan(lo) ? sl : std::min(lo, sl), hi = std::isnan(hi) ? sl : std::max(hi, sl);
    }
    double mean = 0;
    for (double x : v) mean += x;
    f.sweep_mean[c.label] = v.empty() ? NAN : mean / v.size();
    if (!std::isnan(lo)) f.sweep_range[c.label] = {lo, hi};
  }
  std::sort(slopes.begin(), slopes.end(), [](const std::string& a, const std::string& b) { return std::stod(a) < std::stod(b); });
  md << "| slope [rad] |";
  for (const auto& c : cs) md << " " << c.label << " |";
  md << "\n|---|";
  for (std::size_t k = 0; k < cs.size(); ++k) md << "---|";
  md << "\n";
  for (const auto& s : slopes) {
    md << "| " << num(std::stod(s), 4) << " |";
    for (const auto& c : cs) {
      const auto it = share[c.label].find(s);
      md << " " << (it == share[c.label].end() ? std::string("-") : num(100 * it->second, 3) + "%");
      const long n = attractors[c.label][s];
      if (n > 1) md << " (" << n << " attractors)";
      md << " |";
    }
    md << "\n";
  }
  md << "| mean |";
  for (const auto& c : cs) md << " " << num(100 * f.sweep_mean[c.label], 3) << "% |";
  md << "\n\n";
  if (const auto* s = find_stage(r, "basin_sweep")) md_figures(md, *s, "basin size over slope");
}

// Table 2's columns: units per noise kind of a preset.
std::string allocation(const std::string& preset) {
  int n[3] = {0, 0, 0};
  for (const auto& u : learn::unit_allocation(preset)) ++n[static_cast<int>(u.kind)];
  return std::to_string(n[0]) + " / " + std::to_string(n[1]) + " / " + std::to_string(n[2]);
}

std::string count(double v) {
  if (std::isinf(v)) return "not reached";
  return std::isfinite(v) ? std::to_string(std::llround(v)) : std::string("-");
}

void section_learning(std::ostream& md, const StudyResult& r, Findings& f) {
  const fs::path root = r.options.out;
  const LearningStudyOptions& l = r.options.learning;
  const auto t = CsvTable::read(root / "learning/summary.csv");
  f.have_learning = true;
  md << "## 5. The Table 2 learning study\n\n";
  md << "Each noise allocation of the seed's Table 2 trained on the walking MDP (docs/learning.md) for " << l.seeds
     << (l.seeds == 1 ? " seed" : " seeds") << " (" << l.first_seed;
  if (l.seeds > 1) md << " to " << l.first_seed + static_cast<std::uint64_t>(l.seeds) - 1;
  std::string budget = l.training.budget;  // "10000-updates" (validate() allows only update budgets)
  budget = budget.substr(0, budget.find_first_not_of("0123456789"));
  md << "), lock-step (every run bit-identical for its seed), at most " << budget
     << " learner updates per run, scored on the validation set every " << l.training.trainer.eval_every
     << " updates and stopped at the first evaluation whose success rate reaches " << num(l.threshold, 3)
     << "; training and evaluation starts perturbed by up to " << num(100 * l.training.env.perturbation, 3) << "% and "
     << num(100 * l.training.eval.perturbation, 3)
     << "% per coordinate (`learning/summary.csv`, `learning/curves.csv`, the runs and their policies in "
        "`learning/runs/`). Time is counted in learner updates and environment steps, which a seed fixes; the "
        "wall time is this machine's, beside them, and no conclusion below rests on it. An Ape-X run makes "
     << "several environment steps per update (its sample-to-insert ratio), DDPG one.\n\n";
  md << "| preset | Gaussian / OU / parameter units | runs reaching " << num(l.threshold, 3)
     << " | updates to it: median (min - max) | env. steps: median | best success, evaluation set: median | "
        "wall time to it: median | paper |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& preset : l.presets) {
    Findings::Preset p;
    std::vector<double> u, st, best, wall;
    double umin = INFINITY, umax = -INFINITY;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t.at(i, "preset") != preset) continue;
      ++p.runs;
      const bool reached = t.at(i, "reached") == "1";
      p.reached += reached ? 1 : 0;
      const double ui = reached ? numd(t, i, "updates_to_threshold") : INFINITY;
      u.push_back(ui);
      umin = std::min(umin, ui), umax = std::max(umax, ui);
      st.push_back(reached ? numd(t, i, "steps_to_threshold") : INFINITY);
      best.push_back(numd(t, i, "best_evaluation_success"));
      if (reached) wall.push_back(numd(t, i, "time_to_threshold"));
    }
    p.updates = median_of(u), p.steps = median_of(st), p.best = median_of(best);
    f.learning[preset] = p;
    const double wall_median = median_of(wall);
    md << "| " << preset << " | " << allocation(preset) << " | " << p.reached << " / " << p.runs << " | " << count(p.updates);
    if (p.runs > 1) md << " (" << count(umin) << " - " << count(umax) << ")";
    md << " | " << count(p.steps) << " | " << num(p.best, 3) << " | "
       << (std::isfinite(wall_median) ? num(wall_median, 3) + " s wall" + (p.reached < p.runs ? " (reached runs)" : "")
                                      : std::string("-"))
       << " | " << num(paper_hours(preset), 2) << " h |\n";
  }
  md << "\nA run that does not reach the threshold within its budget counts as slower than every run that does "
        "(\"not reached\" as a median: fewer than half the runs reached it).\n\n";
  if (const auto* s = find_stage(r, "learning")) md_figures(md, *s, "learning curves");
}

std::string range_text(const std::map<std::string, std::pair<double, double>>& m, const std::string& k) {
  const auto it = m.find(k);
  return it == m.end() ? "none" : "[" + num(it->second.first) + ", " + num(it->second.second) + "]";
}

double width(const std::map<std::string, std::pair<double, double>>& m, const std::string& k) {
  const auto it = m.find(k);
  return it == m.end() ? -1.0 : it->second.second - it->second.first;
}

void section_claims(std::ostream& md, const StudyResult& r, const Findings& f, bool policy) {
  md << "## 6. The paper's claims and what this run found\n\n";
  md << "The claims as the seed's summary states them; each verdict is computed from the numbers beside it, "
        "which are those of the sections above.\n\n";
  md << "| claim | this run | verdict |\n|---|---|---|\n";
  // 1. passive walking down slopes
  {
    std::string iv;
    double total = 0;
    for (const auto& [lo, hi] : f.passive_stable) iv += (iv.empty() ? "" : ", ") + ("[" + num(lo, 5) + ", " + num(hi, 5) + "]"), total += hi - lo;
    md << "| The passive biped with arc feet walks down slopes (a stable passive gait) | stable period-1 gait for slope in "
       << (iv.empty() ? "no interval" : iv) << " rad (continuation); walking up to " << num(f.last_walk, 5)
       << " rad (orbit diagram) | " << (total > 0 ? "supported" : "not supported") << " |\n";
  }
  // 2-3. Ape-X DPG against DDPG+PER
  const auto ddpg = f.learning.find("ddpg");
  std::vector<std::string> apex;
  for (const auto& [k, v] : f.learning)
    if (k != "ddpg") apex.push_back(k);
  if (ddpg == f.learning.end() || apex.empty()) {
    md << "| Ape-X DPG learns faster and better than DDPG+PER | the learning study did not train both | not tested |\n";
  } else {
    const auto& d = ddpg->second;
    int faster = 0, better = 0, worse = 0;
    std::string speed, quality;
    for (const auto& k : apex) {
      const auto& a = f.learning.at(k);
      faster += a.updates < d.updates ? 1 : 0;
      better += a.best > d.best ? 1 : 0;
      worse += a.best < d.best ? 1 : 0;
      speed += ", " + k + " " + count(a.updates);
      if (std::isfinite(a.updates) && std::isfinite(d.updates) && d.updates > 0)
        speed += " (" + num(a.updates / d.updates, 3) + " of DDPG's)";
      quality += ", " + k + " " + num(a.best, 3);
    }
    const int n = static_cast<int>(apex.size());
    auto verdict = [n](int yes) { return yes == n ? "supported" : yes == 0 ? "not supported" : "partly supported"; };
    const int seeds = r.options.learning.seeds;
    const std::string over = " over " + std::to_string(seeds) + (seeds == 1 ? " seed" : " seeds") + " per preset";
    md << "| Ape-X DPG learns faster than DDPG+PER (Table 2: " << num(paper_hours("apex-2"), 2) << " - "
       << num(paper_hours("apex-6"), 2) << " h against " << num(paper_hours("ddpg"), 2) << " h, "
       << num(paper_hours("apex-2") / paper_hours("ddpg"), 3) << " of DDPG's time) | median updates to "
       << num(r.options.learning.threshold, 3) << over << ": ddpg " << count(d.updates) << speed << " ("
       << faster << " of " << n << " Ape-X presets faster; in environment steps, Ape-X makes several per update) | "
       << verdict(faster) << " |\n";
    md << "| Ape-X DPG learns better than DDPG+PER | median best success on the evaluation set" << over << ": ddpg " << num(d.best, 3)
       << quality << " (" << better << " higher, " << worse << " lower) | "
       << (better == n ? "supported" : better == 0 && worse == 0 ? "not separated (equal)" : better == 0 ? "not supported" : "partly supported")
       << " |\n";
  }
  if (!policy) {
    md << "| The learned policy beats energy shaping (faster convergence, larger basin, larger slope range) | the "
          "study ran without a policy | not tested |\n\n";
    return;
  }
  // 4. convergence from the Table 3 states
  {
    std::string txt;
    int wins = 0;
    for (const char* st : {"a", "b"}) {
      auto said = [&](const std::string& c) {
        const std::string k = std::string(st) + "/" + c;
        return f.fell.at(k) ? std::string("fell") : f.settle.at(k) < 0 ? std::string("not settled") : "step " + std::to_string(f.settle.at(k));
      };
      const long p = f.fell.at(std::string(st) + "/policy") ? -1 : f.settle.at(std::string(st) + "/policy");
      const long e = f.fell.at(std::string(st) + "/energy-best") ? -1 : f.settle.at(std::string(st) + "/energy-best");
      wins += p >= 0 && (e < 0 || p < e) ? 1 : 0;
      txt += std::string(txt.empty() ? "" : "; ") + st + ": policy " + said("policy") + ", energy-best " + said("energy-best");
    }
    md << "| The learned policy makes the gait converge faster than energy shaping | settled (section 2) from " << txt
       << " | " << (wins == 2 ? "supported" : wins == 0 ? "not supported" : "partly supported (one of two states)") << " |\n";
  }
  // 5. basins
  {
    int wins = 0;
    std::string txt;
    for (const char* st : {"a", "b"}) {
      const double p = f.basin_share.at(std::string(st) + "/policy"), e = f.basin_share.at(std::string(st) + "/energy-best");
      wins += p > e ? 1 : 0;
      txt += std::string(txt.empty() ? "" : "; ") + st + ": policy " + num(100 * p, 3) + "%, energy-best " + num(100 * e, 3) + "%";
    }
    const double sp = f.sweep_mean.at("policy"), se = f.sweep_mean.at("energy-best");
    wins += sp > se ? 1 : 0;
    md << "| The learned policy has a larger basin of attraction than energy shaping | converged share of the slice "
          "(section 3) at " << txt << "; mean over the sweep's slopes: policy " << num(100 * sp, 3) << "%, energy-best "
       << num(100 * se, 3) << "% | "
       << (wins == 3 ? "supported" : wins == 0 ? "not supported" : "partly supported (" + std::to_string(wins) + " of 3 comparisons)")
       << " |\n";
  }
  // 6. slope range
  {
    const double p = width(f.stable_range, "policy"), e = width(f.stable_range, "energy-best"),
                 pa = width(f.sweep_range, "policy"), ea = width(f.sweep_range, "energy-best");
    const int wins = (p > e ? 1 : 0) + (pa > ea ? 1 : 0), ties = (p == e ? 1 : 0) + (pa == ea ? 1 : 0);
    md << "| The learned policy walks stably over a larger range of slopes than energy shaping | stable slope range "
          "(section 4): policy " << range_text(f.stable_range, "policy") << ", energy-best "
       << range_text(f.stable_range, "energy-best") << " rad; slopes with a non-empty basin (section 3): policy "
       << range_text(f.sweep_range, "policy") << ", energy-best " << range_text(f.sweep_range, "energy-best") << " rad | "
       << (wins == 2 ? "supported" : wins == 0 && ties == 2 ? "not separated on this slope grid" : wins == 0 ? "not supported" : "partly supported")
       << " |\n";
  }
  md << "\n";
}

}  // namespace

// The runs' common settings as an Ape-X spec (lockstep is refused for DDPG, which always runs
// so), to check them and to name them in the stage's identity.
static TrainingSpec learning_template(const TrainingSpec& t) {
  TrainingSpec a = t;
  a.algo = "apex";
  a.actors = "";
  return a;
}

StudyOptions StudyOptions::quick() {
  StudyOptions o;
  o.max_period = 4;
  o.orbit_slopes = 40;
  o.orbit_record = 32;
  o.orbit_transient_max = 1000;
  o.walk_steps = 40;
  o.basin_cells = 16;
  o.basin_steps = 40;
  o.compare_slopes = 3;
  o.compare_basin_cells = 8;
  o.compare_walk_steps = 40;
  o.compare_effort_starts = 2;
  o.sweep_slopes = 3;  // 0.04, 0.12, 0.2
  o.sweep_cells = 8;
  o.sweep_steps = 40;
  o.learning.seeds = 1;
  o.learning.training.budget = "3000-updates";
  return o;
}

LearningStudyOptions StudyOptions::default_learning() {
  LearningStudyOptions l;
  l.seeds = 3;
  l.threshold = 0.85;
  // The harder set of docs/learning.md (starts perturbed by up to 40%), where the best fixed
  // energy-shaping laws reach 80-86%: on the default 20% set every allocation reaches 0.95 at its
  // first evaluations and nothing is separated.
  l.training.env.perturbation = 0.4;
  l.training.eval.perturbation = 0.4;
  l.training.budget = "10000-updates";
  l.training.trainer.eval_every = 1000;
  l.training.lockstep = true;
  return l;
}

void StudyOptions::validate() const {
  require_option(!out.empty(), "out", out, "must name a folder");
  require_option(!fs::exists(out) || fs::is_directory(out), "out", out, "names a file; must be a folder");
  check_output_directory("out", out);
  require_option(std::isfinite(slope_min) && std::isfinite(slope_max) && slope_min < slope_max, "slope_min",
                 format_g(slope_min), "must be finite and below {slope_max}");
  require_option(max_period >= 1 && max_period <= 64, "max_period", std::to_string(max_period), "must be in [1, 64]");
  require_option(orbit_slopes >= 2, "orbit_slopes", std::to_string(orbit_slopes), "must be at least 2");
  require_option(orbit_record >= 2, "orbit_record", std::to_string(orbit_record), "must be at least 2");
  require_option(orbit_transient_max >= 0, "orbit_transient_max", std::to_string(orbit_transient_max), "must be >= 0");
  require_option(walk_steps >= 1, "walk_steps", std::to_string(walk_steps), "must be at least 1");
  require_option(basin_cells >= 2, "basin_cells", std::to_string(basin_cells), "must be at least 2");
  require_option(basin_steps >= 1, "basin_steps", std::to_string(basin_steps), "must be at least 1");
  require_option(compare_slopes >= 1, "compare_slopes", std::to_string(compare_slopes), "must be at least 1");
  require_option(compare_slope_min <= compare_slope_max, "compare_slope_min", format_g(compare_slope_min),
                 "must be at most {compare_slope_max}");
  require_option(compare_basin_cells >= 0, "compare_basin_cells", std::to_string(compare_basin_cells), "must be >= 0");
  require_option(!policy.empty() ? fs::is_regular_file(policy) : true, "policy", policy, "no such file");
  require_option(std::isfinite(sweep_slope_min) && std::isfinite(sweep_slope_max) && sweep_slope_min <= sweep_slope_max,
                 "sweep_slope_min", format_g(sweep_slope_min), "must be finite and at most {sweep_slope_max}");
  require_option(sweep_slopes >= 1, "sweep_slopes", std::to_string(sweep_slopes), "must be at least 1");
  require_option(sweep_cells >= 2, "sweep_cells", std::to_string(sweep_cells), "must be at least 2");
  require_option(sweep_steps >= 1, "sweep_steps", std::to_string(sweep_steps), "must be at least 1");
  // The learning study's own checks, here so that bad input stops the study before any stage runs.
  const LearningStudyOptions& l = learning;
  require_option(l.seeds >= 1 && l.seeds <= 100, "learning.seeds", std::to_string(l.seeds), "must be in [1, 100]");
  require_option(l.threshold > 0.0 && l.threshold <= 1.0, "learning.threshold", format_g(l.threshold), "must be in (0, 1]");
  require_option(!l.presets.empty(), "learning.presets", "", "give at least one noise allocation");
  for (const auto& p : l.presets) {
    try {
      learn::unit_allocation(p);
    } catch (const std::invalid_argument&) {
      throw OptionError("learning.presets", "'" + p + "'",
                        "expected ddpg, apex-2, apex-4, apex-6 or a list like gaussian:2,ou:1,parameter:1");
    }
  }
  // Reproducible on one commit: a budget of updates, not of wall time, and lock-step training.
  const std::string& b = l.training.budget;
  require_option(b.size() > 7 && b.substr(b.size() - 7) == "updates", "learning.training.budget", b,
                 "must be a number of updates (e.g. 10000-updates), so that the study does not depend on wall time");
  require_option(l.training.lockstep, "learning.training.lockstep", "false",
                 "must be set, so that every run is bit-identical for its seed");
  (void)learning_template(l.training).resolved();  // the hyper-parameters' own checks
}

StudyResult run_study(const StudyOptions& options, const RunContext& ctx) {
  options.validate();
  StudyResult r;
  r.options = options;
  std::string policy = options.policy;
  if (policy.empty()) {
    if (fs::is_regular_file(default_policy())) policy = default_policy().string();
    else ctx.note("study: the shipped policy " + default_policy().string() + " is missing; the study runs without it");
  }
  const auto cs = controllers_of(options, policy);
  bool figures = options.figures;
  if (figures && !detail::find_gnuplot()) {
    figures = false;
    r.figures_note = "gnuplot not found: the report has no figures";
    ctx.note("study: " + r.figures_note);
  }
  fs::create_directories(options.out);
  Pipeline p(options, ctx, r, figures);
  const std::string& pol = policy;
  auto stopped = [&] {
    if (!ctx.stop_requested()) return false;
    r.interrupted_note = "study stopped; finished stages are kept; run the same study again to go on";
    return true;
  };
  // The policy's content, not its name, decides whether results made with it can be reused.
  const std::string policy_id = pol.empty() ? "" : std::to_string(std::hash<std::string>{}(slurp(pol)));

  // 1. continuation with period doublings, and the orbit diagram
  bool ok = p.stage("continuation", {{"slope_min", options.slope_min}, {"slope_max", options.slope_max}, {"max_period", options.max_period}},
                    [&](Stage& s) {
                      ContinueOptions c;
                      c.slope_min = options.slope_min, c.slope_max = options.slope_max;
                      c.max_period = options.max_period;
                      c.out = p.output(s, "branches.csv");
                      c.special = p.output(s, "special_points.csv");
                      const auto res = run_continue(c, ctx);
                      if (!res.failure().empty()) throw IoError(c.out, "continuation failed: " + res.failure());
                      res.write();
                      p.figure(s, "branches.csv", "branches.png");
                      return true;
                    });
  if (!ok || stopped()) return r;
  ok = p.stage("orbit",
               {{"slope_min", options.slope_min}, {"slope_max", options.slope_max}, {"slopes", options.orbit_slopes},
                {"record", options.orbit_record}, {"transient_max", options.orbit_transient_max}},
               [&](Stage& s) {
                 BifurcationOptions b;
                 b.diagram.slope_min = options.slope_min, b.diagram.slope_max = options.slope_max;
                 b.diagram.slope_count = options.orbit_slopes;
                 b.diagram.record = options.orbit_record;
                 b.diagram.transient_max = options.orbit_transient_max;
                 b.out = p.output(s, "orbit.csv");
                 b.summary = p.output(s, "orbit_summary.csv");
                 const auto res = run_bifurcation(b, p.job_context(b.out));
                 if (!p.kept(res)) return false;
                 res.write();
                 p.figure(s, "orbit.csv", "orbit.png");
                 return true;
               });
  if (!ok || stopped()) return r;

  // 2. Table 3 walks
  ok = p.stage("walks",
               {{"slope_a", options.slope_a}, {"slope_b", options.slope_b}, {"steps", options.walk_steps}, {"policy", policy_id}},
               [&](Stage& s) {
                 for (const char* st : {"a", "b"})
                   for (const auto& c : cs) {
                     SimulateOptions w;
                     w.init = st;
                     w.slope = st[0] == 'a' ? options.slope_a : options.slope_b;
                     w.steps = options.walk_steps;
                     w.controller = c.spec;
                     const std::string stem = std::string(st) + "_" + c.label;
                     w.out = p.output(s, "steps_" + stem + ".csv");
                     w.trajectory = p.output(s, "trajectory_" + stem + ".csv");
                     w.dt = 0.01;
                     run_simulate(w, ctx).write();
                     p.figure(s, "trajectory_" + stem + ".csv", "trajectory_" + stem + ".png");
                   }
                 return true;
               });
  if (!ok || stopped()) return r;

  // 3. basins at both slopes per controller
  ok = p.stage("basins",
               {{"slope_a", options.slope_a}, {"slope_b", options.slope_b}, {"cells", options.basin_cells},
                {"steps", options.basin_steps}, {"policy", policy_id}},
               [&](Stage& s) {
                 for (const char* st : {"a", "b"})
                   for (const auto& c : cs) {
                     BasinOptions b;
                     b.init = st;
                     b.slope = st[0] == 'a' ? options.slope_a : options.slope_b;
                     b.grid.cells = {options.basin_cells};
                     b.method.follow.max_steps = options.basin_steps;
                     b.controller = c.spec;
                     const std::string stem = "basin_" + std::string(st) + "_" + c.label;
                     b.out = p.output(s, stem + ".csv");
                     b.attractors = p.output(s, stem + "_attractors.csv");
                     b.no_png = true;  // the plot job draws the figure with axes and legend
                     const auto res = run_basin(b, p.job_context(b.out));
                     if (!p.kept(res)) return false;
                     if (!res.failure().empty()) throw IoError(b.out, "basin failed: " + res.failure());
                     res.write();
                     p.figure(s, stem + ".csv", stem + ".png");
                     if (ctx.stop_requested()) return false;
                   }
                 return true;
               });
  if (!ok || stopped()) return r;

  // 3. basin size over slope per controller
  ok = p.stage("basin_sweep",
               {{"slope_min", options.sweep_slope_min}, {"slope_max", options.sweep_slope_max},
                {"slopes", options.sweep_slopes}, {"cells", options.sweep_cells}, {"steps", options.sweep_steps},
                {"policy", policy_id}},
               [&](Stage& s) {
                 for (const auto& c : cs) {
                   BasinSweepJobOptions b;
                   b.slope_min = options.sweep_slope_min, b.slope_max = options.sweep_slope_max;
                   b.slope_count = options.sweep_slopes;
                   b.grid.cells = {options.sweep_cells};
                   b.method.follow.max_steps = options.sweep_steps;
                   b.controller = c.spec;
                   b.out = p.output(s, "sweep_" + c.label + ".csv");
                   const auto res = run_basin_sweep(b, p.job_context(b.out));
                   if (!p.kept(res)) return false;
                   res.write();
                   p.figure(s, "sweep_" + c.label + ".csv", "sweep_" + c.label + ".png");
                   if (ctx.stop_requested()) return false;
                 }
                 return true;
               });
  if (!ok || stopped()) return r;

  // 4. closed-loop comparison over slope
  ok = p.stage("compare",
               {{"slope_min", options.compare_slope_min}, {"slope_max", options.compare_slope_max},
                {"slopes", options.compare_slopes}, {"basin_cells", options.compare_basin_cells},
                {"walk_steps", options.compare_walk_steps}, {"effort_starts", options.compare_effort_starts},
                {"policy", policy_id}},
               [&](Stage& s) {
                 CompareOptions c;
                 c.comparison.controllers.clear();
                 for (const auto& k : cs) c.comparison.controllers.push_back(k.spec);
                 c.comparison.slope_min = options.compare_slope_min, c.comparison.slope_max = options.compare_slope_max;
                 c.comparison.slopes = options.compare_slopes;
                 c.comparison.basin_cells = options.compare_basin_cells;
                 c.comparison.walk_steps = options.compare_walk_steps;
                 c.comparison.effort_starts = options.compare_effort_starts;
                 c.out = p.output(s, "compare.csv");
                 const auto res = run_compare(c, p.job_context(c.out));
                 if (!p.kept(res)) return false;
                 res.write();
                 p.figure(s, "compare.csv", "compare.png");
                 return true;
               });
  if (!ok || stopped()) return r;

  // 5. the Table 2 learning study; it keeps each finished run in learning/runs/, so a stopped
  // stage goes on inside the job from its finished runs, and an unfinished lock-step run resumes
  // from its checkpoint to the run that never stopped (an interruption adds nothing to a run).
  {
    const LearningStudyOptions& l = options.learning;
    nlohmann::json runs = {{"presets", l.presets},        {"seeds", l.seeds},
                           {"first_seed", l.first_seed},  {"threshold", l.threshold},
                           {"full_budget", l.full_budget}, {"budget", l.training.budget},
                           {"training", learning_template(l.training).resolved().describe()}};
    ok = p.stage("learning", {{"runs", runs}}, [&](Stage& s) {
      LearningStudyOptions run = l;
      run.out = s.dir.string();
      run.training.eval_threads = ctx.threads;  // results do not depend on it
      const auto res = run_learning_study(run, ctx);
      if (!res.complete()) {
        r.interrupted_note = "study stopped in the learning study (" + std::to_string(res.runs.size()) + " of " +
                             std::to_string(l.presets.size() * static_cast<std::size_t>(l.seeds)) +
                             " runs finished, kept); run the same study again to go on";
        return false;
      }
      p.output(s, "summary.csv");
      p.output(s, "curves.csv");
      res.write();
      p.figure(s, "curves.csv", "curves.png");
      return true;
    });
    if (!ok || stopped()) return r;
  }

  std::ostringstream md;
  md << "# saunter study\n\n";
  md << "The seed paper's study of the arc-foot biped, reproduced by `saunter study`"
     << ". Every number below is read from the CSV files beside this report; "
     << "each stage's folder holds its CSVs, their meta.json, its figures with their gnuplot scripts, and the "
     << "stage.json that lets a later run reuse it.\n\n";
  if (!r.figures_note.empty()) md << "Note: " << r.figures_note << ".\n\n";
  md << "Controllers: passive; energy-best (energy shaping, gain tuned per slope: the fair baseline)";
  if (!pol.empty()) md << "; policy (`" << fs::path(pol).filename().string() << "`, the shipped learned policy)";
  md << ".\n\n| stage | this run |\n|---|---|\n";
  for (const auto& s : r.stages)
    md << "| " << s.name << " | " << (s.reused ? std::string("reused") : "computed, " + format_g(s.seconds, 3) + " s wall") << " |\n";
  md << "\n";
  Findings f;
  section_gait(md, r, f);
  section_walks(md, r, cs, f);
  section_basins(md, r, cs, f);
  section_sweep(md, r, cs, f);
  section_compare(md, r, f);
  section_learning(md, r, f);
  section_claims(md, r, f, !pol.empty());
  r.report_md = md.str();
  return r;
}

void StudyResult::write() const {
  if (!complete()) return;
  const fs::path root = options.out;
  write_file_atomically(root / "report.md", report_md);
  if (!options.html) return;
  const auto cmark = detail::find_executable("cmark");
  if (!cmark) {
    html_note = "cmark not found: wrote report.md only (install the Debian package cmark)";
    return;
  }
  const fs::path tmp = root / "report.html.body.tmp";
  // cmark from the report on stdin to the body on stdout, no shell (paths may hold anything).
  if (detail::run_process(*cmark, {"--unsafe"}, {}, {root / "report.md", tmp}).exit_code != 0) {
    fs::remove(tmp);
    throw IoError((root / "report.html").string(), "cmark failed");
  }
  const std::string body = embed_images(slurp(tmp), root);
  fs::remove(tmp);
  write_file_atomically(root / "report.html",
                        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>saunter study</title>\n"
                        "<style>body{font-family:sans-serif;max-width:60em;margin:auto}table{border-collapse:collapse}"
                        "td,th{border:1px solid #ccc;padding:2px 6px}img{max-width:100%}</style></head><body>\n" +
                            body + "</body></html>\n");
}

nlohmann::json StudyResult::json() const {
  nlohmann::json j;
  j["out"] = options.out;
  j["stages"] = nlohmann::json::array();
  for (const auto& s : stages) j["stages"].push_back({{"name", s.name}, {"reused", s.reused}, {"seconds", s.seconds}, {"figures", s.figures}});
  j["report"] = (fs::path(options.out) / "report.md").string();
  if (!html_note.empty()) j["html_note"] = html_note;
  if (!figures_note.empty()) j["figures_note"] = figures_note;
  return j;
}

void StudyResult::report(std::ostream& os) const {
  for (const auto& s : stages)
    os << s.name << ": " << (s.reused ? std::string("reused") : "computed in " + format_g(s.seconds, 3) + " s") << "\n";
  if (!figures_note.empty()) os << figures_note << "\n";
  if (!html_note.empty()) os << html_note << "\n";
  os << "wrote " << (fs::path(options.out) / "report.md").string();
  if (html_note.empty() && options.html) os << " and " << (fs::path(options.out) / "report.html").string();
  os << "\n";
}

}  // namespace saunter::app

namespace saunter::app {

std::string strip_wall_times(const std::string& report_md) {
  static const std::regex wall("[0-9][0-9.]*(e[-+]?[0-9]+)? s wall\\b");
  return std::regex_replace(report_md, wall, "- s wall");
}

}  // namespace saunter::app
