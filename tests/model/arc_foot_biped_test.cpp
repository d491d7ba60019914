// The arc-foot biped against checks that do not reuse its derivation: the Euler-Lagrange residual of
// a Lagrangian built from the point-mass geometry by finite differences, energy conservation,
// momentum balances of the impact.
#include "saunter/model/arc_foot_biped.hpp"

#include <cmath>
#include <functional>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "saunter/control/passive_controller.hpp"
#include "saunter/sim/step_map.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

using test::vec;

struct P2 {
  double x, y;
};

// Geometry straight from the physical assumptions (architecture.md): stance arc centre rolls
// without slipping, hip and centres of mass on the leg axes.
struct Geometry {
  ArcFootParameters p;
  P2 arc1(double t1) const { return {-p.r * t1, p.r}; }
  P2 hip(double t1) const { return {-p.r * t1 - p.l2 * std::sin(t1), p.r + p.l2 * std::cos(t1)}; }
  P2 com1(double t1) const { return {-p.r * t1 - p.l1 * std::sin(t1), p.r + p.l1 * std::cos(t1)}; }
  P2 com2(double t1, double t2) const {
    const P2 h = hip(t1);
    return {h.x + p.c * std::sin(t2), h.y - p.c * std::cos(t2)};
  }
};

// Velocity of a point q -> pos(q) by central differences along qd.
P2 velocity(const std::function<P2(double, double)>& pos, double t1, double t2, double w1, double w2) {
  const double h = 1e-6;
  const P2 a = pos(t1 + h * w1, t2 + h * w2), b = pos(t1 - h * w1, t2 - h * w2);
  return {(a.x - b.x) / (2 * h), (a.y - b.y) / (2 * h)};
}

// Generalised momentum dL/dqd = sum m J^T J qd + J1 qd, with each point's Jacobian J by finite
// differences of its position; T is quadratic in qd, so no difference in qd is needed.
Eigen::Vector2d momentum(const Geometry& g, double t1, double t2, double w1, double w2) {
  const auto& p = g.p;
  const double h = 1e-5;
  auto jac = [&](const std::function<P2(double, double)>& pos) {
    Eigen::Matrix2d J;
    const P2 a1 = pos(t1 + h, t2), b1 = pos(t1 - h, t2), a2 = pos(t1, t2 + h), b2 = pos(t1, t2 - h);
    J << (a1.x - b1.x) / (2 * h), (a2.x - b2.x) / (2 * h), (a1.y - b1.y) / (2 * h), (a2.y - b2.y) / (2 * h);
    return J;
  };
  const Eigen::Matrix2d J1 = jac([&](double a, double) { return g.com1(a); });
  const Eigen::Matrix2d JH = jac([&](double a, double) { return g.hip(a); });
  const Eigen::Matrix2d J2 = jac([&](double a, double b) { return g.com2(a, b); });
  const Eigen::Matrix2d M = p.m1 * J1.transpose() * J1 + p.m2 * JH.transpose() * JH + p.m1 * J2.transpose() * J2 +
                            p.J1 * Eigen::Matrix2d::Identity();
  return M * Eigen::Vector2d(w1, w2);
}

double lagrangian(const Geometry& g, double slope, double t1, double t2, double w1, double w2) {
  const auto& p = g.p;
  auto sq = [](P2 v) { return v.x * v.x + v.y * v.y; };
  const P2 v1 = velocity([&](double a, double) { return g.com1(a); }, t1, t2, w1, w2);
  const P2 vh = velocity([&](double a, double) { return g.hip(a); }, t1, t2, w1, w2);
  const P2 v2 = velocity([&](double a, double b) { return g.com2(a, b); }, t1, t2, w1, w2);
  const double T = 0.5 * p.m1 * sq(v1) + 0.5 * p.m2 * sq(vh) + 0.5 * p.m1 * sq(v2) + 0.5 * p.J1 * (w1 * w1 + w2 * w2);
  // Height along gravity of a slope-frame point: -x sin(slope) + y cos(slope).
  auto height = [&](P2 q) { return -q.x * std::sin(slope) + q.y * std::cos(slope); };
  const double V = p.g * (p.m1 * height(g.com1(t1)) + p.m2 * height(g.hip(t1)) + p.m1 * height(g.com2(t1, t2)));
  return T - V;
}

