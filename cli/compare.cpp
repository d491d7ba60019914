// saunter compare: closed loops side by side over a slope grid (the seed paper's comparison).
#include <memory>

#include "commands.hpp"
#include "saunter/app/compare_job.hpp"

namespace saunter::cli {
namespace {

struct Flags {
  app::CompareOptions o;
  std::vector<std::string> controllers;
  int threads = 0;
  bool json = false, resume = false;
};

}  // namespace

Command add_compare(CLI::App& app) {
  auto f = std::make_shared<Flags>();
  analysis::ComparisonOptions& c = f->o.comparison;
  add_model_flags(app, f->o.model);
  app.add_option("--controller", f->controllers, "a controller to compare (repeat the flag; default passive)");
  app.add_option("--slope-min", c.slope_min, "lowest slope [rad]")->capture_default_str();
  app.add_option("--slope-max", c.slope_max, "highest slope [rad]")->capture_default_str();
  app.add_option("--slopes", c.slopes, "number of slopes on the grid")->capture_default_str();
  app.add_option("--basin-cells", c.basin_cells, "cells per axis of the standard basin slice (0: skip)")->capture_default_str();
  app.add_option("--basin-steps", c.basin_steps, "steps per basin cell")->capture_default_str();
  app.add_option("--walk-steps", c.walk_steps, "steps from Table 3 states a and b and from the perturbed starts")
      ->capture_default_str();
  app.add_option("--effort-starts", c.effort_starts,
                 "perturbed starts per slope whose walks measure the effort (with Table 3 a and b)")
      ->capture_default_str();
  app.add_option("--perturbation", c.perturbation, "relative perturbation of those starts per coordinate")
      ->capture_default_str();
  app.add_option("--threads", f->threads, "threads: slopes at a time, or a lone slope's basin slice (0: all cores)")->capture_default_str();
  app.add_option("--seed", c.seed, "seed of the fixed-point searches")->capture_default_str();
  app.add_option("--out", f->o.out, "CSV, one row per controller and slope")->capture_default_str();
  app.add_flag("--resume", f->resume, "continue an interrupted run from <out>.partial (same arguments)");
  app.add_flag("--json", f->json, "print one JSON document on stdout");
  return {[f] {
            if (!f->controllers.empty()) f->o.comparison.controllers = f->controllers;
            const Session s(f->threads, f->resume, true);
            return finish(app::run_compare(f->o, s.context()), f->json);
          },
          {{"controllers", "--controller"}}};
}

}  // namespace saunter::cli
