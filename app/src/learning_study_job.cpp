#include "saunter/app/learning_study_job.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <mutex>
#include <optional>
#include <ostream>
#include <utility>

#include "saunter/app/learning_setup.hpp"
#include "saunter/app/learning_statistics.hpp"
#include "saunter/app/progress_sink.hpp"
#include "saunter/app/training_task.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/io/sealed_json.hpp"
#include "saunter/util/atomic_file.hpp"
#include "saunter/util/item_distributor.hpp"
#include "saunter/util/section_bytes.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/output_path.hpp"

namespace saunter::app {
namespace {

namespace fs = std::filesystem;

std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

// The training spec of run k of `preset`, resolved (and so validated).
TrainingSpec run_spec(const LearningStudyOptions& o, const std::string& preset, int k) {
  TrainingSpec f = o.training;
  f.seed = o.first_seed + static_cast<std::uint64_t>(k);
  f.algo = preset == "ddpg" ? "ddpg" : "apex";
  f.actors = preset == "ddpg" ? "" : preset;
  f.lockstep = o.training.lockstep && preset != "ddpg";  // DDPG is always one thread
  f.stop_at = o.full_budget ? 0.0 : o.threshold;
  return f.resolved();
}

nlohmann::json to_json(const StudyRun& r, const std::string& identity) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json curve = nlohmann::json::array();
  for (const auto& row : r.curve)
    curve.push_back({row.wall_time, row.env_steps, row.updates, row.score.success, row.score.walked, row.score.converged,
                     num(row.mean_return), row.fall_rate, row.param_sigma, num(row.critic_loss), num(row.mean_q),
                     num(row.actor_grad_norm), num(row.critic_grad_norm), num(row.mean_abs_td)});
  nlohmann::json j = {{"identity", identity},
          {"preset", r.preset},
          {"seed", r.seed},
          {"reached", r.reached},
          {"time_to_threshold", num(r.time_to_threshold)},
          {"updates_to_threshold", num(r.updates_to_threshold)},
          {"steps_to_threshold", num(r.steps_to_threshold)},
          {"best_validation_success", num(r.best_validation)},
          {"best_evaluation_success", num(r.best_evaluation)},
          {"final_validation_success", num(r.final_validation)},
          {"final_evaluation_success", num(r.final_evaluation)},
          {"wall_time", num(r.wall_time)},
          {"updates", num(r.updates)},
          {"env_steps", num(r.env_steps)},
          {"curve", curve}};
  // Counts, not the estimate (an MFPT without falls is infinite, which JSON cannot hold).
  if (r.final_passage)
    j["final_passage"] = {{"walks", r.final_passage->walks}, {"falls", r.final_passage->falls},
                          {"exposure", r.final_passage->exposure}};
  return j;
}

StudyRun from_json(const nlohmann::json& j) {
  auto num = [&](const char* k) { return j.at(k).is_null() ? NAN : j.at(k).get<double>(); };
  StudyRun r;
  r.preset = j.at("preset").get<std::string>();
  r.seed = j.at("seed").get<std::uint64_t>();
  r.reached = j.at("reached").get<bool>();
  r.time_to_threshold = num("time_to_threshold");
  r.updates_to_threshold = num("updates_to_threshold");
  r.steps_to_threshold = num("steps_to_threshold");
  r.best_validation = num("best_validation_success");
  r.best_evaluation = num("best_evaluation_success");
  r.final_validation = num("final_validation_success");
  r.final_evaluation = num("final_evaluation_success");
  r.wall_time = num("wall_time");
  r.updates = num("updates");
  r.env_steps = num("env_steps");
  if (j.contains("final_passage")) {
    const nlohmann::json& p = j.at("final_passage");
    r.final_passage = analysis::estimate_first_passage(p.at("falls").get<long>(), p.at("exposure").get<double>());
    r.final_passage->walks = p.at("walks").get<long>();
  }
  for (const auto& c : j.at("curve")) {
    learn::LogRow row;
    row.wall_time = c[0].get<double>();
    row.env_steps = c[1].get<long>();
    row.updates = c[2].get<long>();
    row.score.success = c[3].get<double>();
    row.score.walked = c[4].get<double>();
    row.score.converged = c[5].get<double>();
    row.mean_return = c[6].is_null() ? NAN : c[6].get<double>();
    row.fall_rate = c[7].get<double>();
    row.param_sigma = c[8].get<double>();
    // The learner's diagnostics (entries 9-13) came with the actor step of 2e-5; a run file of an
    // earlier saunter has the nine entries before them, and its diagnostics are unknown (NaN).
    if (c.size() != 9 && c.size() != 14)
      throw std::invalid_argument("a curve row has " + std::to_string(c.size()) + " entries; expected 14 (or 9)");
    double* diag[] = {&row.critic_loss, &row.mean_q, &row.actor_grad_norm, &row.critic_grad_norm, &row.mean_abs_td};
    for (std::size_t k = 0; k < 5; ++k) *diag[k] = c.size() == 14 && !c[9 + k].is_null() ? c[9 + k].get<double>() : NAN;
    r.curve.push_back(row);
  }
  return r;
}

// The final policy's MFPT is scored on rough ground only: on flat ground a trained gait does not fall.
bool scores_mfpt(const LearningStudyOptions& o) { return !o.training.terrain.flat() && o.mfpt_walks > 0; }

// Each preset names a noise allocation the trainer knows.
void check_presets(const LearningStudyOptions& o) {
  for (const auto& p : o.presets) check_preset(p, "presets");
}

struct PlannedRun {
  std::string preset, name, identity;
  TrainingSpec spec;
};

// The runs in the order of the study (preset by preset, seed by seed): the items of one loop,
// shared over MPI ranks when there are several (each rank trains whole runs, one at a time).
// Resolving every run's spec here checks every flag before the folder is made.
std::vector<PlannedRun> plan_runs(const LearningStudyOptions& o) {
  std::vector<PlannedRun> plan;
  for (const std::string& preset : o.presets)
    for (int k = 0; k < o.seeds; ++k) {
      const TrainingSpec f = run_spec(o, preset, k);
      // The budget is part of a run's identity: a run made with another budget is not reused, so
      // that what summary.meta.json says was run is what was run.
      std::string identity = f.describe().dump() + " budget=" + f.budget +
                             " threshold=" + std::to_string(o.threshold) + (o.full_budget ? " full" : "");
      if (scores_mfpt(o))
        identity += " mfpt=" + std::to_string(o.mfpt_walks) + "x" + std::to_string(o.mfpt_steps) + "@" +
                    format_g(o.mfpt_slope_or_default());
      plan.push_back({preset, preset + "-seed" + std::to_string(f.seed), identity, f});
    }
  return plan;
}

// The first row of the curve at the threshold, and the totals of the last row.
void mark_progress(StudyRun& run, const std::vector<learn::LogRow>& log, double threshold) {
  for (const auto& row : log)
    if (row.score.success >= threshold) {
      run.reached = true;
      run.time_to_threshold = row.wall_time;
      run.updates_to_threshold = static_cast<double>(row.updates);
      run.steps_to_threshold = static_cast<double>(row.env_steps);
      break;
    }
  if (!log.empty()) {
    run.wall_time = log.back().wall_time;
    run.updates = static_cast<double>(log.back().updates);
    run.env_steps = static_cast<double>(log.back().env_steps);
  }
}

// The runs of one study: those finished before (kept), and the others trained, locally or on
// other MPI ranks, each written by the writing process as it finishes.
struct StudyRuns {
  using Output = std::optional<std::pair<std::string, std::string>>;  // result document, policy file

