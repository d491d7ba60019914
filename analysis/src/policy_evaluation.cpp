#include "saunter/analysis/policy_evaluation.hpp"
#include "saunter/analysis/perturbed_starts.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/model/slope_trig.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cmath>
#include <memory>
#include <mutex>
#include <random>
#include <stdexcept>

#include "saunter/io/initial_states.hpp"
#include "saunter/sim/walk.hpp"
#include "saunter/util/item_distributor.hpp"
#include "saunter/util/parallel.hpp"
#include "saunter/util/section_bytes.hpp"
#include "detail/item_codec.hpp"

namespace saunter::analysis {
void EvaluationSetOptions::validate() const {
  require_valid_slope("slope_min", slope_min);
  require_valid_slope("slope_max", slope_max);
  require_option(slope_min <= slope_max, "slope_min", format_g(slope_min), "must be <= {slope_max} = " + format_g(slope_max));
  require_option(slopes >= 1, "slopes", std::to_string(slopes), "must be >= 1");
  require_option(per_slope >= 0, "per_slope", std::to_string(per_slope), "must be >= 0");
  require_option(perturbation >= 0.0 && perturbation < 1.0, "perturbation", format_g(perturbation), "must be in [0, 1)");
  require_option(steps >= 2, "steps", std::to_string(steps), "must be >= 2");
  require_option(std::isfinite(convergence_tol) && convergence_tol > 0.0, "convergence_tol", format_g(convergence_tol),
                 "must be finite and > 0");
  require_option(window >= 1 && window <= steps, "window", std::to_string(window),
                 "must be in [1, {steps}] = [1, " + std::to_string(steps) + "]");
}

EvaluationSet build_evaluation_set(const ModelPtr& model, const IntegratorOptions& iopt, const EvaluationSetOptions& opt) {
  opt.validate();
  EvaluationSet set;
  set.options = opt;
  set.slopes = slope_grid(opt.slope_min, opt.slope_max, opt.slopes);
  const int d = model->section_dim();
  if (opt.include_table3 && model->name() == "arc-foot" && d == 3)
    for (const NamedInitialState& t : table3_states()) {
      EvaluationCase c;
      c.label = t.name;
      c.table3 = true;
      c.slope = t.slope;
      c.start = t.section;
      set.cases.push_back(c);
    }
  if (opt.per_slope == 0) return set;
  set.gaits = passive_gait_table(model, set.slopes, iopt);
  if (set.gaits.front().gait.size() == 0)
    throw std::invalid_argument("evaluation set: model " + model->name() + " has no passive period-1 gait on [" +
                                std::to_string(opt.slope_min) + ", " + std::to_string(opt.slope_max) +
                                "] to centre the perturbed starts on");
  for (std::size_t k = 0; k < set.slopes.size(); ++k) {
    const double slope = set.slopes[k];
    const StateVector& g = set.gaits[k].gait;
    // One stream per slope, so a slope's starts do not depend on the other slopes' draws.
    std::vector<StateVector> starts;
    try {
      starts = perturbed_starts(*model, g, slope, opt.per_slope, opt.perturbation, opt.seed, k);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("evaluation set: ") + e.what());
    }
    for (int j = 0; j < opt.per_slope; ++j) {
      EvaluationCase c;
      c.label = std::to_string(k);  // built by appending: GCC 12 warns falsely (-Wrestrict) on "s" + string
      c.label.insert(c.label.begin(), 's');
      c.label += '-';
      c.label += std::to_string(j);
      c.slope_index = static_cast<int>(k);
      c.slope = slope;
      c.start = starts[static_cast<std::size_t>(j)];
      set.cases.push_back(c);
    }
  }
  return set;
}

namespace {

CaseResult run_case(StepMap& map, const EvaluationCase& c, Controller& ctl, const EvaluationSetOptions& opt) {
  CaseResult r;
  WalkOptions w;
  w.steps = opt.steps;
  const WalkResult walked = walk(map, c.start, c.slope, ctl, w);
  r.steps_walked = walked.steps_walked();
  r.fell = walked.fell();
  if (r.fell) r.fall_reason = walked.steps.back().result.reason;
  StateVector prev = c.start;
  long last_big = 0;
  std::vector<double> changes;
  changes.reserve(static_cast<std::size_t>(r.steps_walked));
  double sum_u = 0.0, sum_t = 0.0;
  for (long k = 0; k < r.steps_walked; ++k) {
    const StepResult& s = walked.steps[static_cast<std::size_t>(k)].result;
    const double ch = (s.section - prev).cwiseAbs().maxCoeff();
    changes.push_back(ch);
    if (!(ch < opt.convergence_tol)) last_big = k + 1;
    sum_u += s.duration > 0 ? std::sqrt(std::max(s.effort, 0.0) / s.duration) : 0.0;
    sum_t += s.duration;
    prev = s.section;
  }
  r.final_state = prev;
  if (r.steps_walked > 0) {
    r.final_change = changes.back();
    r.mean_abs_u = sum_u / static_cast<double>(r.steps_walked);
    r.mean_step_period = sum_t / static_cast<double>(r.steps_walked);
  }
  const long n = r.steps_walked;
  if (n >= opt.window) {
    r.window_change = *std::max_element(changes.end() - opt.window, changes.end());
  }
  if (!r.fell && n == opt.steps && r.window_change < opt.convergence_tol) {
    r.converged = true;
    r.converged_at = last_big;
  }
  return r;
}

}  // namespace

