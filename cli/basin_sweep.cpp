// saunter basin-sweep: basin size over slope. At each slope of a grid, a basin map (direct or cell
// mapping) over the same cells; CSV of the fraction of cells in each attractor's basin and in each
// other outcome, meta.json. Interruptible (Ctrl-C) and resumable by slope.
#include <memory>

#include "basin_flags.hpp"
#include "commands.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/app/basin_sweep_job.hpp"

namespace saunter::cli {
namespace {

struct Flags {
  app::BasinSweepJobOptions o;
  BasinFlags grid;
  bool resume = false, json = false;
};

}  // namespace

Command add_basin_sweep(CLI::App& app) {
  auto f = std::make_shared<Flags>();
  app::BasinSweepJobOptions& o = f->o;
  add_model_flags(app, o.model);
  f->grid.add_to(app, o.method, o.init);
  app.add_option("--slope-min", o.slope_min, "smallest slope [rad]")->required();
  app.add_option("--slope-max", o.slope_max, "largest slope [rad]")->required();
  app.add_option("--slopes", o.slope_count, "number of evenly spaced slopes, both ends included")->required();
  app.add_option("--branch-tol", o.branch_tol, "attractors of neighbouring slopes closer than this are one branch")
      ->capture_default_str();
  app.add_option("--controller", o.controller, saunter::analysis::controller_forms())->capture_default_str();
  app.add_option("--out", o.out, "basin-size CSV")->capture_default_str();
  app.add_flag("--resume", f->resume, "continue an interrupted run from <out>.partial (same arguments)");
  app.add_flag("--json", f->json, "print one JSON document on stdout instead of the summary");
  auto flags = BasinFlags::flag_of();
  flags["slope_count"] = "--slopes";
  return {[f] {
            f->o.grid = f->grid.grid();
            const Session s(f->grid.threads, f->resume, true);
            return finish(app::run_basin_sweep(f->o, s.context()), f->json);
          },
          flags};
}

}  // namespace saunter::cli
