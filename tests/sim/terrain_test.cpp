// Rough terrain: the --terrain grammar and its refusals, the seeded slope streams (the same for a
// walk whatever else is drawn, the families' moments), the quadrature (exact moments), walks on
// rough terrain (flat is the fixed-slope walk bit for bit; the step's slope is recorded), the
// ensemble's per-step slopes against the scalar walk, and the controller without preview.
#include "saunter/sim/terrain.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "saunter/control/passive_controller.hpp"
#include "saunter/control/slope_blind_controller.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/sim/ensemble_step_map.hpp"
#include "saunter/sim/walk.hpp"
#include "saunter/util/option_error.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

using test::kArcGait;

std::string refusal(const std::string& text, bool need_sd = true) {
  try {
    Terrain::parse(text, need_sd);
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "terrain") << text;
    return e.reason();
  }
  ADD_FAILURE() << "accepted " << text;
  return "";
}

std::filesystem::path temp_file(const std::string& name, const std::string& content) {
  const auto p = std::filesystem::temp_directory_path() / ("saunter_terrain_" + std::to_string(::getpid()) + name);
  std::ofstream(p) << content;
  return p;
}

TEST(Terrain, ParsesEveryFamilyAndSpellsItBack) {
  EXPECT_TRUE(Terrain::parse("flat").flat());
  const Terrain n = Terrain::parse("normal:mean=0.078,sd=0.01");
  EXPECT_EQ(n.kind, Terrain::Kind::normal);
  EXPECT_EQ(n.mean, 0.078);
  EXPECT_EQ(n.sd, 0.01);
  EXPECT_EQ(Terrain::parse(n.str()).str(), n.str());
  const Terrain m = Terrain::parse("normal:sd=0.01");
  EXPECT_FALSE(m.mean_given);
  EXPECT_EQ(m.resolve(0.05).mean, 0.05);
  EXPECT_EQ(m.mean_slope(0.05), 0.05);
  const Terrain u = Terrain::parse("uniform:lo=0.05,hi=0.09");
  EXPECT_NEAR(u.roughness(), 0.04 / std::sqrt(12.0), 1e-15);
  EXPECT_NEAR(u.with_roughness(0.002).roughness(), 0.002, 1e-15);
  EXPECT_NEAR(u.with_roughness(0.002).mean_slope(0), 0.07, 1e-15);
  const Terrain a = Terrain::parse("ar1:mean=0.1,sd=0.02,rho=0.5");
  EXPECT_EQ(a.rho, 0.5);
  EXPECT_FALSE(a.independent());
  EXPECT_EQ(Terrain::parse("normal:mean=0.1", false).sd, 0.0);
  EXPECT_EQ(a.json()["kind"], "ar1");
}

TEST(Terrain, RefusesBadInputNamingWhatIsAllowed) {
  EXPECT_NE(refusal("bumpy").find("allowed: flat, normal"), std::string::npos);
  EXPECT_NE(refusal("normal:mean=0.1").find("needs sd"), std::string::npos);
  EXPECT_NE(refusal("normal:mean=0.1,sd=-0.01").find("sd >= 0"), std::string::npos);
  EXPECT_NE(refusal("normal:sd=nan").find("not"), std::string::npos);
  EXPECT_NE(refusal("normal:sd=inf").find("not"), std::string::npos);
  EXPECT_NE(refusal("normal:sd=0.1,sd=0.2").find("twice"), std::string::npos);
  EXPECT_NE(refusal("normal:sd=0.1,rho=0.2").find("unknown key rho"), std::string::npos);
  EXPECT_NE(refusal("ar1:sd=0.1,rho=1").find("rho in (-1, 1)"), std::string::npos);
  EXPECT_NE(refusal("ar1:sd=0.1,rho=-1").find("rho in (-1, 1)"), std::string::npos);
  EXPECT_NE(refusal("uniform:lo=0.2,hi=0.1").find("lo <= hi"), std::string::npos);
  EXPECT_NE(refusal("uniform:lo=0.2,hi=2").find("(-pi/2, pi/2)"), std::string::npos);
  EXPECT_NE(refusal("normal:sd=1e308").find("sd <= 1"), std::string::npos);  // draws would overflow
  EXPECT_NE(refusal("normal:mean=1.6,sd=0.1").find("(-pi/2, pi/2)"), std::string::npos);
  EXPECT_NE(refusal("uniform:lo=0.1").find("needs hi"), std::string::npos);
  EXPECT_NE(refusal("flat:sd=1").find("no parameters"), std::string::npos);
  EXPECT_NE(refusal("normal:sd").find("not key=value"), std::string::npos);
  EXPECT_NE(refusal("file:/nonexistent/profile.csv").find("does not exist"), std::string::npos);
  EXPECT_NE(refusal("file:" + std::filesystem::temp_directory_path().string()).find("not a regular file"),
            std::string::npos);
  const auto empty = temp_file("empty.csv", "slope\n\n# nothing\n");
  EXPECT_NE(refusal("file:" + empty.string()).find("no slopes"), std::string::npos);
  const auto bad = temp_file("bad.csv", "slope\n0.07\n0.08,0.09\n");
  EXPECT_NE(refusal("file:" + bad.string()).find("profile line 3"), std::string::npos);
  const auto steep = temp_file("steep.csv", "0.07\n2.0\n");
  EXPECT_NE(refusal("file:" + steep.string()).find("profile line 2: '2.0' is not a slope"), std::string::npos);
  std::filesystem::remove(steep);
  std::filesystem::remove(empty), std::filesystem::remove(bad);
}

