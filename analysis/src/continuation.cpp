#include "saunter/analysis/continuation.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/model/slope_trig.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "saunter/analysis/fixed_point_search.hpp"

namespace saunter::analysis {

void ContinuationOptions::validate() const {
  require_valid_slope("slope_min", slope_min);
  require_valid_slope("slope_max", slope_max);
  require_option(slope_min < slope_max, "slope_min", format_g(slope_min), "must be below {slope_max} = " + format_g(slope_max));
  require_option(std::isfinite(min_step) && min_step > 0, "min_step", format_g(min_step), "must be finite and > 0");
  require_option(std::isfinite(max_step) && max_step >= min_step, "max_step", format_g(max_step),
                 "must be finite and >= {min_step} = " + format_g(min_step));
  require_option(std::isfinite(initial_step) && initial_step >= min_step && initial_step <= max_step, "initial_step",
                 format_g(initial_step), "must be in [{min_step}, {max_step}] = [" + format_g(min_step) + ", " +
                                             format_g(max_step) + "]");
  require_option(max_points >= 2, "max_points", std::to_string(max_points), "must be >= 2");
  require_option(max_period >= 1 && max_period <= 1024, "max_period", std::to_string(max_period), "must be in [1, 1024]");
  require_option(max_period >= newton.period, "max_period", std::to_string(max_period),
                 "must be >= {period} = " + std::to_string(newton.period));
  require_option(std::isfinite(max_slope_step) && max_slope_step >= 0, "max_slope_step", format_g(max_slope_step),
                 "must be finite and >= 0");
  require_option(std::isfinite(locate_tolerance) && locate_tolerance > 0, "locate_tolerance", format_g(locate_tolerance),
                 "must be finite and > 0");
  newton.validate();
}

std::string to_string(SpecialKind k) {
  switch (k) {
    case SpecialKind::period_doubling: return "period_doubling";
    case SpecialKind::fold: return "fold";
    case SpecialKind::torus: return "torus";
    case SpecialKind::fall: return "fall";
    case SpecialKind::boundary: return "boundary";
  }
  return "unknown";
}

namespace {

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;

struct Point {
  Vec z;  // (section state, slope)
  PeriodicMapResult pm;
  Vec t;  // unit tangent, oriented along the continuation
  FloquetAnalysis fl;
};

enum class Corr { ok, fell, failed };

// Test functions whose sign changes mark the special points between two branch points.
struct Tests {
  double pd, fold, torus;
  bool has_pair;
};

Tests tests_of(const Point& p) {
  const Mat J = p.pm.dF_ds;
  const Eigen::Index d = J.rows();
  Tests t{};
  t.pd = (J + Mat::Identity(d, d)).determinant();
  t.fold = (J - Mat::Identity(d, d)).determinant();
  t.has_pair = false;
  t.torus = 0.0;
  for (const auto& m : p.fl.multipliers)
    if (std::abs(m.imag()) > 1e-9) {
      t.torus = std::max(t.has_pair ? t.torus + 1.0 : -INFINITY, std::abs(m)) - 1.0;
      t.has_pair = true;
    }
  return t;
}

class Continuer {
 public:
  Continuer(StepMap& map, Controller& ctl, const ContinuationOptions& opt)
      : map_(map), ctl_(ctl), opt_(opt), d_(map.model().section_dim()) {}

  ContinuationResult run(const StateVector& start, double slope0) {
    NewtonOptions newton = opt_.newton;
    const FixedPoint fp = find_fixed_point(map_, start, slope0, ctl_, newton);
    if (!fp.converged()) {
      SpecialPoint sp;
      sp.kind = SpecialKind::fall;
      sp.slope = slope0;
      sp.state = start;
      sp.period = newton.period;
      sp.note = "no gait at the start: " + fp.message;
      res_.special.push_back(sp);
      return res_;
    }
    queue_.push_back({fp.state, slope0, newton.period, -1, 0, 0.0, Vec()});
    while (!queue_.empty() && res_.branches.size() < 32) {
      const Seed seed = queue_.front();
      queue_.pop_front();
      follow(seed);
    }
    finish_cascade();
    return res_;
  }

 private:
  struct Seed {
    StateVector s;
    double slope;
    int period;
    int parent;
    int direction;    // 0: both directions (as the options say); 1: away from `from` only
    double pd_slope;  // where it was switched from
    Vec from;         // the period-doubling point it bifurcates from (direction 1)
  };

