// The metastability job: on the rimless wheel (whose chain is checked against an independent one in
// tests/analysis/metastability_chain_test.cpp) the Monte Carlo and chain MFPTs agree within the
// Monte Carlo interval plus the mesh's change, at roughness values whose MFPT spans 10 to 10^3
// steps; the MFPT grows as the roughness falls; the files are the same for 1 and 2 threads; an
// interrupted run resumes to the uninterrupted run's files; bad requests are refused before work.
#include "saunter/app/metastability_job.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "saunter/util/option_error.hpp"
#include "test_support.hpp"

namespace saunter::test {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

app::MetastabilityOptions rimless(const fs::path& dir) {
  app::MetastabilityOptions o;
  o.model.model = "rimless";
  o.slope = 0.12;
  o.sd = {0.12, 0.05, 0.035};
  o.walks = 800;
  o.max_steps = 20000;
  o.cells = 100;
  o.levels = 4;
  o.nodes = 32;
  o.out = (dir / "mfpt.csv").string();
  return o;
}

TEST(MetastabilityJob, MonteCarloAndChainAgreeOnTheRimlessWheel) {
  const TempDir dir("metastability_agree");
  app::RunContext ctx;
  ctx.threads = 2;
  const auto r = app::run_metastability(rimless(dir.path()), ctx);
  ASSERT_TRUE(r.complete());
  ASSERT_EQ(r.rows.size(), 6u);
  double previous = 0.0;
  for (std::size_t k = 0; k < 3; ++k) {
    const app::MfptRow& mc = r.rows[2 * k];
    const app::MfptRow& ch = r.rows[2 * k + 1];
    ASSERT_EQ(mc.method, "monte-carlo");
    ASSERT_EQ(ch.method, "chain");
    EXPECT_EQ(mc.falls, 800);  // no walk reaches the cap at these roughness values
    // The chain's band (its lo/hi) meets the MC interval.
    EXPECT_GE(ch.hi, mc.lo) << "sd " << mc.roughness;
    EXPECT_LE(ch.lo, mc.hi) << "sd " << mc.roughness;
    EXPECT_GT(mc.mfpt, previous);  // smoother ground, longer walks
    previous = mc.mfpt;
    EXPECT_NEAR(ch.mfpt_qsd, 1.0 / (1.0 - ch.lambda), 1e-6 * ch.mfpt_qsd);
  }
  EXPECT_LT(r.rows[0].mfpt, 20);     // about 9 steps
  EXPECT_GT(r.rows[4].mfpt, 400);    // about 740 steps
  r.write();
  EXPECT_TRUE(fs::exists(dir.path() / "mfpt.csv"));
  EXPECT_TRUE(fs::exists(dir.path() / "mfpt_qsd.csv"));
  EXPECT_TRUE(fs::exists(dir.path() / "mfpt.meta.json"));
  EXPECT_NE(slurp(dir.path() / "mfpt.csv").find("controller,roughness,method,mfpt,mfpt_lo,mfpt_hi"), std::string::npos);
}

// Method agreement on the 3-D sections (issue 26): the chain on a mesh grown over the reachable
// set against 2,000 walks, at a roughness whose MFPT is near 80 (arc-foot) and 40 (compass gait)
// steps. The finest mesh's own MFPT (mfpt_mesh) converges from below and slowly: a coarse cell
// smears the state a little every step, which shortens the walk (compass gait: 28.3, 35.7 and
// 37.9 steps at lattices of 48, 96 and 128 cells per coordinate, against 39.5). The reported
// MFPT extrapolates the last two meshes: it must lie within `within` of the walks and inside
// their interval (arc-foot: 78.8 against 77.6 [74.3, 81.1], the finest mesh 75.9; compass gait:
// 38.5 against 39.5 [37.8, 41.3], the finest mesh 35.7).
struct AgreementCase {
  const char* model;
  double slope, sd, within;
  long cells;
};
class MethodAgreement : public ::testing::TestWithParam<AgreementCase> {};

TEST_P(MethodAgreement, MonteCarloAndTheReachableChainAgree) {
  const AgreementCase& c = GetParam();
  const TempDir dir("metastability_agree_3d");
  app::MetastabilityOptions o;
  o.model.model = c.model;
  o.slope = c.slope;
  o.sd = {c.sd};
  o.walks = 2000;
  o.max_steps = 100000;
  o.mesh = "reach";
  o.cells = c.cells;
  o.levels = 2;
  o.nodes = 32;
  o.out = (dir.path() / "mfpt.csv").string();
  app::RunContext ctx;
  ctx.threads = 2;
  const auto r = app::run_metastability(o, ctx);
  ASSERT_TRUE(r.complete());
  ASSERT_EQ(r.rows.size(), 2u);
  const app::MfptRow& mc = r.rows[0];
  const app::MfptRow& ch = r.rows[1];
  ASSERT_EQ(ch.method, "chain");
  std::printf("%s sd %g: Monte Carlo %.4g [%.4g, %.4g], chain %.4g [%.4g, %.4g] on %ld cells\n", c.model, c.sd, mc.mfpt,
              mc.lo, mc.hi, ch.mfpt, ch.lo, ch.hi, ch.cells);
  std::printf("  finest mesh %.4g\n", ch.mfpt_mesh);
  EXPECT_EQ(mc.falls, 2000);
  EXPECT_GE(ch.hi, mc.lo);
  EXPECT_LE(ch.lo, mc.hi);
  EXPECT_NEAR(ch.mfpt / mc.mfpt, 1.0, c.within);
  // Inside the walks' 95% interval (seeded walks: a fixed draw), where the compass gait's finest
  // mesh is not; and moved up from the finest mesh, the way the smear biases it.
  EXPECT_GE(ch.mfpt, mc.lo);
  EXPECT_LE(ch.mfpt, mc.hi);
  EXPECT_GT(ch.mfpt, ch.mfpt_mesh);
  EXPECT_EQ(ch.mfpt_mesh, r.refinements[0].back().mfpt_start);
  EXPECT_LT(ch.cells, 100000);  // a lattice of 96^3 = 884,736 cells, of which the walker reaches few
  ASSERT_EQ(r.refinements.size(), 1u);
  EXPECT_LT(r.refinements[0][0].mfpt_start, r.refinements[0][1].mfpt_start);  // from below
}

INSTANTIATE_TEST_SUITE_P(ThreeDimensionalSections, MethodAgreement,
                         ::testing::Values(AgreementCase{"arc-foot", 0.078, 0.04, 0.05, 48},
                                           AgreementCase{"compass-gait", 0.05, 0.01, 0.05, 48}),
                         [](const auto& info) { return std::string(info.param.model[0] == 'a' ? "ArcFoot" : "CompassGait"); });

TEST(MetastabilityJob, FilesAreTheSameForAnyThreadCountAndAfterAResume) {
  const TempDir dir("metastability_split");
  auto o = rimless(dir.path());
  o.sd = {0.06, 0.05};
  o.walks = 200;
  o.levels = 2;
  std::string one, two;
  for (int threads : {1, 2}) {
    app::RunContext ctx;
    ctx.threads = threads;
    const auto r = app::run_metastability(o, ctx);
    r.write();
    (threads == 1 ? one : two) = slurp(o.out) + slurp(dir.path() / "mfpt_qsd.csv");
  }
  EXPECT_EQ(one, two);
  // Stopped after the first unit (the progress sink raises the flag at the second unit's first
  // block of walks; raised at the end of the first unit's walks, it would stop that unit's
  // chain, and the unit would be done again on resume), then resumed.
  fs::remove(o.out);
  struct StopAfterFirst final : app::ProgressSink {
    std::atomic<bool>* stop;
    long walks;
    void begin(long, const std::string&, long) override {}
    void advance(long n) override {
      done += n;
      if (done > walks) stop->store(true);
    }
    void end() override {}
    long done = 0;
  };
  std::atomic<bool> stop{false};
  StopAfterFirst sink;
  sink.stop = &stop, sink.walks = o.walks;
  app::RunContext ctx;
  ctx.threads = 2, ctx.stop = &stop, ctx.progress = &sink;
  const auto partial = app::run_metastability(o, ctx);
  EXPECT_FALSE(partial.complete());
  EXPECT_EQ(partial.units_done, 1);
  partial.write();  // writes nothing: the run is not complete
  EXPECT_FALSE(fs::exists(o.out));
  EXPECT_TRUE(fs::exists(o.out + ".partial.json"));
  app::RunContext again;
  again.threads = 1, again.resume = true;
  auto other = o;
  other.walks = 201;
  EXPECT_THROW(app::run_metastability(other, again), std::invalid_argument);  // another run's checkpoint
  const auto resumed = app::run_metastability(o, again);
  ASSERT_TRUE(resumed.complete());
  EXPECT_EQ(resumed.resumed_units, 1);
  resumed.write();
  EXPECT_FALSE(fs::exists(o.out + ".partial.json"));
  EXPECT_EQ(slurp(o.out) + slurp(dir.path() / "mfpt_qsd.csv"), one);
  EXPECT_THROW(app::run_metastability(o, again), std::invalid_argument);  // nothing left to resume
}

TEST(MetastabilityJob, AStopBeforeTheFirstUnitKeepsNothingAndSaysSo) {
  const TempDir dir("metastability_stop_first");
  auto o = rimless(dir.path());
  o.sd = {0.06};
  o.walks = 50;
  o.levels = 2;
  std::atomic<bool> stop{true};
  app::RunContext ctx;
  ctx.stop = &stop;
  ctx.resume_hint = "saunter metastability ... --resume";
  const auto r = app::run_metastability(o, ctx);
  EXPECT_FALSE(r.complete());
  EXPECT_EQ(r.units_done, 0);
  EXPECT_TRUE(r.rows.empty());
  EXPECT_FALSE(fs::exists(o.out + ".partial.json"));
  // Not "to resume, run ... --resume", which would be refused: there is no checkpoint.
  EXPECT_NE(r.interrupted_note.find("nothing to keep"), std::string::npos) << r.interrupted_note;
  EXPECT_EQ(r.interrupted_note.find("--resume"), std::string::npos) << r.interrupted_note;
}

TEST(MetastabilityJob, BadRequestsAreRefusedBeforeWork) {
  const TempDir dir("metastability_bad");
  const auto field = [&](app::MetastabilityOptions o) {
    try {
      o.validate();
    } catch (const OptionError& e) {
      return e.field();
    }
    return std::string("accepted");
  };
  auto o = rimless(dir.path());
  EXPECT_EQ(field(o), "accepted");
  auto t = o;
  t.terrain.terrain = "flat";
  EXPECT_EQ(field(t), "terrain");
  t.terrain.terrain = "file:/nonexistent";
  EXPECT_EQ(field(t), "terrain");
  t.terrain.terrain = "ar1:rho=0.5";
  EXPECT_EQ(field(t), "method");  // the chain needs independent slopes
  t.method = "mc";
  EXPECT_EQ(field(t), "accepted");
  t.terrain.terrain = "ar1:rho=1.5";
  EXPECT_EQ(field(t), "terrain");
  auto s = o;
  s.sd = {-0.01};
  EXPECT_EQ(field(s), "sd");
  s.sd = {};
  EXPECT_EQ(field(s), "sd");
  auto m = o;
  m.method = "exact";
  EXPECT_EQ(field(m), "method");
  auto w = o;
  w.walks = 0;
  EXPECT_EQ(field(w), "walks");
  auto c = o;
  c.cells = 5000;
  EXPECT_EQ(field(c), "cells");
  // A bad controller is refused before the start is resolved (which may take a gait search): here
  // before a start of the wrong length, which would be refused first otherwise.
  auto k = o;
  k.model.model = "arc-foot";
  k.controllers = {"passive", "energy:k=2,bogus=1"};
  k.init = "1,2";
  try {
    app::run_metastability(k, app::RunContext{});
    ADD_FAILURE() << "accepted";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "controller") << e.what();
  }
}

}  // namespace
}  // namespace saunter::test
