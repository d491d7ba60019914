#include "saunter/app/train_job.hpp"

#include "saunter/app/run_inputs.hpp"

#include <filesystem>
#include <iomanip>
#include <ostream>

#include "saunter/app/learning_setup.hpp"
#include "saunter/app/resumable_run.hpp"
#include "saunter/learn/replay_buffer.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/output_path.hpp"
#include "saunter/util/output_set.hpp"
#include "saunter/util/resources.hpp"

namespace saunter::app {

namespace {

void write_learning_curve(const std::string& path, const std::vector<learn::LogRow>& rows, const nlohmann::json& meta) {
  learning_curve_table(rows).write_csv(path);
  write_metadata_beside(path, meta, "learning_curve");
}

// The curve so far, rewritten after each evaluation for a user watching a long run. It is not the
// --log file: that is written with the policy, as one set, so a run that fails or is replaced
// (--force) part-way never leaves a new curve beside an earlier policy.
std::string live_curve_path(const std::string& log) { return log + ".partial"; }

}  // namespace

const OptionSpec<TrainOptions>& train_options_spec() {
  static const OptionSpec<TrainOptions> spec = [] {
    using O = TrainOptions;
    OptionSpec<O> s;
    s.include(training_options_spec(), [](O& o) -> TrainingSpec& { return o.training; });
    // A train() in a notebook or script is expected back within a minute, as the other calls; the
    // CLI's ten minutes are for a run started on purpose (docs/python.md, "Defaults").
    s.at("budget").default_in_python(std::string("1m"));
    s.add("out", &O::out, "best policy (saunter-policy JSON)").as(OptionRole::output);
    s.add("log", &O::log, "learning curve CSV (meta.json beside)");
    s.add("checkpoint", &O::checkpoint, "checkpoint file (default: <out>.ckpt)");
    s.add("force", &O::force, "replace an existing policy, curve and checkpoint instead of refusing");
    return s;
  }();
  return spec;
}

void TrainOptions::validate() const { (void)training.resolved(); }

namespace {

// The outputs, checked and locked before any work: their paths, that they differ, and that a fresh
// run does not replace a trained policy unless forced.
void check_train_outputs(const TrainOptions& o, const RunContext& ctx, TrainResult& r) {
  const std::vector<RunInput> inputs = run_inputs(train_options_spec(), o);
  check_output("out", o.out, inputs);
  check_output("log", o.log, inputs);
  if (ctx.writes()) r.lock_output("out", o.out);
  r.options = o;
  r.checkpoint = o.checkpoint.empty() ? o.out + ".ckpt" : o.checkpoint;
  r.resume_hint = ctx.resume_hint;
  check_output("checkpoint", r.checkpoint, inputs);
  check_distinct_outputs("out", o.out, "log", o.log);
  check_distinct_outputs("out", o.out, "checkpoint", r.checkpoint);
  check_distinct_outputs("log", o.log, "checkpoint", r.checkpoint);
  if (ctx.writes()) {
    if (!o.log.empty()) r.lock_output("log", o.log);
    r.lock_output("checkpoint", r.checkpoint);
  }
  // A training checkpoint is kept after the run too (a later run extends it with a larger budget).
  if (!ctx.writes()) {  // another MPI rank: rank 0 checks the files, and sends the units' state
  } else if (ctx.resume) {
    ResumableRun(ctx, "out", o.out, r.checkpoint, std::filesystem::exists(r.checkpoint));
  } else if (!o.force) {
    // A trained policy is hours of work: a fresh run never replaces one silently.
    for (const auto& [field, path] : {std::pair<std::string, std::string>{"out", o.out}, {"log", o.log},
                                      {"checkpoint", r.checkpoint}})
      if (std::filesystem::exists(path))
        throw OptionError(field, path,
                          "exists (a trained policy, its learning curve or its checkpoint); add {resume} to continue "
                          "that run or {force} to replace it");
  }
}

}  // namespace

TrainResult run_train(const TrainOptions& o, const RunContext& ctx) {
  // Asked first: from here on, the other MPI ranks may wait for rank 0 in the channel (for their
  // units' state), and must be told if rank 0's job ends before the run.
  MessageChannel* channel = ctx.distributor ? ctx.distributor->channel() : nullptr;
  const TrainingSpec spec = o.training.resolved();
  TrainResult r;
  check_train_outputs(o, ctx, r);

  // The replay allocates its whole capacity at once; the checkpoint holds what it stores.
  const int obs_dim = make_model(spec.model)->section_dim() + 1;
  const double replay = learn::ReplayBuffer::memory_bytes(obs_dim, 1, static_cast<double>(spec.trainer.replay.capacity));
  const std::string cap = std::to_string(spec.trainer.replay.capacity);
  require_memory("replay_capacity", cap, replay, "the replay buffer");
  require_disk("replay_capacity", cap, r.checkpoint, replay, "a checkpoint of a full replay buffer");
  require_memory("eval_slopes", std::to_string(spec.eval.slopes),
                 600.0 * 2 * (static_cast<double>(spec.eval.slopes) * spec.eval.per_slope + 2),
                 "the evaluation and validation sets");
  const LearningSetup setup(spec);
  learn::Trainer trainer(spec.trainer, [&](int) { return setup.make_env(); });
  const nlohmann::json params = spec.describe();
  trainer.set_identity(params.dump());
  if (channel && channel->processes() > 1) {
    trainer.set_channel(channel, ctx.threads);
    if (spec.trainer.threaded)
      ctx.note("saunter: note: across MPI ranks Ape-X runs lock-step (the learner on rank 0, the units on ranks 1-" +
               std::to_string(channel->processes() - 1) + "), as --lockstep would in one process");
  }
  if (ctx.writes()) {
    trainer.set_checkpoint(r.checkpoint);
    trainer.set_origin(ctx.command_line);
    if (ctx.resume) trainer.resume(r.checkpoint);
  }
  // A resumed run's policy and curve name the command that started the run (so they equal the
  // uninterrupted run's); the curve's meta.json also says which command resumed it.
  const std::string& origin = trainer.origin();

  r.evaluation_cases = static_cast<long>(setup.evaluation_set().cases.size());
  r.curve_meta = {{"command", "train"},
                  {"command_line", origin},
                  {"version", saunter_version()},
                  {"seed", spec.seed},
                  {"parameters", params},
                  {"evaluation_cases", r.evaluation_cases},
                  // not in the run's identity: lanes move an evaluation's numbers by rounding only
                  {"eval_lanes", spec.eval_lanes}};
  if (!spec.terrain.flat()) r.curve_meta["terrain"] = spec.terrain_json();  // flat: the meta.json of before
  if (ctx.resume) r.curve_meta["resumed_by"] = ctx.command_line;
  auto on_row = [&](const learn::LogRow& row) {
    learning_curve_table(trainer.result().log).write_csv(live_curve_path(o.log));  // the row is in the log already
    if (o.on_row) o.on_row(row);
  };
  r.result = trainer.run(setup.evaluator(), on_row, ctx.stop);
  if (!ctx.writes()) return r;  // the other ranks walked units; rank 0 scores and writes
  r.env_steps = trainer.env_steps();
  r.scores = score_training(setup, r.result, trainer.learner().actor());
  r.policy =
      setup.to_policy(r.result.best_actor, training_record(spec, r.result, r.scores, r.env_steps, origin));
  return r;
}

void TrainResult::write_files() const {
  write_learning_curve(options.log, result.log, curve_meta);
  policy.save(options.out);
  OutputSet::after_commit([this] {
    std::error_code ec;
    std::filesystem::remove(live_curve_path(options.log), ec);
  });
}

nlohmann::json TrainResult::json() const {
  return {{"algo", options.training.algo},
          {"seed", options.training.seed},
          {"stop_reason", result.stop_reason},
          {"updates", result.log.empty() ? 0L : result.log.back().updates},
          {"env_steps", env_steps},
          {"wall_time", result.log.empty() ? 0.0 : result.log.back().wall_time},
          {"best_updates", result.best_updates},
          {"best", {{"validation_success", scores.best_validation.success},
                    {"evaluation_success", scores.best_evaluation.success},
                    {"evaluation_walked", scores.best_evaluation.walked}}},
          {"final", {{"updates", scores.final_updates},
                     {"validation_success", scores.final_validation.success},
                     {"evaluation_success", scores.final_evaluation.success}}},
          {"evaluation_cases", evaluation_cases},
          {"out", options.out},
          {"log", options.log},
          {"checkpoint", checkpoint}};
}

void TrainResult::report(std::ostream& os) const {
  os << "trained " << options.training.algo << " (seed " << options.training.seed << "): " << result.stop_reason
     << " after " << (result.log.empty() ? 0L : result.log.back().updates) << " updates, " << env_steps << " steps, "
     << std::fixed << std::setprecision(1) << (result.log.empty() ? 0.0 : result.log.back().wall_time) << " s\n"
     << "best policy (" << result.best_updates << " updates, selected on the validation set: success "
     << std::setprecision(3) << scores.best_validation.success << "): on the " << evaluation_cases
     << " evaluation cases success " << scores.best_evaluation.success << ", walked " << scores.best_evaluation.walked
     << " -> " << options.out << "\n"
     << "final policy (" << scores.final_updates << " updates): validation success " << scores.final_validation.success
     << ", evaluation success " << scores.final_evaluation.success << "\n";
  os.unsetf(std::ios::floatfield);
}

std::string TrainResult::interruption() const {
  return "interrupted; the checkpoint " + checkpoint + " continues the run; to resume, run:\n  " + resume_hint;
}

}  // namespace saunter::app