TEST(ArcFootBiped, EquationsOfMotionSatisfyEulerLagrangeOfTheGeometry) {
  for (const auto& params : {ArcFootParameters::seed_table1(), ArcFootParameters::compass_gait()}) {
    const ArcFootBiped m(params);
    const Geometry g{params};
    const double slope = 0.08, u = 0.7;
    const StateVector x = vec({0.31, -0.2, -1.1, 2.3});
    StateVector dx(4);
    m.dynamics(x, u, slope, dx);
    // d/dt dL/dqd - dL/dq = Q = (-u, u), all derivatives by finite differences of the geometry.
    auto L = [&](double a, double b, double wa, double wb) { return lagrangian(g, slope, a, b, wa, wb); };
    const double e = 1e-4, h = 1e-4;
    const Eigen::Vector2d ddt = (momentum(g, x[0] + e * x[2], x[1] + e * x[3], x[2] + e * dx[2], x[3] + e * dx[3]) -
                                 momentum(g, x[0] - e * x[2], x[1] - e * x[3], x[2] - e * dx[2], x[3] - e * dx[3])) /
                                (2 * e);
    const Eigen::Vector2d dq((L(x[0] + h, x[1], x[2], x[3]) - L(x[0] - h, x[1], x[2], x[3])) / (2 * h),
                             (L(x[0], x[1] + h, x[2], x[3]) - L(x[0], x[1] - h, x[2], x[3])) / (2 * h));
    EXPECT_NEAR(ddt[0] - dq[0], -u, 1e-5) << "stance equation of " << params.r;
    EXPECT_NEAR(ddt[1] - dq[1], u, 1e-5) << "swing equation of " << params.r;
  }
}

TEST(ArcFootBiped, MassMatrixIsSymmetricPositiveDefinite) {
  const ArcFootBiped m(ArcFootParameters::seed_table1());
  for (double a = -1.2; a <= 1.2; a += 0.3)
    for (double b = -1.2; b <= 1.2; b += 0.3) {
      const Eigen::Matrix2d M = m.mass_matrix(a, b);
      EXPECT_EQ(M(0, 1), M(1, 0));
      EXPECT_GT(M(0, 0), 0.0);
      EXPECT_GT(M.determinant(), 0.0);
    }
}

TEST(ArcFootBiped, EnergyIsConservedAlongAPassiveSwing) {
  class Energies final : public TrajectorySink {
   public:
    Energies(const WalkerModel& m, double slope) : m_(m), slope_(slope) {}
    void sample(double, const StateVector& x, double) override {
      const double e = m_.energy(x, slope_);
      if (first_) e0_ = e, first_ = false;
      max_drift_ = std::max(max_drift_, std::abs(e - e0_) / std::abs(e0_));
    }
    double max_drift_ = 0;

   private:
    const WalkerModel& m_;
    double slope_, e0_ = 0;
    bool first_ = true;
  };
  for (const char* name : {"arc-foot", "compass-gait"}) {
    const bool arc = std::string(name) == "arc-foot";
    auto m = std::make_shared<ArcFootBiped>(arc ? ArcFootParameters::seed_table1() : ArcFootParameters::compass_gait(), name);
    for (auto kind : {IntegratorKind::fast, IntegratorKind::sundials}) {
      IntegratorOptions o;
      o.kind = kind;
      StepMap map(m, o);
      PassiveController ctl;
      Energies e(*m, 0.078);
      Sampling s{0.005, &e};
      const StepResult r = map.step(vec({0.37149, -1.24226, 2.97253}), 0.078, ctl, 0, &s);
      EXPECT_GT(r.duration, 0.1);
      EXPECT_LT(e.max_drift_, 1e-9) << name << " " << to_string(kind);
    }
  }
}

// Angular momentum about a fixed point O from the point masses and leg rotations.
double angular_momentum(const ArcFootParameters& p, const std::vector<std::pair<P2, P2>>& mass_pos_vel,
                        const std::vector<double>& masses, double w1, double w2, P2 O) {
  double L = p.J1 * (w1 + w2);
  for (std::size_t i = 0; i < masses.size(); ++i) {
    const auto [r, v] = mass_pos_vel[i];
    L += masses[i] * ((r.x - O.x) * v.y - (r.y - O.y) * v.x);
  }
  return L;
}

