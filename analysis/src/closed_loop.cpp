#include "saunter/util/format.hpp"
#include "saunter/analysis/closed_loop.hpp"

#include <cmath>
#include <functional>
#include <map>
#include <stdexcept>

#include <nlopt.hpp>

#include "saunter/analysis/energy_baseline.hpp"
#include "saunter/analysis/fixed_point_search.hpp"
#include "saunter/control/constant_torque_controller.hpp"
#include "saunter/control/linear_feedback_controller.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/control/policy_controller.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/parse_number.hpp"

namespace saunter::analysis {

std::optional<FixedPoint> passive_gait(const ModelPtr& model, double slope, const IntegratorOptions& iopt,
                                       std::uint64_t seed) {
  StepMap map(model, iopt);
  PassiveController passive;
  SearchOptions so;
  so.seed = seed;
  auto found = search_fixed_points(map, slope, passive, so);
  if (found.empty()) return std::nullopt;
  return found.front();
}

void EnergyTuningOptions::validate() const {
  if (!(std::isfinite(k_max) && k_max > 0)) throw std::invalid_argument("energy tuning: k_max must be > 0");
  if (!(std::isfinite(u_max) && u_max > 0)) throw std::invalid_argument("energy tuning: u_max must be > 0");
  if (max_evaluations < 5) throw std::invalid_argument("energy tuning: max_evaluations must be >= 5");
}

EnergyTuning tune_energy_shaping(const ModelPtr& model, double slope, const IntegratorOptions& iopt,
                                 const EnergyTuningOptions& opt) {
  opt.validate();
  EnergyTuning t;
  const double ref_slope = opt.reference_slope.value_or(slope);
  StateVector guess;
  if (opt.reference_gait) {
    guess = *opt.reference_gait;
  } else {
    const auto ref = passive_gait(model, ref_slope, iopt);
    if (!ref) {
      t.message = "no passive period-1 gait at the reference slope " + format_g(ref_slope);
      return t;
    }
    guess = ref->state;
  }
  StepMap map(model, iopt);
  EnergyShapingParameters p;
  p.u_max = opt.u_max;
  p.reference_slope = ref_slope;
  p.reference_energy = model->energy(model->section_to_state(guess, ref_slope), ref_slope);
  // Spectral radius of the closed-loop gait for gain k (a penalty where there is none).
  auto radius = [&](double k, FixedPoint* out) {
    EnergyShapingParameters q = p;
    q.gain = k;
    EnergyShapingController ctl(model, q);
    const FixedPoint fp = find_fixed_point(map, guess, slope, ctl);
    if (!fp.converged()) return 10.0;
    if (out) *out = fp;
    return fp.floquet.spectral_radius;
  };
  // Coarse log-spaced scan over five decades below k_max (the best gains of the arc-foot walker
  // are near 0.01), then a bounded local search from the best gain.
  double best_k = 0.0, best = radius(0.0, nullptr);
  for (int i = 0; i <= 16; ++i) {
    const double k = opt.k_max * std::pow(10.0, -5.0 + 0.3125 * i);
    const double r = radius(k, nullptr);
    if (r < best) best = r, best_k = k;
  }
  nlopt::opt local(nlopt::LN_COBYLA, 1);
  local.set_lower_bounds(std::vector<double>{0.0});
  local.set_upper_bounds(std::vector<double>{opt.k_max});
  local.set_maxeval(opt.max_evaluations);
  local.set_xtol_abs(1e-6 * opt.k_max);
  local.set_initial_step(std::max(1e-3 * opt.k_max, 0.2 * best_k));
  auto obj = [](unsigned, const double* x, double*, void* data) {
    auto* f = static_cast<std::function<double(double)>*>(data);
    return (*f)(x[0]);
  };
  std::function<double(double)> f = [&](double k) { return radius(k, nullptr); };
  local.set_min_objective(obj, &f);
  std::vector<double> x{best_k};
  double fx = best;
  try {
    local.optimize(x, fx);
  } catch (const std::exception&) {
    // NLopt reports roundoff-limited stops as exceptions; x holds its best point.
  }
  if (fx < best) best = fx, best_k = x[0];
  FixedPoint gait;
  if (radius(best_k, &gait) >= 10.0) {
    t.message = "no gain in [0, k_max] gives a closed-loop period-1 gait";
    return t;
  }
  t.found = true;
  t.parameters = p;
  t.parameters.gain = best_k;
  t.gait = gait;
  return t;
}

// The controller grammar: every form, the ones the core's controllers take directly and the ones
// that need a gait search or a tuning run first, parsed here alone.
const char* controller_forms() {
  return "passive, torque:U, energy:k=K[,umax=U] (E_ref of each slope's passive gait), energy:k=K,eref=E, "
         "energy:k=K,ref=SLOPE, energy-best (gain tuned per slope), linear:FILE, policy:FILE";
}

namespace {

// The forms the core's controllers take as they are (no gait to find first).
std::unique_ptr<Controller> build_direct(const std::string& spec, const ModelPtr& model) {
  std::unique_ptr<Controller> ctl;
  const std::string where = "controller '" + spec + "'";
  if (spec == "passive") {
    ctl = std::make_unique<PassiveController>();
  } else if (spec.rfind("torque:", 0) == 0) {
    ctl = std::make_unique<ConstantTorqueController>(parse_double(spec.substr(7), where));
  } else if (spec.rfind("energy:", 0) == 0) {
    // Only a spec with eref= reaches here: build_closed_loop takes the others.
    const auto kv = parse_key_values(spec.substr(7), where);
    for (const auto& [k, v] : kv)
      if (k != "k" && k != "eref" && k != "umax" && k != "ref")
        throw std::invalid_argument(where + ": unknown key '" + k + "' (allowed: k, eref, ref, umax)");
    if (!kv.count("k")) throw std::invalid_argument(where + ": needs k=GAIN");
    // (The message of the time when this parser sat in the core, kept word for word.)
    if (kv.count("ref"))
      throw std::invalid_argument(where + ": ref=SLOPE needs the reference gait, which the analysis layer finds "
                                  "(saunter::analysis::make_closed_loop)");
    if (!kv.count("eref")) throw std::invalid_argument(where + ": needs eref=ENERGY or ref=SLOPE");
    EnergyShapingParameters p;
    p.gain = kv.at("k");
    p.reference_energy = kv.at("eref");
    if (kv.count("umax")) p.u_max = kv.at("umax");
    ctl = std::make_unique<EnergyShapingController>(model, p);
  } else if (spec.rfind("linear:", 0) == 0) {
    const LinearFeedbackParameters p = LinearFeedbackParameters::load(spec.substr(7));
    if (p.gain.size() != model->section_dim())
      throw std::invalid_argument(where + ": K has " + std::to_string(p.gain.size()) + " entries, model " + model->name() +
                                  " has a " + std::to_string(model->section_dim()) + "-value section state");
    ctl = std::make_unique<LinearFeedbackController>(p);
  } else if (spec.rfind("policy:", 0) == 0) {
    auto net = std::make_shared<const PolicyNetwork>(PolicyNetwork::load(spec.substr(7)));
    if (net->model != model->name())
      throw std::invalid_argument(where + ": the policy is for model '" + net->model + "', not '" + model->name() + "'");
    ctl = std::make_unique<PolicyController>(net, model->section_names(), spec);
  } else {
    throw std::invalid_argument(where + ": allowed forms are " + std::string(controller_forms()));
  }
  if (!model->has_actuator() && !ctl->is_passive())
    throw std::invalid_argument(where + ": model " + model->name() + " has no hip actuator; only passive is allowed");
  return ctl;
}

// A refusal of controller `spec` as OptionError on "controller" (its reason without the parser's
// own "controller '<spec>'" prefix), so that every front end names its flag.
[[noreturn]] void throw_controller_error(const std::string& spec, const std::invalid_argument& e) {
  if (const auto* oe = dynamic_cast<const OptionError*>(&e); oe && oe->field() == "controller") throw *oe;
  std::string why = e.what();
  const std::string prefix = "controller '" + spec + "'";
  if (why.rfind(prefix, 0) == 0) why = why.substr(prefix.size());
  while (!why.empty() && (why[0] == ':' || why[0] == ' ')) why.erase(0, 1);
  throw OptionError("controller", "'" + spec + "'", why);
}

// `check_only`: the spec is parsed and its files read as for the controller, and null returned
// where the gait search or the gain tuning would start (the seconds of work a check must not do).
std::unique_ptr<Controller> build_closed_loop(const std::string& spec, const ModelPtr& model,
                                              const IntegratorOptions& iopt, std::optional<double> slope,
                                              bool check_only = false) {
  const std::string where = "controller '" + spec + "'";
  if (spec.rfind("energy:", 0) == 0 && spec.find("ref=") == std::string::npos) {
    // energy:k=K with no reference: E_ref follows the passive gait of the current slope.
    const auto kv = parse_key_values(spec.substr(7), where);
    for (const auto& [k, v] : kv)
      if (k != "k" && k != "umax" && k != "from" && k != "to")
        throw std::invalid_argument(where + ": unknown key '" + k + "' (allowed: k, umax, from, to; or eref=, ref=)");
    if (!kv.count("k")) throw std::invalid_argument(where + ": needs k=GAIN");
    EnergyShapingParameters p;
    p.gain = kv.at("k");
    if (kv.count("umax")) p.u_max = kv.at("umax");
    p.validate();
    if (!model->has_actuator()) throw std::invalid_argument(where + ": model " + model->name() + " has no hip actuator");
    EnergyScheduleOptions so;
    if (kv.count("from")) so.slope_min = kv.at("from");
    if (kv.count("to")) so.slope_max = kv.at("to");
    if (check_only) return nullptr;
    return std::make_unique<EnergyShapingController>(model, p, build_energy_schedule(model, iopt, so));
  }
  if (spec.rfind("energy:", 0) == 0 && spec.find("ref=") != std::string::npos &&
      spec.find("eref=") == std::string::npos) {
    auto kv = parse_key_values(spec.substr(7), where);
    for (const auto& [k, v] : kv)
      if (k != "k" && k != "ref" && k != "umax")
        throw std::invalid_argument(where + ": unknown key '" + k + "' (allowed: k, eref, ref, umax)");
    if (!kv.count("k")) throw std::invalid_argument(where + ": needs k=GAIN");
    if (!model->has_actuator()) throw std::invalid_argument(where + ": model " + model->name() + " has no hip actuator");
    if (check_only) return nullptr;
    const auto gait = passive_gait(model, kv.at("ref"), iopt);
    if (!gait) throw std::invalid_argument(where + ": no passive period-1 gait at the reference slope " + std::to_string(kv.at("ref")));
    EnergyShapingParameters p;
    p.gain = kv.at("k");
    p.reference_slope = kv.at("ref");
    p.reference_energy = model->energy(model->section_to_state(gait->state, p.reference_slope), p.reference_slope);
    if (kv.count("umax")) p.u_max = kv.at("umax");
    return std::make_unique<EnergyShapingController>(model, p);
  }
  if (spec == "energy-best" || spec.rfind("energy-best:", 0) == 0) {
    EnergyScheduleOptions so;
    EnergyTuningOptions o = slope ? EnergyTuningOptions{} : so.tuning;
    if (spec.size() > 12) {
      for (const auto& [k, v] : parse_key_values(spec.substr(12), where)) {
        if (k == "kmax") o.k_max = v;
        else if (k == "umax") o.u_max = v;
        else if (k == "ref" && slope) o.reference_slope = v;
        else if (k == "from" && !slope) so.slope_min = v;
        else if (k == "to" && !slope) so.slope_max = v;
        else
          throw std::invalid_argument(where + ": unknown key '" + k + "' (allowed: kmax, umax, and " +
                                      (slope ? "ref at one slope" : "from, to for a job spanning slopes") + ")");
      }
    }
    if (!model->has_actuator()) throw std::invalid_argument(where + ": model " + model->name() + " has no hip actuator");
    if (check_only) return nullptr;
    if (!slope) {
      // A job spanning slopes: the gain tuned per slope and E_ref of each slope's passive gait.
      so.tune_gain = true;
      so.tuning = o;
      EnergyShapingParameters p;
      p.u_max = o.u_max;
      return std::make_unique<EnergyShapingController>(model, p, build_energy_schedule(model, iopt, so));
    }
    const EnergyTuning t = tune_energy_shaping(model, *slope, iopt, o);
    if (!t.found) throw std::invalid_argument(where + ": " + t.message);
    return std::make_unique<EnergyShapingController>(model, t.parameters);
  }
  return build_direct(spec, model);
}

}  // namespace

std::unique_ptr<Controller> make_closed_loop(const std::string& spec, const ModelPtr& model,
                                             const IntegratorOptions& iopt, std::optional<double> slope) {
  try {
    return build_closed_loop(spec, model, iopt, slope);
  } catch (const std::invalid_argument& e) {
    throw_controller_error(spec, e);
  }
}

void check_closed_loop(const std::string& spec, const ModelPtr& model, std::optional<double> slope) {
  try {
    build_closed_loop(spec, model, IntegratorOptions{}, slope, true);
  } catch (const std::invalid_argument& e) {
    throw_controller_error(spec, e);
  }
}

}  // namespace saunter::analysis
