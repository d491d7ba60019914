// saunter continue: follow a gait over a slope interval by pseudo-arclength continuation, with its
// period doublings (and the cascade above them), folds, tori and the end of walking.
#include <memory>

#include "commands.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/app/continue_job.hpp"

namespace saunter::cli {

Command add_continue(CLI::App& app) {
  auto o = std::make_shared<app::ContinueOptions>();
  auto json = std::make_shared<bool>(false);
  add_model_flags(app, o->model);
  app.add_option("--slope-min", o->slope_min, "lower end of the slope interval [rad] (default per model)");
  app.add_option("--slope-max", o->slope_max, "upper end [rad]");
  app.add_option("--slope", o->slope, "start slope [rad] (default per model, clamped into the interval)");
  app.add_option("--guess", o->guess, "start guess v1,v2,... (default: the most stable gait a seeded search finds)");
  app.add_option("--period", o->period, "period of the start gait")->capture_default_str();
  app.add_option("--max-period", o->max_period, "switch branches at period doublings up to this period")
      ->capture_default_str();
  app.add_option("--seed", o->seed, "seed of the start search")->capture_default_str();
  app.add_option("--step", o->step, "initial arclength step")->capture_default_str();
  app.add_option("--controller", o->controller, saunter::analysis::controller_forms())->capture_default_str();
  app.add_option("--out", o->out, "branches CSV")->capture_default_str();
  app.add_option("--special", o->special, "special points CSV")->capture_default_str();
  app.add_flag("--one-direction", o->one_direction, "follow increasing slope only from the start");
  app.add_flag("--json", *json, "print one JSON document on stdout");
  return {[o, json] {
            const Session s(0, false, false);
            return finish(app::run_continue(*o, s.context()), *json);
          },
          {{"initial_step", "--step"}}};
}

}  // namespace saunter::cli