TEST(ArcFootBiped, ImpactConservesMomentaAndStopsTheNewContact) {
  for (const auto& params : {ArcFootParameters::seed_table1(), ArcFootParameters::compass_gait()}) {
    const ArcFootBiped m(params);
    const Geometry g{params};
    const double a = -0.27, b = 0.27;  // on the guard, swing leg in front
    const StateVector pre = vec({a, b, -1.3, 0.4});
    const StateVector start = vec({0.3, -0.3, -1.0, 2.0});
    const ImpactResult imp = m.impact(pre, start, 0.05);
    const StateVector& post = imp.post;
    ASSERT_DOUBLE_EQ(post[0], b);
    ASSERT_DOUBLE_EQ(post[1], a);

    // Positions at the impact (pre-impact parametrisation, stance arc rolled to angle a).
    const P2 H = g.hip(a), GA = g.com1(a), GB = g.com2(a, b);
    const P2 C2{H.x + params.l2 * std::sin(b), H.y - params.l2 * std::cos(b)};
    const P2 P{C2.x, C2.y - params.r};
    EXPECT_NEAR(C2.y, params.r, 1e-15);  // the swing arc touches the ground
    // Pre-impact velocities from the geometry.
    auto vel = [&](const std::function<P2(double, double)>& f) { return velocity(f, a, b, pre[2], pre[3]); };
    const P2 vGA = vel([&](double t1, double) { return g.com1(t1); });
    const P2 vH = vel([&](double t1, double) { return g.hip(t1); });
    const P2 vGB = vel([&](double t1, double t2) { return g.com2(t1, t2); });
    // Post-impact: new stance B rolls about P with rate post[2]; new swing A with post[3].
    const double wB = post[2], wA = post[3];
    const P2 vHp{wB * (-(params.r + params.l2 * std::cos(b))), wB * (-params.l2 * std::sin(b))};
    const P2 vGBp{wB * (-(params.r + params.l1 * std::cos(b))), wB * (-params.l1 * std::sin(b))};
    const P2 vGAp{vHp.x + params.c * wA * std::cos(a), vHp.y + params.c * wA * std::sin(a)};
    // Material point of foot B at P after impact: v_H + w x (P - H) must vanish.
    const P2 vP{vHp.x - wB * (P.y - H.y), vHp.y + wB * (P.x - H.x)};
    EXPECT_NEAR(vP.x, 0.0, 1e-12);
    EXPECT_NEAR(vP.y, 0.0, 1e-12);

    const std::vector<double> masses{params.m1, params.m2, params.m1};
    const double Lpre = angular_momentum(params, {{GA, vGA}, {H, vH}, {GB, vGB}}, masses, pre[2], pre[3], P);
    const double Lpost = angular_momentum(params, {{GA, vGAp}, {H, vHp}, {GB, vGBp}}, masses, wA, wB, P);
    EXPECT_NEAR(Lpost, Lpre, 1e-8 * std::abs(Lpre));
    // Trailing leg A about the hip.
    auto leg_about_hip = [&](P2 v, double w) { return params.J1 * w + params.m1 * ((GA.x - H.x) * v.y - (GA.y - H.y) * v.x); };
    EXPECT_NEAR(leg_about_hip(vGAp, wA), leg_about_hip(vGA, pre[2]), 1e-8);

    EXPECT_GE(imp.energy_loss, 0.0);
    EXPECT_NEAR(imp.energy_loss, m.kinetic_energy(pre) - m.kinetic_energy(post), 1e-12);
    // Contact to contact: rolling plus the leg spread.
    EXPECT_NEAR(imp.step_length, params.r * (start[0] - a) + P.x - g.arc1(a).x, 1e-12);
  }
}

TEST(ArcFootBiped, ValidationNamesTheField) {
  ArcFootParameters p;
  p.m1 = -1;
  try {
    p.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("m1"), std::string::npos);
  }
  p = {};
  p.l2 = 0.8;  // no longer l1 + c
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.J1 = NAN;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.g = 0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  EXPECT_NO_THROW(ArcFootParameters::compass_gait().validate());
}

TEST(ArcFootBiped, RejectsStartsWithTheSwingFootInFront) {
  const ArcFootBiped m(ArcFootParameters::seed_table1());
  EXPECT_TRUE(m.invalid_start(vec({-0.2, -1.0, 1.0}), 0.05).has_value());
  EXPECT_TRUE(m.invalid_start(vec({0.2, NAN, 1.0}), 0.05).has_value());
  EXPECT_TRUE(m.invalid_start(vec({0.2, -1.0}), 0.05).has_value());
  EXPECT_FALSE(m.invalid_start(vec({0.2, -1.0, 1.0}), 0.05).has_value());
}

}  // namespace
}  // namespace saunter
