// Tests for saunter::sim::detail::Dop853. The tableau tests check every order
// condition (via generated rooted trees) for the exact coefficient arrays the
// stepper uses, so a transcription error in c, a, b, bhh, er or d fails here; the
// integration tests then check that the stepper wires those arrays up correctly.
#include "sim/detail/dop853.hpp"  // private (lib/src), on the tests' include path

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "alloc_counter.hpp"

namespace {

using saunter::sim::detail::Dop853;
using saunter::sim::detail::Dop853Options;
using saunter::sim::detail::Dop853Status;
namespace tb = saunter::sim::detail::dop853_tableau;

constexpr double kPi = 3.14159265358979323846;
constexpr int S = tb::kStages;
using Real = long double;  // extra precision where available; tolerances also hold for double
// Order-condition tolerance: ~5x the rounding floor of the double coefficients
// (residuals are ~1e-15, ~4e-15 where long double == double), while a coefficient
// wrong in its 12th significant digit already gives residuals of ~1e-13.
constexpr Real kTol = 2e-14L;
using Mat = std::array<std::array<Real, S>, S>;
using Wts = std::array<Real, S>;

Mat tableau_a() {
  Mat m{};
  for (int i = 0; i < S; ++i)
    for (int j = 0; j < S; ++j) m[i][j] = tb::a[i][j];
  return m;
}
Wts to_wts(const tb::Row& r) {
  Wts w{};
  for (int i = 0; i < S; ++i) w[i] = r[i];
  return w;
}

// ---- rooted trees ------------------------------------------------------------
// A tree is its multiset of child subtrees, stored as nonincreasing indices into
// the list of all trees, so each unlabelled tree is generated exactly once.
struct Forest {
  std::vector<std::vector<int>> children;
  std::vector<int> order;
  std::vector<Real> gamma;  // density: order condition is sum b_i Phi_i = 1/gamma
};

void gen_children(Forest& f, int remaining, int max_idx, std::vector<int>& cur, int n) {
  if (remaining == 0) {
    Real g = n;
    for (int c : cur) g *= f.gamma[c];
    f.children.push_back(cur);
    f.order.push_back(n);
    f.gamma.push_back(g);
    return;
  }
  for (int idx = max_idx; idx >= 0; --idx) {
    if (f.order[idx] > remaining) continue;
    cur.push_back(idx);
    gen_children(f, remaining - f.order[idx], idx, cur, n);
    cur.pop_back();
  }
}

Forest make_forest(int max_order) {
  Forest f;
  f.children.push_back({});
  f.order.push_back(1);
  f.gamma.push_back(1);
  for (int n = 2; n <= max_order; ++n) {
    std::vector<int> cur;
    gen_children(f, n - 1, static_cast<int>(f.children.size()) - 1, cur, n);
  }
  return f;
}

// Phi[t][i]: elementary weight of tree t at stage i.
std::vector<Wts> elementary_weights(const Forest& f, const Mat& a) {
  std::vector<Wts> phi(f.children.size());
  for (std::size_t t = 0; t < f.children.size(); ++t) {
    for (int i = 0; i < S; ++i) {
      Real p = 1;
      for (int u : f.children[t]) {
        Real s = 0;
        for (int j = 0; j < S; ++j) s += a[i][j] * phi[u][j];
        p *= s;
      }
      phi[t][i] = p;
    }
  }
  return phi;
}

Real dot(const Wts& w, const Wts& p) {
  Real s = 0;
  for (int i = 0; i < S; ++i) s += w[i] * p[i];
  return s;
}

// max |sum w_i Phi_i(t) - target(t)| over trees with min_order <= order <= max_order.
template <class Target>
Real max_residual(const Forest& f, const std::vector<Wts>& phi, const Wts& w, int min_order,
                  int max_order, Target target) {
  Real worst = 0;
  for (std::size_t t = 0; t < f.children.size(); ++t)
    if (f.order[t] >= min_order && f.order[t] <= max_order)
      worst = std::max(worst, std::fabs(dot(w, phi[t]) - target(t)));
  return worst;
}

const Forest& forest9() {
  static const Forest f = make_forest(9);
  return f;
}

// Weights w_i(s) of the continuous extension y(t0 + s h) = y0 + h sum w_i(s) k_i,
// expanded from the nested form in Dop853::dense / prepare_dense.
Wts dense_weights(Real s) {
  const Real s1 = 1 - s;
  Wts w{};
  for (int i = 0; i < S; ++i) {
    const Real bi = i < 12 ? tb::b[i] : 0.0;
    const Real r1 = bi;
    const Real r2 = (i == 0 ? 1 : 0) - bi;
    const Real r3 = r1 - (i == 12 ? 1 : 0) - r2;
    const Real conpar = tb::d[0][i] + s * (tb::d[1][i] + s1 * (tb::d[2][i] + s * tb::d[3][i]));
    w[i] = s * (r1 + s1 * (r2 + s * (r3 + s1 * conpar)));
  }
  return w;
}

// ---- (a) tableau ---------------------------------------------------------------

TEST(Dop853Tableau, TreeCountsAreCorrect) {
  // Number of rooted trees of order 1..9 (OEIS A000081).
  const int expected[] = {1, 1, 2, 4, 9, 20, 48, 115, 286};
  const Forest& f = forest9();
  for (int n = 1; n <= 9; ++n)
    EXPECT_EQ(std::count(f.order.begin(), f.order.end(), n), expected[n - 1]) << "order " << n;
}

TEST(Dop853Tableau, ExplicitAndRowSums) {
  for (int i = 0; i < S; ++i) {
    Real row = 0;
    for (int j = 0; j < S; ++j) {
      if (j >= i) {
        EXPECT_EQ(tb::a[i][j], 0.0) << "a[" << i << "][" << j << "] not strictly lower";
      }
      row += tb::a[i][j];
    }
    EXPECT_NEAR(static_cast<double>(row), tb::c[i], 1e-14) << "row " << i;
  }
  EXPECT_EQ(tb::c[0], 0.0);
  EXPECT_EQ(tb::c[11], 1.0);
  EXPECT_EQ(tb::c[12], 1.0);  // FSAL stage sits at the new point
  for (int j = 12; j < S; ++j) EXPECT_EQ(tb::b[j], 0.0);
}

TEST(Dop853Tableau, NamedOrderConditionsOfB) {
  const Mat a = tableau_a();
  const Wts b = to_wts(tb::b);
  Wts c{};
  for (int i = 0; i < S; ++i) c[i] = tb::c[i];
  auto mul = [&](const Wts& v) {  // (A v)_i
    Wts r{};
    for (int i = 0; i < S; ++i)
      for (int j = 0; j < S; ++j) r[i] += a[i][j] * v[j];
    return r;
  };
  auto pw = [&](int k) {
    Wts r{};
    for (int i = 0; i < S; ++i) r[i] = std::pow(c[i], static_cast<Real>(k));
    return r;
  };
  auto times = [](Wts u, const Wts& v) {
    for (int i = 0; i < S; ++i) u[i] *= v[i];
    return u;
  };
  // Bushy trees: sum b c^k = 1/(k+1), k = 0..7.
  for (int k = 0; k <= 7; ++k)
    EXPECT_NEAR(static_cast<double>(dot(b, pw(k))), 1.0 / (k + 1), 1e-14) << "sum b c^" << k;
  EXPECT_NEAR(static_cast<double>(dot(b, mul(c))), 1.0 / 6, 1e-14);                  // b A c
  EXPECT_NEAR(static_cast<double>(dot(b, times(c, mul(c)))), 1.0 / 8, 1e-14);        // b (c.Ac)
  EXPECT_NEAR(static_cast<double>(dot(b, mul(pw(2)))), 1.0 / 12, 1e-14);             // b A c^2
  EXPECT_NEAR(static_cast<double>(dot(b, mul(mul(c)))), 1.0 / 24, 1e-14);            // b A A c
  EXPECT_NEAR(static_cast<double>(dot(b, times(pw(5), mul(c)))), 1.0 / 16, 1e-14);   // b (c^5.Ac)
  EXPECT_NEAR(static_cast<double>(dot(b, mul(pw(6)))), 1.0 / 56, 1e-14);             // b A c^6
  Wts tall = c;  // b A^6 c = 1/8!
  for (int k = 0; k < 6; ++k) tall = mul(tall);
  EXPECT_NEAR(static_cast<double>(dot(b, tall) * 40320), 1.0, 1e-12);
}

TEST(Dop853Tableau, AllOrderConditionsOfBUpToOrder8) {
  const Forest& f = forest9();
  const auto phi = elementary_weights(f, tableau_a());
  const Wts b = to_wts(tb::b);
  auto exact = [&](std::size_t t) { return 1 / f.gamma[t]; };
  const Real r8 = max_residual(f, phi, b, 1, 8, exact);
  std::printf("max residual, 200 conditions of order <= 8: %.3Le\n", r8);
  EXPECT_LT(r8, kTol);
  // The machinery is not vacuous: DOP853 is not of order 9.
  EXPECT_GT(max_residual(f, phi, b, 9, 9, exact), 1e-8L);
}

TEST(Dop853Tableau, OrderConditionCheckDetectsSmallPerturbation) {
  const Forest& f = forest9();
  const Wts b = to_wts(tb::b);
  auto exact = [&](std::size_t t) { return 1 / f.gamma[t]; };
  for (auto [i, j] : {std::pair{8, 5}, std::pair{11, 10}, std::pair{4, 2}}) {
    Mat a = tableau_a();
    a[i][j] *= 1 + 1e-11L;  // like a typo in the 12th significant digit
    const auto phi = elementary_weights(f, a);
    EXPECT_GT(max_residual(f, phi, b, 1, 8, exact), 2 * kTol) << "perturbed a[" << i << "][" << j << "]";
  }
}

TEST(Dop853Tableau, EmbeddedThirdOrderWeights) {
  const Forest& f = forest9();
  const auto phi = elementary_weights(f, tableau_a());
  const Wts bhh = to_wts(tb::bhh);
  auto exact = [&](std::size_t t) { return 1 / f.gamma[t]; };
  EXPECT_LT(max_residual(f, phi, bhh, 1, 3, exact), kTol);
  EXPECT_GT(max_residual(f, phi, bhh, 4, 4, exact), 1e-4L);  // genuinely only 3rd order
}

TEST(Dop853Tableau, FifthOrderErrorWeightsAnnihilateLowOrderTrees) {
  // er = b - bhat with bhat of order 5, so sum er_i Phi_i(t) = 0 for order(t) <= 5.
  const Forest& f = forest9();
  const auto phi = elementary_weights(f, tableau_a());
  const Wts er = to_wts(tb::er);
  auto zero = [](std::size_t) { return Real(0); };
  const Real r5 = max_residual(f, phi, er, 1, 5, zero);
  std::printf("max residual of er, order <= 5: %.3Le\n", r5);
  EXPECT_LT(r5, kTol);
  EXPECT_GT(max_residual(f, phi, er, 6, 6, zero), 1e-6L);  // and it does measure order 6
}

TEST(Dop853Tableau, DenseOutputIsOrder7ForAllS) {
  // sum_i w_i(s) Phi_i(t) = s^order / gamma for every tree of order <= 7; this
  // exercises d and the extra stages 13..15 (rows of a and c).
  const Forest& f = forest9();
  const auto phi = elementary_weights(f, tableau_a());
  Real worst = 0;
  for (Real s : {0.0L, 0.1L, 0.25L, 1.0L / 3, 0.5L, 0.7L, 0.9L, 1.0L}) {
    const Wts w = dense_weights(s);
    worst = std::max(worst, max_residual(f, phi, w, 1, 7, [&](std::size_t t) {
                       return std::pow(s, static_cast<Real>(f.order[t])) / f.gamma[t];
                     }));
  }
  std::printf("max residual of dense output, order <= 7: %.3Le\n", worst);
  EXPECT_LT(worst, 2 * kTol);
  // At s = 1 the extension reproduces the step: w(1) = b.
  const Wts w1 = dense_weights(1);
  for (int i = 0; i < S; ++i) EXPECT_NEAR(static_cast<double>(w1[i]), i < 12 ? tb::b[i] : 0.0, 1e-12);
}

TEST(Dop853Tableau, DenseCheckDetectsPerturbedCoefficient) {
  const Forest& f = forest9();
  for (auto [i, j] : {std::pair{13, 12}, std::pair{15, 14}, std::pair{14, 5}}) {
    Mat a = tableau_a();
    a[i][j] *= 1 + 1e-10L;
    const auto phi = elementary_weights(f, a);
    const Wts w = dense_weights(0.5L);
    EXPECT_GT(max_residual(f, phi, w, 1, 7,
                           [&](std::size_t t) { return std::pow(0.5L, static_cast<Real>(f.order[t])) / f.gamma[t]; }),
              4 * kTol)
        << "perturbed a[" << i << "][" << j << "]";
  }
}

// ---- test problems ---------------------------------------------------------------

constexpr double kOmega = 2 * kPi;  // period 1
struct Harmonic {
  using Vec = Dop853<2>::Vec;
  long calls = 0;
  void operator()(double, const Vec& y, Vec& d) {
    ++calls;
    d[0] = y[1];
    d[1] = -kOmega * kOmega * y[0];
  }
  static Vec exact(double t) { return Vec(std::cos(kOmega * t), -kOmega * std::sin(kOmega * t)); }
};

// y' = -t y, y = exp(-t^2/2): non-autonomous.
struct Gauss {
  using Vec = Dop853<1>::Vec;
  void operator()(double t, const Vec& y, Vec& d) const { d[0] = -t * y[0]; }
  static double exact(double t) { return std::exp(-0.5 * t * t); }
};

// y' = y^2 cos t, y(0) = 1/2, y = 1/(2 - sin t): nonlinear and non-autonomous.
struct Riccati {
  using Vec = Dop853<1>::Vec;
  void operator()(double t, const Vec& y, Vec& d) const { d[0] = y[0] * y[0] * std::cos(t); }
  static double exact(double t) { return 1.0 / (2.0 - std::sin(t)); }
};

// x' = -y + x(1-r^2), y' = x + y(1-r^2): r' = r(1-r^2), theta' = 1. Nonlinear 2D.
struct LimitCycle {
  using Vec = Dop853<2>::Vec;
  void operator()(double, const Vec& y, Vec& d) const {
    const double g = 1.0 - y.squaredNorm();
    d[0] = -y[1] + y[0] * g;
    d[1] = y[0] + y[1] * g;
  }
  static Vec exact(double t) {  // from (0.5, 0)
    const double r = 1.0 / std::sqrt(1.0 + 3.0 * std::exp(-2.0 * t));
    return Vec(r * std::cos(t), r * std::sin(t));
  }
  static Vec y0() { return Vec(0.5, 0.0); }
};

// Kepler problem, unit semi-major axis: period 2 pi, strongly varying step sizes.
struct Kepler {
  using Vec = Dop853<4>::Vec;
  void operator()(double, const Vec& y, Vec& d) const {
    const double r2 = y[0] * y[0] + y[1] * y[1];
    const double inv_r3 = 1.0 / (r2 * std::sqrt(r2));
    d << y[2], y[3], -y[0] * inv_r3, -y[1] * inv_r3;
  }
  static Vec y0(double e) { return Vec(1 - e, 0, 0, std::sqrt((1 + e) / (1 - e))); }
};

template <int N, class F>
Dop853Status run_to(Dop853<N>& s, F& f, double t_end) {
  Dop853Status st = Dop853Status::ok;
  while (s.t() != t_end && (st = s.step(f, t_end)) == Dop853Status::ok) {
  }
  return st;
}

Dop853Options fixed(double h) {
  Dop853Options o;
  o.fixed_step = true;
  o.h_init = h;
  return o;
}

// ---- (b) accuracy --------------------------------------------------------------

TEST(Dop853Accuracy, HarmonicOscillatorTenPeriods) {
  Harmonic f;
  Dop853<2> s;
  s.init(f, 0.0, Harmonic::exact(0), Dop853Options{});
  ASSERT_EQ(run_to(s, f, 10.0), Dop853Status::ok);
  EXPECT_EQ(s.t(), 10.0);
  const Harmonic::Vec e = s.y() - Harmonic::exact(10.0);
  std::printf("harmonic: steps %ld, rejected %ld, evals %ld, err x %.2e, v/omega %.2e\n", s.n_steps(),
              s.n_rejected(), s.n_evals(), e[0], e[1] / kOmega);
  EXPECT_LT(std::abs(e[0]), 1e-9);
  EXPECT_LT(std::abs(e[1]) / kOmega, 1e-9);
  EXPECT_GT(s.n_steps(), 50);  // 8th order at 1e-10: tens of steps per period, not thousands
  EXPECT_LT(s.n_steps(), 500);
  EXPECT_LE(s.n_rejected(), s.n_steps() / 10);
  // FSAL accounting: init + h_init probe + 12 per accepted + 11 per rejected attempt.
  EXPECT_EQ(s.n_evals(), 2 + 12 * s.n_steps() + 11 * s.n_rejected());
  EXPECT_EQ(f.calls, s.n_evals());
}

TEST(Dop853Accuracy, GaussianDecayNonAutonomous) {
  Gauss f;
  Dop853<1> s;
  s.init(f, 0.0, Gauss::Vec(1.0), Dop853Options{});
  ASSERT_EQ(run_to(s, f, 3.0), Dop853Status::ok);
  const double rel = std::abs(s.y()[0] / Gauss::exact(3.0) - 1.0);
  std::printf("gauss: steps %ld, rel err %.2e\n", s.n_steps(), rel);
  EXPECT_LT(rel, 1e-9);
  EXPECT_GT(s.n_steps(), 5);
  EXPECT_LT(s.n_steps(), 200);
}

TEST(Dop853Accuracy, KeplerOrbitMatchesReferenceController) {
  // Step statistics below come from a literal Fortran transcription of the step
  // control in Hairer's dop853.f (DP86CO + HINIT, default parameters, rtol 1e-10,
  // atol 1e-12) on the same problem; final states agreed to ~1e-13. A deviation in
  // the controller (exponent, safety, fac bounds, reject handling, HINIT) shifts
  // these counts (e.g. dropping the post-rejection clamp changes 33 -> 34 and
  // 57 -> 59), so they are compared exactly. Caveat: a platform whose rounding
  // differs could in principle flip one borderline accept/reject decision.
  struct Case {
    double e;
    long accepted, rejected, evals;
    double max_err;
  };
  for (const Case& c : {Case{0.5, 118, 33, 1781, 5e-8}, Case{0.8, 191, 57, 2921, 2e-7}}) {
    Kepler f;
    Dop853<4> s;
    s.init(f, 0.0, Kepler::y0(c.e), Dop853Options{});
    ASSERT_EQ(run_to(s, f, 6 * kPi), Dop853Status::ok);
    // Back at the start after 3 periods; the phase error of an eccentric orbit grows
    // along the orbit, so this is looser than the local tolerance.
    const double err = (s.y() - Kepler::y0(c.e)).lpNorm<Eigen::Infinity>();
    std::printf("kepler e=%.1f: steps %ld, rejected %ld, evals %ld, err %.2e\n", c.e, s.n_steps(), s.n_rejected(),
                s.n_evals(), err);
    EXPECT_LT(err, c.max_err);
    EXPECT_EQ(s.n_steps(), c.accepted);
    EXPECT_EQ(s.n_rejected(), c.rejected);
    EXPECT_EQ(s.n_evals(), c.evals);
    EXPECT_EQ(s.n_evals(), 2 + 12 * s.n_steps() + 11 * s.n_rejected());  // FSAL accounting with rejections
  }
}

TEST(Dop853Accuracy, ErrorFollowsTolerance) {
  LimitCycle f;
  double err[2];
  long steps[2];
  const double tols[2] = {1e-6, 1e-11};
  for (int k = 0; k < 2; ++k) {
    Dop853Options o;
    o.rtol = tols[k];
    o.atol = tols[k];
    Dop853<2> s;
    s.init(f, 0.0, LimitCycle::y0(), o);
    ASSERT_EQ(run_to(s, f, 10.0), Dop853Status::ok);
    err[k] = (s.y() - LimitCycle::exact(10.0)).norm();
    steps[k] = s.n_steps();
  }
  std::printf("limit cycle: tol 1e-6 -> err %.2e (%ld steps), tol 1e-11 -> err %.2e (%ld steps)\n", err[0],
              steps[0], err[1], steps[1]);
  EXPECT_LT(err[0], 1e-5);
  EXPECT_LT(err[1], 1e-10);
  EXPECT_LT(err[1], err[0] * 1e-3);
  // 8th order: 1e5 tighter tolerance costs about 10^(5/8) ~ 4x the steps.
  EXPECT_GT(steps[1], 2 * steps[0]);
  EXPECT_LT(steps[1], 8 * steps[0]);
}

// ---- (c) convergence order with fixed steps ----------------------------------------

// Max error over all step ends of a fixed-step run with n steps on [0, t_end].
template <class P, int N, class Exact>
double fixed_step_error(P& f, const typename Dop853<N>::Vec& y0, double t_end, int n, Exact exact) {
  Dop853<N> s;
  s.init(f, 0.0, y0, fixed(t_end / n));
  double worst = 0;
  while (s.t() != t_end) {
    EXPECT_EQ(s.step(f, t_end), Dop853Status::ok);
    worst = std::max(worst, (s.y() - exact(s.t())).template lpNorm<Eigen::Infinity>());
  }
  EXPECT_EQ(s.n_steps(), n);
  EXPECT_EQ(s.n_rejected(), 0);
  EXPECT_EQ(s.n_evals(), 1 + 12 * n);  // no h_init probe in fixed mode
  return worst;
}

template <class P, int N, class Exact>
void expect_eighth_order(const char* name, const typename Dop853<N>::Vec& y0, Exact exact) {
  P f;
  double prev = 0;
  for (int n : {8, 16, 32}) {  // h = 0.5, 0.25, 0.125 on [0, 4]: errors 1e-8 .. 1e-13
    const double e = fixed_step_error<P, N>(f, y0, 4.0, n, exact);
    if (prev > 0) {
      const double p = std::log2(prev / e);
      std::printf("%s n=%d err %.3e observed order %.2f\n", name, n, e, p);
      EXPECT_GT(p, 7.5) << name << " n=" << n;
      EXPECT_LT(p, 8.8) << name << " n=" << n;
    }
    prev = e;
  }
}

TEST(Dop853Convergence, EighthOrderOnRiccati) {
  expect_eighth_order<Riccati, 1>("riccati", Riccati::Vec(0.5),
                                  [](double t) { return Riccati::Vec(Riccati::exact(t)); });
}

TEST(Dop853Convergence, EighthOrderOnLimitCycle) {
  expect_eighth_order<LimitCycle, 2>("limit cycle", LimitCycle::y0(), LimitCycle::exact);
}

// ---- (d) dense output ------------------------------------------------------------

struct DenseErrors {
  double node = 0;   // max error at step ends
  double inner = 0;  // max error at interior points
};

DenseErrors dense_errors_fixed(int n, double t_end) {
  LimitCycle f;
  Dop853<2> s;
  s.init(f, 0.0, LimitCycle::y0(), fixed(t_end / n));
  DenseErrors out;
  while (s.t() != t_end) {
    EXPECT_EQ(s.step(f, t_end), Dop853Status::ok);
    s.prepare_dense(f);
    out.node = std::max(out.node, (s.y() - LimitCycle::exact(s.t())).norm());
    for (int k = 1; k < 20; ++k) {
      const double t = s.t_prev() + (s.t() - s.t_prev()) * k / 20.0;
      out.inner = std::max(out.inner, (s.dense(t) - LimitCycle::exact(t)).norm());
    }
  }
  return out;
}

TEST(Dop853Dense, InteriorErrorScalesLikeH8) {
  const DenseErrors coarse = dense_errors_fixed(8, 4.0);
  const DenseErrors fine = dense_errors_fixed(16, 4.0);
  const double p = std::log2(coarse.inner / fine.inner);
  std::printf("dense h=0.5: inner %.3e node %.3e; h=0.25: inner %.3e node %.3e; order %.2f\n", coarse.inner,
              coarse.node, fine.inner, fine.node, p);
  EXPECT_GT(p, 7.0);
  EXPECT_LT(p, 9.0);
  // Interior error is comparable to the step error (observed ~10x: the extension is
  // order 7, the step order 8), not orders of magnitude worse.
  EXPECT_LT(coarse.inner, 30 * coarse.node);
  EXPECT_LT(fine.inner, 30 * fine.node);
}

TEST(Dop853Dense, AdaptiveDenseMatchesAnalyticEverywhere) {
  Harmonic f;
  Dop853<2> s;
  s.init(f, 0.0, Harmonic::exact(0), Dop853Options{});
  double worst = 0, worst_node = 0;
  while (s.t() != 3.0) {
    ASSERT_EQ(s.step(f, 3.0), Dop853Status::ok);
    s.prepare_dense(f);
    // Endpoints: s = 0 reproduces y_prev exactly, s = 1 reproduces y to rounding.
    EXPECT_EQ(s.dense(s.t_prev()), s.y_prev());
    EXPECT_LT((s.dense(s.t()) - s.y()).norm(), 1e-14);
    worst_node = std::max(worst_node, (s.y() - Harmonic::exact(s.t())).norm());
    for (int k = 1; k < 50; ++k) {
      const double t = s.t_prev() + (s.t() - s.t_prev()) * k / 50.0;
      const Harmonic::Vec e = s.dense(t) - Harmonic::exact(t);
      worst = std::max(worst, std::max(std::abs(e[0]), std::abs(e[1]) / kOmega));
    }
  }
  std::printf("adaptive dense: worst interior %.2e, worst node %.2e\n", worst, worst_node);
  EXPECT_LT(worst, 1e-9);
}

TEST(Dop853Dense, NonAutonomousDenseMatchesAnalytic) {
  // The extra dense stages are evaluated at t_prev + c_i h; only a problem with
  // explicit t-dependence checks that.
  Riccati f;
  Dop853<1> s;
  s.init(f, 0.0, Riccati::Vec(0.5), Dop853Options{});
  double worst = 0, worst_node = 0;
  while (s.t() != 10.0) {
    ASSERT_EQ(s.step(f, 10.0), Dop853Status::ok);
    s.prepare_dense(f);
    worst_node = std::max(worst_node, std::abs(s.y()[0] - Riccati::exact(s.t())));
    for (int k = 1; k < 50; ++k) {
      const double t = s.t_prev() + (s.t() - s.t_prev()) * k / 50.0;
      worst = std::max(worst, std::abs(s.dense(t)[0] - Riccati::exact(t)));
    }
  }
  std::printf("riccati dense: worst interior %.2e, worst node %.2e, %ld steps\n", worst, worst_node, s.n_steps());
  // The extension is one order below the step (local O(h^8) vs O(h^9)): observed
  // ~8x the nodal error here, while wrong stage times give ~1e-2.
  EXPECT_LT(worst, 20 * worst_node);
  EXPECT_LT(worst, 3e-9);
}

TEST(Dop853Dense, DenseDerivativeMatchesF) {
  // The extension is C1: its slope at both ends is f there (finite differences).
  Riccati f;
  Dop853<1> s;
  s.init(f, 0.0, Riccati::Vec(0.5), Dop853Options{});
  ASSERT_EQ(s.step(f, 10.0), Dop853Status::ok);
  ASSERT_EQ(s.step(f, 10.0), Dop853Status::ok);
  s.prepare_dense(f);
  const double h = s.t() - s.t_prev(), eps = 1e-6 * h;
  Riccati::Vec f0;
  f(s.t_prev(), s.y_prev(), f0);
  EXPECT_NEAR((s.dense(s.t_prev() + eps)[0] - s.dense(s.t_prev() - eps)[0]) / (2 * eps), f0[0], 1e-7);
  EXPECT_NEAR((s.dense(s.t() + eps)[0] - s.dense(s.t() - eps)[0]) / (2 * eps), s.dydt()[0], 1e-7);
}

TEST(Dop853Dense, PrepareDenseDoesNotPerturbTheTrajectory) {
  Kepler f;
  Dop853<4> plain, dense;
  plain.init(f, 0.0, Kepler::y0(0.6), Dop853Options{});
  dense.init(f, 0.0, Kepler::y0(0.6), Dop853Options{});
  while (plain.t() != 10.0) {
    ASSERT_EQ(plain.step(f, 10.0), Dop853Status::ok);
    ASSERT_EQ(dense.step(f, 10.0), Dop853Status::ok);
    dense.prepare_dense(f);
    dense.prepare_dense(f);  // idempotent, no extra evaluations
    (void)dense.dense(0.5 * (dense.t_prev() + dense.t()));
    ASSERT_EQ(plain.t(), dense.t());
    for (int i = 0; i < 4; ++i) ASSERT_EQ(plain.y()[i], dense.y()[i]);  // bitwise
  }
  EXPECT_EQ(dense.n_evals(), plain.n_evals() + 3 * plain.n_steps());
}

// ---- (e) landing on t_limit, resuming --------------------------------------------

TEST(Dop853Limit, LandsExactlyOnEveryTick) {
  Harmonic f;
  Dop853<2> s;
  s.init(f, 0.0, Harmonic::exact(0), Dop853Options{});
  const double tick = 0.0137;  // not representable; not commensurate with the steps
  long calls = 0;
  for (int i = 1; i <= 300; ++i) {
    const double t_lim = i * tick;
    while (s.t() != t_lim) {
      ASSERT_EQ(s.step(f, t_lim), Dop853Status::ok);
      ASSERT_LE(s.t(), t_lim);  // never past the limit
      if (i > 1) ++calls;
    }
  }
  // Once past the initial ramp-up the natural step (~0.05) exceeds the tick, so
  // every tick costs exactly one step.
  EXPECT_EQ(calls, 299);
  const double t_end = 300 * tick;
  EXPECT_LT((s.y() - Harmonic::exact(t_end)).norm(), 1e-9 * kOmega);
}

TEST(Dop853Limit, LandsBitExactlyWhereTPlusHWouldRound) {
  // For 0 <= t <= t_limit, t + (t_limit - t) == t_limit always holds, but not when
  // stepping towards a limit of smaller magnitude (here: backwards).
  const double t0 = 5.4935629711667255, t_lim = 0.0034623969468375116;
  ASSERT_NE(t0 + (t_lim - t0), t_lim);  // premise of the test
  auto f = [](double, const Dop853<1>::Vec&, Dop853<1>::Vec& d) { d[0] = 1.0; };
  Dop853<1> s;
  s.init(f, t0, Dop853<1>::Vec(0.0), fixed(10.0));  // one step covers it
  ASSERT_EQ(s.step(f, t_lim), Dop853Status::ok);
  EXPECT_EQ(s.t(), t_lim);
  EXPECT_EQ(s.n_steps(), 1);
  EXPECT_NEAR(s.y()[0], t_lim - t0, 1e-14);
}

TEST(Dop853Limit, SplitIntegrationMatchesUninterrupted) {
  Kepler f;
  Dop853<4> whole, split;
  whole.init(f, 0.0, Kepler::y0(0.5), Dop853Options{});
  split.init(f, 0.0, Kepler::y0(0.5), Dop853Options{});
  ASSERT_EQ(run_to(whole, f, 12.0), Dop853Status::ok);
  ASSERT_EQ(run_to(split, f, 3.3), Dop853Status::ok);
  EXPECT_EQ(split.t(), 3.3);
  ASSERT_EQ(run_to(split, f, 12.0), Dop853Status::ok);
  const double diff = (whole.y() - split.y()).norm();
  std::printf("split vs whole: %.2e, steps %ld vs %ld\n", diff, split.n_steps(), whole.n_steps());
  EXPECT_LT(diff, 1e-9);
  EXPECT_LE(split.n_steps(), whole.n_steps() + 2);
}

TEST(Dop853Limit, TinyLandingStepDoesNotThrottleTheNextStep) {
  Harmonic f;
  Dop853<2> s;
  s.init(f, 0.0, Harmonic::exact(0), Dop853Options{});
  ASSERT_EQ(run_to(s, f, 0.5), Dop853Status::ok);
  const double h_before = s.h_next();
  const double t_tiny = 0.5 + 1e-9;  // e.g. an event located just after a tick
  ASSERT_EQ(s.step(f, t_tiny), Dop853Status::ok);
  EXPECT_EQ(s.t(), t_tiny);
  // Growth after the 1e-9 step is capped at facr (6x); the proposal from before
  // must survive instead of restarting from 6e-9.
  EXPECT_GE(s.h_next(), h_before);
  const long before = s.n_steps();
  ASSERT_EQ(run_to(s, f, 1.0), Dop853Status::ok);
  EXPECT_LT(s.n_steps() - before, 20);  // ~20 steps per period at 1e-10
}

TEST(Dop853Limit, BackwardIntegrationReturnsToStart) {
  LimitCycle f;
  Dop853<2> s;
  s.init(f, 0.0, LimitCycle::y0(), Dop853Options{});
  ASSERT_EQ(run_to(s, f, 2.0), Dop853Status::ok);
  ASSERT_EQ(run_to(s, f, 0.0), Dop853Status::ok);
  EXPECT_EQ(s.t(), 0.0);
  EXPECT_LT(s.h_last(), 0.0);
  // r' = r(1 - r^2) is contracting forward, so backward amplifies errors a little.
  EXPECT_LT((s.y() - LimitCycle::y0()).norm(), 1e-9);
}

TEST(Dop853Limit, FixedStepLandsOnFinalPoint) {
  Riccati f;
  Dop853<1> s;
  s.init(f, 0.0, Riccati::Vec(0.5), fixed(0.1));
  ASSERT_EQ(run_to(s, f, 1.0), Dop853Status::ok);  // 10 * 0.1 != 1.0 in floating point
  EXPECT_EQ(s.t(), 1.0);
  EXPECT_EQ(s.n_steps(), 10);
  ASSERT_EQ(s.step(f, 1.05), Dop853Status::ok);  // shortened to land
  EXPECT_EQ(s.t(), 1.05);
  EXPECT_EQ(s.h_next(), 0.1);  // fixed step kept
}

TEST(Dop853Limit, RestartWithSameStateContinuesIdentically) {
  Kepler f;
  Dop853<4> plain, restarted;
  plain.init(f, 0.0, Kepler::y0(0.6), Dop853Options{});
  restarted.init(f, 0.0, Kepler::y0(0.6), Dop853Options{});
  ASSERT_EQ(run_to(plain, f, 2.0), Dop853Status::ok);
  ASSERT_EQ(run_to(restarted, f, 2.0), Dop853Status::ok);
  const double h_before = restarted.h_next();
  restarted.restart(f, restarted.t(), restarted.y());  // aliasing its own state is fine
  EXPECT_EQ(restarted.h_next(), h_before);
  EXPECT_THROW(restarted.prepare_dense(f), std::logic_error);  // the step is gone
  ASSERT_EQ(run_to(plain, f, 8.0), Dop853Status::ok);
  ASSERT_EQ(run_to(restarted, f, 8.0), Dop853Status::ok);
  EXPECT_EQ(plain.y(), restarted.y());  // bitwise: same FSAL value, same proposal
  EXPECT_EQ(restarted.n_evals(), plain.n_evals() + 1);
}

TEST(Dop853Limit, RestartAfterControlUpdateRefreshesDerivative) {
  // y' = u with u switched from 0 to 1 at t = 1 (zero-order hold); the exact solution
  // is max(0, t - 1), and DOP853 integrates each piece exactly.
  double u = 0.0;
  auto f = [&u](double, const Dop853<1>::Vec&, Dop853<1>::Vec& d) { d[0] = u; };
  Dop853<1> s;
  s.init(f, 0.0, Dop853<1>::Vec(0.0), Dop853Options{});
  ASSERT_EQ(run_to(s, f, 1.0), Dop853Status::ok);
  u = 1.0;
  s.restart(f, s.t(), s.y());
  EXPECT_EQ(s.dydt()[0], 1.0);
  ASSERT_EQ(run_to(s, f, 3.0), Dop853Status::ok);
  EXPECT_NEAR(s.y()[0], 2.0, 1e-14);
  EXPECT_EQ(s.n_rejected(), 0);
}

// ---- (f) failures ----------------------------------------------------------------

TEST(Dop853Failure, NaNDerivativeGivesNonFinite) {
  auto f = [](double t, const Dop853<2>::Vec& y, Dop853<2>::Vec& d) {
    d[0] = y[1];
    d[1] = t > 0.5 ? std::numeric_limits<double>::quiet_NaN() : -y[0];
  };
  Dop853<2> s;
  s.init(f, 0.0, Dop853<2>::Vec(1, 0), Dop853Options{});
  Dop853Status st = Dop853Status::ok;
  while (st == Dop853Status::ok) st = s.step(f, 2.0);
  EXPECT_EQ(st, Dop853Status::non_finite);
  // State stays at the last good point.
  EXPECT_LE(s.t(), 0.5);
  EXPECT_TRUE(s.y().allFinite());
  EXPECT_TRUE(s.dydt().allFinite());
  EXPECT_THROW(s.prepare_dense(f), std::logic_error);  // stages of that step are gone
}

TEST(Dop853Failure, InfiniteDerivativeAtNewPointGivesNonFinite) {
  // Fixed-step mode makes the call sequence deterministic: 1 call in init, then per
  // step 11 stages + the FSAL evaluation at the new point. Poison only call 25, the
  // FSAL evaluation of the second step, which no error estimate ever sees.
  long calls = 0;
  auto f = [&calls](double, const Dop853<1>::Vec& y, Dop853<1>::Vec& d) {
    d[0] = ++calls == 25 ? std::numeric_limits<double>::infinity() : -y[0];
  };
  Dop853<1> s;
  s.init(f, 0.0, Dop853<1>::Vec(1.0), fixed(0.1));
  ASSERT_EQ(s.step(f, 1.0), Dop853Status::ok);
  const double t1 = s.t();
  const Dop853<1>::Vec y1 = s.y(), f1 = s.dydt();
  EXPECT_EQ(s.step(f, 1.0), Dop853Status::non_finite);
  EXPECT_EQ(calls, 25);
  // Nothing of the failed step is committed.
  EXPECT_EQ(s.t(), t1);
  EXPECT_EQ(s.y(), y1);
  EXPECT_EQ(s.dydt(), f1);
  EXPECT_EQ(s.n_steps(), 1);
}

TEST(Dop853Failure, NonFiniteInitialState) {
  Harmonic f;
  Dop853<2> s;
  s.init(f, 0.0, Harmonic::Vec(std::numeric_limits<double>::quiet_NaN(), 0.0), Dop853Options{});
  EXPECT_EQ(s.step(f, 1.0), Dop853Status::non_finite);
}

TEST(Dop853Failure, BlowUpGivesStepTooSmall) {
  auto f = [](double, const Dop853<1>::Vec& y, Dop853<1>::Vec& d) { d[0] = y[0] * y[0]; };  // y = 1/(1-t)
  Dop853<1> s;
  Dop853Options o;
  o.max_steps = 1000000;
  s.init(f, 0.0, Dop853<1>::Vec(1.0), o);
  Dop853Status st = Dop853Status::ok;
  while (st == Dop853Status::ok) st = s.step(f, 2.0);
  EXPECT_EQ(st, Dop853Status::step_too_small);
  // The numerical pole sits within the tolerance of t = 1 (here ~1 + 8e-12).
  EXPECT_NEAR(s.t(), 1.0, 1e-9);
  EXPECT_GT(s.y()[0], 1e9);
}

TEST(Dop853Failure, TooManySteps) {
  Harmonic f;
  Dop853<2> s;
  Dop853Options o;
  o.max_steps = 5;
  s.init(f, 0.0, Harmonic::exact(0), o);
  EXPECT_EQ(run_to(s, f, 100.0), Dop853Status::too_many_steps);
  EXPECT_EQ(s.n_steps() + s.n_rejected(), 5);
}

TEST(Dop853Failure, MisuseThrows) {
  Harmonic f;
  Dop853<2> s;
  EXPECT_THROW(s.step(f, 1.0), std::logic_error);
  s.init(f, 0.0, Harmonic::exact(0), Dop853Options{});
  EXPECT_THROW(s.prepare_dense(f), std::logic_error);  // no step yet
  EXPECT_THROW(s.step(f, 0.0), std::invalid_argument);
  EXPECT_THROW(s.step(f, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  ASSERT_EQ(s.step(f, 1.0), Dop853Status::ok);
  EXPECT_THROW(s.dense(0.5 * s.t()), std::logic_error);  // prepare_dense not called
}

// ---- (g) options -----------------------------------------------------------------

void expect_rejects(void (*mutate)(Dop853Options&), const std::string& field) {
  Dop853Options o;
  mutate(o);
  try {
    o.validate();
    ADD_FAILURE() << "validate() accepted bad " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
  Harmonic f;
  Dop853<2> s;
  EXPECT_THROW(s.init(f, 0.0, Harmonic::exact(0), o), std::invalid_argument) << field;
}

TEST(Dop853OptionsTest, ValidateRejectsBadValues) {
  EXPECT_NO_THROW(Dop853Options{}.validate());
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  constexpr double inf = std::numeric_limits<double>::infinity();
  expect_rejects([](Dop853Options& o) { o.rtol = 0.0; }, "rtol");
  expect_rejects([](Dop853Options& o) { o.rtol = -1e-8; }, "rtol");
  expect_rejects([](Dop853Options& o) { o.rtol = nan; }, "rtol");
  expect_rejects([](Dop853Options& o) { o.atol = -1e-12; }, "atol");
  expect_rejects([](Dop853Options& o) { o.atol = inf; }, "atol");
  expect_rejects([](Dop853Options& o) { o.h_init = -0.1; }, "h_init");
  expect_rejects([](Dop853Options& o) { o.h_max = -1.0; }, "h_max");
  expect_rejects([](Dop853Options& o) { o.max_steps = 0; }, "max_steps");
  expect_rejects([](Dop853Options& o) { o.safety = 1.0; }, "safety");
  expect_rejects([](Dop853Options& o) { o.facl = 0.0; }, "facl");
  expect_rejects([](Dop853Options& o) { o.facr = 0.5; }, "facr");
  expect_rejects([](Dop853Options& o) { o.beta = 0.3; }, "beta");
  expect_rejects([](Dop853Options& o) { o.fixed_step = true; }, "h_init");  // fixed needs h_init > 0
  Dop853Options ok;
  ok.atol = 0.0;  // pure relative control is allowed
  EXPECT_NO_THROW(ok.validate());
}

TEST(Dop853OptionsTest, DefaultsAreThoseOfDop853f) {
  const Dop853Options o;
  EXPECT_EQ(o.rtol, 1e-10);
  EXPECT_EQ(o.atol, 1e-12);
  EXPECT_EQ(o.h_init, 0.0);
  EXPECT_EQ(o.h_max, 0.0);
  EXPECT_EQ(o.max_steps, 100000);
  EXPECT_EQ(o.safety, 0.9);
  EXPECT_EQ(o.facl, 0.333);
  EXPECT_EQ(o.facr, 6.0);
  EXPECT_EQ(o.beta, 0.0);
  EXPECT_FALSE(o.fixed_step);
}

TEST(Dop853OptionsTest, GrowthBoundFacrIsApplied) {
  // Accepted steps satisfy h_next/h <= facr (dop853.f's FAC2), here non-default and
  // with a Lund-stabilised controller (beta > 0).
  Kepler f;
  Dop853<4> s;
  Dop853Options o;
  o.facr = 1.5;
  o.beta = 0.04;
  s.init(f, 0.0, Kepler::y0(0.7), o);
  double hi = 0;
  while (s.t() != 30.0) {
    ASSERT_EQ(s.step(f, 30.0), Dop853Status::ok);
    if (s.t() == 30.0) break;  // the landing step may be shortened
    hi = std::max(hi, s.h_next() / std::abs(s.h_last()));
  }
  EXPECT_LE(hi, 1.5 * (1 + 1e-12));
  EXPECT_GT(hi, 1.4);  // the cap is actually reached
}

TEST(Dop853OptionsTest, ShrinkBoundFaclIsApplied) {
  // A jump at t = 0.01 makes every attempt whose stages pass it fail with a huge
  // error, so each rejection shrinks h by exactly facl (dop853.f's FAC1): from
  // h = 1 with facl = 0.5, attempts 1, 1/2, ..., 1/64 fail and 1/128 succeeds.
  auto f = [](double t, const Dop853<1>::Vec&, Dop853<1>::Vec& d) { d[0] = t < 0.01 ? 0.0 : 1e10; };
  for (const auto& [facl, rejected, h] : {std::tuple{0.5, 7L, 1.0 / 128}, std::tuple{0.333, 5L, std::pow(0.333, 5)}}) {
    Dop853<1> s;
    Dop853Options o;
    o.h_init = 1.0;
    o.facl = facl;
    s.init(f, 0.0, Dop853<1>::Vec(0.0), o);
    ASSERT_EQ(s.step(f, 10.0), Dop853Status::ok);
    EXPECT_EQ(s.n_rejected(), rejected) << "facl " << facl;
    EXPECT_NEAR(s.h_last(), h, 1e-15) << "facl " << facl;
  }
}

TEST(Dop853OptionsTest, HMaxIsRespected) {
  Harmonic f;
  Dop853<2> s;
  Dop853Options o;
  o.h_max = 0.01;
  s.init(f, 0.0, Harmonic::exact(0), o);
  while (s.t() != 1.0) {
    ASSERT_EQ(s.step(f, 1.0), Dop853Status::ok);
    EXPECT_LE(s.h_last(), 0.01);
  }
  EXPECT_GE(s.n_steps(), 100);
}

TEST(Dop853OptionsTest, PureRelativeToleranceWithZeroComponent) {
  // atol = 0 with a component that stays exactly 0 must not produce 0/0.
  auto f = [](double, const Dop853<2>::Vec& y, Dop853<2>::Vec& d) {
    d[0] = -y[0];
    d[1] = 0.0;
  };
  Dop853<2> s;
  Dop853Options o;
  o.atol = 0.0;
  s.init(f, 0.0, Dop853<2>::Vec(1.0, 0.0), o);
  ASSERT_EQ(run_to(s, f, 2.0), Dop853Status::ok);
  EXPECT_NEAR(s.y()[0], std::exp(-2.0), 1e-9 * std::exp(-2.0));
  EXPECT_EQ(s.y()[1], 0.0);
}

// ---- no heap allocation ----------------------------------------------------------

TEST(Dop853Alloc, NoHeapAllocationWhileIntegrating) {
  if (!saunter::test::kAllocationsCountable) GTEST_SKIP() << "a sanitizer owns malloc in this build";
  Kepler f;
  Dop853<4> s;
  Dop853Options o;
  saunter::test::AllocationCounter counter;
  s.init(f, 0.0, Kepler::y0(0.7), o);
  double acc = 0;
  while (s.t() != 20.0) {
    if (s.step(f, 20.0) != Dop853Status::ok) break;
    s.prepare_dense(f);
    acc += s.dense(0.5 * (s.t_prev() + s.t()))[0];
  }
  EXPECT_EQ(counter.stop(), 0);
  EXPECT_EQ(s.t(), 20.0);
  EXPECT_TRUE(std::isfinite(acc));
  // Sanity: the counter works.
  saunter::test::AllocationCounter sanity;
  auto* p = new std::vector<double>(10);
  EXPECT_GE(sanity.stop(), 1);
  delete p;
}

}  // namespace
