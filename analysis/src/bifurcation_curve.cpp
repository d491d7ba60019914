#include "saunter/analysis/bifurcation_curve.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <utility>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <nlohmann/json.hpp>

#include "saunter/control/passive_controller.hpp"
#include "saunter/model/slope_trig.hpp"
#include "saunter/sim/step_map.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"
#include "detail/codim2_test_functions.hpp"
#include "detail/pd_normal_form.hpp"

namespace saunter::analysis {

std::string to_string(CurveKind k) {
  switch (k) {
    case CurveKind::period_doubling: return "period_doubling";
    case CurveKind::fold: return "fold";
    case CurveKind::torus: return "torus";
  }
  return "?";
}

std::string to_string(Codim2Kind k) {
  switch (k) {
    case Codim2Kind::parameter_turning_point: return "parameter_turning_point";
    case Codim2Kind::end_of_walking: return "end_of_walking";
    case Codim2Kind::resonance_1_2: return "resonance_1_2";
    case Codim2Kind::resonance_1_1: return "resonance_1_1";
    case Codim2Kind::fold_flip: return "fold_flip";
    case Codim2Kind::pd_torus: return "pd_torus";
    case Codim2Kind::fold_torus: return "fold_torus";
    case Codim2Kind::neutral_saddle: return "neutral_saddle";
    case Codim2Kind::generalized_period_doubling: return "generalized_period_doubling";
  }
  return "?";
}

void CurveOptions::validate() const {
  require_option(std::isfinite(param_min) && std::isfinite(param_max) && param_min < param_max, "param_min",
                 format_g(param_min), "must be finite and below {param_max} = " + format_g(param_max));
  require_valid_slope("slope_min", slope_min);
  require_valid_slope("slope_max", slope_max);
  require_option(slope_min < slope_max, "slope_min", format_g(slope_min), "must be below {slope_max} = " + format_g(slope_max));
  require_option(period >= 1 && period <= 1024, "period", std::to_string(period), "must be in [1, 1024]");
  require_option(std::isfinite(min_step) && min_step > 0, "min_step", format_g(min_step), "must be finite and > 0");
  require_option(std::isfinite(max_step) && max_step >= min_step, "max_step", format_g(max_step),
                 "must be finite and >= {min_step} = " + format_g(min_step));
  require_option(std::isfinite(initial_step) && initial_step >= min_step && initial_step <= max_step, "initial_step",
                 format_g(initial_step), "must be in [{min_step}, {max_step}]");
  require_option(max_points >= 1, "max_points", std::to_string(max_points), "must be >= 1");
  require_option(std::isfinite(tolerance) && tolerance > 0, "tolerance", format_g(tolerance), "must be finite and > 0");
  require_option(std::isfinite(difference_step) && difference_step > 0, "difference_step", format_g(difference_step),
                 "must be finite and > 0");
  require_option(std::isfinite(normal_form_step) && normal_form_step > 0 && normal_form_step <= 0.1, "normal_form_step",
                 format_g(normal_form_step), "must be in (0, 0.1]");
}

double parameter_value(const WalkerModel& model, const ParameterDirection& d) {
  d.check_names(model.parameter_names(), model.name());
  return model.parameters_json().at(d.name()).get<double>();
}

namespace {

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;
using Complex = std::complex<double>;
using detail::critical_distance;
using detail::critical_multipliers;

// The minors of rows p < q and columns r < s: eigenvalues mu_i mu_j (i < j), so that a pair on
// the unit circle (mu conj(mu) = 1) makes C - I singular.
Mat second_compound(const Mat& J) {
  const Eigen::Index n = J.rows(), m = n * (n - 1) / 2;
  Mat C(m, m);
  Eigen::Index a = 0;
  for (Eigen::Index p = 0; p < n; ++p)
    for (Eigen::Index q = p + 1; q < n; ++q, ++a) {
      Eigen::Index b = 0;
      for (Eigen::Index r = 0; r < n; ++r)
        for (Eigen::Index s = r + 1; s < n; ++s, ++b) C(a, b) = J(p, r) * J(q, s) - J(p, s) * J(q, r);
    }
  return C;
}

Mat condition_matrix(CurveKind kind, const Mat& J) {
  if (kind == CurveKind::period_doubling) return J + Mat::Identity(J.rows(), J.cols());
  if (kind == CurveKind::fold) return J - Mat::Identity(J.rows(), J.cols());
  const Mat C = second_compound(J);
  return C - Mat::Identity(C.rows(), C.cols());
}

struct Eval {
  Vec F;   // P^k(s) - s
  Mat DF;  // [dP^k/ds - I, dP^k/dslope, dP^k/dt]
  Mat J;   // the monodromy matrix dP^k/ds
};

struct Bordered {
  double g = 0.0;
  Vec v, w;  // right and left null vectors of the condition matrix (approximations)
};

class Follower {
 public:
  Follower(const ModelPtr& base, const IntegratorOptions& iopt, CurveKind kind, const CurveOptions& opt)
      : base_(base), iopt_(iopt), kind_(kind), opt_(opt), d_(base->section_dim()),
        p0_(parameter_value(*base, opt.direction)) {}