TEST(Terrain, ReadsAProfileAndRefusesAWalkPastItsEnd) {
  const auto p = temp_file("ok.csv", "slope\n0.07\n# a comment\n0.08\n0.09\n");
  Terrain t = Terrain::parse("file:" + p.string());
  ASSERT_EQ(t.profile.size(), 3u);
  EXPECT_NO_THROW(t.check_length(3));
  EXPECT_THROW(t.check_length(4), OptionError);
  TerrainStream s(t, 0.0);
  EXPECT_EQ(s.next(), 0.07);
  EXPECT_EQ(s.next(), 0.08);
  EXPECT_EQ(s.next(), 0.09);
  EXPECT_THROW(s.next(), OptionError);
  t.wrap = true;
  EXPECT_NO_THROW(t.check_length(100));
  TerrainStream w(t, 0.0);
  for (int k = 0; k < 3; ++k) w.next();
  EXPECT_EQ(w.next(), 0.07);
  std::filesystem::remove(p);
}

TEST(TerrainStream, EachWalkHasItsOwnReproducibleStream) {
  const Terrain t = Terrain::parse("normal:mean=0.078,sd=0.01");
  TerrainStream a(t, 0, 7, 3), b(t, 0, 7, 3), c(t, 0, 7, 4), d(t, 0, 8, 3);
  for (int k = 0; k < 100; ++k) {
    const double x = a.next();
    EXPECT_EQ(x, b.next());
    EXPECT_NE(x, c.next());
    EXPECT_NE(x, d.next());
  }
  const Terrain flat = Terrain::parse("flat");
  TerrainStream f(flat, 0.05, 1, 2);
  EXPECT_EQ(f.next(), 0.05);
}

TEST(TerrainStream, DrawsHaveTheFamiliesMoments) {
  constexpr int n = 40000;
  const auto moments = [](const Terrain& t, double& mean, double& sd, double& lag1) {
    TerrainStream s(t, 0, 11, 0);
    std::vector<double> x(n);
    for (double& v : x) v = s.next();
    mean = 0, sd = 0, lag1 = 0;
    for (double v : x) mean += v;
    mean /= n;
    for (double v : x) sd += (v - mean) * (v - mean);
    for (int k = 1; k < n; ++k) lag1 += (x[k] - mean) * (x[k - 1] - mean);
    lag1 /= sd, sd = std::sqrt(sd / (n - 1));
  };
  double m, s, r;
  // Tolerances of about 5 standard errors (mean: sd/sqrt(n); sd: sd/sqrt(2n); lag-1: 1/sqrt(n)).
  moments(Terrain::parse("normal:mean=0.1,sd=0.02"), m, s, r);
  EXPECT_NEAR(m, 0.1, 5 * 0.02 / std::sqrt(n));
  EXPECT_NEAR(s, 0.02, 5 * 0.02 / std::sqrt(2.0 * n));
  EXPECT_NEAR(r, 0.0, 5 / std::sqrt(n));
  moments(Terrain::parse("uniform:lo=0.05,hi=0.09"), m, s, r);
  EXPECT_NEAR(m, 0.07, 5 * 0.0116 / std::sqrt(n));
  EXPECT_NEAR(s, 0.04 / std::sqrt(12.0), 0.0003);
  moments(Terrain::parse("ar1:mean=0.1,sd=0.02,rho=0.6"), m, s, r);
  EXPECT_NEAR(m, 0.1, 5 * 0.02 * 2 / std::sqrt(n));  // correlated draws: (1+rho)/(1-rho) = 4x the variance
  EXPECT_NEAR(s, 0.02, 0.0006);
  EXPECT_NEAR(r, 0.6, 0.02);
}