  bool eval(const Vec& z, int k, PeriodicMapResult& pm) {
    const StateVector s = z.head(d_);
    if (!s.allFinite() || !std::isfinite(z[d_]) || map_.model().invalid_start(s, z[d_])) return false;
    pm = periodic_map(map_, s, z[d_], ctl_, k);
    return pm.walked();
  }

  static bool lower_period(const PeriodicMapResult& pm, int k) {
    for (int p = 1; p < k; ++p) {
      if (k % p) continue;
      bool repeats = true;
      for (int i = p; i < k && repeats; ++i)
        repeats = (pm.points[static_cast<std::size_t>(i)] - pm.points[static_cast<std::size_t>(i - p)]).cwiseAbs().maxCoeff() < 1e-6;
      if (repeats) return true;
    }
    return false;
  }

  Mat jacobian(const PeriodicMapResult& pm) const {
    Mat J(d_, d_ + 1);
    J.leftCols(d_) = Mat(pm.dF_ds) - Mat::Identity(d_, d_);
    J.col(d_) = Vec(pm.dF_dslope);
    return J;
  }

  // Null vector of J (d x d+1), oriented like `ref`.
  Vec tangent(const Mat& J, const Vec& ref) const {
    Mat A(d_ + 1, d_ + 1);
    A.topRows(d_) = J;
    A.row(d_) = ref.transpose();
    Vec b = Vec::Zero(d_ + 1);
    b[d_] = 1.0;
    Vec t = A.fullPivLu().solve(b);
    t.normalize();
    if (t.dot(ref) < 0) t = -t;
    return t;
  }

  // Newton on [F(z); t.(z - zp)] = 0 from the prediction zp.
  Corr correct(const Vec& zp, const Vec& t, int k, Point& out) {
    Vec z = zp;
    PeriodicMapResult pm;
    for (int it = 0; it < 12; ++it) {
      if (!eval(z, k, pm)) return Corr::fell;
      const Vec F = Vec(pm.end) - z.head(d_);
      const double res = F.cwiseAbs().maxCoeff();
      if (res < opt_.newton.tolerance && it > 0) {
        // A period-k branch may pass close to the branch of a divisor of k (whose points are fixed
        // points of P^k too): landing there is a failed step, not a point of this branch.
        if (k > 1 && lower_period(pm, k)) return Corr::failed;
        out.z = z;
        out.pm = pm;
        out.fl = floquet(pm.dF_ds);
        out.t = tangent(jacobian(pm), t);
        return Corr::ok;
      }
      Mat A(d_ + 1, d_ + 1);
      A.topRows(d_) = jacobian(pm);
      A.row(d_) = t.transpose();
      Vec rhs(d_ + 1);
      rhs.head(d_) = -F;
      rhs[d_] = -t.dot(z - zp);
      const Vec dz = A.fullPivLu().solve(rhs);
      if (!dz.allFinite()) return Corr::failed;
      z += dz;
      if (dz.norm() > 0.5) return Corr::failed;  // diverging: shrink the step instead
    }
    return Corr::failed;
  }

  // Bisection along the secant from a to b for the sign change of test function `f`, to the
  // location tolerance in arclength (which bounds the error in slope).
  bool locate(const Point& a, const Point& b, int k, const std::function<double(const Point&)>& f, Point& at) {
    const double fa = f(a);
    double lo = 0.0, hi = 1.0;
    const Vec dz = b.z - a.z;
    const double len = dz.norm();
    const Vec dir = dz / len;
    Point best = b;
    while ((hi - lo) * len > 0.5 * opt_.locate_tolerance) {
      const double mid = 0.5 * (lo + hi);
      Point p;
      if (correct(a.z + mid * dz, dir, k, p) != Corr::ok) return false;
      if ((f(p) > 0) == (fa > 0)) lo = mid;
      else hi = mid, best = p;
    }
    at = best;
    return true;
  }

  void add_special(SpecialKind kind, int branch, int k, const Point& p, const std::string& note = "") {
    SpecialPoint sp;
    sp.kind = kind;
    sp.branch = branch;
    sp.period = k;
    sp.slope = p.z[d_];
    sp.state = p.z.head(d_);
    sp.floquet = p.fl;
    sp.note = note;
    res_.special.push_back(sp);
  }

  static BranchPoint to_branch_point(const Point& p, int d) {
    return {p.z[d], p.z.head(d), p.pm.gait_period, p.fl};
  }

