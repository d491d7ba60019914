#include "item_codec.hpp"

#include <cstdint>
#include <string>

namespace saunter::analysis::detail {
namespace {

template <class E>
void put_enum(SectionWriter& w, E e) {
  w.pod(static_cast<std::int32_t>(e));
}
template <class E>
E get_enum(SectionReader& r, int last) {
  const auto v = r.pod<std::int32_t>();
  if (v < 0 || v > last) r.corrupt("enumerator " + std::to_string(v) + " out of range");
  return static_cast<E>(v);
}

}  // namespace

void put(SectionWriter& w, const StateVector& v) { w.array(v); }
StateVector get_state(SectionReader& r) { return r.array<StateVector>(); }

void put(SectionWriter& w, const Attractor& a) {
  w.pod(static_cast<std::int32_t>(a.id));
  w.pod(static_cast<std::int32_t>(a.period));
  w.pod(static_cast<std::uint64_t>(a.orbit.size()));
  for (const StateVector& s : a.orbit) put(w, s);
  w.pod(static_cast<std::uint64_t>(a.step_periods.size()));
  for (double t : a.step_periods) w.pod(t);
  w.pod(a.gait_period);
  w.pod(static_cast<std::uint64_t>(a.multipliers.size()));
  for (const auto& m : a.multipliers) {
    w.pod(m.real());
    w.pod(m.imag());
  }
  w.pod(a.spectral_radius);
}

Attractor get_attractor(SectionReader& r) {
  Attractor a;
  a.id = r.pod<std::int32_t>();
  a.period = r.pod<std::int32_t>();
  for (auto n = r.count(20); n > 0; --n) a.orbit.push_back(get_state(r));
  for (auto n = r.count(sizeof(double)); n > 0; --n) a.step_periods.push_back(r.pod<double>());
  a.gait_period = r.pod<double>();
  for (auto n = r.count(2 * sizeof(double)); n > 0; --n) {
    const double re = r.pod<double>();
    a.multipliers.emplace_back(re, r.pod<double>());
  }
  a.spectral_radius = r.pod<double>();
  return a;
}

void put(SectionWriter& w, const std::vector<Attractor>& v) {
  w.pod(static_cast<std::uint64_t>(v.size()));
  for (const Attractor& a : v) put(w, a);
}

std::vector<Attractor> get_attractors(SectionReader& r) {
  std::vector<Attractor> v;
  for (auto n = r.count(8); n > 0; --n) v.push_back(get_attractor(r));
  return v;
}

void put(SectionWriter& w, const CellOutcome& c) {
  put_enum(w, c.label);
  w.pod(static_cast<std::int32_t>(c.attractor));
  w.pod(static_cast<std::int32_t>(c.steps_to_converge));
  w.pod(static_cast<std::int32_t>(c.steps_to_fall));
  put_enum(w, c.fall_reason);
  w.pod(c.probability);
}

CellOutcome get_cell(SectionReader& r) {
  CellOutcome c;
  c.label = get_enum<CellLabel>(r, static_cast<int>(CellLabel::outside));
  c.attractor = r.pod<std::int32_t>();
  c.steps_to_converge = r.pod<std::int32_t>();
  c.steps_to_fall = r.pod<std::int32_t>();
  c.fall_reason = get_enum<FallReason>(r, static_cast<int>(kFallReasons.back()));
  c.probability = r.pod<double>();
  return c;
}

void put(SectionWriter& w, const SlopeOrbit& o) {
  w.pod(static_cast<std::int64_t>(o.index));
  w.pod(o.slope);
  put_enum(w, o.fall_reason);
  w.pod(static_cast<std::int64_t>(o.fall_step));
  w.pod(o.fall_step_period);
  w.pod(static_cast<std::int64_t>(o.first_step));
  w.flag(o.settled);
  w.pod(static_cast<std::uint64_t>(o.states.size()));
  for (const StateVector& s : o.states) put(w, s);
  w.pod(static_cast<std::uint64_t>(o.step_periods.size()));
  for (double t : o.step_periods) w.pod(t);
  w.pod(static_cast<std::int32_t>(o.distinct_points));
  w.flag(o.period.has_value());
  w.pod(static_cast<std::int32_t>(o.period.value_or(0)));
  w.pod(o.lyapunov);
  w.pod(o.lyapunov_error);
  w.pod(static_cast<std::int64_t>(o.lyapunov_steps));
  w.pod(o.lyapunov_benettin);
  w.pod(o.mean_step_period);
  put_enum(w, o.gait);
  w.pod(o.gait_spectral_radius);
}

SlopeOrbit get_orbit(SectionReader& r) {
  SlopeOrbit o;
  o.index = r.pod<std::int64_t>();
  o.slope = r.pod<double>();
  o.fall_reason = get_enum<FallReason>(r, static_cast<int>(kFallReasons.back()));
  o.fall_step = r.pod<std::int64_t>();
  o.fall_step_period = r.pod<double>();
  o.first_step = r.pod<std::int64_t>();
  o.settled = r.flag();
  for (auto n = r.count(20); n > 0; --n) o.states.push_back(get_state(r));
  for (auto n = r.count(sizeof(double)); n > 0; --n) o.step_periods.push_back(r.pod<double>());
  o.distinct_points = r.pod<std::int32_t>();
  const bool has_period = r.flag();
  const auto period = r.pod<std::int32_t>();
  if (has_period) o.period = period;
  o.lyapunov = r.pod<double>();
  o.lyapunov_error = r.pod<double>();
  o.lyapunov_steps = r.pod<std::int64_t>();
  o.lyapunov_benettin = r.pod<double>();
  o.mean_step_period = r.pod<double>();
  o.gait = get_enum<GaitStatus>(r, static_cast<int>(GaitStatus::unstable));
  o.gait_spectral_radius = r.pod<double>();
  return o;
}

void put(SectionWriter& w, const CaseResult& c) {
  w.pod(static_cast<std::int64_t>(c.steps_walked));
  w.flag(c.fell);
  put_enum(w, c.fall_reason);
  w.flag(c.converged);
  w.flag(c.succeeded);
  w.pod(static_cast<std::int64_t>(c.converged_at));
  w.pod(c.final_change);
  w.pod(c.window_change);
  w.pod(c.mean_abs_u);
  w.pod(c.mean_step_period);
  put(w, c.final_state);
}

CaseResult get_case(SectionReader& r) {
  CaseResult c;
  c.steps_walked = r.pod<std::int64_t>();
  c.fell = r.flag();
  c.fall_reason = get_enum<FallReason>(r, static_cast<int>(kFallReasons.back()));
  c.converged = r.flag();
  c.succeeded = r.flag();
  c.converged_at = r.pod<std::int64_t>();
  c.final_change = r.pod<double>();
  c.window_change = r.pod<double>();
  c.mean_abs_u = r.pod<double>();
  c.mean_step_period = r.pod<double>();
  c.final_state = get_state(r);
  return c;
}

void put(SectionWriter& w, const SlopeComparison& c) {
  w.pod(static_cast<std::int32_t>(c.index));
  w.pod(c.slope);
  w.pod(static_cast<std::uint64_t>(c.rows.size()));
  for (const ComparisonRow& x : c.rows) {
    w.string(x.controller);
    w.string(x.resolved);
    w.pod(x.slope);
    w.string(x.status);
    w.flag(x.gait);
    w.flag(x.stable);
    w.pod(x.spectral_radius);
    put(w, x.gait_state);
    for (double v : {x.gait_period, x.step_length, x.gait_u_rms, x.gait_cost_of_transport, x.walk_u_rms,
                     x.walk_cost_of_transport, x.basin_fraction})
      w.pod(v);
    w.pod(static_cast<std::int64_t>(x.walk_steps_walked));
    w.pod(static_cast<std::int32_t>(x.starts_walked));
    w.pod(static_cast<std::int64_t>(x.steps_a));
    w.pod(static_cast<std::int64_t>(x.steps_b));
    w.string(x.outcome_a);
    w.string(x.outcome_b);
    w.string(x.assessment);
  }
}

SlopeComparison get_slope_comparison(SectionReader& r) {
  SlopeComparison c;
  c.index = r.pod<std::int32_t>();
  c.slope = r.pod<double>();
  // A row takes at least its fixed-size fields and eight string lengths.
  for (auto n = r.count(120); n > 0; --n) {
    ComparisonRow x;
    x.controller = r.string();
    x.resolved = r.string();
    x.slope = r.pod<double>();
    x.status = r.string();
    x.gait = r.flag();
    x.stable = r.flag();
    x.spectral_radius = r.pod<double>();
    x.gait_state = get_state(r);
    for (double* v : {&x.gait_period, &x.step_length, &x.gait_u_rms, &x.gait_cost_of_transport, &x.walk_u_rms,
                      &x.walk_cost_of_transport, &x.basin_fraction})
      *v = r.pod<double>();
    x.walk_steps_walked = r.pod<std::int64_t>();
    x.starts_walked = r.pod<std::int32_t>();
    x.steps_a = r.pod<std::int64_t>();
    x.steps_b = r.pod<std::int64_t>();
    x.outcome_a = r.string();
    x.outcome_b = r.string();
    x.assessment = r.string();
    c.rows.push_back(std::move(x));
  }
  return c;
}

void put(SectionWriter& w, const SlopeBasins& s) {
  w.pod(static_cast<std::int64_t>(s.index));
  w.pod(s.slope);
  for (long v : {s.total, s.walking, s.fell, s.invalid, s.outside}) w.pod(static_cast<std::int64_t>(v));
  w.pod(static_cast<std::uint64_t>(s.attractors.size()));
  for (const SweepAttractor& a : s.attractors) {
    put(w, a.attractor);
    w.pod(static_cast<std::int64_t>(a.cells));
    w.pod(static_cast<std::int32_t>(a.branch));
  }
}

SlopeBasins get_slope_basins(SectionReader& r) {
  SlopeBasins s;
  s.index = r.pod<std::int64_t>();
  s.slope = r.pod<double>();
  for (long* v : {&s.total, &s.walking, &s.fell, &s.invalid, &s.outside}) *v = r.pod<std::int64_t>();
  for (auto n = r.count(40); n > 0; --n) {
    SweepAttractor a;
    a.attractor = get_attractor(r);
    a.cells = r.pod<std::int64_t>();
    a.branch = r.pod<std::int32_t>();
    s.attractors.push_back(std::move(a));
  }
  return s;
}

}  // namespace saunter::analysis::detail
