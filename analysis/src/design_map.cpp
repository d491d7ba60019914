#include "saunter/analysis/design_map.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <optional>

#include "saunter/analysis/fixed_point.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/sim/step_map.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/parallel.hpp"

namespace saunter::analysis {

void DesignMapOptions::validate() const {
  continuation.validate();
  curve.validate();
}

namespace {

std::optional<CurveKind> curve_kind(SpecialKind k) {
  if (k == SpecialKind::period_doubling) return CurveKind::period_doubling;
  if (k == SpecialKind::fold) return CurveKind::fold;
  if (k == SpecialKind::torus) return CurveKind::torus;
  return std::nullopt;
}

// Whether curve c passes through (slope, param): its polyline crosses param within 1e-4 of slope
// (curve points lie a few 1e-3 apart, so a chord is that close to the curve).
bool passes_through(const BifurcationCurve& c, double slope, double param) {
  for (std::size_t i = 1; i < c.points.size(); ++i) {
    const CurvePoint &a = c.points[i - 1], &b = c.points[i];
    if ((a.param - param) * (b.param - param) > 0 || a.param == b.param) continue;
    const double s = a.slope + (param - a.param) / (b.param - a.param) * (b.slope - a.slope);
    if (std::abs(s - slope) < 1e-4) return true;
  }
  return false;
}

}  // namespace

DesignMap design_map(const ModelPtr& base, const IntegratorOptions& iopt, const StateVector& start, double slope0,
                     const DesignMapOptions& opt) {
  opt.validate();
  DesignMap r;
  r.base_param = parameter_value(*base, opt.curve.direction);
  std::vector<double> values = opt.start_values;
  if (values.empty()) values.push_back(r.base_param);
  std::vector<ModelPtr> models;
  for (double v : values) {
    models.push_back(v == r.base_param ? base : base->moved_along(opt.curve.direction, v - r.base_param));
    StepMap map(models.back(), iopt);
    PassiveController ctl;
    r.starts.push_back({v, continue_in_slope(map, ctl, start, slope0, opt.continuation)});
  }
  struct Seed {
    const SpecialPoint* point;
    std::size_t run;
  };
  std::vector<Seed> starts;
  for (std::size_t k = 0; k < r.starts.size(); ++k)
    for (const auto& sp : r.starts[k].result.special)
      if (curve_kind(sp.kind)) starts.push_back({&sp, k});
  std::vector<BifurcationCurve> curves(starts.size());
  std::vector<std::vector<Codim2Point>> codim2(starts.size());
  ParallelOptions po;
  po.threads = opt.threads;
  parallel_for(static_cast<long>(starts.size()), po, [&](long i) {
    const Seed& seed = starts[static_cast<std::size_t>(i)];
    const SpecialPoint& sp = *seed.point;
    CurveOptions co = opt.curve;
    co.period = sp.period;
    curves[static_cast<std::size_t>(i)] = continue_bifurcation_curve(models[seed.run], iopt, *curve_kind(sp.kind), sp.state,
                                                                     sp.slope, co, codim2[static_cast<std::size_t>(i)], 0);
  });
  for (std::size_t i = 0; i < starts.size(); ++i) {
    const SpecialPoint& sp = *starts[i].point;
    const double at = r.starts[starts[i].run].param;
    bool duplicate = false;
    for (const auto& c : r.curves)
      if (c.kind == curves[i].kind && c.period == curves[i].period && passes_through(c, sp.slope, at)) {
        r.skipped.push_back(to_string(sp.kind) + " at slope " + format_exact(sp.slope) + ", " + opt.curve.direction.name() +
                            " = " + format_exact(at) + ": on curve " + std::to_string(c.id));
        duplicate = true;
        break;
      }
    if (duplicate) continue;
    curves[i].id = static_cast<int>(r.curves.size()) + 1;
    for (auto& c : codim2[i]) c.curve = curves[i].id, r.codim2.push_back(c);
    r.curves.push_back(std::move(curves[i]));
  }
  return r;
}

namespace {

// Whether the multipliers other than the critical one(s) of a curve point are inside the unit
// circle (the gait is stable on one side of the curve there).
bool others_inside(CurveKind kind, const FloquetAnalysis& f) {
  const auto& mu = f.multipliers;
  std::vector<bool> critical(mu.size(), false);
  double best = INFINITY;
  std::size_t bi = 0, bj = 0;
  for (std::size_t i = 0; i < mu.size(); ++i)
    for (std::size_t j = kind == CurveKind::torus ? i + 1 : i; j < mu.size(); ++j) {
      const double d = kind == CurveKind::torus ? std::abs(mu[i] * mu[j] - 1.0)
                                                : std::abs(mu[i] - (kind == CurveKind::fold ? 1.0 : -1.0));
      if (d < best && (kind != CurveKind::torus || std::abs(mu[i].imag()) > 1e-9)) best = d, bi = i, bj = j;
      if (kind != CurveKind::torus) break;
    }
  critical[bi] = critical[bj] = true;
  for (std::size_t i = 0; i < mu.size(); ++i)
    if (!critical[i] && std::abs(mu[i]) >= 1.0) return false;
  return true;
}

}  // namespace

std::vector<StabilityChartRow> stability_chart(const DesignMap& map, const ModelPtr& base, const IntegratorOptions& iopt,
                                               const StateVector& start, const DesignMapOptions& opt, int count) {
  std::vector<StabilityChartRow> rows;
  const CurveOptions& c = opt.curve;
  StateVector guess = start;
  for (int k = 0; k < count; ++k) {
    StabilityChartRow row;
    row.param = c.param_min + (c.param_max - c.param_min) * k / (count - 1);
    row.stable_min = row.stable_max = std::numeric_limits<double>::quiet_NaN();
    try {
      StepMap step(base->moved_along(c.direction, row.param - map.base_param), iopt);
      PassiveController ctl;
      const FixedPoint fp = find_fixed_point(step, guess, c.slope_min, ctl);
      if (fp.converged() && fp.floquet.stable) row.stable_min = c.slope_min, guess = fp.state;
    } catch (const std::invalid_argument&) {
    }
    for (const auto& curve : map.curves) {
      if (curve.period != 1) continue;
      for (std::size_t i = 1; i < curve.points.size(); ++i) {
        const CurvePoint &a = curve.points[i - 1], &b = curve.points[i];
        if ((a.param - row.param) * (b.param - row.param) > 0 || a.param == b.param) continue;
        const double w = (row.param - a.param) / (b.param - a.param);
        const double s = a.slope + w * (b.slope - a.slope);
        if (!others_inside(curve.kind, (w < 0.5 ? a : b).floquet) || s <= c.slope_min) continue;
        if (!(s >= row.stable_max)) row.stable_max = s, row.bound = to_string(curve.kind), row.curve = curve.id;
      }
    }
    if (std::isnan(row.stable_min)) row.stable_max = std::numeric_limits<double>::quiet_NaN(), row.bound.clear(), row.curve = 0;
    rows.push_back(row);
  }
  return rows;
}

}  // namespace saunter::analysis