  double p0() const { return p0_; }
  int dim() const { return d_; }

  // P^k and its derivatives at z = (s, slope, t), t the parameter's offset from the base value.
  // Returns why not ("" if it walked).
  std::string eval(const Vec& z, Eval& e) {
    if (!z.allFinite()) return "not finite";
    const double slope = z[d_], t = z[d_ + 1];
    StepMap* map = nullptr;
    try {
      map = &map_at(t);
    } catch (const std::invalid_argument& ex) {
      return std::string("the parameters leave the model's valid range: ") + ex.what();
    }
    StateVector s = z.head(d_);
    Mat Js = Mat::Identity(d_, d_);
    Vec Jslope = Vec::Zero(d_), Jt = Vec::Zero(d_);
    for (int i = 0; i < opt_.period; ++i) {
      if (auto why = map->model().invalid_start(s, slope)) return "fell: " + *why;
      const StepJacobian sj = map->step_with_parameter_jacobian(s, slope, opt_.direction, ctl_, i);
      if (!sj.result.walked()) return "fell: " + std::string(to_string(sj.result.reason));
      const Mat A = sj.dP_ds;
      Js = A * Js;
      Jslope = A * Jslope + Vec(sj.dP_dslope);
      Jt = A * Jt + Vec(sj.dP_dparam);
      s = sj.result.section;
    }
    e.F = Vec(s) - z.head(d_);
    e.J = Js;
    e.DF.resize(d_, d_ + 2);
    e.DF.leftCols(d_) = Js - Mat::Identity(d_, d_);
    e.DF.col(d_) = Jslope;
    e.DF.col(d_ + 1) = Jt;
    return "";
  }

  void init_borders(const Mat& J) {
    const Mat A = condition_matrix(kind_, J);
    Eigen::JacobiSVD<Mat> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
    b_ = svd.matrixU().col(A.cols() - 1);
    c_ = svd.matrixV().col(A.cols() - 1);
  }
  // MatCont's update: the borders become the null vectors of the last accepted point.
  void update_borders(const Mat& J) {
    const Bordered bz = bordered(J);
    if (bz.v.allFinite() && bz.w.allFinite() && bz.v.norm() > 0 && bz.w.norm() > 0)
      c_ = bz.v.normalized(), b_ = bz.w.normalized();
  }

  // The bordered scalar g of [[A, b], [c^T, 0]] [v; g] = [0; 1]: zero exactly where A is singular.
  Bordered bordered(const Mat& J) const {
    const Mat A = condition_matrix(kind_, J);
    const Eigen::Index n = A.rows();
    Mat M = Mat::Zero(n + 1, n + 1);
    M.topLeftCorner(n, n) = A;
    M.topRightCorner(n, 1) = b_;
    M.bottomLeftCorner(1, n) = c_.transpose();
    Vec e = Vec::Zero(n + 1);
    e[n] = 1.0;
    const Vec x = M.fullPivLu().solve(e), y = M.transpose().fullPivLu().solve(e);
    return {x[n], x.head(n), y.head(n)};
  }

