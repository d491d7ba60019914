// The learning jobs: evaluate (a policy or controller on the evaluation set), train, learning_study.
#include <deque>
#include <mutex>

#include <pybind11/stl.h>

#include "jobs.hpp"
#include "saunter/app/evaluate_job.hpp"
#include "saunter/app/learning_study_job.hpp"
#include "saunter/app/train_job.hpp"

namespace saunter::python {
namespace {

py::object policy_object(const PolicyNetwork& p, const std::string& path) {
  auto net = std::make_shared<PolicyNetwork>(p);
  return py::module_::import("saunter").attr("Policy").attr("_from_network")(
      net, path.empty() ? py::object(py::none()) : py::object(py::str(path)));
}

py::dict score_dict(const learn::EvaluationScore& s) {
  py::dict d;
  d["success"] = s.success;
  d["walked"] = s.walked;
  d["converged"] = s.converged;
  return d;
}

py::dict log_row_dict(const learn::LogRow& r) {
  py::dict d;
  d["wall_time"] = r.wall_time;
  d["env_steps"] = r.env_steps;
  d["updates"] = r.updates;
  d["episodes"] = r.episodes;
  d["mean_return"] = r.mean_return;
  d["fall_rate"] = r.fall_rate;
  d["success_rate"] = r.score.success;
  d["walked_rate"] = r.score.walked;
  d["converged_rate"] = r.score.converged;
  d["critic_loss"] = r.critic_loss;
  d["mean_q"] = r.mean_q;
  d["param_sigma"] = r.param_sigma;
  return d;
}

py::object curve_table(const std::vector<learn::LogRow>& rows) {
  std::vector<double> wall, ret, fall, succ, walked, conv, loss, q, sigma;
  std::vector<long> steps, updates, episodes;
  for (const auto& r : rows) {
    wall.push_back(r.wall_time);
    steps.push_back(r.env_steps);
    updates.push_back(r.updates);
    episodes.push_back(r.episodes);
    ret.push_back(r.mean_return);
    fall.push_back(r.fall_rate);
    succ.push_back(r.score.success);
    walked.push_back(r.score.walked);
    conv.push_back(r.score.converged);
    loss.push_back(r.critic_loss);
    q.push_back(r.mean_q);
    sigma.push_back(r.param_sigma);
  }
  Columns c;
  c.add("wall_time", wall);
  c.add("env_steps", steps);
  c.add("updates", updates);
  c.add("episodes", episodes);
  c.add("mean_return", ret);
  c.add("fall_rate", fall);
  c.add("success_rate", succ);
  c.add("walked_rate", walked);
  c.add("converged_rate", conv);
  c.add("critic_loss", loss);
  c.add("mean_q", q);
  c.add("param_sigma", sigma);
  return c.table();
}

// ---- evaluate ---------------------------------------------------------------------------------

struct EvaluateCall {
  app::EvaluateOptions o;
  RunOptions run;
  bool no_table3 = false;
};

void init_evaluate(py::module_& m) {
  using S = EvaluateCall;
  auto t = std::make_shared<OptionTable<S>>();
  add_model_options(*t, [](S& s) -> app::ModelSpec& { return s.o.model; });
  t->add_custom(
      "policy",
      [](S& s, py::handle h) {
        if (h.is_none()) return;
        if (py::hasattr(h, "_policy_network") && py::hasattr(h, "path") && !h.attr("path").is_none())
          s.o.policy = py::str(h.attr("path")).cast<std::string>();
        else s.o.policy = Convert<std::string>::from(h, "policy");
      },
      [](const S&) { return py::none(); }, "policy JSON file (docs/policy-format.md) or a saunter.Policy; its model is used");
  add_controller_option<S>(*t, [](S& s) -> std::string& { return s.o.controller; });
  t->add("slope_min", [](S& s) -> double& { return s.o.set.slope_min; }, "lowest slope of the grid [rad]");
  t->add("slope_max", [](S& s) -> double& { return s.o.set.slope_max; }, "highest slope of the grid [rad]");
  t->add("slopes", [](S& s) -> int& { return s.o.set.slopes; }, "slopes on the grid");
  t->add("per_slope", [](S& s) -> int& { return s.o.set.per_slope; }, "perturbed starts per slope");
  t->add("perturbation", [](S& s) -> double& { return s.o.set.perturbation; },
         "largest relative perturbation of each coordinate");
  t->add("seed", [](S& s) -> std::uint64_t& { return s.o.set.seed; }, "seed of the perturbed starts");
  t->add("steps", [](S& s) -> long& { return s.o.set.steps; }, "steps walked per case");
  t->add("convergence_tol", [](S& s) -> double& { return s.o.set.convergence_tol; },
         "converged: max over the last `window` steps of max_i |s_{k+1} - s_k|_i below this");
  t->add("window", [](S& s) -> int& { return s.o.set.window; }, "last steps over which the change must stay below the tolerance");
  t->add("no_table3", [](S& s) -> bool& { return s.no_table3; }, "leave out the Table 3 states a and b");
  t->add("lanes", [](S& s) -> int& { return s.o.lanes; },
         "cases walked together on SIMD lanes (0: auto, 1: one at a time, the scalar reference)");
  add_out_option<S>(*t, [](S& s) -> std::string& { return s.o.out; }, "CSV, one row per case");
  add_run_options(*t, true, false);

  auto def = std::make_shared<JobDef<S, app::EvaluateResult>>();
  def->function = "evaluate";
  def->command = "evaluate";
  def->positional = {"policy"};
  def->paths = [](S& s, const ScratchDir* scratch) {
    s.o.set.include_table3 = !s.no_table3;
    if (scratch) s.o.out = scratch->file("evaluation.csv");
  };
  def->run = [](const S& s, const app::RunContext& ctx) { return app::run_evaluate(s.o, ctx); };
  def_job(m, def, t,
          "A policy (or any controller) on the fixed evaluation set (`saunter evaluate`): success by slope and "
          "from Table 3 states a and b. Returns an EvaluateResult: cases (the CSV's columns), summary, per_slope, "
          "table3.");

  using H = Held<app::EvaluateResult>;
  ResultClass<app::EvaluateResult>(m, "EvaluateResult")
      .def_property_readonly("model", [](const H& h) { return h.r.model->name(); })
      .def_property_readonly("controller", [](const H& h) { return h.r.controller; })
      .def_property_readonly("seconds", [](const H& h) { return h.r.report_data.seconds; })
      .def_property_readonly("summary", [](const H& h) { return to_python(h.r.summary_json()); },
                             "success_rate, walked_rate, converged_rate, per slope and Table 3 (the --json summary)")
      .def_property_readonly("success_rate", [](const H& h) { return h.r.report_data.summary.success_rate; })
      .def_property_readonly("per_slope", [](const H& h) {
        std::vector<double> slope, rate;
        std::vector<long> cases, successes, walked;
        for (const auto& p : h.r.report_data.summary.per_slope) {
          slope.push_back(p.slope);
          cases.push_back(p.cases);
          successes.push_back(p.successes);
          walked.push_back(p.walked);
          rate.push_back(p.rate());
        }
        Columns c;
        c.add("slope", slope);
        c.add("cases", cases);
        c.add("successes", successes);
        c.add("walked", walked);
        c.add("success_rate", rate);
        return c.table();
      }, "success of the perturbed cases per grid slope")
      .def_property_readonly("cases", [](const H& h) {
        std::vector<long> idx, steps, conv_at;
        std::vector<std::string> label, outcome, reason;
        std::vector<bool> table3, converged, success;
        std::vector<double> slope, fc, wc, u, period;
        std::vector<StateVector> start;
        for (std::size_t i = 0; i < h.r.set.cases.size(); ++i) {
          const auto& c = h.r.set.cases[i];
          const auto& x = h.r.report_data.results[i];
          idx.push_back(static_cast<long>(i));
          label.push_back(c.label);
          table3.push_back(c.table3);
          slope.push_back(c.slope);
          start.push_back(c.start);
          steps.push_back(x.steps_walked);
          outcome.push_back(analysis::outcome(x));
          reason.emplace_back(to_string(x.fall_reason));
          converged.push_back(x.converged);
          conv_at.push_back(x.converged_at);
          fc.push_back(x.final_change);
          wc.push_back(x.window_change);
          u.push_back(x.mean_abs_u);
          period.push_back(x.mean_step_period);
          success.push_back(x.success());
        }
        Columns c;
        c.add("case", idx);
        c.add("label", label);
        c.add("table3", table3);
        c.add("slope", slope);
        c.add_states(h.r.model->section_names(), start);
        c.add("steps_walked", steps);
        c.add("outcome", outcome);
        c.add("fall_reason", reason);
        c.add("converged", converged);
        c.add("converged_at", conv_at);
        c.add("final_step_change", fc);
        c.add("window_step_change", wc);
        c.add("mean_abs_u", u);
        c.add("mean_step_period", period);
        c.add("success", success);
        return c.table();
      }, "one row per case, the CSV's columns")
      .def("__repr__", [](const H& h) {
        const auto& s = h.r.report_data.summary;
        return "EvaluateResult(" + h.r.controller + " on " + std::to_string(s.cases) + " cases: success rate " +
               std::to_string(s.success_rate) + ")";
      });
}

// ---- train and learning-study -----------------------------------------------------------------

/// The training flags `train` and `learning_study` share (cli/training_flags.cpp).
template <class S>
void add_training_options(OptionTable<S>& t, std::function<app::TrainingSpec&(S&)> spec) {
  t.add("model", [spec](S& s) -> std::string& { return spec(s).model; }, "walker model (an actuated one)");
  t.add("algo", [spec](S& s) -> std::string& { return spec(s).algo; }, "ddpg or apex (Ape-X DPG)");
  t.add("actors", [spec](S& s) -> std::string& { return spec(s).actors; },
        "noise allocation: apex-2, apex-4 (apex default), apex-6, ddpg, or e.g. 'gaussian:2,ou:1,parameter:1'");
  t.add("per", [spec](S& s) -> std::string& { return spec(s).per; }, "prioritized replay: on | off");
  t.add("budget", [spec](S& s) -> std::string& { return spec(s).budget; }, "wall time (10m, 90s, 1.5h) or updates (20000-updates)");
  t.add("lockstep", [spec](S& s) -> bool& { return spec(s).lockstep; },
        "apex: units and learner in one thread, bit-identical for a seed");
  t.add("stop_at", [spec](S& s) -> double& { return spec(s).stop_at; },
        "stop once the evaluation success rate reaches this (0: the whole budget)");
  t.add("threads", [spec](S& s) -> int& { return spec(s).eval_threads; }, "threads of each evaluation (0: all cores)",
        {"eval_threads"});
  t.add("eval_lanes", [spec](S& s) -> int& { return spec(s).eval_lanes; },
        "evaluation cases walked together on SIMD lanes (0: auto, 1: one at a time, the scalar reference)");
  t.add("eval_every", [spec](S& s) -> long& { return spec(s).trainer.eval_every; }, "updates between evaluations");
  t.add("checkpoint_every", [spec](S& s) -> long& { return spec(s).trainer.checkpoint_every; },
        "updates between checkpoints (0: at the end only)");
  t.add("batch", [spec](S& s) -> int& { return spec(s).trainer.batch_size; }, "minibatch size", {"batch_size"});
  t.add("gamma", [spec](S& s) -> double& { return spec(s).trainer.gamma; }, "discount");
  t.add("n_step", [spec](S& s) -> int& { return spec(s).trainer.n_step; }, "n-step returns");
  t.add("warmup", [spec](S& s) -> long& { return spec(s).trainer.warmup; }, "transitions before the first update");
  t.add("replay_capacity", [spec](S& s) -> std::size_t& { return spec(s).trainer.replay.capacity; }, "replay capacity (FIFO)");
  t.add("alpha", [spec](S& s) -> double& { return spec(s).trainer.replay.alpha; }, "priority exponent");
  t.add("beta0", [spec](S& s) -> double& { return spec(s).trainer.beta0; }, "initial importance exponent (annealed to 1)");
  t.add("beta_updates", [spec](S& s) -> long& { return spec(s).trainer.beta_anneal_updates; },
        "updates over which beta reaches 1", {"beta_anneal_updates"});
  t.add("ratio", [spec](S& s) -> std::optional<double>& { return spec(s).ratio; },
        "learner updates per inserted transition (None: 1 ddpg, 0.25 apex)");
  t.add("unit_batch", [spec](S& s) -> std::optional<int>& { return spec(s).unit_batch; },
        "apex: steps a unit takes before sending (None: 16)");
  t.add("sync_every", [spec](S& s) -> std::optional<int>& { return spec(s).sync_every; },
        "apex: unit steps between parameter refreshes (None: 64)");
  t.add("unit_lanes", [spec](S& s) -> std::optional<int>& { return spec(s).unit_lanes; },
        "apex, lock-step and MPI runs: SIMD lanes the units walk on together (None: auto; 1: each alone)");
  t.add("actor_lr", [spec](S& s) -> double& { return spec(s).trainer.ddpg.actor_adam.learning_rate; }, "actor learning rate");
  t.add("critic_lr", [spec](S& s) -> double& { return spec(s).trainer.ddpg.critic_adam.learning_rate; },
        "critic learning rate");
  t.add("tau", [spec](S& s) -> double& { return spec(s).trainer.ddpg.tau; }, "soft target update rate");
  t.add("hard_update", [spec](S& s) -> int& { return spec(s).trainer.ddpg.hard_update_every; },
        "copy targets every K updates instead (0: soft)", {"hard_update_every"});
  t.add("hidden", [spec](S& s) -> std::vector<int>& { return spec(s).trainer.ddpg.actor_hidden; },
        "hidden layer sizes of both networks", {"actor_hidden"});
  t.add("noise_sigma", [spec](S& s) -> double& { return spec(s).trainer.units.front().sigma; },
        "Gaussian std / OU diffusion (normalised action units)");
  t.add("param_target", [spec](S& s) -> double& { return spec(s).trainer.units.front().param_target; },
        "parameter noise: target action distance");
  t.add("u_max", [spec](S& s) -> double& { return spec(s).env.u_max; }, "torque bound [N m]");
  t.add("train_slope_min", [spec](S& s) -> double& { return spec(s).env.slope_min; }, "training slopes, lower end [rad]");
  t.add("train_slope_max", [spec](S& s) -> double& { return spec(s).env.slope_max; }, "training slopes, upper end [rad]");
  t.add("episode_steps", [spec](S& s) -> int& { return spec(s).env.max_steps; }, "episode bound");
  t.add("perturbation", [spec](S& s) -> double& { return spec(s).env.perturbation; },
        "relative start perturbation per coordinate");
  t.add("alive_bonus", [spec](S& s) -> double& { return spec(s).env.reward.alive_bonus; }, "reward per walked step");
  t.add("convergence_weight", [spec](S& s) -> double& { return spec(s).env.reward.convergence_weight; },
        "weight of the step-to-step change");
  t.add("torque_weight", [spec](S& s) -> double& { return spec(s).env.reward.torque_weight; }, "weight of (u/u_max)^2");
  t.add("fall_penalty", [spec](S& s) -> double& { return spec(s).env.reward.fall_penalty; }, "penalty of a fall");
  t.add("eval_slopes", [spec](S& s) -> int& { return spec(s).eval.slopes; }, "evaluation slopes over the training range");
  t.add("eval_per_slope", [spec](S& s) -> int& { return spec(s).eval.per_slope; }, "evaluation starts per slope");
  t.add("eval_seed", [spec](S& s) -> std::uint64_t& { return spec(s).eval.seed; },
        "seed of the evaluation starts (fixed; not the run seed)");
  t.add("validation_seed", [spec](S& s) -> std::uint64_t& { return spec(s).validation_seed; },
        "seed of the validation starts, on which the best policy is selected");
  t.add("eval_perturbation", [spec](S& s) -> double& { return spec(s).eval.perturbation; },
        "relative perturbation of the evaluation starts");
}

struct TrainCall {
  app::TrainOptions o;
  RunOptions run;
  py::object on_row = py::none();
  // Learning-curve rows from the learner's thread, passed to on_row on the calling thread.
  struct Rows {
    std::mutex mu;
    std::deque<learn::LogRow> rows;
  };
  std::shared_ptr<Rows> pending = std::make_shared<Rows>();
};

void init_train(py::module_& m) {
  using S = TrainCall;
  auto t = std::make_shared<OptionTable<S>>();
  add_training_options<S>(*t, [](S& s) -> app::TrainingSpec& { return s.o.training; });
  t->add("seed", [](S& s) -> std::uint64_t& { return s.o.training.seed; }, "run seed (every random stream derives from it)");
  add_out_option<S>(*t, [](S& s) -> std::string& { return s.o.out; }, "best policy (saunter-policy JSON)");
  t->add("log", [](S& s) -> std::string& { return s.o.log; }, "learning curve CSV");
  t->add("checkpoint", [](S& s) -> std::string& { return s.o.checkpoint; }, "checkpoint file ('': <out>.ckpt)");
  t->add("force", [](S& s) -> bool& { return s.o.force; }, "replace an existing policy, curve and checkpoint");
  t->add_custom(
      "on_row",
      [](S& s, py::handle h) {
        if (!h.is_none() && !PyCallable_Check(h.ptr()))
          raise_option_error("on_row", detail::describe(h), "must be a function on_row(row: dict)");
        s.on_row = py::reinterpret_borrow<py::object>(h);
      },
      [](const S&) { return py::none(); }, "on_row(row): each learning-curve row as a dict, after each evaluation");
  add_run_options(*t, false, true);

  auto def = std::make_shared<JobDef<S, app::TrainResult>>();
  def->function = "train";
  def->command = "train";
  def->positional = {};
  def->paths = [](S& s, const ScratchDir* scratch) {
    if (scratch) {
      s.o.out = scratch->file("policy.json");
      s.o.log = scratch->file("curve.csv");
      s.o.checkpoint.clear();
    }
    if (!s.on_row.is_none()) {
      auto pending = s.pending;
      s.o.on_row = [pending](const learn::LogRow& r) {
        std::lock_guard lock(pending->mu);
        pending->rows.push_back(r);
      };
      py::object f = s.on_row;
      s.run.poll = [pending, f] {
        std::deque<learn::LogRow> rows;
        {
          std::lock_guard lock(pending->mu);
          rows.swap(pending->rows);
        }
        for (const auto& r : rows) f(log_row_dict(r));
      };
    }
  };
  def->run = [](const S& s, const app::RunContext& ctx) { return app::run_train(s.o, ctx); };
  def_job(m, def, t,
          "Train a hip-torque policy: DDPG with prioritized replay, or Ape-X DPG (`saunter train`). Returns a "
          "TrainResult: policy (the best, a saunter.Policy), curve (the learning curve), scores. Ctrl-C stops "
          "cleanly; with out= the best policy so far and the curve are written and a checkpoint is left that "
          "resume=True continues.");

  using H = Held<app::TrainResult>;
  ResultClass<app::TrainResult>(m, "TrainResult")
      .def_property_readonly("policy", [](const H& h) {
        return policy_object(h.r.policy, h.written ? h.r.options.out : std::string());
      }, "the best policy (selected on the validation set), a saunter.Policy")
      .def_property_readonly("curve", [](const H& h) { return curve_table(h.r.result.log); },
                             "the learning curve, the curve CSV's columns")
      .def_property_readonly("scores", [](const H& h) {
        py::dict d;
        d["best_validation"] = score_dict(h.r.scores.best_validation);
        d["best_evaluation"] = score_dict(h.r.scores.best_evaluation);
        d["final_validation"] = score_dict(h.r.scores.final_validation);
        d["final_evaluation"] = score_dict(h.r.scores.final_evaluation);
        d["best_updates"] = h.r.scores.best_updates;
        d["final_updates"] = h.r.scores.final_updates;
        return d;
      }, "the best and the final policy on the validation and the evaluation set")
      .def_property_readonly("stop_reason", [](const H& h) { return h.r.result.stop_reason; })
      .def_property_readonly("env_steps", [](const H& h) { return h.r.env_steps; })
      .def_property_readonly("checkpoint", [](const H& h) -> py::object {
        return h.written ? py::object(py::str(h.r.checkpoint)) : py::object(py::none());
      })
      .def("__repr__", [](const H& h) {
        return "TrainResult(" + h.r.options.training.algo + ", seed " + std::to_string(h.r.options.training.seed) +
               ": " + h.r.result.stop_reason + ", best evaluation success " +
               std::to_string(h.r.scores.best_evaluation.success) + ")";
      });
}

struct LearningStudyCall {
  app::LearningStudyOptions o;
  RunOptions run;
};

void init_learning_study(py::module_& m) {
  using S = LearningStudyCall;
  auto t = std::make_shared<OptionTable<S>>();
  add_training_options<S>(*t, [](S& s) -> app::TrainingSpec& { return s.o.training; });
  t->add("presets", [](S& s) -> std::vector<std::string>& { return s.o.presets; },
         "noise allocations: ddpg, apex-2, apex-4, apex-6 or custom lists");
  t->add("seeds", [](S& s) -> int& { return s.o.seeds; }, "seeds per preset");
  t->add("first_seed", [](S& s) -> std::uint64_t& { return s.o.first_seed; }, "seeds are first_seed, first_seed + 1, ...");
  t->add("threshold", [](S& s) -> double& { return s.o.threshold; }, "success rate that counts as learned");
  t->add("full_budget", [](S& s) -> bool& { return s.o.full_budget; }, "keep training after the threshold");
  add_out_option<S>(*t, [](S& s) -> std::string& { return s.o.out; },
                    "output directory (summary.csv, curves.csv, runs/; finished runs there are kept and resumed)");
  add_run_options(*t, false, false);

  auto def = std::make_shared<JobDef<S, app::LearningStudyResult>>();
  def->function = "learning_study";
  def->command = "learning-study";
  def->positional = {};
  def->paths = [](S& s, const ScratchDir* scratch) {
    if (scratch) s.o.out = scratch->file("learning-study");
  };
  def->run = [](const S& s, const app::RunContext& ctx) { return app::run_learning_study(s.o, ctx); };
  def_job(m, def, t,
          "The seed's Table 2 study (`saunter learning-study`): each noise allocation for several seeds, time to "
          "learn. Returns a LearningStudyResult: runs (the summary CSV's columns) and curves.");

  using H = Held<app::LearningStudyResult>;
  ResultClass<app::LearningStudyResult>(m, "LearningStudyResult")
      .def_property_readonly("runs", [](const H& h) {
        std::vector<std::string> preset;
        std::vector<long> seed, reached;
        std::vector<double> ttt, utt, stt, bv, be, fv, fe, wall, upd, steps, paper;
        for (const auto& x : h.r.runs) {
          preset.push_back(x.preset);
          seed.push_back(static_cast<long>(x.seed));
          reached.push_back(x.reached ? 1 : 0);
          ttt.push_back(x.time_to_threshold);
          utt.push_back(x.updates_to_threshold);
          stt.push_back(x.steps_to_threshold);
          bv.push_back(x.best_validation);
          be.push_back(x.best_evaluation);
          fv.push_back(x.final_validation);
          fe.push_back(x.final_evaluation);
          wall.push_back(x.wall_time);
          upd.push_back(x.updates);
          steps.push_back(x.env_steps);
          paper.push_back(app::paper_hours(x.preset));
        }
        Columns c;
        c.add("preset", preset);
        c.add("seed", seed);
        c.add("reached", reached);
        c.add("time_to_threshold", ttt);
        c.add("updates_to_threshold", utt);
        c.add("steps_to_threshold", stt);
        c.add("best_validation_success", bv);
        c.add("best_evaluation_success", be);
        c.add("final_validation_success", fv);
        c.add("final_evaluation_success", fe);
        c.add("wall_time", wall);
        c.add("updates", upd);
        c.add("env_steps", steps);
        c.add("paper_hours", paper);
        return c.table();
      }, "one row per finished run")
      .def_property_readonly("curves", [](const H& h) {
        py::dict d;
        for (const auto& x : h.r.runs) d[py::str(x.preset + ":" + std::to_string(x.seed))] = curve_table(x.curve);
        return d;
      }, "'preset:seed' -> that run's learning curve")
      .def("__repr__", [](const H& h) {
        return "LearningStudyResult(" + std::to_string(h.r.runs.size()) + " runs" +
               (h.r.interrupted ? ", interrupted" : "") + ")";
      });
}

}  // namespace

void init_learning_jobs(py::module_& m) {
  init_evaluate(m);
  init_train(m);
  init_learning_study(m);
}

}  // namespace saunter::python