TEST(Terrain, QuadratureIntegratesPolynomialsExactly) {
  const auto moment = [](const std::vector<Terrain::Node>& q, int p, double c) {
    double sum = 0.0, w = 0.0;
    for (const auto& nd : q) sum += nd.weight * std::pow(nd.slope - c, p), w += nd.weight;
    EXPECT_NEAR(w, 1.0, 1e-14);
    return sum;
  };
  const auto gh = Terrain::parse("normal:mean=0.1,sd=0.02").quadrature(8);
  ASSERT_EQ(gh.size(), 8u);
  EXPECT_NEAR(moment(gh, 1, 0.1), 0.0, 1e-16);
  EXPECT_NEAR(moment(gh, 2, 0.1), 0.02 * 0.02, 1e-17);
  EXPECT_NEAR(moment(gh, 4, 0.1), 3 * std::pow(0.02, 4), 1e-20);
  EXPECT_NEAR(moment(gh, 14, 0.1) / std::pow(0.02, 14), 135135.0, 1e-6);  // 13!!, degree 14 < 2n
  const auto gl = Terrain::parse("uniform:lo=0.05,hi=0.09").quadrature(5);
  EXPECT_NEAR(moment(gl, 2, 0.07), 0.04 * 0.04 / 12, 1e-17);
  EXPECT_NEAR(moment(gl, 8, 0.07), std::pow(0.02, 8) / 9, 1e-25);
  EXPECT_EQ(Terrain::parse("normal:mean=0.1,sd=0").quadrature(8).size(), 1u);
  EXPECT_THROW(Terrain::parse("ar1:mean=0.1,sd=0.02,rho=0.6").quadrature(8), OptionError);
  EXPECT_THROW(Terrain::parse("normal:sd=0.01").quadrature(0), OptionError);
}

TEST(TerrainWalk, FlatIsTheFixedSlopeWalkAndEachStepRecordsItsSlope) {
  const ModelPtr model = make_model("arc-foot");
  StepMap map(model);
  PassiveController ctl;
  WalkOptions opt;
  opt.steps = 30;
  const WalkResult fixed = walk(map, kArcGait, 0.078, ctl, opt);
  const Terrain flat;
  TerrainStream fs(flat, 0.078);
  const WalkResult same = walk(map, kArcGait, fs, ctl, opt);
  ASSERT_EQ(same.steps.size(), fixed.steps.size());
  for (std::size_t k = 0; k < same.steps.size(); ++k) {
    EXPECT_EQ(same.steps[k].result.section, fixed.steps[k].result.section);
    EXPECT_EQ(same.steps[k].slope, 0.078);
  }
  // A normal terrain with no spread is the flat one too; a rough one changes the walk.
  const Terrain calm = Terrain::parse("normal:mean=0.078,sd=0");
  TerrainStream cs(calm, 0.0, 5);
  EXPECT_EQ(walk(map, kArcGait, cs, ctl, opt).steps.back().result.section, fixed.steps.back().result.section);
  const Terrain rough = Terrain::parse("normal:mean=0.078,sd=0.002");
  TerrainStream rs(rough, 0.0, 5, 0), check(rough, 0.0, 5, 0);
  const WalkResult r = walk(map, kArcGait, rs, ctl, opt);
  for (const WalkStep& ws : r.steps) EXPECT_EQ(ws.slope, check.next());
  EXPECT_NE(r.steps.back().result.section, fixed.steps.back().result.section);
}