  // Follows one direction from p; returns the points after p and why it stopped.
  std::vector<Point> march(Point p, int k, int branch, std::string& why) {
    std::vector<Point> out;
    double h = opt_.initial_step;
    bool last_fell = false;
    while (static_cast<int>(out.size()) < opt_.max_points) {
      Point q;
      const Corr c = correct(p.z + h * p.t, p.t, k, q);
      if (c != Corr::ok) {
        last_fell = c == Corr::fell;
        h *= 0.5;
        if (h < opt_.min_step) {
          why = last_fell ? "fall" : "corrector_failure";
          add_special(last_fell ? SpecialKind::fall : SpecialKind::boundary, branch, k, p,
                      last_fell ? "the gait stops existing: every continuation beyond this point falls"
                                : "the corrector failed to converge");
          return out;
        }
        continue;
      }
      const double dslope_max = opt_.max_slope_step > 0 ? opt_.max_slope_step : (opt_.slope_max - opt_.slope_min) / 200;
      if (std::abs(q.z[d_] - p.z[d_]) > dslope_max && h > opt_.min_step) {
        h *= 0.5;
        continue;
      }
      // Leaving the interval: end on its boundary.
      const double sl = q.z[d_];
      if (sl > opt_.slope_max || sl < opt_.slope_min) {
        const double bound = sl > opt_.slope_max ? opt_.slope_max : opt_.slope_min;
        NewtonOptions nw = opt_.newton;
        nw.period = k;
        const FixedPoint fb = find_fixed_point(map_, q.z.head(d_), bound, ctl_, nw);
        if (fb.converged()) {
          Point e;
          e.z = Vec(d_ + 1);
          e.z.head(d_) = Vec(fb.state);
          e.z[d_] = bound;
          eval(e.z, k, e.pm);
          e.fl = floquet(e.pm.dF_ds);
          e.t = tangent(jacobian(e.pm), p.t);
          detect(p, e, k, branch);
          out.push_back(e);
        }
        why = "boundary";
        return out;
      }
      detect(p, q, k, branch);
      out.push_back(q);
      // Larger steps where the corrector converges at once.
      h = std::min(opt_.max_step, h * 1.6);
      p = q;
    }
    why = "max_points";
    return out;
  }

  void detect(const Point& a, const Point& b, int k, int branch) {
    const Tests ta = tests_of(a), tb = tests_of(b);
    if ((ta.pd > 0) != (tb.pd > 0)) {
      Point at;
      if (locate(a, b, k, [](const Point& p) { return tests_of(p).pd; }, at)) {
        add_special(SpecialKind::period_doubling, branch, k, at);
        if (2 * k <= opt_.max_period) switch_branch(at, k, branch);
        else pd_beyond_.push_back({branch, at.z[d_]});
      }
    }
    if ((ta.fold > 0) != (tb.fold > 0)) {
      Point at;
      if (locate(a, b, k, [](const Point& p) { return tests_of(p).fold; }, at)) add_special(SpecialKind::fold, branch, k, at);
    }
    if (ta.has_pair && tb.has_pair && (ta.torus > 0) != (tb.torus > 0)) {
      Point at;
      if (locate(a, b, k, [](const Point& p) { return tests_of(p).torus; }, at)) add_special(SpecialKind::torus, branch, k, at);
    }
  }

  // Period-2k orbit bifurcating at the period doubling `at` (of a period-k branch): Newton on
  // P^{2k} from the PD point displaced along the critical eigenvector, just past the PD slope.
  void switch_branch(const Point& at, int k, int branch) {
    const Eigen::EigenSolver<Mat> es(Mat(at.pm.dF_ds));
    Eigen::Index ic = 0;
    for (Eigen::Index i = 1; i < es.eigenvalues().size(); ++i)
      if (std::abs(es.eigenvalues()[i] + 1.0) < std::abs(es.eigenvalues()[ic] + 1.0)) ic = i;
    Vec v = es.eigenvectors().col(ic).real();
    v.normalize();
    NewtonOptions nw = opt_.newton;
    nw.period = 2 * k;
    const StateVector s0 = at.z.head(d_);
    const double phi = at.z[d_];
    for (double dphi : {1e-5, 1e-4, 1e-3})
      for (int side : {+1, -1})
        for (double eps : {0.3, 1.0, 3.0}) {
          const double sl = phi + side * dphi;
          const StateVector guess = s0 + eps * std::sqrt(dphi) * StateVector(v);
          if (map_.model().invalid_start(guess, sl)) continue;
          const FixedPoint f = find_fixed_point(map_, guess, sl, ctl_, nw);
          if (!f.converged() || minimal_period(f, 1e-7) != 2 * k) continue;
          queue_.push_back({f.state, sl, 2 * k, branch, 1, phi, at.z});
          return;
        }
    SpecialPoint* last = &res_.special.back();
    last->note = "no period-" + std::to_string(2 * k) + " orbit found near it";
  }

