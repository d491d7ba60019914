#include "saunter/control/make_controller.hpp"

#include <map>
#include <stdexcept>

#include "saunter/control/constant_torque_controller.hpp"
#include "saunter/control/energy_shaping_controller.hpp"
#include "saunter/control/linear_feedback_controller.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/control/policy_controller.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/parse_number.hpp"

namespace saunter {

const char* controller_forms() {
  return "passive, torque:U, energy:k=K[,umax=U] (E_ref of each slope's passive gait), energy:k=K,eref=E, "
         "energy:k=K,ref=SLOPE, energy-best (gain tuned per slope), linear:FILE, policy:FILE";
}

std::map<std::string, double> parse_key_values(const std::string& list, const std::string& what) {
  std::map<std::string, double> kv;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = list.find(',', start);
    const std::string item = list.substr(start, comma - start);
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) throw std::invalid_argument(what + ": '" + item + "' is not key=value");
    kv[item.substr(0, eq)] = parse_double(item.substr(eq + 1), what + " " + item.substr(0, eq));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return kv;
}

namespace {

std::unique_ptr<Controller> build_controller(const std::string& spec, const ModelPtr& model) {
  std::unique_ptr<Controller> ctl;
  const std::string where = "controller '" + spec + "'";
  if (spec == "passive") {
    ctl = std::make_unique<PassiveController>();
  } else if (spec.rfind("torque:", 0) == 0) {
    ctl = std::make_unique<ConstantTorqueController>(parse_double(spec.substr(7), where));
  } else if (spec.rfind("energy:", 0) == 0) {
    const auto kv = parse_key_values(spec.substr(7), where);
    for (const auto& [k, v] : kv)
      if (k != "k" && k != "eref" && k != "umax" && k != "ref")
        throw std::invalid_argument(where + ": unknown key '" + k + "' (allowed: k, eref, ref, umax)");
    if (!kv.count("k")) throw std::invalid_argument(where + ": needs k=GAIN");
    if (kv.count("ref"))
      throw std::invalid_argument(where + ": ref=SLOPE needs the reference gait, which the analysis layer finds "
                                  "(saunter::analysis::make_closed_loop)");
    if (!kv.count("eref"))
      throw std::invalid_argument(where + ": needs eref=ENERGY here; ref=SLOPE and the slope schedule (no eref) need "
                                  "the passive gaits, which the analysis layer finds (saunter::analysis::make_closed_loop)");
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
  } else if (spec == "energy-best") {
    throw std::invalid_argument(where + ": energy-best is tuned per slope by the analysis layer (saunter::analysis::make_closed_loop)");
  } else {
    throw std::invalid_argument(where + ": allowed forms are " + std::string(controller_forms()));
  }
  if (!model->has_actuator() && !ctl->is_passive())
    throw std::invalid_argument(where + ": model " + model->name() + " has no hip actuator; only passive is allowed");
  return ctl;
}

}  // namespace

std::unique_ptr<Controller> make_controller(const std::string& spec, const ModelPtr& model) {
  // Every refusal as an OptionError on "controller" (front ends name their flag); the reason keeps
  // what the parser said, without its own "controller '<spec>'" prefix.
  try {
    return build_controller(spec, model);
  } catch (const std::invalid_argument& e) {
    throw_controller_error(spec, e);
  }
}

void throw_controller_error(const std::string& spec, const std::invalid_argument& e) {
  if (const auto* oe = dynamic_cast<const OptionError*>(&e); oe && oe->field() == "controller") throw *oe;
  std::string why = e.what();
  const std::string prefix = "controller '" + spec + "'";
  if (why.rfind(prefix, 0) == 0) why = why.substr(prefix.size());
  while (!why.empty() && (why[0] == ':' || why[0] == ' ')) why.erase(0, 1);
  throw OptionError("controller", "'" + spec + "'", why);
}

std::unique_ptr<Controller> make_controller(const std::string& spec, const WalkerModel& model) {
  // Non-owning: the caller keeps the model alive for the controller's lifetime.
  return make_controller(spec, ModelPtr(&model, [](const WalkerModel*) {}));
}

}  // namespace saunter
