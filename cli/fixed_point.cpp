// saunter fixed-point: period-k gaits at one slope, from a guess (Newton) or without one (search),
// with their Floquet multipliers and stability.
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "analysis_output.hpp"
#include "cli_common.hpp"
#include "commands.hpp"
#include "saunter/analysis/fixed_point_search.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/control/make_controller.hpp"
#include "saunter/util/parse_number.hpp"
#include "saunter/io/run_metadata.hpp"

namespace saunter::cli {
namespace {

struct FixedPointArgs {
  ModelOptions model;
  double slope = NAN;
  std::string guess;
  int period = 1;
  int starts = 200;
  unsigned long long seed = 1;
  double tolerance = 1e-11;
  std::string controller = "passive";
  std::string out = "fixed_points.csv";
  bool json = false;
};

int run_fixed_point(const FixedPointArgs& a) {
  check_slope(a.slope);
  if (a.period < 1) throw std::invalid_argument("--period " + std::to_string(a.period) + ": must be >= 1");
  if (a.starts < 1) throw std::invalid_argument("--starts " + std::to_string(a.starts) + ": must be >= 1");
  if (a.out.empty()) throw std::invalid_argument("--out: must name a file");
  const ModelPtr model = a.model.make();
  const IntegratorOptions iopt = a.model.integrator_options();
  const auto ctl = analysis::make_closed_loop(a.controller, model, iopt, a.slope);
  const int d = model->section_dim();
  analysis::NewtonOptions newton;
  newton.period = a.period;
  newton.tolerance = a.tolerance;
  newton.validate();
  std::optional<StateVector> guess;
  if (!a.guess.empty()) {
    const std::vector<double> v = parse_double_list(a.guess, "--guess");
    if (static_cast<int>(v.size()) != d)
      throw std::invalid_argument("--guess: model " + model->name() + " takes " + std::to_string(d) + " values, got " +
                                  std::to_string(v.size()));
    StateVector g(d);
    for (int i = 0; i < d; ++i) g[i] = v[static_cast<std::size_t>(i)];
    if (auto why = model->invalid_start(g, a.slope)) throw std::invalid_argument("--guess: " + *why);
    guess = g;
  }

  StepMap map(model, iopt);
  std::vector<analysis::FixedPoint> fps;
  if (guess) {
    fps.push_back(analysis::find_fixed_point(map, *guess, a.slope, *ctl, newton));
  } else {
    analysis::SearchOptions so;
    so.period = a.period;
    so.starts = a.starts;
    so.seed = a.seed;
    so.newton = newton;
    fps = analysis::search_fixed_points(map, a.slope, *ctl, so);
  }

  const auto names = model->section_names();
  std::vector<std::string> h{"id", "period", "point", "slope"};
  h.insert(h.end(), names.begin(), names.end());
  for (const char* c : {"step_period", "gait_period", "residual", "iterations", "status", "stable", "spectral_radius", "dominant"})
    h.emplace_back(c);
  const auto mc = multiplier_columns(d);
  h.insert(h.end(), mc.begin(), mc.end());
  CsvWriter csv(a.out, h);
  for (std::size_t id = 0; id < fps.size(); ++id) {
    const auto& fp = fps[id];
    const std::size_t npts = fp.converged() ? fp.orbit.size() : 1;
    for (std::size_t p = 0; p < npts; ++p) {
      const StateVector& s = fp.converged() ? fp.orbit[p] : fp.state;
      csv << static_cast<long>(id + 1) << fp.period << static_cast<long>(p) << a.slope;
      for (int i = 0; i < d; ++i) csv << s[i];
      csv << (p < fp.step_periods.size() ? fp.step_periods[p] : NAN) << fp.gait_period << fp.residual << fp.iterations
          << to_string(fp.status) << (fp.floquet.stable ? "true" : "false") << fp.floquet.spectral_radius
          << analysis::to_string(fp.floquet.dominant);
      write_multipliers(csv, fp.floquet.multipliers, d);
      csv.end_row();
    }
  }
  csv.commit();
  nlohmann::json meta = make_run_metadata(command_line(), *model, *ctl, iopt,
                                          guess ? std::nullopt : std::optional<unsigned long long>(a.seed));
  meta["command"] = "fixed-point";
  meta["slope"] = a.slope;
  meta["period"] = a.period;
  meta["newton_tolerance"] = a.tolerance;
  if (guess) meta["guess"] = std::vector<double>(guess->data(), guess->data() + d);
  else meta["search"] = {{"starts", a.starts}, {"box", "model default (plausible_section_box)"}};
  write_metadata_beside(a.out, meta);

  if (a.json) {
    nlohmann::json j;
    j["model"] = model->name();
    j["slope"] = a.slope;
    j["period"] = a.period;
    j["controller"] = ctl->name();
    j["seed"] = guess ? nlohmann::json(nullptr) : nlohmann::json(a.seed);
    j["fixed_points"] = nlohmann::json::array();
    for (const auto& fp : fps) {
      nlohmann::json f;
      f["status"] = to_string(fp.status);
      f["state"] = section_json(fp.state, names);
      f["orbit"] = nlohmann::json::array();
      for (const auto& p : fp.orbit) f["orbit"].push_back(section_json(p, names));
      f["gait_period"] = fp.gait_period;
      f["residual"] = fp.residual;
      f["iterations"] = fp.iterations;
      f["stable"] = fp.floquet.stable;
      f["spectral_radius"] = fp.floquet.spectral_radius;
      f["dominant"] = analysis::to_string(fp.floquet.dominant);
      f["multipliers"] = multipliers_json(fp.floquet.multipliers);
      if (!fp.message.empty()) f["message"] = fp.message;
      j["fixed_points"].push_back(f);
    }
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "model " << model->name() << ", slope " << a.slope << " rad, period " << a.period << ", controller "
            << ctl->name() << (guess ? ", Newton from the guess" : ", search with seed " + std::to_string(a.seed)) << "\n";
  if (fps.empty()) std::cout << "no period-" << a.period << " gait found\n";
  std::cout << std::setprecision(12);
  for (std::size_t id = 0; id < fps.size(); ++id) {
    const auto& fp = fps[id];
    std::cout << "#" << id + 1 << " " << to_string(fp.status);
    if (!fp.message.empty()) std::cout << " (" << fp.message << ")";
    std::cout << ":";
    for (int i = 0; i < d; ++i) std::cout << " " << names[static_cast<std::size_t>(i)] << "=" << fp.state[i];
    std::cout << "\n   gait period " << fp.gait_period << ", residual " << std::setprecision(2) << fp.residual
              << std::setprecision(12) << ", " << (fp.floquet.stable ? "stable" : "unstable") << " (spectral radius "
              << std::setprecision(8) << fp.floquet.spectral_radius << ", dominant "
              << analysis::to_string(fp.floquet.dominant) << ")\n   multipliers:";
    for (const auto& m : fp.floquet.multipliers) {
      std::cout << " " << m.real();
      if (m.imag() != 0) std::cout << (m.imag() > 0 ? "+" : "") << m.imag() << "i";
    }
    std::cout << std::setprecision(12) << "\n";
  }
  std::cout << "wrote " << a.out << "\n";
  return 0;
}

}  // namespace

Action add_fixed_point(CLI::App& app) {
  auto a = std::make_shared<FixedPointArgs>();
  a->model.add_to(app);
  app.add_option("--slope", a->slope, "slope [rad]")->required();
  app.add_option("--guess", a->guess, "initial guess v1,v2,... (section state); without it, a seeded search");
  app.add_option("--period", a->period, "period k of the gait (fixed point of P^k)")->capture_default_str();
  app.add_option("--starts", a->starts, "random starts of the search")->capture_default_str();
  app.add_option("--seed", a->seed, "seed of the search's start sampler")->capture_default_str();
  app.add_option("--tol", a->tolerance, "Newton tolerance on max|P^k(s) - s|")->capture_default_str();
  app.add_option("--controller", a->controller, saunter::controller_forms())->capture_default_str();
  app.add_option("--out", a->out, "CSV, one row per orbit point")->capture_default_str();
  app.add_flag("--json", a->json, "print one JSON document on stdout");
  return [a] { return run_fixed_point(*a); };
}

}  // namespace saunter::cli
