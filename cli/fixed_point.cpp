// saunter fixed-point: period-k gaits at one slope, from a guess (Newton) or without one (search),
// with their Floquet multipliers and stability.
#include <memory>

#include "commands.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/app/fixed_point_job.hpp"

namespace saunter::cli {

Command add_fixed_point(CLI::App& app) {
  auto o = std::make_shared<app::FixedPointOptions>();
  auto json = std::make_shared<bool>(false);
  add_model_flags(app, o->model);
  app.add_option("--slope", o->slope, "slope [rad]")->required();
  app.add_option("--guess", o->guess, "initial guess v1,v2,... (section state); without it, a seeded search");
  app.add_option("--period", o->period, "period k of the gait (fixed point of P^k)")->capture_default_str();
  app.add_option("--starts", o->starts, "random starts of the search")->capture_default_str();
  app.add_option("--seed", o->seed, "seed of the search's start sampler")->capture_default_str();
  app.add_option("--tol", o->tolerance, "Newton tolerance on max|P^k(s) - s|")->capture_default_str();
  app.add_option("--controller", o->controller, saunter::analysis::controller_forms())->capture_default_str();
  app.add_option("--out", o->out, "CSV, one row per orbit point")->capture_default_str();
  app.add_flag("--json", *json, "print one JSON document on stdout");
  return {[o, json] {
            const Session s(0, false, true);
            return finish(app::run_fixed_point(*o, s.context()), *json);
          },
          {{"tolerance", "--tol"}}};
}

}  // namespace saunter::cli
