#include "cli_common.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "saunter/io/initial_states.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/model/slope_trig.hpp"
#include "saunter/util/parse_number.hpp"
#include "saunter/model/rimless_wheel.hpp"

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

void check_slope(double slope) { require_valid_slope("--slope", slope); }

StartState default_start(const WalkerModel& m) {
  const std::string n = m.name();
  if (n == "arc-foot") {
    const auto a = *find_table3_state("a");
    return {a.section, a.slope, "seed Table 3, state a"};
  }
  if (n == "compass-gait") {
    StateVector s(3);
    s << 0.27102868049905704, -1.0923835898842393, -0.37737394890586157;
    return {s, 3.0 * M_PI / 180.0, "period-1 gait at a 3 degree slope (docs/model.md)"};
  }
  if (n == "simplest") {
    StateVector s(2);
    s << 0.20031090049483, -0.19983247291764;
    return {s, 0.009, "Garcia et al. 1998, long-period gait at slope 0.009"};
  }
  const auto& rw = dynamic_cast<const RimlessWheel&>(m);
  StateVector s(1);
  s << rw.analytic_omega(0.1);
  return {s, 0.1, "analytic steady rolling at slope 0.1"};
}

StartState resolve_start(const std::string& init, const std::optional<double>& slope_flag, const WalkerModel& m,
                         bool slope_required) {
  StartState st;
  if (init == "default") {
    st = default_start(m);
  } else if (auto t3 = find_table3_state(init)) {
    if (m.section_dim() != 3)
      throw std::invalid_argument("--init " + init + ": Table 3 states have 3 values; model " + m.name() +
                                  " has a " + std::to_string(m.section_dim()) + "-value section state");
    st = {t3->section, t3->slope, "seed Table 3, state " + init};
  } else {
    const std::vector<double> v = parse_double_list(init, "--init");
    if (static_cast<int>(v.size()) != m.section_dim()) {
      std::string names;
      for (const auto& nm : m.section_names()) names += (names.empty() ? "" : ",") + nm;
      throw std::invalid_argument("--init: model " + m.name() + " takes " + std::to_string(m.section_dim()) +
                                  " values (" + names + "), got " + std::to_string(v.size()));
    }
    st.section.resize(m.section_dim());
    for (int i = 0; i < m.section_dim(); ++i) st.section[i] = v[static_cast<std::size_t>(i)];
    st.slope = 0.0;
    st.source = "command line";
    if (slope_required && !slope_flag) throw std::invalid_argument("--slope is required with --init v1,v2,...");
  }
  if (slope_flag) st.slope = *slope_flag;
  check_slope(st.slope);
  if (auto why = m.invalid_start(st.section, st.slope)) throw std::invalid_argument("--init: " + *why);
  return st;
}

}  // namespace saunter::cli
