#include "saunter/app/model_spec.hpp"

#include "saunter/io/model_file.hpp"

namespace saunter::app {

ModelPtr ModelSpec::make() const {
  if (model.empty()) return params.empty() ? make_model("arc-foot") : load_model_file(params);
  return make_model(model, params.empty() ? std::nullopt : std::optional<std::filesystem::path>(params));
}

const OptionSpec<ModelSpec>& model_options_spec() {
  static const OptionSpec<ModelSpec> spec = [] {
    OptionSpec<ModelSpec> s;
    s.add("model", &ModelSpec::model, "walker model: arc-foot, compass-gait, simplest, rimless (Python: or a saunter.Model); default: the --params file's model, else arc-foot")
        .as(OptionRole::model);
    s.add("params", &ModelSpec::params, "TOML parameter file (data/models/*.toml); overrides the built-in parameters")
        .as(OptionRole::input);
    // The ranges are the integrator's (IntegratorOptions::validate, which integrator_options() runs).
    s.add("rtol", &ModelSpec::rtol, "relative tolerance of the swing-phase integration");
    s.add("integrator", &ModelSpec::integrator, "fast (DOP853) or sundials (CVODES)");
    s.add("t_max", &ModelSpec::t_max, "longest step duration before 'no heel strike' (default: the model's)")
        .in_unit("s");
    return s;
  }();
  return spec;
}

IntegratorOptions ModelSpec::integrator_options() const {
  IntegratorOptions o;
  o.kind = parse_integrator_kind(integrator);
  o.rtol = rtol;
  o.t_max = t_max;
  o.validate();
  return o;
}

}  // namespace saunter::app
