// SimdTarget: the names, the refusals (an unknown target, one the processor lacks), and the
// ensemble's results on each target the processor runs: bit for bit the same on the targets with
// FMA (avx2, avx512: the same IEEE operations per lane, only more lanes per register), and within a
// bound on sse2 (no FMA: each a*b+c rounds twice), against the scalar step map too.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "saunter/control/passive_controller.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/sim/ensemble_step_map.hpp"
#include "saunter/sim/simd_target.hpp"
#include "saunter/sim/step_map.hpp"
#include "saunter/util/option_error.hpp"
#include "scoped_env.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

using test::kArcGait;

// Restores the default target when a test ends.
struct TargetReset {
  ~TargetReset() { set_simd_target(std::nullopt); }
};

std::vector<SimdTarget> simd_targets_here() {
  std::vector<SimdTarget> v;
  for (SimdTarget t : available_simd_targets())
    if (t != SimdTarget::scalar) v.push_back(t);
  return v;
}

TEST(SimdTarget, NamesReadBackAndAnUnknownOneIsRefused) {
  for (SimdTarget t : available_simd_targets()) EXPECT_EQ(parse_simd_target(std::string(to_string(t))), t);
  EXPECT_EQ(available_simd_targets().back(), SimdTarget::scalar);
  try {
    parse_simd_target("avx3");
    FAIL() << "an unknown target was taken";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "SAUNTER_SIMD");
    EXPECT_EQ(e.value(), "avx3");
    for (SimdTarget t : built_simd_targets()) EXPECT_NE(e.reason().find(std::string(to_string(t))), std::string::npos) << e.reason();
  }
}

TEST(SimdTarget, ATargetTheProcessorLacksIsRefusedNamingWhatItHas) {
  if (simd_targets_here().empty() || simd_targets_here().front() == SimdTarget::sse2) GTEST_SKIP() << "no AVX2 here";
  TargetReset reset;
  test::ScopedEnv pretend("SAUNTER_CPU_CHECK_PRETEND_MISSING", "avx2");
  for (SimdTarget t : available_simd_targets()) EXPECT_TRUE(t == SimdTarget::sse2 || t == SimdTarget::scalar) << to_string(t);
  EXPECT_EQ(cpu_extensions().find("avx2"), std::string::npos) << cpu_extensions();
  for (SimdTarget t : built_simd_targets()) {
    if (t != SimdTarget::avx2 && t != SimdTarget::avx512) continue;
    const std::string name(to_string(t));
    try {
      parse_simd_target(name);
      FAIL() << name << " was taken on a processor without AVX2";
    } catch (const OptionError& e) {
      EXPECT_NE(e.reason().find("cannot run"), std::string::npos) << e.reason();
      EXPECT_NE(e.reason().find("sse2"), std::string::npos) << "names what the processor has: " << e.reason();
    }
  }
  EXPECT_THROW(set_simd_target(SimdTarget::avx2), OptionError);
}

TEST(SimdTarget, TheDefaultIsTheWidestTheProcessorRunsAndLanesFollowTheTarget) {
  TargetReset reset;
  if (!std::getenv("SAUNTER_SIMD")) {
    EXPECT_EQ(active_simd_target(), available_simd_targets().front());
  }
  for (SimdTarget t : available_simd_targets()) {
    set_simd_target(t);
    EXPECT_EQ(active_simd_target(), t);
    EXPECT_EQ(simd_lane_width(), simd_width(t));
    const std::vector<int> lanes = allowed_lane_counts();
    EXPECT_EQ(lanes.size(), t == SimdTarget::scalar ? 1u : 4u);
    EXPECT_EQ(resolve_lanes(0), t == SimdTarget::scalar ? 1 : 8);
  }
}

// Each start's walk of up to `steps` steps (its last step's result), on `lanes` lanes of the active
// target: walkers that fall free their lane for the next, so lanes mix walkers of all ages.
std::vector<StepResult> ensemble_steps(const ModelPtr& model, const std::vector<StateVector>& s0, double slope, int lanes,
                                       int steps = 1) {
  EnsembleStepMap ens(model, {}, lanes);
  std::vector<StepResult> got(s0.size());
  std::vector<std::size_t> job(static_cast<std::size_t>(lanes));
  std::vector<int> taken(s0.size(), 0);
  std::size_t next = 0;
  ens.run(
      [&](int lane) -> std::optional<LaneStart> {
        if (next == s0.size()) return std::nullopt;
        job[static_cast<std::size_t>(lane)] = next;
        return LaneStart{s0[next++], slope};
      },
      [&](int lane, const StepResult& r) {
        const std::size_t j = job[static_cast<std::size_t>(lane)];
        got[j] = r;
        return r.walked() && !model->invalid_start(r.section, slope) && ++taken[j] < steps;
      });
  return got;
}

bool same_bits(const StateVector& a, const StateVector& b) {
  if (a.size() != b.size()) return false;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (std::memcmp(&a[i], &b[i], sizeof(double)) != 0) return false;
  return true;
}

double max_rel(const StateVector& a, const StateVector& b) {
  double m = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]) / std::max(1.0, std::abs(b[i])));
  return m;
}

