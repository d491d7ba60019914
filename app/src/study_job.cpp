#include "saunter/app/study_job.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <ostream>
#include <set>
#include <sstream>

#include "detail/csv_table.hpp"
#include "detail/gnuplot_process.hpp"
#include "saunter/app/basin_job.hpp"
#include "saunter/app/bifurcation_job.hpp"
#include "saunter/app/compare_job.hpp"
#include "saunter/app/continue_job.hpp"
#include "saunter/app/plot_job.hpp"
#include "saunter/app/simulate_job.hpp"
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

std::optional<fs::path> find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    const fs::path p = fs::path(dir.empty() ? "." : dir) / name;
    if (::access(p.c_str(), X_OK) == 0) return p;
  }
  return std::nullopt;
}

// cmark from stdin file to stdout file, no shell (paths may hold anything).
bool run_cmark(const fs::path& exe, const fs::path& in, const fs::path& out) {
  const pid_t pid = ::fork();
  if (pid < 0) return false;
  if (pid == 0) {
    const int i = ::open(in.c_str(), O_RDONLY);
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (i < 0 || o < 0) ::_exit(127);
    ::dup2(i, 0);
    ::dup2(o, 1);
    const std::string e = exe.string();
    char* argv[] = {const_cast<char*>(e.c_str()), const_cast<char*>("--unsafe"), nullptr};
    ::execv(e.c_str(), argv);
    ::_exit(127);
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) < 0) return false;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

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
    const fs::path record = s.dir / "stage.json";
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
    fs::create_directories(s.dir);
    // A stale record would vouch for outputs about to change; it is written again at the end.
    fs::remove(record);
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

void section_gait(std::ostream& md, const StudyResult& r) {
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
      max_period = std::max(max_period, (long)numd(os, i, "period_estimate"));
    } else if (std::isnan(first_fall) && !std::isnan(last_walk)) {
      first_fall = s;
    }
  }
  md << "| outcome | slopes |\n|---|---|\n";
  for (const auto& [k, n] : regimes) md << "| " << k << " | " << n << " |\n";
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

void section_walks(std::ostream& md, const StudyResult& r, const std::vector<Controller>& cs) {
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
      const std::string outcome = !fall.empty() ? "fell: " + fall
                                  : settle >= 0 ? "settled at step " + std::to_string(settle)
                                                : "walking, not settled";
      md << "| " << st << " | " << c.label << " | " << outcome << " | " << walked << " | " << num(effort) << " |\n";
    }
  md << "\n";
  if (const auto* s = find_stage(r, "walks")) md_figures(md, *s, "walk");
}

void section_basins(std::ostream& md, const StudyResult& r, const std::vector<Controller>& cs) {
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

void section_compare(std::ostream& md, const StudyResult& r) {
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
    md << "- " << (c.rfind("policy:", 0) == 0 ? "policy" : c) << ": "
       << (it == range.end() ? "none" : "[" + num(it->second.first) + ", " + num(it->second.second) + "] rad") << "\n";
  }
  md << "\n";
  if (const auto* s = find_stage(r, "compare")) md_figures(md, *s, "comparison");
}

}  // namespace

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
  return o;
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
                 run_compare(c, ctx).write();
                 p.figure(s, "compare.csv", "compare.png");
                 return true;
               });
  if (!ok || stopped()) return r;

  std::ostringstream md;
  md << "# saunter study\n\n";
  md << "The seed paper's study of the arc-foot biped, reproduced by `saunter study`"
     << " into `" << options.out << "`. Every number below is read from the CSV files beside this report; "
     << "each stage's folder holds its CSVs, their meta.json, its figures with their gnuplot scripts, and the "
     << "stage.json that lets a later run reuse it.\n\n";
  if (!r.figures_note.empty()) md << "Note: " << r.figures_note << ".\n\n";
  md << "Controllers: passive; energy-best (energy shaping, gain tuned per slope: the fair baseline)";
  if (!pol.empty()) md << "; policy (`" << fs::path(pol).filename().string() << "`, the shipped learned policy)";
  md << ".\n\n| stage | this run |\n|---|---|\n";
  for (const auto& s : r.stages)
    md << "| " << s.name << " | " << (s.reused ? std::string("reused") : "computed in " + format_g(s.seconds, 3) + " s") << " |\n";
  md << "\n";
  section_gait(md, r);
  section_walks(md, r, cs);
  section_basins(md, r, cs);
  section_compare(md, r);
  md << "## 5. The Table 2 learning study\n\nNot part of this version of the study: run `saunter learning-study`.\n";
  r.report_md = md.str();
  return r;
}

void StudyResult::write() const {
  if (!complete()) return;
  const fs::path root = options.out;
  write_file_atomically(root / "report.md", report_md);
  if (!options.html) return;
  const auto cmark = find_on_path("cmark");
  if (!cmark) {
    html_note = "cmark not found: wrote report.md only (install the Debian package cmark)";
    return;
  }
  const fs::path tmp = root / "report.html.body.tmp";
  if (!run_cmark(*cmark, root / "report.md", tmp)) {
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
