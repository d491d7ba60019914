// saunter evaluate: a policy (or any controller) on the fixed evaluation set (docs/learning.md):
// per-case CSV + meta.json, and a summary of success by slope and from Table 3 states a and b.
#include <memory>

#include "commands.hpp"
#include "saunter/app/evaluate_job.hpp"

namespace saunter::cli {
namespace {

struct Flags {
  app::EvaluateOptions o;
  bool no_table3 = false, json = false;
  int threads = 0;
};

}  // namespace

Command add_evaluate(CLI::App& app) {
  auto f = std::make_shared<Flags>();
  app::EvaluateOptions& o = f->o;
  analysis::EvaluationSetOptions& set = o.set;
  add_model_flags(app, o.model);
  app.get_option("--model")->description("walker model (default: the policy's; arc-foot for a controller)");
  app.add_option("policy", o.policy, "policy JSON file (docs/policy-format.md); its model is used");
  app.add_option("--controller", o.controller, "evaluate this controller instead of a policy (docs/control.md)");
  app.add_option("--slope-min", set.slope_min, "lowest slope of the grid [rad]")->capture_default_str();
  app.add_option("--slope-max", set.slope_max, "highest slope of the grid [rad]")->capture_default_str();
  app.add_option("--slopes", set.slopes, "slopes on the grid")->capture_default_str();
  app.add_option("--per-slope", set.per_slope, "perturbed starts per slope")->capture_default_str();
  app.add_option("--perturbation", set.perturbation, "largest relative perturbation of each coordinate")
      ->capture_default_str();
  app.add_option("--seed", set.seed, "seed of the perturbed starts")->capture_default_str();
  app.add_option("--steps", set.steps, "steps walked per case")->capture_default_str();
  app.add_option("--convergence-tol", set.convergence_tol, "converged: max over the last --window steps of max_i |s_{k+1} - s_k|_i (section state) below this")
      ->capture_default_str();
  app.add_option("--window", set.window, "last steps over which the change must stay below the tolerance")
      ->capture_default_str();
  app.add_flag("--no-table3", f->no_table3, "leave out the Table 3 states a and b");
  app.add_option("--threads", f->threads, "threads (0: all cores)")->capture_default_str();
  app.add_option("--lanes", o.lanes,
                 "cases walked together on SIMD lanes (0: auto, the widest this processor runs; 1: one at a time, "
                 "the scalar reference); for arc-foot walkers under per-step controllers and policies")
      ->capture_default_str();
  app.add_option("--out", o.out, "CSV, one row per case (meta.json beside it)")->capture_default_str();
  app.add_flag("--json", f->json, "print one JSON document on stdout");
  return {[f] {
            f->o.set.include_table3 = !f->no_table3;
            const Session s(f->threads, false, false);
            return finish(app::run_evaluate(f->o, s.context()), f->json);
          },
          {{"policy", "evaluate"}}};
}

}  // namespace saunter::cli
