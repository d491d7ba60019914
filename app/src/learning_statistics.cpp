#include "saunter/app/learning_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "saunter/analysis/stats/performance_profile.hpp"
#include "saunter/analysis/stats/permutation_test.hpp"
#include "saunter/analysis/stats/power_analysis.hpp"
#include "saunter/analysis/stats/probability_of_improvement.hpp"
#include "saunter/analysis/stats/robust_aggregate.hpp"
#include "saunter/util/format.hpp"

namespace saunter::app {
namespace {

namespace st = analysis::stats;

// Relabellings of the permutation test: its p-value is exact to about +-0.002 at 5%.
constexpr long kPermutations = 10000;
// The power a "would separate them" seed count is for (Colas et al.'s usual 0.8).
constexpr double kPower = 0.8;

// The values of `measure` over the runs of `preset` (NaN scores, a run without an evaluation, left out).
std::vector<double> values_of(const std::vector<StudyRun>& runs, const std::string& preset, const std::string& measure,
                              int& n, int& reached) {
  std::vector<double> v;
  n = reached = 0;
  for (const auto& r : runs) {
    if (r.preset != preset) continue;
    ++n;
    reached += r.reached ? 1 : 0;
    const double x = measure_value(r, measure);
    if (!std::isnan(x)) v.push_back(x);
  }
  return v;
}

// Scores oriented so that larger is better (times negated: -inf is a censored time).
std::vector<double> oriented(std::vector<double> v, bool lower_is_better) {
  if (lower_is_better)
    for (double& x : v) x = -x;
  return v;
}

PresetComparison compare(const std::vector<double>& preset, const std::vector<double>& baseline,
                         const LearningMeasure& m, const st::BootstrapOptions& b) {
  PresetComparison c;
  c.measure = m.name;
  const st::StratifiedSample x = st::one_stratum(oriented(preset, m.lower_is_better)),
                             y = st::one_stratum(oriented(baseline, m.lower_is_better));
  c.improvement = st::probability_of_improvement_interval(x, y, b);
  c.p_value = st::improvement_permutation_p(x, y, kPermutations, b.seed);
  // The percentile interval alone is too narrow with few seeds (it covers 75% at 3 a group), so
  // a verdict also needs the permutation test, whose false-positive rate is alpha at any count.
  const double alpha = 1.0 - b.confidence;
  if (c.improvement.lo > 0.5 && c.p_value < alpha) {
    c.verdict = "supported";
  } else if (c.improvement.hi < 0.5 && c.p_value < alpha) {
    c.verdict = "contradicted";
  } else {
    c.verdict = "not separable";
    c.seeds_needed = st::seeds_for_improvement(c.improvement.estimate, alpha, kPower);
  }
  return c;
}

// The thresholds of a measure's profile: success in steps of 0.01; an MFPT log-spaced from one
// step to past the longest finite one (a run without a fall is above every threshold).
std::vector<double> profile_thresholds(const std::string& measure, const std::vector<double>& all) {
  std::vector<double> t;
  if (measure == "best_evaluation_success") {
    for (int k = 0; k <= 100; ++k) t.push_back(k / 100.0);
    return t;
  }
  double top = 10.0;
  for (double v : all)
    if (std::isfinite(v)) top = std::max(top, 1.5 * v);
  for (int k = 0; k <= 60; ++k) t.push_back(std::pow(top, k / 60.0));
  return t;
}

void add_profiles(LearningStatistics& s, const std::vector<StudyRun>& runs, const LearningStudyOptions& o,
                  const st::BootstrapOptions& b, bool rough) {
  for (const std::string measure : {"best_evaluation_success", "final_mfpt"}) {
    if (measure == "final_mfpt" && !rough) continue;
    std::vector<double> all;
    for (const auto& r : runs)
      if (const double x = measure_value(r, measure); !std::isnan(x)) all.push_back(x);
    const std::vector<double> thresholds = profile_thresholds(measure, all);
    for (const auto& preset : o.presets) {
      int n = 0, reached = 0;
      const std::vector<double> v = values_of(runs, preset, measure, n, reached);
      if (v.empty()) continue;
      std::vector<st::ConfidenceInterval> f;
      if (o.intervals && v.size() >= 2) {
        f = st::performance_profile(st::one_stratum(v), thresholds, b).fraction;
      } else {
        for (double x : st::fraction_above(st::one_stratum(v), thresholds)) f.push_back({x, NAN, NAN});
      }
      for (std::size_t k = 0; k < thresholds.size(); ++k) s.profiles.push_back({preset, measure, thresholds[k], f[k]});
    }
  }
}

void add_curve(LearningStatistics& s, const std::vector<StudyRun>& runs, const LearningStudyOptions& o,
               st::Aggregate agg, const st::BootstrapOptions& b) {
  for (const auto& preset : o.presets) {
    std::vector<const StudyRun*> of;
    std::vector<long> updates;
    for (const auto& r : runs)
      if (r.preset == preset && !r.curve.empty()) {
        of.push_back(&r);
        for (const auto& row : r.curve) updates.push_back(row.updates);
      }
    std::sort(updates.begin(), updates.end());
    updates.erase(std::unique(updates.begin(), updates.end()), updates.end());
    for (long u : updates) {
      std::vector<double> v;
      for (const StudyRun* r : of) {
        // The row at u, or the last before it: a run stopped at the threshold keeps that success.
        const learn::LogRow* at = nullptr;
        for (const auto& row : r->curve)
          if (row.updates <= u) at = &row;
        if (at) v.push_back(at->score.success);
      }
      if (v.empty()) continue;
      CurvePoint c{preset, u, static_cast<int>(v.size()), {}};
      c.success = o.intervals && v.size() >= 2 ? st::aggregate_interval(agg, st::one_stratum(v), b)
                                               : st::ConfidenceInterval{st::aggregate(agg, st::one_stratum(v)), NAN, NAN};
      s.curve.push_back(c);
    }
  }
}

}  // namespace

const std::vector<LearningMeasure>& learning_measures() {
  static const std::vector<LearningMeasure> m{{"updates_to_threshold", "learner updates to the threshold", true},
                                              {"steps_to_threshold", "environment steps to the threshold", true},
                                              {"time_to_threshold", "wall time to the threshold [s]", true},
                                              {"best_evaluation_success", "best policy's success, evaluation set", false},
                                              {"final_mfpt", "final policy's mean first-passage time [steps]", false}};
  return m;
}

double measure_value(const StudyRun& r, const std::string& measure) {
  if (measure == "best_evaluation_success") return r.best_evaluation;
  if (measure == "final_mfpt") return r.final_passage ? r.final_passage->mfpt : NAN;  // +inf: no fall seen
  if (!r.reached) return INFINITY;
  if (measure == "updates_to_threshold") return r.updates_to_threshold;
  if (measure == "steps_to_threshold") return r.steps_to_threshold;
  if (measure == "time_to_threshold") return r.time_to_threshold;
  throw std::logic_error("measure_value: no measure " + measure);
}

std::string baseline_preset(const LearningStudyOptions& o) {
  for (const auto& p : o.presets)
    if (p == "ddpg") return p;
  return o.presets.empty() ? std::string() : o.presets.front();
}

LearningStatistics learning_statistics(const std::vector<StudyRun>& runs, const LearningStudyOptions& o, int threads) {
  LearningStatistics s;
  s.statistic = o.statistic;
  s.intervals = o.intervals;
  const st::Aggregate agg = st::parse_aggregate(o.statistic);
  st::BootstrapOptions b;
  b.resamples = o.bootstrap;
  b.seed = o.stats_seed;
  b.threads = threads;
  s.confidence = b.confidence;
  const std::string base = baseline_preset(o);
  const bool rough = std::any_of(runs.begin(), runs.end(), [](const StudyRun& r) { return r.final_passage.has_value(); });
  for (const auto& preset : o.presets)
    for (const auto& m : learning_measures()) {
      if (m.name == "final_mfpt" && !rough) continue;  // scored on rough ground only
      PresetAggregate a;
      a.preset = preset, a.measure = m.name;
      const std::vector<double> v = values_of(runs, preset, m.name, a.runs, a.reached);
      if (v.empty()) {
        a.value = {NAN, NAN, NAN};
      } else if (o.intervals && v.size() >= 2) {
        a.value = st::aggregate_interval(agg, st::one_stratum(v), b);
      } else {
        a.value = {st::aggregate(agg, st::one_stratum(v)), NAN, NAN};
      }
      s.aggregates.push_back(a);
      if (!o.intervals || preset == base) continue;
      int n0 = 0, r0 = 0;
      const std::vector<double> w = values_of(runs, base, m.name, n0, r0);
      if (v.size() < 2 || w.size() < 2) continue;  // an interrupted study: too few runs to compare
      PresetComparison c = compare(v, w, m, b);
      c.preset = preset, c.baseline = base;
      s.comparisons.push_back(c);
    }
  add_profiles(s, runs, o, b, rough);
  add_curve(s, runs, o, agg, b);
  return s;
}

const PresetAggregate* LearningStatistics::aggregate(const std::string& preset, const std::string& measure) const {
  for (const auto& a : aggregates)
    if (a.preset == preset && a.measure == measure) return &a;
  return nullptr;
}

const PresetComparison* LearningStatistics::comparison(const std::string& preset, const std::string& measure) const {
  for (const auto& c : comparisons)
    if (c.preset == preset && c.measure == measure) return &c;
  return nullptr;
}

ResultTable LearningStatistics::aggregates_table() const {
  std::vector<std::string> preset, measure, stat;
  std::vector<long> runs, reached;
  std::vector<double> est, lo, hi;
  for (const auto& a : aggregates) {
    preset.push_back(a.preset), measure.push_back(a.measure), stat.push_back(statistic);
    runs.push_back(a.runs), reached.push_back(a.reached);
    est.push_back(a.value.estimate), lo.push_back(a.value.lo), hi.push_back(a.value.hi);
  }
  ResultTable t;
  t.add("preset", std::move(preset));
  t.add("measure", std::move(measure));
  t.add("statistic", std::move(stat));
  t.add("runs", std::move(runs));
  t.add("reached", std::move(reached));
  t.add("estimate", std::move(est));
  t.add("lo", std::move(lo));
  t.add("hi", std::move(hi));
  return t;
}

ResultTable LearningStatistics::comparisons_table() const {
  std::vector<std::string> preset, baseline, measure, verdict;
  std::vector<double> p, lo, hi, pv, need;
  for (const auto& c : comparisons) {
    preset.push_back(c.preset), baseline.push_back(c.baseline), measure.push_back(c.measure);
    p.push_back(c.improvement.estimate), lo.push_back(c.improvement.lo), hi.push_back(c.improvement.hi);
    pv.push_back(c.p_value), verdict.push_back(c.verdict), need.push_back(c.seeds_needed);
  }
  ResultTable t;
  t.add("preset", std::move(preset));
  t.add("baseline", std::move(baseline));
  t.add("measure", std::move(measure));
  t.add("p_improvement", std::move(p));
  t.add("lo", std::move(lo));
  t.add("hi", std::move(hi));
  t.add("p_value", std::move(pv));
  t.add("verdict", std::move(verdict));
  t.add("seeds_needed", std::move(need));
  return t;
}

ResultTable LearningStatistics::profiles_table() const {
  std::vector<std::string> preset, measure;
  std::vector<double> threshold, fraction, lo, hi;
  for (const auto& p : profiles) {
    preset.push_back(p.preset), measure.push_back(p.measure), threshold.push_back(p.threshold);
    fraction.push_back(p.fraction.estimate), lo.push_back(p.fraction.lo), hi.push_back(p.fraction.hi);
  }
  ResultTable t;
  t.add("preset", std::move(preset));
  t.add("measure", std::move(measure));
  t.add("threshold", std::move(threshold));
  t.add("fraction", std::move(fraction));
  t.add("lo", std::move(lo));
  t.add("hi", std::move(hi));
  return t;
}

ResultTable LearningStatistics::curve_table() const {
  std::vector<std::string> preset, stat;
  std::vector<long> updates, runs;
  std::vector<double> est, lo, hi;
  for (const auto& c : curve) {
    preset.push_back(c.preset), updates.push_back(c.updates), runs.push_back(c.runs), stat.push_back(statistic);
    est.push_back(c.success.estimate), lo.push_back(c.success.lo), hi.push_back(c.success.hi);
  }
  ResultTable t;
  t.add("preset", std::move(preset));
  t.add("updates", std::move(updates));
  t.add("runs", std::move(runs));
  t.add("statistic", std::move(stat));
  t.add("estimate", std::move(est));
  t.add("lo", std::move(lo));
  t.add("hi", std::move(hi));
  return t;
}

nlohmann::json LearningStatistics::json() const {
  auto num = [](double v) {
    return std::isinf(v) ? nlohmann::json("censored") : std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v);
  };
  nlohmann::json a = nlohmann::json::array(), c = nlohmann::json::array();
  for (const auto& x : aggregates)
    a.push_back({{"preset", x.preset}, {"measure", x.measure}, {"statistic", statistic}, {"runs", x.runs},
                 {"reached", x.reached}, {"estimate", num(x.value.estimate)}, {"lo", num(x.value.lo)},
                 {"hi", num(x.value.hi)}});
  for (const auto& x : comparisons)
    c.push_back({{"preset", x.preset}, {"baseline", x.baseline}, {"measure", x.measure},
                 {"p_improvement", num(x.improvement.estimate)}, {"lo", num(x.improvement.lo)},
                 {"hi", num(x.improvement.hi)}, {"p_value", x.p_value}, {"verdict", x.verdict},
                 {"seeds_needed", num(x.seeds_needed)}});
  return {{"aggregates", a}, {"comparisons", c}, {"confidence", confidence}};
}

std::string censored_number(double v, int digits) {
  if (std::isinf(v)) return "censored";
  return std::isnan(v) ? std::string("-") : format_g(v, digits);
}

std::string with_interval(const analysis::stats::ConfidenceInterval& ci, int digits) {
  std::string s = censored_number(ci.estimate, digits);
  if (std::isnan(ci.lo) || std::isnan(ci.hi)) return s;
  s.append(" [").append(censored_number(ci.lo, digits)).append(", ").append(censored_number(ci.hi, digits)).append("]");
  return s;
}

std::string verdict_text(const PresetComparison& c) {
  if (c.verdict != "not separable") return c.verdict;
  if (std::isinf(c.seeds_needed)) return "not separable (no difference seen: no seed count would separate them)";
  std::string s = "not separable (about ";
  return s.append(format_g(c.seeds_needed, 6)).append(" seeds per preset would separate a difference this size)");
}

}  // namespace saunter::app
