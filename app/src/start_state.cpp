#include "saunter/app/start_state.hpp"

#include <cmath>

#include "saunter/io/initial_states.hpp"
#include "saunter/model/rimless_wheel.hpp"
#include "saunter/model/slope_trig.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/parse_number.hpp"

namespace saunter::app {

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

StateVector parse_section_state(const std::string& text, const WalkerModel& m, const std::string& field) {
  const std::vector<double> v = parse_double_list(text, field);
  if (static_cast<int>(v.size()) != m.section_dim()) {
    std::string names;
    for (const auto& nm : m.section_names()) names += (names.empty() ? "" : ",") + nm;
    throw OptionError(field, "", "model " + m.name() + " takes " + std::to_string(m.section_dim()) + " values (" + names +
                                     "), got " + std::to_string(v.size()));
  }
  StateVector s(m.section_dim());
  for (int i = 0; i < m.section_dim(); ++i) s[i] = v[static_cast<std::size_t>(i)];
  return s;
}

StartState resolve_start(const std::string& init, const std::optional<double>& slope, const WalkerModel& m,
                         bool slope_required, const std::string& init_field) {
  StartState st;
  if (init == "default") {
    st = default_start(m);
  } else if (auto t3 = find_table3_state(init)) {
    if (m.section_dim() != 3)
      throw OptionError(init_field, init, "Table 3 states have 3 values; model " + m.name() + " has a " +
                                              std::to_string(m.section_dim()) + "-value section state");
    st = {t3->section, t3->slope, "seed Table 3, state " + init};
  } else {
    st.section = parse_section_state(init, m, init_field);
    st.slope = 0.0;
    st.source = "command line";
    if (slope_required && !slope) throw OptionError("slope", "", "is required with {" + init_field + "} v1,v2,...");
  }
  if (slope) st.slope = *slope;
  require_valid_slope("slope", st.slope);
  if (auto why = m.invalid_start(st.section, st.slope)) throw OptionError(init_field, "", *why);
  return st;
}

}  // namespace saunter::app
