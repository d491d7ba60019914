#include "saunter/app/model_spec.hpp"

#include "saunter/io/model_file.hpp"

namespace saunter::app {

ModelPtr ModelSpec::make() const {
  return make_model(model, params.empty() ? std::nullopt : std::optional<std::filesystem::path>(params));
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
