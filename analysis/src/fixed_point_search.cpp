#include "saunter/analysis/fixed_point_search.hpp"
#include "saunter/util/option_error.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <nlopt.hpp>

namespace saunter::analysis {

void SearchOptions::validate(int section_dim) const {
  require_option(period >= 1, "period", std::to_string(period), "must be >= 1");
  require_option(starts >= 1, "starts", std::to_string(starts), "must be >= 1");
  require_option(max_evaluations >= 10, "max_evaluations", std::to_string(max_evaluations), "must be >= 10");
  if (box) {
    if (box->lo.size() != section_dim || box->hi.size() != section_dim)
      throw OptionError("box", "", "must have " + std::to_string(section_dim) + " values per bound");
    for (int i = 0; i < section_dim; ++i)
      if (!(std::isfinite(box->lo[i]) && std::isfinite(box->hi[i]) && box->lo[i] < box->hi[i]))
        throw OptionError("box", "", "need finite lo < hi in every coordinate");
  }
  newton.validate();
}

int minimal_period(const FixedPoint& fp, double tol) {
  const int k = static_cast<int>(fp.orbit.size());
  for (int p = 1; p < k; ++p) {
    if (k % p) continue;
    bool repeats = true;
    for (int i = p; i < k && repeats; ++i) repeats = (fp.orbit[static_cast<std::size_t>(i)] - fp.orbit[static_cast<std::size_t>(i - p)]).cwiseAbs().maxCoeff() < tol;
    if (repeats) return p;
  }
  return k;
}

namespace {

struct Objective {
  StepMap* map;
  Controller* ctl;
  double slope;
  int period;
  const std::atomic<bool>* stop;  // set: every evaluation returns at once (the search ends after it)
  bool cut = false;               // an evaluation returned early because of stop
};

// |P^k(s) - s|^2, or a penalty growing with how early the walk fails (keeps BOBYQA moving).
double objective(unsigned n, const double* x, double*, void* data) {
  auto* o = static_cast<Objective*>(data);
  StateVector s(static_cast<Eigen::Index>(n));
  for (unsigned i = 0; i < n; ++i) s[i] = x[i];
  if (o->map->model().invalid_start(s, o->slope)) return 1e6;
  StateVector cur = s;
  for (int i = 0; i < o->period; ++i) {
    if (o->stop && o->stop->load(std::memory_order_relaxed)) {
      o->cut = true;
      return 1e6;
    }
    if (o->map->model().invalid_start(cur, o->slope)) return 1e3 * (o->period - i + 1);
    const StepResult r = o->map->step(cur, o->slope, *o->ctl, i);
    if (!r.walked()) return 1e3 * (o->period - i);
    cur = r.section;
  }
  return (cur - s).squaredNorm();
}

bool on_same_orbit(const FixedPoint& a, const FixedPoint& b, double tol) {
  for (const StateVector& p : a.orbit)
    if ((p - b.state).cwiseAbs().maxCoeff() < tol) return true;
  return false;
}

}  // namespace

std::vector<FixedPoint> search_fixed_points(StepMap& map, double slope, Controller& ctl, const SearchOptions& opt) {
  const int d = map.model().section_dim();
  opt.validate(d);
  const SectionBox box = opt.box.value_or(map.model().plausible_section_box(slope));
  NewtonOptions newton = opt.newton;
  newton.period = opt.period;
  newton.stop = opt.stop;
  std::mt19937_64 rng(opt.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Objective obj{&map, &ctl, slope, opt.period, opt.stop};
  std::vector<FixedPoint> found;
  std::vector<double> lo(box.lo.data(), box.lo.data() + d), hi(box.hi.data(), box.hi.data() + d);
  for (int k = 0; k < opt.starts; ++k) {
    if (opt.stop && opt.stop->load(std::memory_order_relaxed)) break;
    // A start cut short by stop is not done (the job counts the starts it finished).
    struct Done {
      const std::function<void()>& f;
      const bool& cut;
      ~Done() {
        if (f && !cut) f();
      }
    } done{opt.on_start_done, obj.cut};
    std::vector<double> x(static_cast<std::size_t>(d));
    for (int i = 0; i < d; ++i) x[static_cast<std::size_t>(i)] = lo[static_cast<std::size_t>(i)] + unit(rng) * (hi[static_cast<std::size_t>(i)] - lo[static_cast<std::size_t>(i)]);
    double fval = objective(static_cast<unsigned>(d), x.data(), nullptr, &obj);
    if (fval >= 1e3) continue;  // a start that falls at once tells BOBYQA nothing
    nlopt::opt local(d == 1 ? nlopt::LN_COBYLA : nlopt::LN_BOBYQA, static_cast<unsigned>(d));
    local.set_lower_bounds(lo);
    local.set_upper_bounds(hi);
    local.set_min_objective(objective, &obj);
    local.set_maxeval(opt.max_evaluations);
    local.set_ftol_abs(1e-20);
    local.set_xtol_rel(1e-10);
    try {
      local.optimize(x, fval);
    } catch (const std::exception&) {
      // NLopt signals roundoff limits and the like by exceptions; x holds its best point so far.
    }
    if (obj.cut) break;
    if (!(fval < 1e-4)) continue;  // not near a fixed point
    StateVector guess(d);
    for (int i = 0; i < d; ++i) guess[i] = x[static_cast<std::size_t>(i)];
    FixedPoint fp = find_fixed_point(map, guess, slope, ctl, newton);
    if (fp.message == "stopped") obj.cut = true;
    if (!fp.converged()) continue;
    if (minimal_period(fp, 1e-6) < opt.period) continue;
    const bool known = std::any_of(found.begin(), found.end(),
                                   [&](const FixedPoint& f) { return on_same_orbit(f, fp, opt.distinct_tolerance * 10); });
    if (!known) found.push_back(std::move(fp));
  }
  std::sort(found.begin(), found.end(), [](const FixedPoint& a, const FixedPoint& b) {
    return a.floquet.spectral_radius < b.floquet.spectral_radius;
  });
  return found;
}

}  // namespace saunter::analysis
