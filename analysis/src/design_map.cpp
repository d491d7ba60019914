#include "saunter/analysis/design_map.hpp"

#include <cmath>
#include <optional>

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
  {
    StepMap map(base, iopt);
    PassiveController ctl;
    r.start = continue_in_slope(map, ctl, start, slope0, opt.continuation);
  }
  std::vector<const SpecialPoint*> starts;
  for (const auto& sp : r.start.special)
    if (curve_kind(sp.kind)) starts.push_back(&sp);
  std::vector<BifurcationCurve> curves(starts.size());
  std::vector<std::vector<Codim2Point>> codim2(starts.size());
  ParallelOptions po;
  po.threads = opt.threads;
  parallel_for(static_cast<long>(starts.size()), po, [&](long i) {
    const SpecialPoint& sp = *starts[static_cast<std::size_t>(i)];
    CurveOptions co = opt.curve;
    co.period = sp.period;
    curves[static_cast<std::size_t>(i)] = continue_bifurcation_curve(base, iopt, *curve_kind(sp.kind), sp.state, sp.slope, co,
                                                                     codim2[static_cast<std::size_t>(i)], 0);
  });
  for (std::size_t i = 0; i < starts.size(); ++i) {
    const SpecialPoint& sp = *starts[i];
    bool duplicate = false;
    for (const auto& c : r.curves)
      if (c.kind == curves[i].kind && c.period == curves[i].period && passes_through(c, sp.slope, r.base_param)) {
        r.skipped.push_back(to_string(sp.kind) + " at slope " + format_exact(sp.slope) + ": on curve " + std::to_string(c.id));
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

}  // namespace saunter::analysis