  const LearningStudyOptions& o;
  const RunContext& ctx;
  const std::vector<PlannedRun>& plan;
  const fs::path& runs_dir;
  ScopedProgress& progress;
  std::vector<std::optional<StudyRun>> done = std::vector<std::optional<StudyRun>>(plan.size());
  std::vector<long> todo{};
  std::mutex mu{};  // keep() runs for a local run and for one from another rank at the same time

  // Reuses each run finished before; the others are to do.
  void keep_finished() {
    for (std::size_t k = 0; k < plan.size(); ++k) {
      const fs::path result = runs_dir / (plan[k].name + ".json");
      if (ctx.writes() && fs::exists(result)) {
        done[k] = read_finished(k, result);
        ctx.note(plan[k].name + ": done before, kept");
        progress.advance();
      } else {
        todo.push_back(static_cast<long>(k));
      }
    }
  }

  // A finished run is reused as it is: its record is sealed, so an edited or damaged one is
  // refused rather than reported.
  StudyRun read_finished(std::size_t k, const fs::path& result) const {
    nlohmann::json j;
    StudyRun kept;
    try {
      j = read_sealed_json(result);
      if (!j.contains("identity") || !j.at("identity").is_string()) throw std::invalid_argument("no identity");
      kept = from_json(j);
    } catch (const std::exception& e) {
      throw std::invalid_argument("learning-study: run record " + result.string() + " is corrupt (" +
                                  first_line(e.what()) + "); delete it to rerun that run");
    }
    if (j.at("identity").get<std::string>() != plan[k].identity)
      throw OptionError("out", o.out, "holds runs made with other flags; use another {out} or the same flags");
    return kept;
  }

