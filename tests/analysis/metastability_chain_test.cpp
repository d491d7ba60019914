// The Markov chain of metastable walking on rough terrain, on the rimless wheel (section: the
// post-impact rolling rate omega). The key check builds the wheel's chain a second, independent
// way in this file (the analytic step map, Gauss-Hermite nodes by Golub-Welsch, Eigen's dense
// LU) and compares saunter's chain (StepMap steps, UMFPACK) with it on the same mesh, and a Monte
// Carlo estimate (analytic walks on continuous normal slopes, fed to first_passage_estimate) with
// it on a fine mesh, at four roughnesses whose MFPT spans 10 to 10^4 steps. Then: vanishing
// roughness, thread invariance, mesh refinement, the quasi-stationary identity and the checks.
#include "saunter/analysis/metastability_chain.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "saunter/analysis/first_passage_estimate.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/model/rimless_wheel.hpp"
#include "saunter/sim/step_map.hpp"
#include "saunter/util/option_error.hpp"

namespace saunter::analysis {
namespace {

// The default wheel (l = 1, alpha = pi/8, g = 9.81) on a mean slope of 0.12 rad, where the gait's
// margin over the roll-back limit (omega* = 1.341 against 0.851) makes sd 0.12 .. 0.027 rad span
// MFPTs of 9 .. 1.5e4 steps (explored with this file's own chain before choosing).
constexpr double kAlpha = 0.39269908169872414, kG = 9.81, kL = 1.0, kMeanSlope = 0.12;
constexpr double kOmegaMax = 3.0;  // the mesh [0, 3): steeper nodes never carry omega beyond it

// One step of the wheel from omega on `slope`: it rolls over the top if the kinetic energy beats
// the climb to the vertical, then energy is conserved to the next impact, which keeps cos(2 alpha)
// of the rate. Nothing: it rolled back (a fall). On a slope steeper than alpha the hub starts
// past the vertical and rolls on from rest (StepMap showed it: the bare climb condition
// 1 - cos(alpha - slope) would call that a fall).
std::optional<double> analytic_step(double w, double slope) {
  if (slope < kAlpha && w * w < 2 * kG / kL * (1 - std::cos(kAlpha - slope))) return std::nullopt;
  const double c = std::cos(2 * kAlpha);
  return std::sqrt(c * c * (w * w + 2 * kG / kL * (std::cos(slope - kAlpha) - std::cos(slope + kAlpha))));
}

double gait_omega() { return RimlessWheel(RimlessWheelParameters{}).analytic_omega(kMeanSlope); }

// Gauss-Hermite nodes and weights for the standard normal (probabilists' Hermite) by Golub-Welsch:
// the eigenvalues of the Jacobi matrix (off-diagonal sqrt(k)) and the squared first components.
void gauss_hermite(int n, double mean, double sd, std::vector<double>& slopes, std::vector<double>& weights) {
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(n, n);
  for (int k = 1; k < n; ++k) j(k, k - 1) = j(k - 1, k) = std::sqrt(static_cast<double>(k));
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(j);
  slopes.resize(static_cast<std::size_t>(n));
  weights.resize(static_cast<std::size_t>(n));
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    slopes[static_cast<std::size_t>(i)] = mean + sd * es.eigenvalues()[i];
    sum += weights[static_cast<std::size_t>(i)] = es.eigenvectors()(0, i) * es.eigenvectors()(0, i);
  }
  for (double& w : weights) w /= sum;  // sums to 1 to rounding already
}

// The independent chain: cells [i h, (i + 1) h) of [0, kOmegaMax), each centre stepped by the
// analytic map at each node, (I - Q) t = 1 by dense LU. Returns t.
Eigen::VectorXd independent_chain(long cells, int nodes, double sd) {
  std::vector<double> z, wz;
  gauss_hermite(nodes, kMeanSlope, sd, z, wz);
  const double h = kOmegaMax / static_cast<double>(cells);
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(cells, cells);
  for (long i = 0; i < cells; ++i)
    for (std::size_t j = 0; j < z.size(); ++j)
      if (const auto w = analytic_step((static_cast<double>(i) + 0.5) * h, z[j])) {
        const auto c = static_cast<long>(std::floor(*w / h));
        if (c >= 0 && c < cells) a(i, c) -= wz[j];
      }
  return a.partialPivLu().solve(Eigen::VectorXd::Ones(cells));
}
double independent_mfpt(long cells, int nodes, double sd) {
  return independent_chain(cells, nodes, sd)[static_cast<long>(gait_omega() / (kOmegaMax / static_cast<double>(cells)))];
}

MetastabilityChainOptions wheel_chain(long cells, int nodes, double sd) {
  MetastabilityChainOptions o;
  o.mesh.lo = StateVector::Constant(1, 0.0);
  o.mesh.hi = StateVector::Constant(1, kOmegaMax);
  o.mesh.cells = {cells};
  gauss_hermite(nodes, kMeanSlope, sd, o.slopes, o.weights);
  return o;
}

ChainStepperFactory wheel_step_map() {
  return step_map_stepper(std::make_shared<RimlessWheel>(RimlessWheelParameters{}), IntegratorOptions{}, PassiveController{});
}

StateVector gait() { return StateVector::Constant(1, gait_omega()); }

TEST(MetastabilityChain, TheAnalyticMapIsTheModelsStepMap) {
  // The convention of the test's map, checked against saunter's wheel before anything rests on it.
  StepMap map(std::make_shared<RimlessWheel>(RimlessWheelParameters{}));
  PassiveController passive;
  const RimlessWheel wheel{RimlessWheelParameters{}};
  EXPECT_NEAR(*analytic_step(wheel.analytic_omega(kMeanSlope), kMeanSlope), wheel.analytic_omega(kMeanSlope), 1e-14);
  for (double slope : {-0.05, 0.0, 0.12, 0.3, 0.5})
    for (double w : {0.0, 0.6, 0.9, 1.3, 2.0}) {
      const StepResult r = map.step(StateVector::Constant(1, w), slope, passive);
      const auto a = analytic_step(w, slope);
      ASSERT_EQ(r.walked(), a.has_value()) << w << " " << slope;
      if (a) {
        EXPECT_NEAR(r.section[0], *a, 1e-9) << w << " " << slope;
      }
    }
}

struct Roughness {
  double sd;
  long walks;  // Monte Carlo walks: about 1000-2000 falls each
};

TEST(MetastabilityChain, RimlessWheelAgreesWithAnIndependentChainAndMonteCarlo) {
  const long cells = 400;
  const int nodes = 32;
  const double w0 = gait_omega();
  double previous = 0;
  for (const Roughness& r : {Roughness{0.12, 2000}, Roughness{0.05, 2000}, Roughness{0.035, 1500}, Roughness{0.027, 1000}}) {
    SCOPED_TRACE(r.sd);
    // 1. saunter's chain against the independent one on the same mesh and nodes: the same chain
    // but for StepMap's integration error (1e-9 in omega). That moves an image into the next cell
    // only where it lies within 1e-9 of a boundary, and flips a fall only where the wheel barely
    // tops the vertical (the integration near the unstable equilibrium): a few cells differ,
    // by a node's weight, and the gait's cell feels them far less.
    const MetastabilityChain chain = build_metastability_chain(wheel_chain(cells, nodes, r.sd), wheel_step_map());
    const Eigen::VectorXd t = independent_chain(cells, nodes, r.sd);
    const double saunter_mfpt = *chain.mfpt_from(gait());
    const double same_mesh = t[static_cast<long>(w0 / (kOmegaMax / cells))];
    EXPECT_NEAR(saunter_mfpt / same_mesh, 1.0, 2e-5);
    long differ = 0;
    double worst = 0;
    for (long i = 0; i < cells; ++i) {
      const double e = std::abs(chain.steps_to_fall[static_cast<std::size_t>(i)] / t[i] - 1);
      differ += !(e < 1e-4);
      worst = std::max(worst, e);
    }
    EXPECT_LE(differ, cells / 100);
    EXPECT_LT(worst, 0.01);
    EXPECT_TRUE(chain.times_resolved);
    EXPECT_TRUE(chain.eigen.converged);
    EXPECT_NEAR(chain.mfpt_qsd / chain.mfpt_lambda, 1.0, 1e-9);  // qsd^T (I - Q) t = (1 - lambda) qsd^T t

    // 2. Monte Carlo on continuous normal slopes (no mesh, no nodes) against the independent
    // chain on a fine mesh, allowing the chain its own error: the mesh's (800 cells against 400)
    // and the quadrature's (64 nodes against 32).
    const double fine = independent_mfpt(800, nodes, r.sd);
    const double chain_error = std::abs(fine - independent_mfpt(400, nodes, r.sd)) + std::abs(independent_mfpt(800, 64, r.sd) - fine);
    std::mt19937_64 rng(20260426);
    std::normal_distribution<double> slope(kMeanSlope, r.sd);
    std::vector<WalkOutcome> walks;
    for (long k = 0; k < r.walks; ++k) {
      WalkOutcome o;
      double w = w0;
      while (o.steps < 1000000 && !o.fell) {
        ++o.steps;
        const auto next = analytic_step(w, slope(rng));
        if (next) {
          w = *next;
        } else {
          o.fell = true;
        }
      }
      walks.push_back(o);
    }
    // 99%, not 95%: four independent checks at 95% would all pass only 81% of the time.
    const FirstPassageEstimate mc = estimate_first_passage(walks, 0.99);
    const FirstPassageEstimate mc95 = estimate_first_passage(walks, 0.95);
    std::printf("sd %.3f: chain %.4g (saunter, %ld cells), independent %.4g (400 cells) %.4g (800 cells, error %.2g); "
                "MC %.4g [%.4g, %.4g] (95%%, %ld falls); lambda %.8f, %d iterations; %ld cells differ\n",
                r.sd, saunter_mfpt, cells, same_mesh, fine, chain_error, mc95.mfpt, mc95.mfpt_lo, mc95.mfpt_hi, mc95.falls,
                chain.lambda, chain.eigen.iterations, differ);
    EXPECT_GT(fine, mc.mfpt_lo - chain_error);
    EXPECT_LT(fine, mc.mfpt_hi + chain_error);
    EXPECT_GT(saunter_mfpt, previous);  // rougher terrain falls sooner
    previous = saunter_mfpt;
  }
  EXPECT_GT(previous, 1e4);
}

TEST(MetastabilityChain, VanishingRoughnessStopsTheFalls) {
  // As sd -> 0 the quasi-stationary fall rate 1 - lambda goes to 0 and the MFPT from the gait
  // grows without bound: past 10^12 steps (sd 0.01) double precision no longer resolves the
  // times, which the chain says, and at sd 0.005 no node takes the gait's cells to a fall at all
  // (a closed set, MFPT infinite).
  double previous_rate = 1;
  double previous_mfpt = 0;
  for (double sd : {0.03, 0.02, 0.015, 0.01, 0.005}) {
    SCOPED_TRACE(sd);
    const MetastabilityChain c = build_metastability_chain(wheel_chain(300, 32, sd), wheel_step_map());
    const double mfpt = *c.mfpt_from(gait());
    std::printf("sd %.3f: MFPT %.4g (resolved %d), 1 - lambda %.3g (converged %d: %s), %ld cells never fall\n", sd, mfpt,
                c.times_resolved, 1 - c.lambda, c.eigen.converged, c.eigen.note.c_str(), c.never_fall_cells);
    // At sd 0.01 the solves are beyond double precision: t turns negative (times_resolved says
    // so) and the inverse iteration reports that it lost positivity, with lambda NaN.
    if (!std::isnan(c.lambda)) {
      // Strictly smaller while 1 - lambda is resolved; below 1e-12 (or 0, when cells never fall) a
      // build may round it to 0 at two roughness values in a row (clang -O1 does at sd 0.01).
      if (previous_rate > 1e-12) EXPECT_LT(1 - c.lambda, previous_rate);
      else EXPECT_LE(1 - c.lambda, previous_rate);
      previous_rate = 1 - c.lambda;
    } else {
      EXPECT_FALSE(c.eigen.converged);
      EXPECT_FALSE(c.times_resolved);
    }
    if (sd > 0.012) {
      EXPECT_TRUE(c.times_resolved);
      EXPECT_GT(mfpt, previous_mfpt);
      EXPECT_NEAR(mfpt * (1 - c.lambda), 1.0, 0.2);  // from the gait nearly as from the QSD
      previous_mfpt = mfpt;
    }
  }
  EXPECT_GT(previous_mfpt, 1e11);
  EXPECT_EQ(previous_rate, 0.0);
}

TEST(MetastabilityChain, ResultsDoNotDependOnTheThreads) {
  MetastabilityChainOptions o = wheel_chain(1000, 16, 0.04);
  o.samples = 3;
  o.threads = 1;
  const MetastabilityChain one = build_metastability_chain(o, wheel_step_map());
  o.threads = 2;
  const MetastabilityChain two = build_metastability_chain(o, wheel_step_map());
  EXPECT_EQ(one.to, two.to);
  EXPECT_EQ(one.prob, two.prob);
  EXPECT_EQ(one.steps_to_fall, two.steps_to_fall);
  EXPECT_EQ(one.qsd, two.qsd);
  EXPECT_EQ(one.lambda, two.lambda);
}

TEST(MetastabilityChain, SubCellSamplesSplitACellsWeight) {
  // With k samples per cell every probability is a node weight over k, and each row sums to 1.
  MetastabilityChainOptions o = wheel_chain(50, 8, 0.05);
  o.samples = 4;
  const MetastabilityChain c = build_metastability_chain(o, wheel_step_map());
  for (long i = 0; i < c.cell_count(); ++i) {
    double s = c.fall[static_cast<std::size_t>(i)];
    for (long k = c.ptr[static_cast<std::size_t>(i)]; k < c.ptr[static_cast<std::size_t>(i) + 1]; ++k) s += c.prob[static_cast<std::size_t>(k)];
    EXPECT_NEAR(s, 1.0, 1e-14);
  }
  // Cells below omega 0.6 roll back on every node but the steepest: their fall share is high.
  EXPECT_GT(c.fall[0], 0.99);
  // t_0 = 1 + sum_j Q_0j t_j, between 1 and 1 + (1 - fall_0) max t.
  const double t0 = *c.mfpt_from(StateVector::Constant(1, 0.01));
  EXPECT_GE(t0, 1.0);
  EXPECT_LE(t0, 1.0 + (1.0 - c.fall[0]) * *std::max_element(c.steps_to_fall.begin(), c.steps_to_fall.end()));
}

TEST(MetastabilityChain, RefinementStopsWhenTheMfptSettles) {
  ChainRefinementOptions o;
  o.chain = wheel_chain(50, 32, 0.05);
  o.start = gait();
  o.tolerance = 0.02;
  const ChainRefinement r = refine_metastability_chain(o, wheel_step_map());
  ASSERT_TRUE(r.converged()) << r.status;
  ASSERT_GE(r.levels.size(), 2u);
  for (std::size_t i = 1; i < r.levels.size(); ++i) EXPECT_EQ(r.levels[i].cell_count, 2 * r.levels[i - 1].cell_count);
  EXPECT_LT(r.levels.back().relative_change, 0.02);
  EXPECT_EQ(r.finest.cell_count(), r.levels.back().cell_count);
  for (const ChainLevel& l : r.levels) std::printf("%ld cells: MFPT %.4g, change %.3g\n", l.cell_count, l.mfpt_start, l.relative_change);
  // The settled value against the independent chain on a fine mesh (its own error is ~1%).
  EXPECT_NEAR(r.levels.back().mfpt_start / independent_mfpt(1600, 32, 0.05), 1.0, 0.04);

  ChainRefinementOptions given = o;
  given.cells = {{40}, {80}};
  const ChainRefinement g = refine_metastability_chain(given, wheel_step_map());
  EXPECT_EQ(g.levels.size(), 2u);
}

TEST(MetastabilityChain, AStopEndsTheRefinementAtTheNextSolveKeepingTheLevelsBefore) {
  // The analytic wheel, counting its steps: the flag rises during the second level's stepping,
  // so that level stops and the refinement reports the first level alone.
  std::atomic<bool> stop{false};
  std::atomic<long> steps{0};
  ChainRefinementOptions o;
  o.chain = wheel_chain(50, 8, 0.05);
  o.chain.stop = &stop;
  o.start = gait();
  o.tolerance = 1e-9;  // never converges by itself
  o.max_levels = 4;
  const long first_level = 50 * 8;  // cells x nodes
  const ChainStepperFactory counting = pointwise_stepper([&](const StateVector& s, double slope) -> std::optional<StateVector> {
    if (++steps > first_level + 10) stop.store(true);
    const auto w = analytic_step(s[0], slope);
    return w ? std::optional<StateVector>(StateVector::Constant(1, *w)) : std::nullopt;
  });
  const ChainRefinement r = refine_metastability_chain(o, counting);
  EXPECT_EQ(r.status, "stopped");
  ASSERT_EQ(r.levels.size(), 1u);
  EXPECT_EQ(r.levels[0].cell_count, 50);
  EXPECT_TRUE(r.finest.stopped);
  EXPECT_FALSE(r.converged());
  // Raised before any work: no level at all.
  const ChainRefinement none = refine_metastability_chain(o, counting);
  EXPECT_EQ(none.status, "stopped");
  EXPECT_TRUE(none.levels.empty());
  // And without the flag the same refinement runs its four levels.
  stop.store(false);
  o.chain.stop = nullptr;
  EXPECT_EQ(refine_metastability_chain(o, counting).levels.size(), 4u);
}

TEST(MetastabilityChain, BiCGSTABGivesTheLusTimesAndDistribution) {
  // 3000 cells: above the 2,000 where the automatic choice takes BiCGSTAB.
  MetastabilityChainOptions o = wheel_chain(3000, 16, 0.05);
  const MetastabilityChain automatic = build_metastability_chain(o, wheel_step_map());
  o.solver = MetastabilityChainOptions::Solver::lu;
  const MetastabilityChain lu = build_metastability_chain(o, wheel_step_map());
  EXPECT_EQ(automatic.solver, "bicgstab");
  EXPECT_GT(automatic.solver_iterations, 0);
  EXPECT_EQ(automatic.factor_nonzeros, 0);
  EXPECT_EQ(lu.solver, "lu");
  EXPECT_GT(lu.factor_nonzeros, 0);
  ASSERT_EQ(automatic.steps_to_fall.size(), lu.steps_to_fall.size());
  double worst = 0, qsd_l1 = 0;
  for (std::size_t i = 0; i < lu.steps_to_fall.size(); ++i) {
    worst = std::max(worst, std::abs(automatic.steps_to_fall[i] / lu.steps_to_fall[i] - 1));
    qsd_l1 += std::abs(automatic.qsd[i] - lu.qsd[i]);
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(qsd_l1, 1e-9);
  EXPECT_NEAR(automatic.lambda, lu.lambda, 1e-13);
  EXPECT_TRUE(automatic.eigen.converged);
}

TEST(MetastabilityChain, AReachableMeshHasTheBoxsTimesOnTheCellsItReaches) {
  // The times from a cell depend only on the cells reachable from it, so a mesh grown from the
  // gait gives every cell it reaches the box chain's time for that cell, and leaves out only the
  // cells the gait never reaches (on the wheel: rates no node's image hits).
  MetastabilityChainOptions o = wheel_chain(3000, 16, 0.05);
  o.solver = MetastabilityChainOptions::Solver::lu;
  const MetastabilityChain box = build_metastability_chain(o, wheel_step_map());
  o.reach_from = gait();
  o.threads = 1;
  const MetastabilityChain one = build_metastability_chain(o, wheel_step_map());
  o.threads = 2;
  o.solver = MetastabilityChainOptions::Solver::automatic;
  const MetastabilityChain reach = build_metastability_chain(o, wheel_step_map());
  ASSERT_FALSE(reach.lattice.empty());
  std::printf("reachable: %ld of %ld cells (%s), MFPT from the gait %.6g against %.6g\n", reach.cell_count(),
              box.cell_count(), reach.solver.c_str(), *reach.mfpt_from(gait()), *box.mfpt_from(gait()));
  EXPECT_FALSE(reach.truncated);
  EXPECT_LT(reach.cell_count(), box.cell_count());
  EXPECT_TRUE(std::is_sorted(reach.lattice.begin(), reach.lattice.end()));
  EXPECT_EQ(one.lattice, reach.lattice);  // the same cells for 1 and 2 threads
  EXPECT_EQ(one.to, reach.to);
  EXPECT_EQ(one.prob, reach.prob);
  for (long i = 0; i < reach.cell_count(); ++i) {
    const long c = reach.cell_of(i);
    EXPECT_NEAR(reach.steps_to_fall[static_cast<std::size_t>(i)] / box.steps_to_fall[static_cast<std::size_t>(c)], 1.0, 1e-9)
        << "cell " << c;
    EXPECT_EQ(reach.state_of(box.mesh.centre(c)), i);
  }
  EXPECT_NEAR(*reach.mfpt_from(gait()) / *box.mfpt_from(gait()), 1.0, 1e-9);
  EXPECT_NEAR(reach.lambda, box.lambda, 1e-12);  // the gait's neighbourhood holds the QSD
  // A cell the search never reached has no state.
  long unreached = 0;
  for (long c = 0; c < box.cell_count(); ++c) unreached += !reach.state_of(box.mesh.centre(c)).has_value();
  EXPECT_EQ(unreached, box.cell_count() - reach.cell_count());

  // Capped: the cells left out count as falls, so the gait falls sooner, and the chain says so.
  o.max_cells = 50;
  const MetastabilityChain capped = build_metastability_chain(o, wheel_step_map());
  EXPECT_TRUE(capped.truncated);
  EXPECT_EQ(capped.cell_count(), 50);
  EXPECT_LT(*capped.mfpt_from(gait()), *reach.mfpt_from(gait()));
  ChainRefinementOptions ro;
  ro.chain = o;
  ro.chain.mesh.cells = {300};
  ro.start = gait();
  const ChainRefinement r = refine_metastability_chain(ro, wheel_step_map());
  EXPECT_EQ(r.status, "max_cells");
  EXPECT_TRUE(r.levels.back().truncated);
}

TEST(MetastabilityChain, OptionsAreCheckedBeforeAnyWork) {
  auto field_of = [](const MetastabilityChainOptions& o) {
    try {
      o.validate();
    } catch (const OptionError& e) {
      return e.field();
    }
    return std::string();
  };
  const MetastabilityChainOptions good = wheel_chain(100, 8, 0.05);
  EXPECT_EQ(field_of(good), "");
  MetastabilityChainOptions o = good;
  o.weights[0] += 0.1;
  EXPECT_EQ(field_of(o), "weights");
  o = good;
  o.weights.pop_back();
  EXPECT_EQ(field_of(o), "weights");
  o = good;
  o.mesh.hi[0] = -1;
  EXPECT_EQ(field_of(o), "mesh.hi");
  o = good;
  o.mesh.cells = {10, 10, 10, 10};
  EXPECT_EQ(field_of(o), "mesh.cells");
  o = good;
  o.samples = 0;
  EXPECT_EQ(field_of(o), "samples");
  // 10^7 cells x 8 nodes x 16 bytes = 1.28 GB, over a 1 GB limit: refused, naming the estimate.
  o = good;
  o.mesh.cells = {10000000};
  o.max_memory = 1e9;
  EXPECT_DOUBLE_EQ(o.memory_estimate(), 1.28e9);
  try {
    o.validate();
    ADD_FAILURE() << "accepted";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "max_memory");
    EXPECT_NE(e.reason().find("1.28e+09 bytes"), std::string::npos) << e.reason();
  }
  EXPECT_THROW(build_metastability_chain(o, wheel_step_map()), OptionError);
}

}  // namespace
}  // namespace saunter::analysis

