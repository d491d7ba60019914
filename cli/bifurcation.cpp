// saunter bifurcation: final-state (orbit) diagram over slope with the largest Lyapunov exponent;
// orbit CSV, optional per-slope summary CSV, meta.json; interruptible (Ctrl-C) and resumable.
#include <memory>

#include "commands.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/app/bifurcation_job.hpp"

namespace saunter::cli {
namespace {

struct Flags {
  app::BifurcationOptions o;
  int threads = 0;
  bool no_lyapunov = false, resume = false, json = false;
};

}  // namespace

Command add_bifurcation(CLI::App& app) {
  auto f = std::make_shared<Flags>();
  app::BifurcationOptions& o = f->o;
  add_model_flags(app, o.model);
  app.add_option("--slope-min", o.diagram.slope_min, "smallest slope [rad]")->required();
  app.add_option("--slope-max", o.diagram.slope_max, "largest slope [rad]")->required();
  app.add_option("--slopes", o.diagram.slope_count, "number of evenly spaced slopes, both ends included")->required();
  app.add_option("--transient", o.diagram.transient,
                 "steps dropped at least at each slope; the walk goes on until it settles on a cycle, up to "
                 "--transient-max")
      ->capture_default_str();
  app.add_option("--transient-max", o.diagram.transient_max,
                 "most steps dropped before the record (at most --transient: a fixed transient)")
      ->capture_default_str();
  app.add_option("--record", o.diagram.record, "steps recorded after the transient (M)")->capture_default_str();
  app.add_option("--init", o.init,
                 "start: default (each slope's period-1 gait, continued from the model's default start) | a | b "
                 "(seed Table 3) | v1,v2,... (section state)")
      ->capture_default_str();
  app.add_option("--mode", o.mode, "fixed (every slope from the start) | continue (from the previous slope)")
      ->capture_default_str();
  app.add_option("--threads", f->threads, "worker threads (0: all cores)")->capture_default_str();
  app.add_option("--lanes", o.diagram.lanes,
                 "fixed mode: slopes walked together on SIMD lanes (0: auto; 1: one at a time, the scalar "
                 "reference; passive arc-foot walkers only; the orbits are the same either way)")
      ->capture_default_str();
  app.add_option("--chunks", o.diagram.chunks,
                 "continue mode: contiguous slope chunks walked in parallel, each from its first slope's start")
      ->capture_default_str();
  app.add_flag("--no-lyapunov", f->no_lyapunov, "skip the Lyapunov exponent");
  app.add_option("--lyapunov-steps", o.diagram.lyapunov_steps,
                 "orbits that did not settle: most steps with Jacobians for the exponent and its uncertainty")
      ->capture_default_str();
  app.add_option("--cluster-tol", o.diagram.cluster_tol,
                 "max-norm distance below which two section states count as one point, and within which of a "
                 "stable cycle an orbit has settled")
      ->capture_default_str();
  app.add_option("--controller", o.controller, saunter::analysis::controller_forms())->capture_default_str();
  app.add_option("--out", o.out, "orbit CSV (one row per recorded step)")->capture_default_str();
  app.add_option("--summary", o.summary, "per-slope summary CSV");
  app.add_flag("--resume", f->resume, "continue an interrupted run from <out>.partial (same arguments)");
  app.add_flag("--json", f->json, "print one JSON document on stdout instead of the summary");
  return {[f] {
            f->o.diagram.lyapunov = !f->no_lyapunov;
            const Session s(f->threads, f->resume, true);
            return finish(app::run_bifurcation(f->o, s.context()), f->json);
          },
          {{"slope_count", "--slopes"}, {"start", "--init"}}};
}

}  // namespace saunter::cli