  // Trains run k: its result document and its policy file as text, or nothing if stopped. Only
  // the writing process keeps a training checkpoint (another rank's run starts again if stopped).
  Output train(std::size_t k) const {
    const PlannedRun& p = plan[k];
    const TrainingSpec& f = p.spec;
    const fs::path ckpt = runs_dir / (p.name + ".ckpt");
    const LearningSetup setup(f);
    learn::Trainer trainer(f.trainer, [&](int) { return setup.make_env(); });
    trainer.set_identity(p.identity);
    if (ctx.writes()) {
      trainer.set_checkpoint(ckpt);
      if (fs::exists(ckpt)) {
        trainer.resume(ckpt);
        ctx.note(p.name + ": resuming from its checkpoint");
      }
    }
    ctx.note(p.name + ": training (" + f.budget + " budget, threshold " + format_g(o.threshold, 6) + ")");
    const learn::TrainingResult res = trainer.run(setup.evaluator(), {}, ctx.stop);
    if (res.interrupted) return std::nullopt;
    StudyRun run;
    run.preset = p.preset;
    run.seed = f.seed;
    run.curve = res.log;
    mark_progress(run, res.log, o.threshold);
    const TrainingScores sc = score_training(setup, res, trainer.learner().actor());
    run.best_validation = sc.best_validation.success;
    run.best_evaluation = sc.best_evaluation.success;
    run.final_validation = sc.final_validation.success;
    run.final_evaluation = sc.final_evaluation.success;
    if (scores_mfpt(o))
      run.final_passage =
          setup.first_passage(trainer.learner().actor(), o.mfpt_slope_or_default(), o.mfpt_walks, o.mfpt_steps);
    PolicyNetwork policy =
        setup.to_policy(res.best_actor, training_record(f, res, sc, trainer.env_steps(), ctx.command_line));
    policy.validate();
    nlohmann::json record = to_json(run, p.identity);
    seal_json(record);
    return std::make_pair(record.dump(1) + "\n", policy.to_json().dump(1) + "\n");
  }

  // Written by the writing process whichever rank trained the run: the policy, then the result
  // document that marks the run finished.
  void keep(std::size_t k, const std::string& result, const std::string& policy) {
    const PlannedRun& p = plan[k];
    write_file_atomically(runs_dir / (p.name + ".policy.json"), policy);
    write_file_atomically(runs_dir / (p.name + ".json"), result);
    fs::remove(runs_dir / (p.name + ".ckpt"));
    done[k] = from_json(nlohmann::json::parse(result));
    const StudyRun& x = *done[k];
    ctx.note(p.name + ": " + (x.reached ? "reached the threshold" : "did not reach the threshold") +
             ", best validation success " + format_g(x.best_validation, 6) + ", on the evaluation set " +
             format_g(x.best_evaluation, 6));
    progress.advance();
  }

  // A run handed to another rank: its id there, its output back here in an LRES section.
  RemoteItems remote_items() {
    RemoteItems remote;
    remote.task = id_task("LTSK", [this](long i) { return todo[static_cast<std::size_t>(i)]; });
    remote.run = [this](const std::string& task, int) {
      const long k = read_id_task(task, "LTSK", static_cast<long>(plan.size()), "run");
      const Output out = train(static_cast<std::size_t>(k));
      SectionWriter res("LRES");
      res.flag(out.has_value());
      res.string(out ? out->first : std::string());
      res.string(out ? out->second : std::string());
      return section_bytes(res);
    };
    remote.accept = [this](long i, const std::string& bytes) {
      SectionReader res = read_section_bytes(bytes, "LRES");
      const bool finished = res.flag();
      const std::string result = res.string(), policy = res.string();
      res.finish();
      std::lock_guard<std::mutex> lock(mu);
      if (finished) keep(static_cast<std::size_t>(todo[static_cast<std::size_t>(i)]), result, policy);
    };
    return remote;
  }