namespace saunter::analysis {
namespace {

// Timing only (run with --gtest_also_run_disabled_tests): the wheel's chain with 32 nodes (sd
// 0.035), stepped by StepMap and by the analytic map. 10^5 cells did not fit: the images of 32
// Gauss-Hermite nodes (+-10 sd) spread over much of the mesh, and UMFPACK's LU of (I - Q) had
// grown past 14 GB when stopped. Measured on 9cec48b (2 threads, shared machine): 5000 cells
// 0.6 s stepping (StepMap), 2.3 s solving, 5.9e6 LU nonzeros; 10^4 cells 1.2 s, 18.6 s, 2.4e7;
// 2 x 10^4 cells 2.2 s, 136 s, 9.7e7: the factors are about n^2/4, dense in effect.
TEST(MetastabilityChain, DISABLED_TimingOfTheChain) {
  for (long cells : {5000L, 10000L})
  for (int analytic = 0; analytic < 2; ++analytic) {
    MetastabilityChainOptions o = wheel_chain(cells, 32, 0.035);
    o.threads = 2;
    const ChainStepperFactory f = analytic ? pointwise_stepper([](const StateVector& s, double slope) -> std::optional<StateVector> {
      const auto w = analytic_step(s[0], slope);
      if (!w) return std::nullopt;
      return StateVector::Constant(1, *w);
    })
                                           : wheel_step_map();
    const MetastabilityChain c = build_metastability_chain(o, f);
    std::printf("%s: %ld cells x %ld nodes, %zu transitions, LU %ld nonzeros; build %.2f s, solve %.2f s "
                "(%d iterations); MFPT from the gait %.5g, 1/(1 - lambda) %.5g\n",
                analytic ? "analytic map" : "StepMap", c.cell_count(), c.nodes, c.to.size(), c.factor_nonzeros,
                c.build_seconds, c.solve_seconds, c.eigen.iterations, *c.mfpt_from(gait()), c.mfpt_lambda);
  }
}

}  // namespace
}  // namespace saunter::analysis