TEST(TerrainWalk, TheEnsembleTakesEachStepsSlopeAsTheScalarWalkDoes) {
  std::vector<int> lanes;
  for (int l : allowed_lane_counts())
    if (l > 1) lanes.push_back(l);
  if (lanes.empty()) GTEST_SKIP() << "no SIMD lanes on this processor";
  const ModelPtr model = make_model("arc-foot");
  const Terrain rough = Terrain::parse("normal:mean=0.078,sd=0.003");
  PassiveController ctl;
  StepMap scalar(model);
  constexpr int walks = 21, steps = 40;
  WalkOptions opt;
  opt.steps = steps;
  for (int l : lanes) {
    EnsembleStepMap ens(model, {}, l);
    std::vector<std::vector<StepResult>> got(walks);
    std::vector<TerrainStream> streams;
    for (int w = 0; w < walks; ++w) streams.emplace_back(rough, 0.0, 9, w);
    std::vector<int> job(static_cast<std::size_t>(l), -1);
    int next = 0;
    ens.run(
        [&](int lane) -> std::optional<LaneStart> {
          if (next == walks) return std::nullopt;
          job[static_cast<std::size_t>(lane)] = next;
          return LaneStart{kArcGait, streams[static_cast<std::size_t>(next++)].next()};
        },
        [&](int lane, const StepResult& r) {
          const auto w = static_cast<std::size_t>(job[static_cast<std::size_t>(lane)]);
          got[w].push_back(r);
          if (!r.walked() || got[w].size() == steps) return false;
          ens.set_next_slope(lane, streams[w].next());
          return true;
        });
    for (int w = 0; w < walks; ++w) {
      TerrainStream s(rough, 0.0, 9, w);
      const WalkResult ref = walk(scalar, kArcGait, s, ctl, opt);
      const auto& g = got[static_cast<std::size_t>(w)];
      ASSERT_EQ(g.size(), ref.steps.size()) << "lanes " << l << ", walk " << w;
      for (std::size_t k = 0; k < g.size(); ++k) {
        EXPECT_EQ(g[k].reason, ref.steps[k].result.reason);
        if (g[k].walked()) {
          EXPECT_LE((g[k].section - ref.steps[k].result.section).cwiseAbs().maxCoeff(), 1e-10)
              << "lanes " << l << ", walk " << w << ", step " << k;
        }
      }
    }
  }
}

// Records the slope it is told.
class SlopeRecorder final : public Controller {
 public:
  std::string name() const override { return "recorder"; }
  void begin_step(const StepContext& ctx) override { seen.push_back(ctx.slope); }
  double torque(double, const StateVector&, double slope) const override {
    torque_slope = slope;
    return 0.0;
  }
  nlohmann::json describe() const override { return {{"type", "recorder"}}; }
  std::unique_ptr<Controller> clone() const override { return std::make_unique<SlopeRecorder>(*this); }
  std::vector<double> seen;
  mutable double torque_slope = -1;
};

TEST(SlopeBlindController, SeesTheMeanSlopeWhileTheWalkerWalksTheTrueOne) {
  auto rec = std::make_unique<SlopeRecorder>();
  SlopeRecorder* inner = rec.get();
  SlopeBlindController blind(std::move(rec), 0.078);
  const ModelPtr model = make_model("arc-foot");
  StepMap map(model);
  const Terrain rough = Terrain::parse("normal:mean=0.078,sd=0.002");
  TerrainStream s(rough, 0.0, 3);
  WalkOptions opt;
  opt.steps = 5;
  const WalkResult r = walk(map, kArcGait, s, blind, opt);
  ASSERT_EQ(inner->seen.size(), r.steps.size());
  for (double v : inner->seen) EXPECT_EQ(v, 0.078);
  EXPECT_EQ(inner->torque_slope, 0.078);
  EXPECT_NE(r.steps[1].slope, 0.078);
  EXPECT_EQ(blind.describe()["preview"], "none");
}

}  // namespace
}  // namespace saunter
