// saunter evaluate: a policy (or any controller) on the fixed evaluation set (docs/learning.md):
// per-case CSV + meta.json, and a summary of success by slope and from Table 3 states a and b.
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/analysis/policy_evaluation.hpp"
#include "saunter/control/policy_controller.hpp"
#include "saunter/io/csv_writer.hpp"
#include "saunter/io/progress_reporter.hpp"
#include "saunter/io/run_metadata.hpp"

namespace saunter::cli {
namespace {

struct EvaluateArgs {
  ModelOptions model;
  std::string policy;
  std::string controller;
  analysis::EvaluationSetOptions set;
  bool no_table3 = false;
  int threads = 2;
  std::string out = "evaluation.csv";
  bool json = false;
  CLI::App* app = nullptr;
};

std::string percent(int n, int of) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(1) << (of ? 100.0 * n / of : 0.0) << "%";
  return os.str();
}

std::string describe_outcome(const analysis::Table3Outcome& t) {
  if (t.outcome == "converged") return "converged (settled from step " + std::to_string(t.converged_at) + ")";
  if (t.outcome == "walking") return "walked all steps without settling on a period-1 gait";
  return "fell at step " + std::to_string(t.steps_walked + 1) + " (" + t.outcome + ")";
}

int run_evaluate(EvaluateArgs& a) {
  if (a.policy.empty() == a.controller.empty())
    throw std::invalid_argument("evaluate: give a policy file or --controller SPEC (exactly one)");
  if (a.out.empty()) throw std::invalid_argument("--out: must name a file");
  if (a.threads < 0) throw std::invalid_argument("--threads: must be >= 0 (0: all cores), got " + std::to_string(a.threads));
  check_slope(a.set.slope_min);
  check_slope(a.set.slope_max);
  a.set.include_table3 = !a.no_table3;
  a.set.validate();

  ModelPtr model;
  std::unique_ptr<Controller> ctl;
  const IntegratorOptions iopt = a.model.integrator_options();
  if (!a.policy.empty()) {
    const std::string where = "policy file " + a.policy;
    auto net = std::make_shared<const PolicyNetwork>(PolicyNetwork::load(a.policy));
    if (a.app->get_option("--model")->count() > 0 && a.model.model != net->model)
      throw std::invalid_argument(where + ": made for model '" + net->model + "', not --model " + a.model.model);
    ModelOptions mo = a.model;
    mo.model = net->model;
    try {
      model = mo.make();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(where + ": " + e.what());
    }
    if (model->name() != net->model)
      throw std::invalid_argument(where + ": made for model '" + net->model + "', not '" + model->name() + "'");
    try {
      ctl = std::make_unique<PolicyController>(net, model->section_names(), "policy:" + a.policy);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(where + ": " + e.what());
    }
  } else {
    model = a.model.make();
    ctl = analysis::make_closed_loop(a.controller, model, iopt, std::nullopt);
  }

  const analysis::EvaluationSet set = analysis::build_evaluation_set(model, iopt, a.set);
  analysis::EvaluationReport rep;
  {
    ProgressReporter progress(static_cast<long>(set.cases.size()), "cases");
    analysis::EvaluationHooks hooks;
    hooks.on_case_done = [&] { progress.advance(); };
    rep = analysis::evaluate(set, *ctl, model, iopt, a.threads, hooks);
    progress.finish();
  }
  const analysis::EvaluationSummary& s = rep.summary;

  const auto names = model->section_names();
  std::vector<std::string> h{"case", "label", "table3", "slope"};
  for (const auto& n : names) h.push_back(n);
  for (const char* c : {"steps_walked", "outcome", "fall_reason", "converged", "converged_at", "final_step_change",
                        "window_step_change", "mean_abs_u", "mean_step_period", "success"})
    h.emplace_back(c);
  CsvWriter csv(a.out, h);
  for (std::size_t i = 0; i < set.cases.size(); ++i) {
    const analysis::EvaluationCase& c = set.cases[i];
    const analysis::CaseResult& r = rep.results[i];
    csv << static_cast<long>(i) << c.label << (c.table3 ? "true" : "false") << c.slope;
    for (int k = 0; k < c.start.size(); ++k) csv << c.start[k];
    csv << r.steps_walked << analysis::outcome(r) << std::string(to_string(r.fall_reason))
        << (r.converged ? "true" : "false") << r.converged_at << r.final_change << r.window_change << r.mean_abs_u
        << r.mean_step_period << (r.success() ? "true" : "false");
    csv.end_row();
  }
  csv.commit();

  nlohmann::json options{{"slope_min", a.set.slope_min}, {"slope_max", a.set.slope_max}, {"slopes", a.set.slopes},
                         {"per_slope", a.set.per_slope}, {"perturbation", a.set.perturbation},
                         {"steps", a.set.steps}, {"convergence_tol", a.set.convergence_tol},
                         {"window", a.set.window}, {"include_table3", a.set.include_table3}};
  nlohmann::json per_slope = nlohmann::json::array();
  for (const auto& p : s.per_slope)
    per_slope.push_back({{"slope", p.slope}, {"cases", p.cases}, {"successes", p.successes}, {"walked", p.walked},
                         {"success_rate", p.rate()}});
  nlohmann::json table3 = nlohmann::json::array();
  for (const auto& t : s.table3)
    table3.push_back({{"label", t.label}, {"slope", t.slope}, {"outcome", t.outcome}, {"steps_walked", t.steps_walked},
                      {"converged_at", t.converged_at}});
  nlohmann::json summary{{"cases", s.cases}, {"successes", s.successes}, {"success_rate", s.success_rate},
                         {"walked_rate", s.walked_rate}, {"converged_rate", s.converged_rate},
                         {"mean_converged_at", std::isfinite(s.mean_converged_at) ? nlohmann::json(s.mean_converged_at) : nlohmann::json()},
                         {"per_slope", per_slope}, {"table3", table3}};

  nlohmann::json meta = make_run_metadata(command_line(), *model, *ctl, iopt, a.set.seed);
  meta["command"] = "evaluate";
  if (!a.policy.empty()) meta["policy"] = a.policy;
  meta["evaluation_set"] = options;
  meta["evaluation_set"]["definition"] =
      "Table 3 states a and b at their slopes, then per grid slope per_slope starts: the passive period-1 gait "
      "of the slope (or of the nearest slope with one), each coordinate scaled by 1 + U(-p, p); success: walked "
      "all steps and max over the last `window` steps of max|s_{k+1} - s_k| < convergence_tol";
  meta["threads"] = a.threads;
  meta["summary"] = summary;
  write_metadata_beside(a.out, meta);

  if (a.json) {
    nlohmann::json j;
    j["model"] = model->name();
    j["controller"] = ctl->name();
    j["seed"] = a.set.seed;
    j["options"] = options;
    j["summary"] = summary;
    j["seconds"] = rep.seconds;
    j["out"] = a.out;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "evaluation of " << ctl->name() << " on " << model->name() << ": " << s.cases << " cases (";
  if (!s.table3.empty()) std::cout << "Table 3 a, b + ";
  std::cout << a.set.slopes << " slopes x " << a.set.per_slope << " starts within " << 100 * a.set.perturbation
            << "% of the passive gait, seed " << a.set.seed << "), " << a.set.steps << " steps each\n";
  std::cout << "success " << percent(s.successes, s.cases) << " (" << s.successes << "/" << s.cases
            << "); walked all steps " << percent(s.walked, s.cases) << "; converged among those "
            << percent(s.converged, s.walked);
  if (s.successes) std::cout << "; settled after " << std::setprecision(3) << s.mean_converged_at << " steps on average";
  std::cout << "\n";
  if (a.set.per_slope > 0) {
    std::cout << std::left << std::setw(10) << "slope" << std::setw(10) << "success" << "walked\n";
    for (const auto& p : s.per_slope) {
      std::ostringstream sl;
      sl << std::fixed << std::setprecision(4) << p.slope;
      std::cout << std::setw(10) << sl.str() << std::setw(10)
                << (std::to_string(p.successes) + "/" + std::to_string(p.cases)) << p.walked << "/" << p.cases << "\n";
    }
  }
  for (const auto& t : s.table3)
    std::cout << "Table 3 " << t.label << " (slope " << t.slope << "): " << describe_outcome(t) << "\n";
  std::ostringstream secs;
  secs << std::setprecision(3) << rep.seconds;
  std::cout << "wrote " << a.out << " (" << secs.str() << " s)\n";
  return 0;
}

}  // namespace

Action add_evaluate(CLI::App& app) {
  auto a = std::make_shared<EvaluateArgs>();
  a->app = &app;
  a->model.add_to(app);
  app.add_option("policy", a->policy, "policy JSON file (docs/policy-format.md); its model is used");
  app.add_option("--controller", a->controller, "evaluate this controller instead of a policy (docs/control.md)");
  app.add_option("--slope-min", a->set.slope_min, "lowest slope of the grid [rad]")->capture_default_str();
  app.add_option("--slope-max", a->set.slope_max, "highest slope of the grid [rad]")->capture_default_str();
  app.add_option("--slopes", a->set.slopes, "slopes on the grid")->capture_default_str();
  app.add_option("--per-slope", a->set.per_slope, "perturbed starts per slope")->capture_default_str();
  app.add_option("--perturbation", a->set.perturbation, "largest relative perturbation of each coordinate")->capture_default_str();
  app.add_option("--seed", a->set.seed, "seed of the perturbed starts")->capture_default_str();
  app.add_option("--steps", a->set.steps, "steps walked per case")->capture_default_str();
  app.add_option("--convergence-tol", a->set.convergence_tol, "max step-to-step change (max-norm) of a converged walk")
      ->capture_default_str();
  app.add_option("--window", a->set.window, "last steps over which the change must stay below the tolerance")
      ->capture_default_str();
  app.add_flag("--no-table3", a->no_table3, "leave out the Table 3 states a and b");
  app.add_option("--threads", a->threads, "threads (0: all cores)")->capture_default_str();
  app.add_option("--out", a->out, "CSV, one row per case (meta.json beside it)")->capture_default_str();
  app.add_flag("--json", a->json, "print one JSON document on stdout");
  return [a] { return run_evaluate(*a); };
}

}  // namespace saunter::cli
