#include "cli_common.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "saunter/io/model_file.hpp"

namespace saunter::cli {
namespace {
std::string g_command_line;

std::string quote(const std::string& a) {
  if (!a.empty() && a.find_first_of(" \t\n'\"\\$`*?[]{}()<>|&;!#~") == std::string::npos) return a;
  std::string q = "'";
  for (char ch : a) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}
}  // namespace

void ModelOptions::add_to(CLI::App& app) {
  app.add_option("--model", model, "walker model: arc-foot, compass-gait, simplest, rimless")
      ->capture_default_str();
  app.add_option("--params", params, "TOML parameter file (data/models/*.toml); overrides the built-in parameters");
  app.add_option("--rtol", rtol, "relative tolerance of the swing-phase integration")->capture_default_str();
  app.add_option("--integrator", integrator, "fast (DOP853) or sundials (CVODES)")->capture_default_str();
  app.add_option("--t-max", t_max, "longest step duration before 'no heel strike' (default: the model's)");
}

ModelPtr ModelOptions::make() const {
  return make_model(model, params.empty() ? std::nullopt : std::optional<std::filesystem::path>(params));
}

IntegratorOptions ModelOptions::integrator_options() const {
  IntegratorOptions o;
  o.kind = parse_integrator_kind(integrator);
  o.rtol = rtol;
  o.t_max = t_max;
  o.validate();
  return o;
}

std::string command_line() { return g_command_line; }

void set_command_line(int argc, char** argv) {
  g_command_line.clear();
  for (int i = 0; i < argc; ++i) g_command_line += (i ? " " : "") + quote(argv[i]);
}

void check_slope(double slope) {
  if (!(std::isfinite(slope) && std::abs(slope) < std::numbers::pi / 2))
    throw std::invalid_argument("--slope " + std::to_string(slope) + ": must be finite with |slope| < pi/2 rad");
}

}  // namespace saunter::cli
