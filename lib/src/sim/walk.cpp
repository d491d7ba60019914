#include "saunter/util/format.hpp"
#include "saunter/sim/walk.hpp"
#include "saunter/util/option_error.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace saunter {

void WalkOptions::validate(bool with_trajectory) const {
  require_option(steps >= 0, "steps", std::to_string(steps), "must be >= 0");
  if (with_trajectory)
    require_option(std::isfinite(sample_dt) && sample_dt > 0.0, "sample_dt", format_g(sample_dt), "must be finite and > 0");
}

namespace {

// Shifts one step's samples to walk time and position.
class StepSampler final : public TrajectorySink {
 public:
  StepSampler(const WalkerModel& m, WalkTrajectorySink* out) : m_(m), out_(out) {}
  void start(long step, double t0, double x0, const StateVector& start_state) {
    step_ = step, t0_ = t0, x0_ = x0, start_ = start_state;
  }
  void sample(double t, const StateVector& x, double u) override {
    SlopePoint hip = m_.hip_position(x, start_);
    hip.x += x0_;
    out_->row(step_, t0_ + t, x, hip, u);
  }

 private:
  const WalkerModel& m_;
  WalkTrajectorySink* out_;
  long step_ = 0;
  double t0_ = 0, x0_ = 0;
  StateVector start_;
};

}  // namespace

WalkResult walk(StepMap& map, const StateVector& s0, double slope, Controller& ctl,
                const WalkOptions& opt, WalkTrajectorySink* sink) {
  const Terrain flat;
  TerrainStream terrain(flat, slope);
  return walk(map, s0, terrain, ctl, opt, sink);
}

WalkResult walk(StepMap& map, const StateVector& s0, TerrainStream& terrain, Controller& ctl,
                const WalkOptions& opt, WalkTrajectorySink* sink) {
  opt.validate(sink != nullptr);
  const WalkerModel& m = map.model();
  double slope = terrain.next();  // step 1's (also checks the start when no step is asked)
  if (auto why = m.invalid_start(s0, slope)) throw std::invalid_argument("invalid start state: " + *why);
  WalkResult res;
  res.steps.reserve(static_cast<std::size_t>(opt.steps));
  StepSampler sampler(m, sink);
  Sampling sampling{opt.sample_dt, &sampler};
  StateVector x = m.section_to_state(s0, slope);
  double t = 0.0, xc = 0.0;
  for (long k = 1; k <= opt.steps; ++k) {
    if (opt.stop && opt.stop->load(std::memory_order_relaxed)) {
      res.stopped = true;
      break;
    }
    WalkStep ws;
    ws.step = k;
    ws.t_start = t;
    ws.x_contact = xc;
    if (k > 1) slope = terrain.next();
    ws.slope = slope;
    if (sink) sampler.start(k, t, xc, x);
    ws.result = map.step_from_state(x, slope, ctl, k - 1, sink ? &sampling : nullptr);
    const bool walked = ws.result.walked();
    t += ws.result.duration;
    xc += ws.result.step_length;
    if (walked) x = ws.result.post_impact;
    res.steps.push_back(std::move(ws));
    if (!walked) break;
  }
  return res;
}

}  // namespace saunter
