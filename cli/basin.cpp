// saunter basin: a basin-of-attraction map over a slice (or box) of the section state, by direct
// simulation of every cell or by simple / generalized cell mapping; cell CSV, attractor CSV,
// meta.json, PNG image. The direct method is interruptible (Ctrl-C) and resumable by rows.
#include <memory>

#include "basin_flags.hpp"
#include "commands.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/app/basin_job.hpp"

namespace saunter::cli {
namespace {

struct Flags {
  app::BasinOptions o;
  BasinFlags grid;
  bool resume = false, json = false;
};

}  // namespace

Command add_basin(CLI::App& app) {
  auto f = std::make_shared<Flags>();
  app::BasinOptions& o = f->o;
  add_model_flags(app, o.model);
  f->grid.add_to(app, o.method, o.init);
  app.add_option("--slope", o.slope, "slope [rad] (default: the --init state's; required with --init v1,...)");
  app.add_flag("--polish", o.polish, "move the base to the period-1 gait found by Newton from --init");
  app.add_option("--controller", o.controller, saunter::analysis::controller_forms())->capture_default_str();
  app.add_option("--out", o.out, "cell CSV (one row per cell)")->capture_default_str();
  app.add_option("--attractors", o.attractors, "attractor CSV (default: <out stem>_attractors.csv)");
  app.add_option("--png", o.png, "image of the map (default: <out stem>.png)");
  app.add_flag("--no-png", o.no_png, "write no image");
  app.add_option("--pixel", o.pixel, "image pixels per cell (0: at least 400 pixels a side)")->capture_default_str();
  app.add_flag("--resume", f->resume, "direct method: continue an interrupted run from <out>.partial (same arguments)");
  app.add_flag("--json", f->json, "print one JSON document on stdout instead of the summary");
  return {[f] {
            f->o.grid = f->grid.grid();
            const Session s(f->grid.threads, f->resume, true);
            return finish(app::run_basin(f->o, s.context()), f->json);
          },
          BasinFlags::flag_of()};
}

}  // namespace saunter::cli
