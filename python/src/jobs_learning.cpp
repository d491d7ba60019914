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

// A learning-curve row as on_row gives it: the curve table's columns, one value each.
py::dict log_row_dict(const learn::LogRow& r) { return row_of(app::learning_curve_table({r}), 0); }

py::object curve_table(const std::vector<learn::LogRow>& rows) { return table_of(app::learning_curve_table(rows)); }

// ---- evaluate ---------------------------------------------------------------------------------

struct EvaluateCall {
  app::EvaluateOptions o;
  RunOptions run;
};

void init_evaluate(py::module_& m) {
  using S = EvaluateCall;
  auto t = std::make_shared<OptionTable<S>>();
  add_spec_options<S, app::EvaluateOptions>(*t, app::evaluate_options_spec(), [](S& s) -> app::EvaluateOptions& { return s.o; });
  add_run_options(*t, true, false);

  auto def = std::make_shared<JobDef<S, app::EvaluateResult>>();
  def->function = "evaluate";
  def->command = "evaluate";
  def->positional = {"policy"};
  def->paths = [](S& s, const ScratchDir* scratch) {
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
        return table_of(h.r.table());
      }, "one row per case, the CSV's columns")
      .def("__repr__", [](const H& h) {
        const auto& s = h.r.report_data.summary;
        return "EvaluateResult(" + h.r.controller + " on " + std::to_string(s.cases) + " cases: success rate " +
               std::to_string(s.success_rate) + ")";
      });
}

// ---- train and learning-study -----------------------------------------------------------------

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
  add_spec_options<S, app::TrainOptions>(*t, app::train_options_spec(), [](S& s) -> app::TrainOptions& { return s.o; });
  t->add_custom(
      "on_row",
      [](S& s, py::handle h) {
        if (!h.is_none() && !PyCallable_Check(h.ptr()))
          raise_option_error("on_row", detail::describe(h), "must be a function on_row(row: dict)");
        s.on_row = py::reinterpret_borrow<py::object>(h);
      },
      [](const S&) { return py::none(); }, "on_row(row): each learning-curve row as a dict, after each evaluation");
  t->annotate("on_row", "Callable[[dict[str, Any]], object]");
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
  add_spec_options<S, app::LearningStudyOptions>(*t, app::learning_study_options_spec(),
                                                 [](S& s) -> app::LearningStudyOptions& { return s.o; });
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
          "learn. Returns a LearningStudyResult: runs (the summary CSV's columns), curves, statistics and comparisons.");

  using H = Held<app::LearningStudyResult>;
  ResultClass<app::LearningStudyResult>(m, "LearningStudyResult")
      .def_property_readonly("runs", [](const H& h) { return table_of(h.r.summary_table()); },
                             "one row per finished run, the summary CSV's columns")
      .def_property_readonly("curves", [](const H& h) {
        py::dict d;
        for (const auto& x : h.r.runs) d[py::str(x.preset + ":" + std::to_string(x.seed))] = curve_table(x.curve);
        return d;
      }, "'preset:seed' -> that run's learning curve")
      .def_property_readonly("statistics", [](const H& h) { return table_of(h.r.statistics_table()); },
                             "per preset and measure: the aggregate over seeds and its interval (statistics.csv)")
      .def_property_readonly("comparisons", [](const H& h) { return table_of(h.r.comparisons_table()); },
                             "each preset against the baseline: P(does better), interval, p-value, verdict "
                             "(comparisons.csv)")
      .def_property_readonly("profiles", [](const H& h) { return table_of(h.r.profiles_table()); },
                             "performance profiles: per preset and measure, the fraction of runs above each "
                             "threshold with its bootstrap band (profiles.csv)")
      .def_property_readonly("curve_statistics", [](const H& h) { return table_of(h.r.curve_statistics_table()); },
                             "the learning curve over seeds: per preset and evaluation, the aggregate success and "
                             "its interval (curve_statistics.csv)")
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