  // The runs to do, one at a time on each process.
  void train_the_rest() {
    const ParallelOptions one_at_a_time{1, ctx.stop};
    distributed_for(static_cast<long>(todo.size()), one_at_a_time, ctx.distributor, [this](long i, int) {
      const auto k = static_cast<std::size_t>(todo[static_cast<std::size_t>(i)]);
      const Output out = train(k);
      std::lock_guard<std::mutex> lock(mu);
      if (out) keep(k, out->first, out->second);
    }, remote_items());
  }
};

}  // namespace

void check_preset(const std::string& preset, const std::string& field) {
  try {
    learn::unit_allocation(preset);
  } catch (const std::invalid_argument&) {
    // "ddpg,apex-4": two named allocations where one custom list was expected.
    const bool names = preset.find(',') != std::string::npos && preset.find(':') == std::string::npos;
    throw OptionError(field, "'" + preset + "'",
                      std::string("expected ddpg, apex-2, apex-4, apex-6 or a list like gaussian:2,ou:1,parameter:1") +
                          (names ? " (several allocations are separate words: ddpg apex-4)" : ""));
  }
}

double paper_hours(const std::string& preset) {
  if (preset == "ddpg") return 6.4;
  if (preset == "apex-2") return 4.2;
  if (preset == "apex-4") return 4.2;
  if (preset == "apex-6") return 4.3;
  return NAN;
}

const OptionSpec<LearningStudyOptions>& learning_study_options_spec() {
  static const OptionSpec<LearningStudyOptions> spec = [] {
    using O = LearningStudyOptions;
    OptionSpec<O> s;
    // The task sets the threshold too; each run has its own algo, actors, seed and stop_at.
    s.add_access<std::string>(
         "task", [](const O& o) { return o.training.task; },
         [](O& o, std::string v) {
           if (const TrainingTask* k = set_training_task(o.training, std::move(v))) o.threshold = k->threshold;
         },
         training_task_help(true))
        .one_of(training_task_names())
        .applied_first();
    s.include(training_options_spec(), [](O& o) -> TrainingSpec& { return o.training; },
              {"task", "algo", "actors", "seed", "stop_at"});
    s.add("presets", &O::presets, "noise allocations: ddpg, apex-2, apex-4, apex-6 or custom lists")
        .repeatable()
        .split_at(' ');
    s.add("seeds", &O::seeds, "seeds per preset").in(1, 100);
    s.add("first_seed", &O::first_seed, "seeds are {first_seed}, {first_seed} + 1, ...");
    s.add("threshold", &O::threshold, "success rate that counts as learned").in(0, 1);
    s.at("threshold").bounds.min_open = true;
    s.add("full_budget", &O::full_budget, "keep training after the threshold (final success over the whole budget)");
    s.add("mfpt_walks", &O::mfpt_walks,
          "rough ground: walks that score the final policy's mean first-passage time, from the gait at the middle "
          "training slope")
        .at_least(0)
        .note("0: not scored");
    s.add("mfpt_steps", &O::mfpt_steps, "rough ground: step cap of each of those walks").at_least(1);
    s.add("mfpt_slope", &O::mfpt_slope,
          "rough ground: those walks start on the passive gait nearest this slope (default: three quarters up the "
          "training slopes)")
        .in_unit("rad");
    s.add("statistic", &O::statistic, "aggregate over seeds, reported with its bootstrap interval")
        .one_of({"iqm", "median"});
    s.add("bootstrap", &O::bootstrap, "bootstrap resamples per confidence interval").at_least(1000);
    s.add("stats_seed", &O::stats_seed, "seed of the bootstrap and permutation draws (the runs keep theirs)");
    s.add_access<bool>(
         "no_intervals", [](const O& o) { return !o.intervals; }, [](O& o, bool v) { o.intervals = !v; },
         "report the aggregates alone, without intervals or verdicts (allows {seeds} 1)")
        .also("intervals");
    s.add("out", &O::out, "output directory (summary.csv, curves.csv, runs/; finished runs there are kept and resumed)")
        .as(OptionRole::output);
    return s;
  }();
  return spec;
}

void LearningStudyOptions::validate() const {
  learning_study_options_spec().check(*this);
  require_option(!presets.empty(), "presets", "", "give at least one noise allocation");
  require_option(!intervals || seeds >= 2, "seeds", std::to_string(seeds),
                 "must be at least 2 for confidence intervals (or give {intervals})");
  if (mfpt_slope)
    require_option(*mfpt_slope >= training.env.slope_min && *mfpt_slope <= training.env.slope_max, "mfpt_slope",
                   format_g(*mfpt_slope), "must be within the training slopes [" + format_g(training.env.slope_min) + ", " +
                       format_g(training.env.slope_max) + "] ({train_slope_min}, {train_slope_max})");
}