  // R = (P^k(s) - s, g) at z and its Jacobian in z (the last row by forward differences of g,
  // each evaluated with the exact monodromy matrix, as MatCont does).
  std::string system(const Vec& z, Vec& R, Mat& DR, Eval& e) {
    if (auto why = eval(z, e); !why.empty()) return why;
    const double g = bordered(e.J).g;
    R.resize(d_ + 1);
    R.head(d_) = e.F;
    R[d_] = g;
    DR.resize(d_ + 1, d_ + 2);
    DR.topRows(d_) = e.DF;
    for (int i = 0; i < d_ + 2; ++i) {
      Eval ei;
      double h = opt_.difference_step;
      Vec zi = z;
      zi[i] += h;
      if (!eval(zi, ei).empty()) {
        zi[i] = z[i] - h, h = -h;
        if (auto why = eval(zi, ei); !why.empty()) return why;
      }
      DR(d_, i) = (bordered(ei.J).g - g) / h;
    }
    return "";
  }

  // Newton on R = 0 with the columns `free` of z free (the rest held), plus, with a tangent, the
  // arclength condition tangent . (z - zp) = 0.
  std::string newton(Vec& z, const Vec* tangent, const Vec& zp, Eval& e, int& iterations) {
    const bool arclength = tangent != nullptr;
    const int n = d_ + (arclength ? 2 : 1);
    Vec R;
    Mat DR;
    for (iterations = 0; iterations < 12; ++iterations) {
      if (auto why = system(z, R, DR, e); !why.empty()) return why;
      if (R.cwiseAbs().maxCoeff() < opt_.tolerance && iterations > 0) {
        last_DR_ = DR;
        return "";
      }
      Mat A(n, n);
      Vec rhs(n);
      A.topRows(d_ + 1) = DR.leftCols(n);
      rhs.head(d_ + 1) = -R;
      if (arclength) {
        A.row(d_ + 1) = tangent->transpose();
        rhs[d_ + 1] = -tangent->dot(z - zp);
      }
      const Vec dz = A.fullPivLu().solve(rhs);
      if (!dz.allFinite() || dz.norm() > 0.2) return "Newton diverged";
      z.head(n) += dz;
    }
    return "Newton did not converge in 12 iterations";
  }

  // Unit null vector of DR (d+1 x d+2) oriented like `ref`.
  Vec tangent(const Mat& DR, const Vec& ref) const {
    Mat A(d_ + 2, d_ + 2);
    A.topRows(d_ + 1) = DR;
    A.row(d_ + 1) = ref.transpose();
    Vec b = Vec::Zero(d_ + 2);
    b[d_ + 1] = 1.0;
    Vec t = A.fullPivLu().solve(b);
    if (!t.allFinite() || t.norm() == 0) {
      Eigen::JacobiSVD<Mat> svd(DR, Eigen::ComputeFullV);
      t = svd.matrixV().col(d_ + 1);
    }
    t.normalize();
    if (t.dot(ref) < 0) t = -t;
    return t;
  }

  CurvePoint point_of(const Vec& z, const Eval& e) {
    CurvePoint p;
    p.state = z.head(d_);
    p.slope = z[d_];
    p.param = p0_ + z[d_ + 1];
    p.floquet = floquet(StateMatrix(e.J));
    p.critical = critical_distance(kind_, p.floquet.multipliers);
    if (kind_ == CurveKind::period_doubling) p.pd_coefficient = pd_coefficient(z, e.J);
    return p;
  }

  // The normal-form coefficient of P^k at z, from the exact monodromy matrices at the section
  // states z +- h q (same slope and parameter).
  double pd_coefficient(const Vec& z, const Mat& J) {
    const detail::JacobianAt at = [&](const Vec& s) -> std::optional<Mat> {
      Vec zs = z;
      zs.head(d_) = s;
      Eval es;
      if (!eval(zs, es).empty()) return std::nullopt;
      return es.J;
    };
    const auto nf = detail::pd_normal_form(J, z.head(d_), at, opt_.normal_form_step);
    return nf ? nf->c : std::numeric_limits<double>::quiet_NaN();
  }

