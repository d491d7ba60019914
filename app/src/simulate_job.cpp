#include "saunter/app/simulate_job.hpp"

#include "saunter/app/run_inputs.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "detail/vocabulary.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/app/common_options.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/sim/step_map.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/output_path.hpp"
#include "saunter/util/resources.hpp"

namespace saunter::app {
namespace {

class TrajectoryRecorder final : public WalkTrajectorySink {
 public:
  explicit TrajectoryRecorder(Trajectory& t) : t_(t) {}
  void row(long step, double t, const StateVector& x, SlopePoint hip, double u) override {
    t_.step.push_back(step);
    t_.t.push_back(t);
    t_.state.push_back(x);
    t_.hip_x.push_back(hip.x);
    t_.hip_y.push_back(hip.y);
    t_.u.push_back(u);
  }

 private:
  Trajectory& t_;
};

}  // namespace

const OptionSpec<SimulateOptions>& simulate_options_spec() {
  static const OptionSpec<SimulateOptions> spec = [] {
    using O = SimulateOptions;
    OptionSpec<O> s;
    s.include(model_options_spec(), [](O& o) -> ModelSpec& { return o.model; });
    s.add("slope", &O::slope, "slope angle (default: that of the start state)").in_unit("rad");
    s.add("init", &O::init, "start: a | b (seed Table 3, with its slope) | v1,v2,... (section state) | default");
    s.add("steps", &O::steps, "number of steps").at_least(0);
    s.add("torque", &O::torque, "constant hip torque U (same as {controller} torque:U)").in_unit("N m");
    s.add("controller", &O::controller, controller_help()).as(OptionRole::controller);
    s.add("out", &O::out, "per-step CSV").as(OptionRole::output);
    s.add("trajectory", &O::trajectory, "trajectory CSV sampled every {dt}");
    s.add("dt", &O::dt, "trajectory sampling interval").in_unit("s").above(0);
    s.add("convergence_tol", &O::convergence_tol,
          "converged to a period-1 gait from the first step after which every max_i |s_{k+1} - s_k|_i stays below "
          "this");
    s.include(terrain_options_spec(), [](O& o) -> TerrainSettings& { return o.terrain; });
    return s;
  }();
  return spec;
}

void SimulateOptions::validate() const {
  simulate_options_spec().check(*this);
  analysis::WalkSummaryOptions{convergence_tol}.validate();
  require_option(!torque || controller == "passive", "torque", "", "give {torque} or {controller}, not both");
  terrain.validate();
}

SimulateResult run_simulate(const SimulateOptions& o, const RunContext& ctx) {
  // Every input is checked before anything runs or is written.
  o.validate();
  const std::vector<RunInput> inputs = run_inputs(simulate_options_spec(), o);
  check_output("out", o.out, inputs);
  if (!o.trajectory.empty()) {
    check_output("trajectory", o.trajectory, inputs);
    check_distinct_outputs("out", o.out, "trajectory", o.trajectory);
  }
  SimulateResult r;
  r.lock_output("out", o.out);
  if (!o.trajectory.empty()) r.lock_output("trajectory", o.trajectory);
  r.options = o;
  r.model = o.model.make();
  const IntegratorOptions iopt = o.model.integrator_options();
  r.start = resolve_start(o.init, o.slope, *r.model);
  const std::string tspec = o.torque ? "torque:" + format_exact(*o.torque) : std::string();
  const Terrain terrain = o.terrain.make(r.start.slope);
  terrain.check_length(o.steps);
  const auto ctl = o.terrain.controller_view(
      analysis::make_closed_loop(o.torque ? tspec : o.controller, r.model, iopt, r.start.slope), terrain,
      r.start.slope);
  r.controller = ctl->name();
  analysis::WalkSummaryOptions sopt;
  sopt.convergence_tol = o.convergence_tol;
  sopt.validate();

  // Every step is kept (and written): refuse what cannot fit before walking.
  const double per_step = sizeof(WalkStep) + 8.0 * r.model->state_dim() * 4;
  require_memory("steps", std::to_string(o.steps), per_step * static_cast<double>(o.steps), "the walk's record");
  require_disk("steps", std::to_string(o.steps), o.out, 25.0 * (r.model->section_dim() + 10) * static_cast<double>(o.steps),
               "the per-step CSV");
  StepMap map(r.model, iopt);
  if (!o.trajectory.empty() && o.steps > 0) {
    // Samples per step from the first step's duration (one step walked ahead).
    auto probe = ctl->clone();
    const StepResult first = map.step(r.start.section, r.start.slope, *probe);
    const double rows = static_cast<double>(o.steps) * (std::max(first.duration, 1e-3) / o.dt + 1.0);
    const std::string dt = format_g(o.dt);
    require_memory("dt", dt, rows * (sizeof(StateVector) + 48.0), "a trajectory of about " + format_g(rows, 3) + " samples");
    require_disk("dt", dt, o.trajectory, rows * 25.0 * (r.model->state_dim() + 5), "the trajectory CSV");
  }
  WalkOptions wopt;
  wopt.steps = o.steps;
  wopt.sample_dt = o.dt;
  TrajectoryRecorder rec(r.trajectory);
  TerrainStream slopes(terrain, r.start.slope, o.terrain.terrain_seed, 0);
  r.walk = walk(map, r.start.section, slopes, *ctl, wopt, o.trajectory.empty() ? nullptr : &rec);
  r.summary = analysis::summarize_walk(r.walk, r.start.section, sopt);

  r.meta = make_run_metadata(ctx.command_line, *r.model, *ctl, iopt, std::nullopt);
  r.meta["command"] = "simulate";
  r.meta["slope"] = r.start.slope;
  r.meta["steps"] = o.steps;
  r.meta["initial_section"] = detail::to_vector(r.start.section);
  r.meta["initial_section_names"] = r.model->section_names();
  r.meta["initial_source"] = r.start.source;
  if (!o.terrain.flat()) r.meta["terrain"] = o.terrain.json(terrain);  // flat: the meta.json of before
  return r;
}

StateVector SimulateResult::last_section() const {
  StateVector last = start.section;
  for (const WalkStep& ws : walk.steps)
    if (ws.result.walked()) last = ws.result.section;
  return last;
}

ResultTable SimulateResult::steps_table() const {
  const WalkerModel& m = *model;
  std::vector<long> step{0};
  std::vector<double> t{0.0}, slope{start.slope}, period{0}, length{0}, loss{0}, work{0}, effort{0};
  std::vector<StateVector> s{start.section};
  std::vector<std::string> status{"start"}, reason{""};
  for (const WalkStep& ws : walk.steps) {
    const StepResult& r = ws.result;
    step.push_back(ws.step);
    t.push_back(ws.t_start + r.duration);
    slope.push_back(ws.slope);
    s.push_back(r.walked() ? r.section : m.state_to_section(r.pre_impact));
    period.push_back(r.duration);
    length.push_back(r.step_length);
    loss.push_back(r.energy_loss);
    work.push_back(r.work);
    effort.push_back(r.effort);
    status.emplace_back(r.walked() ? "walked" : "fell");
    reason.emplace_back(to_string(r.reason));
  }
  ResultTable c;
  c.add("step", std::move(step));
  c.add("t", std::move(t));
  c.add("slope", std::move(slope));
  c.add_states(m.section_names(), s);
  c.add("step_period", std::move(period));
  c.add("step_length", std::move(length));
  c.add("energy_loss", std::move(loss));
  c.add("work", std::move(work));
  c.add("effort", std::move(effort));
  c.add("status", std::move(status));
  c.add("fall_reason", std::move(reason));
  return c;
}

ResultTable SimulateResult::trajectory_table() const {
  ResultTable c;
  c.add("step", trajectory.step);
  c.add("t", trajectory.t);
  c.add_states(model->state_names(), trajectory.state);
  c.add("hip_x", trajectory.hip_x);
  c.add("hip_y", trajectory.hip_y);
  c.add("u", trajectory.u);
  return c;
}

void SimulateResult::write_files() const {
  // Both files are written before either is renamed into place.
  const ResultTable steps = steps_table(), traj = trajectory_table();
  if (options.trajectory.empty()) steps.write_csv(options.out);
  else ResultTable::write_csvs({{&steps, options.out}, {&traj, options.trajectory}});
  write_metadata_beside(options.out, meta, "steps");
  if (!options.trajectory.empty()) {
    nlohmann::json tm = meta;
    tm["sample_dt"] = options.dt;
    write_metadata_beside(options.trajectory, tm, "trajectory");
  }
}

nlohmann::json SimulateResult::json() const {
  const analysis::WalkSummary& s = summary;
  nlohmann::json j;
  j["model"] = model->name();
  j["slope"] = start.slope;
  j["controller"] = controller;
  j["steps_attempted"] = s.steps_attempted;
  j["steps_walked"] = s.steps_walked;
  j["status"] = s.fell ? "fell" : "walked";
  j["fall_reason"] = std::string(to_string(s.fall_reason));
  j["fall_step"] = s.fell ? nlohmann::json(s.fall_step) : nlohmann::json(nullptr);
  j["converged_at"] = s.converged_at ? nlohmann::json(*s.converged_at) : nlohmann::json(nullptr);
  j["final_step_change"] = s.final_step_change;
  j["mean_step_period"] = s.mean_step_period;
  j["mean_step_length"] = s.mean_step_length;
  j["distance"] = s.distance;
  j["duration"] = s.duration;
  j["final_section"] = detail::section_json(last_section(), model->section_names());
  if (meta.contains("terrain")) j["terrain"] = meta["terrain"];
  j["out"] = options.out;
  return j;
}

void SimulateResult::report(std::ostream& os) const {
  const analysis::WalkSummary& s = summary;
  os << "model " << model->name() << ", slope " << start.slope << " rad, controller " << controller
     << ", start: " << start.source << "\n";
  if (meta.contains("terrain"))
    os << "terrain " << meta["terrain"]["spec"].get<std::string>() << " (seed " << options.terrain.terrain_seed
       << ", preview " << options.terrain.preview << ")\n";
  if (s.fell)
    os << "fell at step " << s.fall_step << " (" << to_string(s.fall_reason) << ") after walking " << s.steps_walked
       << " steps\n";
  else
    os << "walked " << s.steps_walked << " of " << options.steps << " steps\n";
  if (s.converged_at)
    os << "converged to a period-1 gait after " << *s.converged_at << " steps (|s_k+1 - s_k| < "
       << options.convergence_tol << ")\n";
  else if (!s.fell && s.steps_walked >= 2)
    os << "not converged: last step changed the section state by " << s.final_step_change << "\n";
  if (s.steps_walked > 0) {
    os << std::setprecision(10) << "mean step period " << s.mean_step_period << " s, mean step length "
       << s.mean_step_length << " m, distance " << s.distance << " m\n";
    os << "last section state:";
    const auto names = model->section_names();
    const StateVector last = last_section();
    for (int i = 0; i < last.size(); ++i) os << " " << names[static_cast<std::size_t>(i)] << "=" << last[i];
    os << "\n";
  }
  os << "wrote " << options.out << (options.trajectory.empty() ? std::string() : " and " + options.trajectory) << "\n";
}

}  // namespace saunter::app