double LearningStudyOptions::mfpt_slope_or_default() const {
  return mfpt_slope.value_or(training.env.slope_min + 0.75 * (training.env.slope_max - training.env.slope_min));
}

LearningStudyResult run_learning_study(const LearningStudyOptions& o, const RunContext& ctx) {
  o.validate();
  check_presets(o);
  require_option(!o.out.empty(), "out", "", "must name a directory");

  LearningStudyResult r;
  r.options = o;
  const std::vector<PlannedRun> plan = plan_runs(o);
  const fs::path dir(o.out), runs_dir = dir / "runs";
  if (ctx.writes()) {  // the other MPI ranks write nothing
    check_output_directory("out", o.out);
    r.lock_output("out", o.out);
    fs::create_directories(runs_dir);
  }
  ScopedProgress progress(ctx.progress, static_cast<long>(plan.size()), "runs");
  StudyRuns runs{o, ctx, plan, runs_dir, progress};
  runs.keep_finished();
  runs.train_the_rest();
  for (const auto& x : runs.done) {
    if (x) r.runs.push_back(*x);
    else r.interrupted = true;
  }
  r.meta = {{"command", "learning-study"},
            {"command_line", ctx.command_line},
            {"version", saunter_version()},
            {"seed", o.first_seed},
            {"parameters",
             {{"presets", o.presets},
              {"seeds", o.seeds},
              {"threshold", o.threshold},
              {"full_budget", o.full_budget},
              {"statistic", o.statistic},
              {"bootstrap", o.bootstrap},
              {"stats_seed", o.stats_seed},
              {"intervals", o.intervals},
              {"training", o.training.describe()}}}};
  if (scores_mfpt(o))
    r.meta["parameters"]["final_mfpt"] = {{"walks", o.mfpt_walks},
                                          {"max_steps", o.mfpt_steps},
                                          {"slope", o.mfpt_slope_or_default()},
                                          {"start", "the passive period-1 gait nearest the slope"},
                                          {"terrain_seed", o.training.terrain.terrain_seed}};
  r.statistics = std::make_shared<const LearningStatistics>(learning_statistics(r.runs, o, ctx.threads));
  return r;
}

void LearningStudyResult::write_files() const {
  const fs::path dir(options.out);
  const ResultTable curves = curves_table(), summary = summary_table(), stats = statistics_table(),
                    comparisons = comparisons_table(), profiles = profiles_table(), bands = curve_statistics_table();
  std::vector<std::pair<const ResultTable*, fs::path>> files{{&curves, dir / "curves.csv"},
                                                             {&summary, dir / "summary.csv"},
                                                             {&stats, dir / "statistics.csv"},
                                                             {&profiles, dir / "profiles.csv"},
                                                             {&bands, dir / "curve_statistics.csv"}};
  if (options.intervals) files.push_back({&comparisons, dir / "comparisons.csv"});
  ResultTable::write_csvs(files);
  write_metadata_beside(dir / "curves.csv", meta, "study_curves");
  write_metadata_beside(dir / "summary.csv", meta, "study_summary");
  write_metadata_beside(dir / "statistics.csv", meta, "study_statistics");
  write_metadata_beside(dir / "profiles.csv", meta, "study_profiles");
  write_metadata_beside(dir / "curve_statistics.csv", meta, "study_curve_statistics");
  // comparisons.csv has no figure; summary.meta.json records its options.
}

ResultTable LearningStudyResult::profiles_table() const {
  return statistics ? statistics->profiles_table() : LearningStatistics{}.profiles_table();
}

ResultTable LearningStudyResult::curve_statistics_table() const {
  return statistics ? statistics->curve_table() : LearningStatistics{}.curve_table();
}

ResultTable LearningStudyResult::statistics_table() const {
  return statistics ? statistics->aggregates_table() : LearningStatistics{}.aggregates_table();
}

ResultTable LearningStudyResult::comparisons_table() const {
  return statistics ? statistics->comparisons_table() : LearningStatistics{}.comparisons_table();
}