  CurveKind kind() const { return kind_; }
  /// The Jacobian of R at the last point newton() converged to.
  const Mat& last_jacobian() const { return last_DR_; }
  const CurveOptions& options() const { return opt_; }

 private:
  StepMap& map_at(double t) {
    for (auto& [ti, m] : maps_)
      if (ti == t) return *m;
    if (maps_.size() >= 4) maps_.erase(maps_.begin());
    const ModelPtr m = t == 0.0 ? base_ : base_->moved_along(opt_.direction, t);
    maps_.emplace_back(t, std::make_unique<StepMap>(m, iopt_));
    return *maps_.back().second;
  }

  ModelPtr base_;
  IntegratorOptions iopt_;
  CurveKind kind_;
  CurveOptions opt_;
  int d_;
  double p0_;
  PassiveController ctl_;
  Vec b_, c_;
  Mat last_DR_;
  std::vector<std::pair<double, std::unique_ptr<StepMap>>> maps_;
};

Codim2Point codim2_between(Codim2Kind kind, int curve, const CurvePoint& a, const CurvePoint& b, double alpha,
                           const std::string& note) {
  Codim2Point c;
  c.kind = kind;
  c.curve = curve;
  c.slope = a.slope + alpha * (b.slope - a.slope);
  c.param = a.param + alpha * (b.param - a.param);
  c.state = a.state + alpha * (b.state - a.state);
  c.note = note;
  return c;
}

// The sign changes of the codim-2 test functions and of the parameter's tangent component
// between two consecutive points a -> b.
void detect_codim2(const Follower& f, int curve, const CurvePoint& a, const CurvePoint& b, double ta, double tb,
                   std::vector<Codim2Point>& out) {
  for (const auto& c : detail::codim2_crossings(f.kind(), a.floquet.multipliers, b.floquet.multipliers))
    out.push_back(codim2_between(c.kind, curve, a, b, c.alpha,
                                 "located by linear interpolation of its test function between curve points"));
  const double ca = a.pd_coefficient, cb = b.pd_coefficient;
  if (const auto g = detail::generalized_pd_crossing(a.floquet.multipliers, b.floquet.multipliers, ca, cb))
    out.push_back(codim2_between(g->kind, curve, a, b, g->alpha,
                                 std::string("the period doubling turns ") + (cb > 0 ? "supercritical" : "subcritical") +
                                     " (normal-form coefficient " + format_g(ca, 4) + " to " + format_g(cb, 4) +
                                     ", located by linear interpolation)"));
  if ((ta > 0) != (tb > 0) && ta != 0)
    out.push_back(codim2_between(Codim2Kind::parameter_turning_point, curve, a, b, ta / (ta - tb),
                                 "the curve turns back in " + f.options().direction.name()));
}

// One direction (+1 or -1 in the parameter at the start) from the corrected start z0.
std::string follow(Follower& f, const Vec& z0, const Eval& e0, const CurvePoint& start, double sign, int curve,
                   std::vector<CurvePoint>& pts, std::vector<Codim2Point>& codim2) {
  const CurveOptions& o = f.options();
  const int d = f.dim();
  Vec R;
  Mat DR;
  Eval e;
  f.init_borders(e0.J);
  Vec z = z0;
  if (auto why = f.system(z, R, DR, e); !why.empty()) return "ends at the start: " + why;
  Vec ref = Vec::Zero(d + 2);
  ref[d + 1] = sign;
  Vec tan = f.tangent(DR, ref);
  CurvePoint prev = start;
  double h = o.initial_step;
  std::string last_fail;
  while (static_cast<int>(pts.size()) < o.max_points) {
    const Vec zp = z + h * tan;
    Vec zn = zp;
    Eval en;
    int its = 0;
    if (auto why = f.newton(zn, &tan, zp, en, its); !why.empty()) {
      last_fail = why;
      h *= 0.5;
      if (h >= o.min_step) continue;
      if (last_fail.rfind("fell", 0) == 0) {
        Codim2Point c = codim2_between(Codim2Kind::end_of_walking, curve, prev, prev, 0.0,
                                       "the gait stops existing just beyond (" + last_fail + ")");
        codim2.push_back(c);
        return "boundary: the gait stops existing (" + last_fail + ")";
      }
      return "ends: " + last_fail;
    }
    CurvePoint p = f.point_of(zn, en);
    if (f.kind() == CurveKind::torus && critical_multipliers(CurveKind::torus, p.floquet.multipliers).empty()) {
      // The pair turned real: past here the condition holds for mu, 1/mu, a neutral saddle.
      const Codim2Kind k = detail::torus_pair_end(prev.floquet.multipliers);
      codim2.push_back(codim2_between(k, curve, prev, p, 0.5, "the torus pair turns real between these curve points"));
      return "the critical pair turns real (" + to_string(k) + ")";
    }
    const Vec tn = f.tangent(f.last_jacobian(), tan);
    detect_codim2(f, curve, prev, p, sign * tan[d + 1], sign * tn[d + 1], codim2);
    pts.push_back(p);
    f.update_borders(en.J);
    z = zn, tan = tn, prev = p;
    if (p.param >= o.param_max) return "param_max";
    if (p.param <= o.param_min) return "param_min";
    if (p.slope >= o.slope_max) return "slope_max";
    if (p.slope <= o.slope_min) return "slope_min";
    if (its <= 3) h = std::min(1.5 * h, o.max_step);
  }
  return "max_points";
}

}  // namespace

std::optional<CurvePoint> correct_on_curve(const ModelPtr& base, const IntegratorOptions& iopt, CurveKind kind,
                                           const CurveOptions& opt, double param, const StateVector& s, double slope) {
  Follower f(base, iopt, kind, opt);
  const int d = f.dim();
  Vec z(d + 2);
  z.head(d) = s;
  z[d] = slope;
  z[d + 1] = param - f.p0();
  Eval e;
  if (!f.eval(z, e).empty()) return std::nullopt;
  f.init_borders(e.J);
  int its = 0;
  if (!f.newton(z, nullptr, z, e, its).empty()) return std::nullopt;
  return f.point_of(z, e);
}

BifurcationCurve continue_bifurcation_curve(const ModelPtr& base, const IntegratorOptions& iopt, CurveKind kind,
                                            const StateVector& s0, double slope0, const CurveOptions& opt,
                                            std::vector<Codim2Point>& codim2, int id) {
  opt.validate();
  BifurcationCurve c;
  c.id = id;
  c.kind = kind;
  c.period = opt.period;
  Follower f(base, iopt, kind, opt);
  const int d = f.dim();
  Vec z(d + 2);
  z.head(d) = s0;
  z[d] = slope0;
  z[d + 1] = 0.0;
  Eval e;
  if (auto why = f.eval(z, e); !why.empty()) {
    c.end_first = c.end_last = "no gait at the start: " + why;
    return c;
  }
  if (kind == CurveKind::torus && critical_multipliers(kind, floquet(StateMatrix(e.J)).multipliers).empty()) {
    c.end_first = c.end_last = "not a torus start: no complex pair of multipliers";
    return c;
  }
  f.init_borders(e.J);
  int its = 0;
  if (auto why = f.newton(z, nullptr, z, e, its); !why.empty()) {
    c.end_first = c.end_last = "the start does not converge onto the curve: " + why;
    return c;
  }
  std::vector<CurvePoint> down, up;
  const CurvePoint start = f.point_of(z, e);
  c.end_first = follow(f, z, e, start, -1.0, id, down, codim2);
  c.end_last = follow(f, z, e, start, +1.0, id, up, codim2);
  c.points.assign(down.rbegin(), down.rend());
  c.points.push_back(start);
  c.points.insert(c.points.end(), up.begin(), up.end());
  return c;
}

}  // namespace saunter::analysis
