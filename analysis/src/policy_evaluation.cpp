#include "saunter/analysis/policy_evaluation.hpp"
#include "saunter/analysis/perturbed_starts.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/model/slope_trig.hpp"

#include <algorithm>
#include <chrono>
#include <functional>
#include <optional>
#include <utility>
#include <cstdint>
#include <cmath>
#include <memory>
#include <mutex>
#include <random>
#include <stdexcept>

#include "saunter/io/initial_states.hpp"
#include "saunter/sim/ensemble_step_map.hpp"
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

EvaluationSet build_evaluation_set(const ModelPtr& model, const IntegratorOptions& iopt, const EvaluationSetOptions& opt,
                                   const WalkTerrain& terrain) {
  opt.validate();
  terrain.terrain.check_length(opt.steps);
  EvaluationSet set;
  set.options = opt;
  set.terrain = terrain;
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

// A case's result from the steps it walked (the last one may be the fall), as walk() gives them.
CaseResult case_result(const EvaluationCase& c, const WalkResult& walked, const EvaluationSet& set) {
  const EvaluationSetOptions& opt = set.options;
  CaseResult r;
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
  const bool walked_all = !r.fell && n == opt.steps;
  if (walked_all && r.window_change < opt.convergence_tol) {
    r.converged = true;
    r.converged_at = last_big;
  }
  r.succeeded = set.terrain.flat() ? r.converged : walked_all;
  return r;
}

// Case i's controller: a fresh clone of the prototype (a controller's per-walk state cannot leak
// between cases), blind to each step's slope without preview.
std::unique_ptr<Controller> case_controller(const Controller& prototype, const EvaluationCase& c,
                                            const EvaluationSet& set) {
  return set.terrain.view(prototype.clone(), c.slope);
}

TerrainStream case_slopes(const ResolvedTerrains& ground, const EvaluationCase& c, const EvaluationSet& set, long i) {
  return TerrainStream(ground.at(c.slope), c.slope, set.terrain.seed, static_cast<std::uint64_t>(i));
}

CaseResult run_case(StepMap& map, const ResolvedTerrains& ground, const EvaluationSet& set, const Controller& prototype,
                    long i) {
  const EvaluationCase& c = set.cases[static_cast<std::size_t>(i)];
  const std::unique_ptr<Controller> ctl = case_controller(prototype, c, set);
  TerrainStream slopes = case_slopes(ground, c, set, i);
  WalkOptions w;
  w.steps = set.options.steps;
  return case_result(c, walk(map, c.start, slopes, *ctl, w), set);
}

// Cases [first, last) of `set` on ensemble lanes, each lane walking one case (with its own clone of
// the controller) as walk() does, then taking the next; `done` gets each case as it ends.
void run_cases_on_lanes(EnsembleStepMap& ens, const ResolvedTerrains& ground, const EvaluationSet& set,
                        const Controller& prototype, long first, long last,
                        const std::function<void(long, CaseResult&&)>& done) {
  const auto count = static_cast<std::size_t>(last - first);
  const bool rough = !set.terrain.flat();
  std::vector<WalkResult> walks(count);
  std::vector<std::unique_ptr<Controller>> ctls(count);
  std::vector<std::optional<TerrainStream>> slopes(count);
  std::vector<long> at(static_cast<std::size_t>(ens.lanes()), -1);  // the case each lane walks
  long next = first;
  ens.run(
      [&](int lane) -> std::optional<LaneStart> {
        if (next == last) return std::nullopt;
        const long i = next++;
        const EvaluationCase& c = set.cases[static_cast<std::size_t>(i)];
        auto& ctl = ctls[static_cast<std::size_t>(i - first)];
        ctl = case_controller(prototype, c, set);  // fresh per case, as the scalar path
        auto& s = slopes[static_cast<std::size_t>(i - first)];
        s.emplace(case_slopes(ground, c, set, i));
        walks[static_cast<std::size_t>(i - first)].steps.reserve(static_cast<std::size_t>(set.options.steps));
        at[static_cast<std::size_t>(lane)] = i;
        return LaneStart{c.start, s->next(), ctl.get()};
      },
      [&](int lane, const StepResult& r) {
        const long i = at[static_cast<std::size_t>(lane)];
        WalkResult& w = walks[static_cast<std::size_t>(i - first)];
        WalkStep ws;
        ws.step = static_cast<long>(w.steps.size()) + 1;
        ws.result = r;
        w.steps.push_back(std::move(ws));
        if (r.walked() && static_cast<long>(w.steps.size()) < set.options.steps) {
          if (rough) ens.set_next_slope(lane, slopes[static_cast<std::size_t>(i - first)]->next());
          return true;
        }
        done(i, case_result(set.cases[static_cast<std::size_t>(i)], w, set));
        w = WalkResult{};
        ctls[static_cast<std::size_t>(i - first)].reset();
        slopes[static_cast<std::size_t>(i - first)].reset();
        return false;
      },
      /*from_post_impact=*/true);  // walk() chains its steps from the post-impact state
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
  int n_at = 0;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const EvaluationCase& c = set.cases[i];
    const CaseResult& r = results[i];
    const bool walked_all = !r.fell && r.steps_walked == set.options.steps;
    ++s.cases;
    s.walked += walked_all;
    s.converged += r.converged;
    s.successes += r.success();
    const bool settled = r.success() && r.converged;  // flat: every success
    n_at += settled;
    if (settled) sum_at += static_cast<double>(r.converged_at);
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
  if (n_at) s.mean_converged_at = sum_at / n_at;
  return s;
}

int evaluation_lanes(int lanes, const WalkerModel& model, const Controller& ctl, const IntegratorOptions& iopt) {
  validate_lanes(lanes);
  const int l = resolve_lanes(lanes);
  return EnsembleStepMap::supports(model, ctl, iopt, l) ? l : 1;
}

EvaluationReport evaluate(const EvaluationSet& set, const Controller& prototype, const ModelPtr& model,
                          const IntegratorOptions& iopt, int threads, const EvaluationHooks& hooks, int lanes) {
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
  const int l = evaluation_lanes(lanes, *model, prototype, iopt);
  rep.lanes = l;
  // Work items: single cases, or on lanes blocks of cases (up to four per lane, fewer where the set
  // would leave threads without an item). A case's result does not depend on the grouping.
  const long per = lane_block(n, resolve_threads(threads), l);
  std::vector<std::pair<long, long>> items;
  for (long b = 0; b < n; b += per) items.emplace_back(b, std::min(n, b + per));
  const long n_items = static_cast<long>(items.size());

  std::mutex mu;
  const ParallelOptions popt{threads, nullptr};
  WorkerLocal<StepMap> maps(popt, l > 1 ? 0 : n_items, [&] { return std::make_unique<StepMap>(model, iopt); });
  WorkerLocal<EnsembleStepMap> ensembles(popt, l > 1 ? n_items : 0,
                                         [&] { return std::make_unique<EnsembleStepMap>(model, iopt, l, true); });
  // Cases [first, last) into `put`.
  std::vector<double> walk_slopes;
  for (const EvaluationCase& c : set.cases) walk_slopes.push_back(c.slope);
  const ResolvedTerrains ground(set.terrain.terrain, walk_slopes);
  auto run_item = [&](long first, long last, int worker, const std::function<void(long, CaseResult&&)>& put) {
    if (l > 1) return run_cases_on_lanes(ensembles.get(worker), ground, set, prototype, first, last, put);
    for (long i = first; i < last; ++i) put(i, run_case(maps.get(worker), ground, set, prototype, i));
  };
  auto done = [&](long i, CaseResult&& c) {
    rep.results[static_cast<std::size_t>(i)] = std::move(c);
    if (hooks.on_case_done) {
      const std::lock_guard<std::mutex> lock(mu);
      hooks.on_case_done();
    }
  };
  // Every process builds the same set, so an item travels as its range of case indices.
  RemoteItems remote;
  remote.task = [&](long w) {
    SectionWriter t("ETSK");
    t.pod(static_cast<std::int64_t>(items[static_cast<std::size_t>(w)].first));
    t.pod(static_cast<std::int64_t>(items[static_cast<std::size_t>(w)].second));
    return section_bytes(t);
  };
  remote.run = [&](const std::string& task, int worker) {
    SectionReader t = read_section_bytes(task, "ETSK");
    const long first = t.pod<std::int64_t>(), last = t.pod<std::int64_t>();
    t.finish();
    if (first < 0 || last > n || first >= last) t.corrupt("cases out of range");
    std::vector<std::pair<long, CaseResult>> out;
    run_item(first, last, worker, [&](long i, CaseResult&& c) { out.emplace_back(i, std::move(c)); });
    SectionWriter res("ERES");
    res.pod(static_cast<std::uint64_t>(out.size()));
    for (const auto& [i, c] : out) {
      res.pod(static_cast<std::int64_t>(i));
      detail::put(res, c);
    }
    return section_bytes(res);
  };
  remote.accept = [&](long w, const std::string& result) {
    const auto [first, last] = items[static_cast<std::size_t>(w)];
    SectionReader res = read_section_bytes(result, "ERES");
    if (res.count(8) != static_cast<std::uint64_t>(last - first)) res.corrupt("not the item's number of cases");
    for (long k = first; k < last; ++k) {
      const long i = res.pod<std::int64_t>();
      if (i < first || i >= last) res.corrupt("a case outside the item");
      done(i, detail::get_case(res));
    }
    res.finish();
  };
  distributed_for(n_items, popt, hooks.distributor, [&](long w, int worker) {
    const auto [first, last] = items[static_cast<std::size_t>(w)];
    run_item(first, last, worker, done);
  }, remote);
  rep.summary = summarize_evaluation(set, rep.results);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace saunter::analysis