nlohmann::json LearningStudyResult::json() const {
  nlohmann::json j = nlohmann::json::array();
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  for (const auto& x : runs)
    j.push_back({{"preset", x.preset},
                 {"seed", x.seed},
                 {"reached", x.reached},
                 {"time_to_threshold", num(x.time_to_threshold)},
                 {"updates_to_threshold", num(x.updates_to_threshold)},
                 {"best_validation_success", num(x.best_validation)},
                 {"best_evaluation_success", num(x.best_evaluation)},
                 {"final_validation_success", num(x.final_validation)},
                 {"final_evaluation_success", num(x.final_evaluation)}});
  return {{"runs", j},
          {"statistics", statistics ? statistics->json() : nlohmann::json(nullptr)},
          {"out", options.out},
          {"complete", complete()}};
}

namespace {

// The table of aggregates: one row per preset, each measure's aggregate with its interval.
void report_aggregates(std::ostream& os, const LearningStudyResult& r) {
  const LearningStatistics& st = *r.statistics;
  const std::string agg = st.statistic + (st.intervals ? " [95%]" : "");
  // The measures the statistics have (the final MFPT on rough ground only), each's column head.
  const std::map<std::string, std::string> heads{{"updates_to_threshold", "updates: "},
                                                 {"steps_to_threshold", "env. steps: "},
                                                 {"time_to_threshold", "wall time [s]: "},
                                                 {"best_evaluation_success", "best (eval. set): "},
                                                 {"final_mfpt", "final MFPT [steps]: "}};
  std::vector<const LearningMeasure*> shown;
  for (const auto& m : learning_measures())
    if (!r.options.presets.empty() && st.aggregate(r.options.presets.front(), m.name)) shown.push_back(&m);
  os << std::left << std::setw(9) << "preset" << std::setw(5) << "runs" << std::setw(8) << "reached";
  for (const LearningMeasure* m : shown) os << std::setw(st.intervals ? 32 : 18) << (heads.at(m->name) + agg) << ' ';
  os << "paper [h]\n";
  for (const std::string& preset : r.options.presets) {
    const PresetAggregate* first = st.aggregate(preset, learning_measures().front().name);
    os << std::setw(9) << preset << std::setw(5) << (first ? first->runs : 0) << std::setw(8)
       << (first ? first->reached : 0);
    for (const LearningMeasure* m : shown) {
      const PresetAggregate* a = st.aggregate(preset, m->name);
      // Counts in full (a budget of 10^5 updates has 6 digits); success, seconds and steps to 3.
      const int digits = m->name == "updates_to_threshold" || m->name == "steps_to_threshold" ? 9 : 3;
      os << std::setw(st.intervals ? 32 : 18) << (a ? with_interval(a->value, digits) : std::string("-")) << ' ';
    }
    os << format_g(paper_hours(preset), 2) << "\n";
  }
}

// Each preset against the baseline, measure by measure: P, its interval, the permutation p, the verdict.
void report_comparisons(std::ostream& os, const LearningStudyResult& r) {
  const LearningStatistics& st = *r.statistics;
  if (st.comparisons.empty()) return;
  os << "against " << st.comparisons.front().baseline
     << ": P = probability that a run of the preset does better (reaches the threshold sooner, or scores higher), "
        "95% bootstrap interval, permutation p-value; the verdict is for \"the preset does better\"\n";
  for (const auto& c : st.comparisons) {
    std::string label;
    for (const auto& m : learning_measures())
      if (m.name == c.measure) label = m.label;
    os << "  " << c.preset << ", " << label << ": P " << with_interval(c.improvement, 3) << ", p "
       << format_g(c.p_value, 2) << ": " << verdict_text(c) << "\n";
  }
}

}  // namespace

void LearningStudyResult::report(std::ostream& os) const {
  const fs::path dir(options.out);
  if (statistics) {
    os << "over " << options.seeds << (options.seeds == 1 ? " seed" : " seeds")
       << " per preset; a run that never reached " << format_g(options.threshold, 3)
       << " is censored (slower than every run that did)\n";
    report_aggregates(os, *this);
    report_comparisons(os, *this);
  }
  os << "wrote " << (dir / "summary.csv").string() << ", " << (dir / "statistics.csv").string()
     << (options.intervals ? ", " + (dir / "comparisons.csv").string() : std::string()) << ", "
     << (dir / "profiles.csv").string() << ", " << (dir / "curve_statistics.csv").string() << " and "
     << (dir / "curves.csv").string() << "\n";
}

}  // namespace saunter::app
