// saunter simulate: walk a model for N steps; per-step CSV, optional trajectory CSV, meta.json.
#include <memory>

#include "commands.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/app/simulate_job.hpp"

namespace saunter::cli {

Command add_simulate(CLI::App& app) {
  auto o = std::make_shared<app::SimulateOptions>();
  auto json = std::make_shared<bool>(false);
  add_model_flags(app, o->model);
  app.add_option("--slope", o->slope, "slope angle [rad] (default: that of the start state)");
  app.add_option("--init", o->init, "start: a | b (seed Table 3, with its slope) | v1,v2,... (section state) | default")
      ->capture_default_str();
  app.add_option("--steps", o->steps, "number of steps")->capture_default_str();
  app.add_option("--torque", o->torque, "constant hip torque U [N m] (same as --controller torque:U)");
  app.add_option("--controller", o->controller, saunter::analysis::controller_forms())->capture_default_str();
  app.add_option("--out", o->out, "per-step CSV")->capture_default_str();
  app.add_option("--trajectory", o->trajectory, "trajectory CSV sampled every --dt");
  app.add_option("--dt", o->dt, "trajectory sampling interval [s]")->capture_default_str();
  app.add_option("--convergence-tol", o->convergence_tol, "converged to a period-1 gait from the first step after which every max_i |s_{k+1} - s_k|_i stays below this")
      ->capture_default_str();
  app.add_flag("--json", *json, "print one JSON document on stdout instead of the summary");
  return {[o, json] {
            const Session s(0, false, false);
            return finish(app::run_simulate(*o, s.context()), *json);
          },
          {}};
}

}  // namespace saunter::cli