  void follow(const Seed& seed) {
    Branch br;
    br.id = static_cast<int>(res_.branches.size()) + 1;
    br.period = seed.period;
    br.parent = seed.parent;
    if (seed.parent > 0) cascade_links_.push_back({seed.parent, br.id, seed.pd_slope});
    Point p0;
    p0.z = Vec(d_ + 1);
    p0.z.head(d_) = Vec(seed.s);
    p0.z[d_] = seed.slope;
    if (!eval(p0.z, seed.period, p0.pm)) return;
    p0.fl = floquet(p0.pm.dF_ds);
    // Orientation: increasing slope, or for a switched branch away from its period doubling
    // (near the pitchfork the tangent is almost orthogonal to the slope axis).
    Vec ref = Vec::Zero(d_ + 1);
    ref[d_] = 1.0;
    if (seed.direction == 1) ref = (p0.z - seed.from).normalized();
    p0.t = tangent(jacobian(p0.pm), ref);
    const int id = br.id;
    res_.branches.push_back(br);
    std::string why_fwd, why_back;
    const std::vector<Point> fwd = march(p0, seed.period, id, why_fwd);
    std::vector<Point> back;
    if (seed.direction == 0 && opt_.both_directions) {
      Point pb = p0;
      pb.t = -p0.t;
      back = march(pb, seed.period, id, why_back);
    }
    Branch& b = res_.branches[static_cast<std::size_t>(id - 1)];
    for (auto it = back.rbegin(); it != back.rend(); ++it) b.points.push_back(to_branch_point(*it, d_));
    b.points.push_back(to_branch_point(p0, d_));
    for (const Point& q : fwd) b.points.push_back(to_branch_point(q, d_));
    b.end = back.empty() && why_back.empty() ? why_fwd : why_back + " | " + why_fwd;
  }

  // The cascade: follow parent -> child links from the start branch, one period doubling each,
  // plus the first period doubling of the last branch (not switched because of max_period).
  void finish_cascade() {
    int branch = 1;
    while (true) {
      auto it = std::find_if(cascade_links_.begin(), cascade_links_.end(), [&](const auto& l) { return l.parent == branch; });
      if (it == cascade_links_.end()) break;
      res_.cascade.push_back(it->slope);
      branch = it->child;
    }
    auto beyond = std::find_if(pd_beyond_.begin(), pd_beyond_.end(), [&](const auto& p) { return p.first == branch; });
    if (beyond != pd_beyond_.end() && !res_.cascade.empty()) res_.cascade.push_back(beyond->second);
    for (std::size_t i = 1; i + 1 < res_.cascade.size(); ++i)
      res_.feigenbaum_ratios.push_back((res_.cascade[i] - res_.cascade[i - 1]) / (res_.cascade[i + 1] - res_.cascade[i]));
  }

  struct Link {
    int parent, child;
    double slope;
  };

  StepMap& map_;
  Controller& ctl_;
  const ContinuationOptions& opt_;
  int d_;
  ContinuationResult res_;
  std::deque<Seed> queue_;
  std::vector<Link> cascade_links_;
  std::vector<std::pair<int, double>> pd_beyond_;
};

}  // namespace

ContinuationResult continue_in_slope(StepMap& map, Controller& ctl, const StateVector& start, double slope0,
                                     const ContinuationOptions& opt) {
  opt.validate();
  if (start.size() != map.model().section_dim())
    throw std::invalid_argument("start state has " + std::to_string(start.size()) + " values; model " +
                                map.model().name() + " has " + std::to_string(map.model().section_dim()));
  if (!(slope0 >= opt.slope_min && slope0 <= opt.slope_max))
    throw std::invalid_argument("start slope " + format_g(slope0) + " is outside the continuation range");
  Continuer c(map, ctl, opt);
  return c.run(start, slope0);
}

}  // namespace saunter::analysis