TEST(SimdTarget, TheEnsembleGivesTheSameBitsOnEveryTargetWithFmaAndStaysWithinBoundWithout) {
  const std::vector<SimdTarget> targets = simd_targets_here();
  if (targets.empty()) GTEST_SKIP() << "no SIMD target on this processor";
  TargetReset reset;
  const ModelPtr model = make_model("arc-foot");
  const double slope = 0.078;
  std::vector<StateVector> s0;  // around the gait: most walk, some fall
  for (int j = 0; s0.size() < 331; ++j) {
    const StateVector s = test::vec({kArcGait[0] + 0.3 * ((j % 11) / 10.0 - 0.5) + 1e-3 * (j % 13),
                                     kArcGait[1] + 1.6 * ((j % 7) / 6.0 - 0.5), kArcGait[2] + 0.8 * ((j % 5) / 4.0 - 0.5)});
    if (!model->invalid_start(s, slope)) s0.push_back(s);
  }
  StepMap scalar(model);
  PassiveController ctl;
  std::vector<StepResult> ref;
  for (const StateVector& s : s0) ref.push_back(scalar.step(s, slope, ctl));

  std::map<SimdTarget, std::vector<StepResult>> first;  // each target's results on its widest lane count
  for (SimdTarget t : targets) {
    set_simd_target(t);
    for (int lanes : allowed_lane_counts()) {
      if (lanes == 1) continue;
      SCOPED_TRACE(std::string(to_string(t)) + ", lanes " + std::to_string(lanes));
      const std::vector<StepResult> got = ensemble_steps(model, s0, slope, lanes);
      if (!first.count(t)) first[t] = got;
      for (std::size_t i = 0; i < s0.size(); ++i) {
        const StepResult &a = got[i], &b = first[t][i];
        // Lanes are independent: the lane count never changes a walker's bits.
        ASSERT_EQ(a.reason, b.reason);
        EXPECT_TRUE(same_bits(a.pre_impact, b.pre_impact) && a.duration == b.duration && a.n_evals == b.n_evals) << "start " << i;
        ASSERT_EQ(a.reason, ref[i].reason) << "start " << i;
        EXPECT_LE(max_rel(a.pre_impact, ref[i].pre_impact), 1e-10) << "start " << i;
      }
    }
  }
  // FMA targets: the same bits. Without FMA (sse2): the same outcomes and counts, values within 1e-12.
  const std::vector<StepResult>* fma = nullptr;
  for (SimdTarget t : targets)
    if (t != SimdTarget::sse2 && !fma) fma = &first[t];
  for (SimdTarget t : targets) {
    if (!fma || &first[t] == fma) continue;
    double worst = 0.0;
    for (std::size_t i = 0; i < s0.size(); ++i) {
      const StepResult &a = first[t][i], &b = (*fma)[i];
      SCOPED_TRACE(std::string(to_string(t)) + ", start " + std::to_string(i));
      ASSERT_EQ(a.reason, b.reason);
      EXPECT_EQ(a.n_steps, b.n_steps);
      if (t == SimdTarget::sse2) {
        worst = std::max({worst, max_rel(a.pre_impact, b.pre_impact), std::abs(a.duration - b.duration)});
        if (b.walked()) worst = std::max(worst, max_rel(a.section, b.section));
      } else {
        EXPECT_TRUE(same_bits(a.pre_impact, b.pre_impact) && same_bits(a.section, b.section) && a.duration == b.duration &&
                    a.step_length == b.step_length && a.energy_loss == b.energy_loss && a.n_evals == b.n_evals)
            << "reason " << static_cast<int>(a.reason) << " duration " << a.duration - b.duration << " evals " << a.n_evals << " "
            << b.n_evals << " pre " << (a.pre_impact - b.pre_impact).transpose() << " section " << max_rel(a.section, b.section);
      }
    }
    if (t == SimdTarget::sse2) {
      EXPECT_LE(worst, 1e-12) << "sse2 against the FMA targets";
      RecordProperty("sse2_max_relative_difference", std::to_string(worst));
      std::printf("sse2 against the FMA targets: largest relative difference %.3g\n", worst);
    }
  }
}

TEST(SimdTarget, WalksGiveTheSameBitsWhateverTheLaneCount) {
  const std::vector<SimdTarget> targets = simd_targets_here();
  if (targets.empty()) GTEST_SKIP() << "no SIMD target on this processor";
  TargetReset reset;
  const ModelPtr model = make_model("arc-foot");
  const double slope = 0.078;
  std::vector<StateVector> s0;
  for (int i = 0; i < 24; ++i)
    for (int j = 0; j < 24; ++j) {
      const StateVector s = test::vec({0.25 + 0.3 * (i + 0.5) / 24, -2.2 + 1.2 * (j + 0.5) / 24, 1.7518529674884624});
      if (!model->invalid_start(s, slope)) s0.push_back(s);
    }
  std::optional<std::vector<StepResult>> ref;
  std::string ref_name;
  for (SimdTarget t : targets) {
    set_simd_target(t);
    for (int lanes : allowed_lane_counts()) {
      if (lanes == 1) continue;
      const std::vector<StepResult> got = ensemble_steps(model, s0, slope, lanes, 30);
      const std::string name = std::string(to_string(t)) + " on " + std::to_string(lanes) + " lanes";
      if (!ref) {
        ref = got;
        ref_name = name;
      }
      int differ = 0;
      for (std::size_t i = 0; i < s0.size(); ++i)
        if (!(same_bits(got[i].pre_impact, (*ref)[i].pre_impact) && got[i].duration == (*ref)[i].duration)) ++differ;
      std::printf("%s against %s: %d of %zu walks differ\n", name.c_str(), ref_name.c_str(), differ, s0.size());
      if (t != SimdTarget::sse2) {
        EXPECT_EQ(differ, 0) << name << " against " << ref_name;
      }
    }
  }
}

}  // namespace
}  // namespace saunter