std::string outcome(const CaseResult& r) {
  if (r.fell) return std::string(to_string(r.fall_reason));
  return r.converged ? "converged" : "walking";
}

EvaluationSummary summarize_evaluation(const EvaluationSet& set, const std::vector<CaseResult>& results) {
  if (results.size() != set.cases.size())
    throw std::invalid_argument("evaluation summary: " + std::to_string(results.size()) + " results for " +
                                std::to_string(set.cases.size()) + " cases");
  EvaluationSummary s;
  s.per_slope.resize(set.slopes.size());
  for (std::size_t k = 0; k < set.slopes.size(); ++k) s.per_slope[k].slope = set.slopes[k];
  double sum_at = 0.0;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const EvaluationCase& c = set.cases[i];
    const CaseResult& r = results[i];
    const bool walked_all = !r.fell && r.steps_walked == set.options.steps;
    ++s.cases;
    s.walked += walked_all;
    s.converged += r.converged;
    s.successes += r.success();
    if (r.success()) sum_at += static_cast<double>(r.converged_at);
    if (c.slope_index >= 0) {
      SlopeSuccess& p = s.per_slope[static_cast<std::size_t>(c.slope_index)];
      ++p.cases;
      p.successes += r.success();
      p.walked += walked_all;
    }
    if (c.table3) s.table3.push_back({c.label, c.slope, outcome(r), r.steps_walked, r.converged_at});
  }
  if (s.cases) {
    s.success_rate = static_cast<double>(s.successes) / s.cases;
    s.walked_rate = static_cast<double>(s.walked) / s.cases;
  }
  if (s.walked) s.converged_rate = static_cast<double>(s.converged) / s.walked;
  if (s.successes) s.mean_converged_at = sum_at / s.successes;
  return s;
}

EvaluationReport evaluate(const EvaluationSet& set, const Controller& prototype, const ModelPtr& model,
                          const IntegratorOptions& iopt, int threads, const EvaluationHooks& hooks) {
  set.options.validate();
  if (threads < 0) throw std::invalid_argument("evaluate: threads must be >= 0, got " + std::to_string(threads));
  for (const EvaluationCase& c : set.cases)
    if (c.start.size() != model->section_dim())
      throw std::invalid_argument("evaluate: case " + c.label + " has " + std::to_string(c.start.size()) +
                                  " values, model " + model->name() + " has " + std::to_string(model->section_dim()));
    else if (auto why = model->invalid_start(c.start, c.slope))
      throw std::invalid_argument("evaluate: case " + c.label + " cannot start a step: " + *why);
  const auto t0 = std::chrono::steady_clock::now();
  EvaluationReport rep;
  rep.controller = prototype.name();
  rep.results.resize(set.cases.size());
  const long n = static_cast<long>(set.cases.size());
  std::mutex mu;
  const ParallelOptions popt{threads, nullptr};
  WorkerLocal<StepMap> maps(popt, n, [&] { return std::make_unique<StepMap>(model, iopt); });
  auto one_case = [&](long i, int worker) {
    // A fresh clone per case: a controller's per-walk state cannot leak between cases.
    const std::unique_ptr<Controller> ctl = prototype.clone();
    return run_case(maps.get(worker), set.cases[static_cast<std::size_t>(i)], *ctl, set.options);
  };
  auto done = [&](long i, CaseResult&& c) {
    rep.results[static_cast<std::size_t>(i)] = std::move(c);
    if (hooks.on_case_done) {
      const std::lock_guard<std::mutex> lock(mu);
      hooks.on_case_done();
    }
  };
  // Every process builds the same set, so a case travels as its index.
  RemoteItems remote;
  remote.task = id_task("ETSK", [](long i) { return i; });
  remote.run = [&](const std::string& task, int worker) {
    const long i = read_id_task(task, "ETSK", n, "case");
    SectionWriter res("ERES");
    detail::put(res, one_case(i, worker));
    return section_bytes(res);
  };
  remote.accept = [&](long i, const std::string& result) {
    SectionReader res = read_section_bytes(result, "ERES");
    CaseResult c = detail::get_case(res);
    res.finish();
    done(i, std::move(c));
  };
  distributed_for(n, popt, hooks.distributor, [&](long i, int worker) { done(i, one_case(i, worker)); }, remote);
  rep.summary = summarize_evaluation(set, rep.results);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace saunter::analysis
