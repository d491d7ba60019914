#include "saunter/app/fixed_point_job.hpp"

#include "saunter/app/run_inputs.hpp"

#include <iomanip>
#include <ostream>

#include "detail/vocabulary.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/analysis/fixed_point_search.hpp"
#include "saunter/analysis/floquet.hpp"
#include "saunter/app/progress_sink.hpp"
#include "saunter/app/start_state.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/model/slope_trig.hpp"
#include "saunter/app/common_options.hpp"
#include "saunter/sim/step_map.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/output_path.hpp"
#include "saunter/util/resources.hpp"

namespace saunter::app {

const OptionSpec<FixedPointOptions>& fixed_point_options_spec() {
  static const OptionSpec<FixedPointOptions> spec = [] {
    using O = FixedPointOptions;
    OptionSpec<O> s;
    s.include(model_options_spec(), [](O& o) -> ModelSpec& { return o.model; });
    s.add("slope", &O::slope, "slope").in_unit("rad").needed();
    s.add("guess", &O::guess, "initial guess v1,v2,... (section state); without it, a seeded search");
    s.add("period", &O::period, "period k of the gait (fixed point of P^k)").at_least(1);
    // A start is a Newton solve of a few ms: a million is about an hour on one core already.
    s.add("starts", &O::starts, "random starts of the search").in(1, 1000000);
    s.add("seed", &O::seed, "seed of the search's start sampler");
    s.add("tol", &O::tolerance, "Newton tolerance on max|P^k(s) - s|").also("tolerance");
    s.add("controller", &O::controller, controller_help()).as(OptionRole::controller);
    s.add("out", &O::out, "CSV, one row per orbit point").as(OptionRole::output);
    return s;
  }();
  return spec;
}

void FixedPointOptions::validate() const {
  require_valid_slope("slope", slope);
  fixed_point_options_spec().check(*this);
}

FixedPointResult run_fixed_point(const FixedPointOptions& o, const RunContext& ctx) {
  o.validate();
  const std::vector<RunInput> inputs = run_inputs(fixed_point_options_spec(), o);
  check_output("out", o.out, inputs);
  // A period-k orbit keeps k states and k Jacobians.
  require_memory("period", std::to_string(o.period), static_cast<double>(o.period) * 300.0 * 4,
                 "a period-" + std::to_string(o.period) + " orbit");
  FixedPointResult r;
  r.lock_output("out", o.out);
  r.options = o;
  r.model = o.model.make();
  const IntegratorOptions iopt = o.model.integrator_options();
  const auto ctl = analysis::make_closed_loop(o.controller, r.model, iopt, o.slope);
  r.controller = ctl->name();
  analysis::NewtonOptions newton;
  newton.period = o.period;
  newton.tolerance = o.tolerance;
  newton.validate();
  std::optional<StateVector> guess;
  if (!o.guess.empty()) {
    const StateVector g = parse_section_state(o.guess, *r.model, "guess");
    if (auto why = r.model->invalid_start(g, o.slope)) throw OptionError("guess", "", *why);
    guess = g;
  }
  r.from_guess = guess.has_value();

  StepMap map(r.model, iopt);
  if (guess) {
    r.fixed_points.push_back(analysis::find_fixed_point(map, *guess, o.slope, *ctl, newton));
  } else {
    analysis::SearchOptions so;
    so.period = o.period;
    so.starts = o.starts;
    so.seed = o.seed;
    so.newton = newton;
    so.stop = ctx.stop;
    ScopedProgress progress(ctx.progress, o.starts, "starts");
    so.on_start_done = [&] {
      ++r.starts_done;
      progress.advance();
    };
    r.fixed_points = analysis::search_fixed_points(map, o.slope, *ctl, so);
    r.stopped = r.starts_done < o.starts;
  }

  r.meta = make_run_metadata(ctx.command_line, *r.model, *ctl, iopt,
                             guess ? std::nullopt : std::optional<unsigned long long>(o.seed));
  r.meta["command"] = "fixed-point";
  r.meta["slope"] = o.slope;
  r.meta["period"] = o.period;
  r.meta["newton_tolerance"] = o.tolerance;
  if (guess) r.meta["guess"] = detail::to_vector(*guess);
  else r.meta["search"] = {{"starts", o.starts}, {"box", "model default (plausible_section_box)"}};
  return r;
}

std::string FixedPointResult::interruption() const {
  return "the search stopped after " + std::to_string(starts_done) + " of " + std::to_string(options.starts) +
         " starts; nothing was written (a search is short and is not checkpointed: run it again)";
}

ResultTable FixedPointResult::table() const {
  std::vector<long> id, period, point, iterations;
  std::vector<double> slope, step_period, gait_period, residual, rho;
  std::vector<std::string> status, leading, crossing;
  std::vector<bool> stable;
  std::vector<StateVector> state;
  std::vector<std::vector<std::complex<double>>> mu;
  for (std::size_t k = 0; k < fixed_points.size(); ++k) {
    const auto& fp = fixed_points[k];
    const std::size_t npts = fp.converged() ? fp.orbit.size() : 1;
    for (std::size_t p = 0; p < npts; ++p) {
      id.push_back(static_cast<long>(k + 1));
      period.push_back(fp.period);
      point.push_back(static_cast<long>(p));
      slope.push_back(options.slope);
      state.push_back(fp.converged() ? fp.orbit[p] : fp.state);
      step_period.push_back(p < fp.step_periods.size() ? fp.step_periods[p] : NAN);
      gait_period.push_back(fp.gait_period);
      residual.push_back(fp.residual);
      iterations.push_back(fp.iterations);
      status.emplace_back(to_string(fp.status));
      stable.push_back(fp.floquet.stable);
      rho.push_back(fp.floquet.spectral_radius);
      leading.emplace_back(analysis::leading_multiplier(fp.floquet));
      crossing.emplace_back(analysis::crossing(fp.floquet));
      mu.push_back(fp.floquet.multipliers);
    }
  }
  ResultTable t;
  t.add("id", std::move(id));
  t.add("period", std::move(period));
  t.add("point", std::move(point));
  t.add("slope", std::move(slope));
  t.add_states(model->section_names(), state);
  t.add("step_period", std::move(step_period));
  t.add("gait_period", std::move(gait_period));
  t.add("residual", std::move(residual));
  t.add("iterations", std::move(iterations));
  t.add("status", std::move(status));
  t.add("stable", std::move(stable));
  t.add("spectral_radius", std::move(rho));
  t.add("leading_multiplier", std::move(leading));
  t.add("crossing", std::move(crossing));
  t.add_multipliers(mu, model->section_dim());
  return t;
}

void FixedPointResult::write_files() const {
  if (stopped) return;  // a partial search is not the answer to the question asked
  table().write_csv(options.out);
  write_metadata_beside(options.out, meta, "fixed_points");
}

nlohmann::json FixedPointResult::json() const {
  const auto names = model->section_names();
  nlohmann::json j;
  j["model"] = model->name();
  j["slope"] = options.slope;
  j["period"] = options.period;
  j["controller"] = controller;
  j["seed"] = from_guess ? nlohmann::json(nullptr) : nlohmann::json(options.seed);
  j["fixed_points"] = nlohmann::json::array();
  for (const auto& fp : fixed_points) {
    nlohmann::json f;
    f["status"] = to_string(fp.status);
    f["state"] = detail::section_json(fp.state, names);
    f["orbit"] = nlohmann::json::array();
    for (const auto& p : fp.orbit) f["orbit"].push_back(detail::section_json(p, names));
    f["gait_period"] = fp.gait_period;
    f["residual"] = fp.residual;
    f["iterations"] = fp.iterations;
    f["stable"] = fp.floquet.stable;
    f["spectral_radius"] = fp.floquet.spectral_radius;
    f["leading_multiplier"] = analysis::leading_multiplier(fp.floquet);
    f["crossing"] = analysis::crossing(fp.floquet);
    f["multipliers"] = detail::multipliers_json(fp.floquet.multipliers);
    if (!fp.message.empty()) f["message"] = fp.message;
    j["fixed_points"].push_back(f);
  }
  return j;
}

void FixedPointResult::report(std::ostream& os) const {
  const int d = model->section_dim();
  const auto names = model->section_names();
  os << "model " << model->name() << ", slope " << options.slope << " rad, period " << options.period
     << ", controller " << controller
     << (from_guess ? ", Newton from the guess" : ", search with seed " + std::to_string(options.seed)) << "\n";
  if (fixed_points.empty()) os << "no period-" << options.period << " gait found\n";
  os << std::setprecision(12);
  for (std::size_t id = 0; id < fixed_points.size(); ++id) {
    const auto& fp = fixed_points[id];
    os << "#" << id + 1 << " " << to_string(fp.status);
    if (!fp.message.empty()) os << " (" << fp.message << ")";
    os << ":";
    for (int i = 0; i < d; ++i) os << " " << names[static_cast<std::size_t>(i)] << "=" << fp.state[i];
    os << "\n   gait period " << fp.gait_period << ", residual " << std::setprecision(2) << fp.residual
       << std::setprecision(12) << ", " << (fp.floquet.stable ? "stable" : "unstable") << " (spectral radius "
       << std::setprecision(8) << fp.floquet.spectral_radius << "; " << analysis::describe_leading(fp.floquet)
       << ")\n   multipliers:";
    for (const auto& m : fp.floquet.multipliers) {
      os << " " << m.real();
      if (m.imag() != 0) os << (m.imag() > 0 ? "+" : "") << m.imag() << "i";
    }
    os << std::setprecision(12) << "\n";
  }
  if (stopped) os << "(found in the first " << starts_done << " of " << options.starts << " starts)\n";
  else os << "wrote " << options.out << "\n";
}

}  // namespace saunter::app
