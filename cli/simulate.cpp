// saunter simulate: walk a model for N steps; per-step CSV, optional trajectory CSV, meta.json.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "saunter/analysis/walk_summary.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/control/make_controller.hpp"
#include "saunter/io/csv_writer.hpp"
#include "saunter/util/parse_number.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/sim/walk.hpp"

namespace saunter::cli {
namespace {

struct SimulateArgs {
  ModelOptions model;
  std::optional<double> slope;
  std::string init = "default";
  long steps = 10;
  std::optional<double> torque;
  std::string controller = "passive";
  std::string out = "steps.csv";
  std::string trajectory;
  double dt = 0.01;
  double convergence_tol = 1e-8;
  bool json = false;
};

class TrajectoryCsv final : public WalkTrajectorySink {
 public:
  TrajectoryCsv(const std::string& path, const WalkerModel& m) : csv_(path, header(m)) {}
  void row(long step, double t, const StateVector& x, SlopePoint hip, double u) override {
    csv_ << step << t;
    for (int i = 0; i < x.size(); ++i) csv_ << x[i];
    csv_ << hip.x << hip.y << u;
    csv_.end_row();
  }
  void commit() { csv_.commit(); }

 private:
  static std::vector<std::string> header(const WalkerModel& m) {
    std::vector<std::string> h{"step", "t"};
    for (const auto& n : m.state_names()) h.push_back(n);
    for (const char* n : {"hip_x", "hip_y", "u"}) h.emplace_back(n);
    return h;
  }
  CsvWriter csv_;
};

void write_steps(const std::string& path, const WalkerModel& m, const StateVector& s0, double slope,
                 const WalkResult& w) {
  std::vector<std::string> h{"step", "t", "slope"};
  for (const auto& n : m.section_names()) h.push_back(n);
  for (const char* n : {"step_period", "step_length", "energy_loss", "work", "effort", "status", "fall_reason"})
    h.emplace_back(n);
  CsvWriter csv(path, h);
  csv << 0L << 0.0 << slope;
  for (int i = 0; i < s0.size(); ++i) csv << s0[i];
  csv << 0.0 << 0.0 << 0.0 << 0.0 << 0.0 << "start" << "";
  csv.end_row();
  for (const WalkStep& ws : w.steps) {
    const StepResult& r = ws.result;
    const StateVector s = r.walked() ? r.section : m.state_to_section(r.pre_impact);
    csv << ws.step << ws.t_start + r.duration << slope;
    for (int i = 0; i < s.size(); ++i) csv << s[i];
    csv << r.duration << r.step_length << r.energy_loss << r.work << r.effort
        << (r.walked() ? "walked" : "fell") << std::string(to_string(r.reason));
    csv.end_row();
  }
  csv.commit();
}

int run_simulate(const SimulateArgs& a) {
  // Validate every input before anything runs or is written.
  if (a.steps < 0) throw std::invalid_argument("--steps " + std::to_string(a.steps) + ": must be >= 0");
  if (!(std::isfinite(a.dt) && a.dt > 0.0)) throw std::invalid_argument("--dt: must be finite and > 0");
  if (a.out.empty()) throw std::invalid_argument("--out: must name a file");
  if (a.torque && a.controller != "passive")
    throw std::invalid_argument("--torque and --controller: give one of them");
  const ModelPtr model = a.model.make();
  const IntegratorOptions iopt = a.model.integrator_options();
  const StartState start = resolve_start(a.init, a.slope, *model);
  const StateVector& s0 = start.section;
  const double slope = start.slope;
  const std::string& source = start.source;
  std::ostringstream tspec;
  tspec.precision(17);
  if (a.torque) tspec << "torque:" << *a.torque;
  const std::unique_ptr<Controller> ctl = analysis::make_closed_loop(a.torque ? tspec.str() : a.controller, model, iopt, slope);
  analysis::WalkSummaryOptions sopt;
  sopt.convergence_tol = a.convergence_tol;
  sopt.validate();

  StepMap map(model, iopt);
  WalkOptions wopt;
  wopt.steps = a.steps;
  wopt.sample_dt = a.dt;
  std::unique_ptr<TrajectoryCsv> traj;
  if (!a.trajectory.empty()) traj = std::make_unique<TrajectoryCsv>(a.trajectory, *model);
  const WalkResult w = walk(map, s0, slope, *ctl, wopt, traj.get());
  const analysis::WalkSummary sum = analysis::summarize_walk(w, s0, sopt);

  nlohmann::json meta = make_run_metadata(command_line(), *model, *ctl, iopt, std::nullopt);
  meta["command"] = "simulate";
  meta["slope"] = slope;
  meta["steps"] = a.steps;
  meta["initial_section"] = std::vector<double>(s0.data(), s0.data() + s0.size());
  meta["initial_section_names"] = model->section_names();
  meta["initial_source"] = source;
  write_steps(a.out, *model, s0, slope, w);
  write_metadata_beside(a.out, meta);
  if (traj) {
    traj->commit();
    nlohmann::json tm = meta;
    tm["sample_dt"] = a.dt;
    write_metadata_beside(a.trajectory, tm);
  }

  // The last section state reached (the start if no step was walked).
  StateVector last = s0;
  for (const WalkStep& ws : w.steps)
    if (ws.result.walked()) last = ws.result.section;
  if (a.json) {
    nlohmann::json j;
    j["model"] = model->name();
    j["slope"] = slope;
    j["controller"] = ctl->name();
    j["steps_attempted"] = sum.steps_attempted;
    j["steps_walked"] = sum.steps_walked;
    j["status"] = sum.fell ? "fell" : "walked";
    j["fall_reason"] = std::string(to_string(sum.fall_reason));
    j["fall_step"] = sum.fell ? nlohmann::json(sum.fall_step) : nlohmann::json(nullptr);
    j["converged_at"] = sum.converged_at ? nlohmann::json(*sum.converged_at) : nlohmann::json(nullptr);
    j["final_step_change"] = sum.final_step_change;
    j["mean_step_period"] = sum.mean_step_period;
    j["mean_step_length"] = sum.mean_step_length;
    j["distance"] = sum.distance;
    j["duration"] = sum.duration;
    nlohmann::json fs;
    const auto names = model->section_names();
    for (int i = 0; i < last.size(); ++i) fs[names[static_cast<std::size_t>(i)]] = last[i];
    j["final_section"] = fs;
    j["out"] = a.out;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "model " << model->name() << ", slope " << slope << " rad, controller " << ctl->name()
            << ", start: " << source << "\n";
  if (sum.fell)
    std::cout << "fell at step " << sum.fall_step << " (" << to_string(sum.fall_reason) << ") after walking "
              << sum.steps_walked << " steps\n";
  else
    std::cout << "walked " << sum.steps_walked << " of " << a.steps << " steps\n";
  if (sum.converged_at)
    std::cout << "converged to a period-1 gait after " << *sum.converged_at << " steps (|s_k+1 - s_k| < "
              << a.convergence_tol << ")\n";
  else if (!sum.fell && sum.steps_walked >= 2)
    std::cout << "not converged: last step changed the section state by " << sum.final_step_change << "\n";
  if (sum.steps_walked > 0) {
    std::cout << std::setprecision(10) << "mean step period " << sum.mean_step_period << " s, mean step length "
              << sum.mean_step_length << " m, distance " << sum.distance << " m\n";
    std::cout << "last section state:";
    const auto names = model->section_names();
    for (int i = 0; i < last.size(); ++i) std::cout << " " << names[static_cast<std::size_t>(i)] << "=" << last[i];
    std::cout << "\n";
  }
  std::cout << "wrote " << a.out << (traj ? " and " + a.trajectory : std::string()) << "\n";
  return 0;
}

}  // namespace

Action add_simulate(CLI::App& app) {
  auto a = std::make_shared<SimulateArgs>();
  a->model.add_to(app);
  app.add_option("--slope", a->slope, "slope angle [rad] (default: that of the start state)");
  app.add_option("--init", a->init, "start: a | b (seed Table 3, with its slope) | v1,v2,... (section state) | default")
      ->capture_default_str();
  app.add_option("--steps", a->steps, "number of steps")->capture_default_str();
  app.add_option("--torque", a->torque, "constant hip torque U [N m] (same as --controller torque:U)");
  app.add_option("--controller", a->controller, saunter::controller_forms())->capture_default_str();
  app.add_option("--out", a->out, "per-step CSV")->capture_default_str();
  app.add_option("--trajectory", a->trajectory, "trajectory CSV sampled every --dt");
  app.add_option("--dt", a->dt, "trajectory sampling interval [s]")->capture_default_str();
  app.add_option("--convergence-tol", a->convergence_tol, "period-1 convergence tolerance on the section state")
      ->capture_default_str();
  app.add_flag("--json", a->json, "print one JSON document on stdout instead of the summary");
  return [a] { return run_simulate(*a); };
}

}  // namespace saunter::cli
