// Cell mapping: the graph analyses on hand-made graphs (CSparse strongly connected components,
// UMFPACK absorption probabilities), agreement with the direct map (>= 97% of the cells) on the
// simplest walker's section and on a slice of the arc-foot walker's 3-D cell map, thread
// independence, and the step counts along chains of cells.
#include "saunter/app/basin_job.hpp"
#include "saunter/analysis/cell_mapping.hpp"

#include <fstream>
#include <iterator>
#include <utility>

#include <gtest/gtest.h>

#include "saunter/sim/ensemble_step_map.hpp"

#include "saunter/analysis/basin_output.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/io/model_file.hpp"
#include "test_support.hpp"

namespace saunter::analysis {
namespace {

using test::vec;
using test::kGarcia009;
using test::kArcGait;
using test::TempDir;


BasinAxis axis(int coordinate, double lo, double hi, long cells) {
  BasinAxis a;
  a.coordinate = coordinate;
  a.lo = lo;
  a.hi = hi;
  a.cells = cells;
  return a;
}

TEST(CellGraph, PeriodicGroupsDomainsAndStepsOfASimpleCellMap) {
  // 0 -> 1 -> 2 -> 1 (a 2-cycle), 3 -> 4 -> 4 (a fixed cell), 5 -> 6 -> 0, 6 is reached in 2 steps.
  const std::vector<long> image{1, 2, 1, 4, 4, 6, 0};
  const std::vector<int> weight{1, 1, 1, 3, 1, 1, 2};
  const SimpleCellAnalysis a = analyze_simple_cell_map(image, weight);
  ASSERT_EQ(a.groups.size(), 2u);
  const long g12 = a.group[1], g4 = a.group[4];
  EXPECT_NE(g12, g4);
  EXPECT_EQ(a.groups[static_cast<std::size_t>(g12)], (std::vector<long>{1, 2}));
  EXPECT_EQ(a.groups[static_cast<std::size_t>(g4)], (std::vector<long>{4}));
  EXPECT_EQ(a.group[0], g12);
  EXPECT_EQ(a.group[5], g12);
  EXPECT_EQ(a.group[6], g12);
  EXPECT_EQ(a.group[3], g4);
  EXPECT_EQ(a.steps, (std::vector<long>{1, 0, 0, 3, 0, 4, 3}));
  EXPECT_EQ(a.last, (std::vector<long>{0, 1, 2, 3, 4, 0, 0}));
}

TEST(CellGraph, GamblersRuinAbsorptionProbabilitiesAreExact) {
  // States 0..6; 0 and 6 absorb; from i, up with p, down with q. P(reach 6 from i) is known.
  const long n = 7;
  const double p = 0.4, q = 0.6;
  std::vector<Transition> t{{0, 0, 1.0}, {6, 6, 1.0}};
  for (long i = 1; i < 6; ++i) {
    t.push_back({i, i + 1, p});
    t.push_back({i, i - 1, q});
  }
  const MarkovAnalysis a = analyze_markov_chain(n, t);
  ASSERT_EQ(a.persistent.size(), 2u);
  EXPECT_EQ(a.persistent_of[3], -1);
  const long top = a.persistent_of[6];
  const std::vector<double> x = absorption_probabilities(n, t, a, {{top}, {a.persistent_of[0]}});
  const double r = q / p;
  for (long i = 0; i < n; ++i) {
    const double exact = (1.0 - std::pow(r, static_cast<double>(i))) / (1.0 - std::pow(r, 6.0));
    EXPECT_NEAR(x[static_cast<std::size_t>(i)], exact, 1e-12) << i;
    EXPECT_NEAR(x[static_cast<std::size_t>(n + i)], 1.0 - exact, 1e-12) << i;
  }
}

TEST(CellGraph, ALeakyCycleIsNotPersistent) {
  // 1 <-> 2 with a leak to the absorbing 0: only {0} is persistent.
  const std::vector<Transition> t{{0, 0, 1.0}, {1, 2, 1.0}, {2, 1, 0.9}, {2, 0, 0.1}};
  const MarkovAnalysis a = analyze_markov_chain(3, t);
  ASSERT_EQ(a.persistent.size(), 1u);
  EXPECT_EQ(a.persistent[0], (std::vector<long>{0}));
  const std::vector<double> x = absorption_probabilities(3, t, a, {{0}});
  for (double v : x) EXPECT_NEAR(v, 1.0, 1e-12);
}

CellMappingOptions simplest_zoom(long n, CellMappingMethod m) {
  CellMappingOptions o;
  o.slope = 0.009;
  o.grid.base = kGarcia009;
  o.grid.axes = {axis(0, 0.17, 0.23, n), axis(1, -0.23, -0.17, n)};
  o.method = m;
  return o;
}

DirectBasinOptions as_direct(const CellMappingOptions& c) {
  DirectBasinOptions d;
  d.grid = c.grid;
  d.slope = c.slope;
  d.follow = c.follow;
  return d;
}

TEST(CellMapping, SimpleAndGeneralizedAgreeWithTheDirectMapOnTheSimplestWalkersSection) {
  const ModelPtr model = make_model("simplest");
  PassiveController ctl;
  const CellMappingOptions scm = simplest_zoom(50, CellMappingMethod::simple);
  const BasinMap direct = direct_basin_map(model, {}, ctl, as_direct(scm));
  const BasinMap cell = cell_mapping_basin_map(model, {}, ctl, scm);
  ASSERT_EQ(cell.attractors.size(), 1u);
  EXPECT_LT((cell.attractors[0].orbit[0] - kGarcia009).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_EQ(cell.method, "cell");
  EXPECT_GE(basin_agreement(direct, cell, 1e-6), 0.97);
  const BasinCounts cd = count_outcomes(direct), cc = count_outcomes(cell);
  EXPECT_GT(cd.converged, 200);  // a window on the thin basin: a fair share of cells converge
  EXPECT_NEAR(static_cast<double>(cc.converged), static_cast<double>(cd.converged), 0.1 * static_cast<double>(cd.converged));

  CellMappingOptions gcm = scm;
  gcm.method = CellMappingMethod::generalized;
  gcm.samples = 3;
  const BasinMap g = cell_mapping_basin_map(model, {}, ctl, gcm);
  EXPECT_EQ(g.method, "gcm");
  EXPECT_GE(basin_agreement(direct, g, 1e-6), 0.97);
  for (const CellOutcome& c : g.cells) {
    EXPECT_GE(c.probability, 0.0);
    EXPECT_LE(c.probability, 1.0 + 1e-12);
    EXPECT_EQ(c.steps_to_converge, -1);
  }
}

TEST(CellMapping, ThreeDimensionalCellMapAgreesWithTheDirectMapOnItsMiddleSlice) {
  const ModelPtr model = make_model("arc-foot");
  PassiveController ctl;
  CellMappingOptions o;
  o.slope = 0.078;
  o.grid.base = kArcGait;
  const long n = 16, nz = 7;
  const double h = 0.3;
  o.grid.axes = {axis(0, 0.05, 0.75, n), axis(1, -3.5, -0.5, n), axis(2, kArcGait[2] - h, kArcGait[2] + h, nz)};
  o.threads = 2;
  const BasinMap box = cell_mapping_basin_map(model, {}, ctl, o);
  ASSERT_EQ(box.attractors.size(), 1u);
  EXPECT_EQ(box.cells.size(), static_cast<std::size_t>(n * n * nz));
  EXPECT_EQ(box.cells[static_cast<std::size_t>(*o.grid.locate(kArcGait))].label, CellLabel::converged);

  DirectBasinOptions d;
  d.grid.base = kArcGait;
  d.grid.axes = {o.grid.axes[0], o.grid.axes[1]};
  d.slope = o.slope;
  const BasinMap direct = direct_basin_map(model, {}, ctl, d);
  BasinMap layer = direct;  // the box's middle layer: its cell centres are the slice's
  layer.attractors = box.attractors;
  const long mid = nz / 2;
  for (long c = 0; c < n * n; ++c) layer.cells[static_cast<std::size_t>(c)] = box.cells[static_cast<std::size_t>(mid * n * n + c)];
  EXPECT_GE(basin_agreement(direct, layer, 1e-6), 0.97);
}

TEST(CellMapping, ASliceOfTheArcFootSectionIsMappedInsideABoxAndAgreesWithTheDirectMap) {
  const ModelPtr model = make_model("arc-foot");
  PassiveController ctl;
  CellMappingOptions o;
  o.slope = 0.078;
  o.grid.base = kArcGait;
  o.grid.axes = {axis(0, 0.05, 0.75, 24), axis(1, -3.5, -0.5, 24)};
  o.threads = 2;
  const BasinGrid box = cell_mapping_grid(*model, o);
  ASSERT_EQ(box.dim(), 3);  // dtheta2 added, 5 cells deep, centred on the slice
  EXPECT_EQ(box.axes[2].coordinate, 2);
  EXPECT_EQ(box.axes[2].cells, 5);
  EXPECT_DOUBLE_EQ(box.centre(2, 2), kArcGait[2]);
  const BasinMap cell = cell_mapping_basin_map(model, {}, ctl, o);
  EXPECT_EQ(cell.cells.size(), 24u * 24u);
  DirectBasinOptions d;
  d.grid = o.grid;
  d.slope = o.slope;
  const BasinMap direct = direct_basin_map(model, {}, ctl, d);
  EXPECT_GE(basin_agreement(direct, cell, 1e-6), 0.97);
  ASSERT_EQ(cell.attractors.size(), 1u);
  EXPECT_EQ(cell.cells[static_cast<std::size_t>(*o.grid.locate(kArcGait))].label, CellLabel::converged);

  // The plane through the gait along theta1 and dtheta1, as directions: the same cells.
  CellMappingOptions p = o;
  for (int k = 0; k < 2; ++k) {
    p.grid.axes[static_cast<std::size_t>(k)].coordinate = -1;
    p.grid.axes[static_cast<std::size_t>(k)].direction = StateVector::Unit(3, k);
    p.grid.axes[static_cast<std::size_t>(k)].lo -= kArcGait[k];
    p.grid.axes[static_cast<std::size_t>(k)].hi -= kArcGait[k];
  }
  const BasinGrid pbox = cell_mapping_grid(*model, p);
  ASSERT_EQ(pbox.dim(), 3);
  EXPECT_NEAR(std::abs(pbox.axes[2].direction[2]), 1.0, 1e-12);
  const BasinMap plane = cell_mapping_basin_map(model, {}, ctl, p);
  EXPECT_GE(basin_agreement(cell, plane, 1e-6), 0.97);
}

// The embedding holds given points: widened symmetrically at the same cell width, the count odd
// (the slice stays the middle layer), at most 99 cells; points inside already change nothing.
TEST(CellMapping, TheEmbeddingIsWidenedToHoldTheGivenPoints) {
  const ModelPtr model = make_model("arc-foot");
  CellMappingOptions o;
  o.slope = 0.078;
  o.grid.base = kArcGait;
  o.grid.axes = {axis(0, 0.05, 0.75, 8), axis(1, -3.5, -0.5, 8)};
  const BasinGrid plain = cell_mapping_grid(*model, o);
  const double width = plain.cell_width(2);
  StateVector inside = kArcGait, far = kArcGait, very_far = kArcGait;
  inside[2] += 0.5 * width;
  far[2] -= 6.2 * width;
  very_far[2] += 1000 * width;
  o.hold = {inside};
  EXPECT_EQ(cell_mapping_grid(*model, o).axes[2].cells, 5);
  o.hold = {inside, far};
  const BasinGrid wide = cell_mapping_grid(*model, o);
  EXPECT_EQ(wide.axes[2].cells, 15);  // 6.2 + 0.5 cells each side: 13.4 -> 14 -> odd 15
  EXPECT_NEAR(wide.cell_width(2), width, 1e-12 * width);
  EXPECT_NEAR(wide.centre(2, 7), kArcGait[2], 1e-12);
  EXPECT_TRUE(points_outside(wide, o.hold).empty());
  EXPECT_EQ(points_outside(plain, o.hold).size(), 1u);
  o.hold = {very_far};
  const BasinGrid capped = cell_mapping_grid(*model, o);
  EXPECT_EQ(capped.axes[2].cells, 99);
  EXPECT_TRUE(points_outside(capped, o.hold).empty());  // coarser cells, but it holds the point
}

// What the slice's starts converge to: the gait, found from the slice through it.
TEST(CellMapping, SliceAttractorPointsAreTheOrbitsTheSliceReaches) {
  const ModelPtr model = make_model("arc-foot");
  PassiveController ctl;
  CellMappingOptions o;
  o.slope = 0.078;
  o.grid.base = kArcGait;
  o.grid.axes = {axis(0, 0.05, 0.75, 24), axis(1, -3.5, -0.5, 24)};
  const auto points = slice_attractor_points(model, {}, ctl, o);
  ASSERT_EQ(points.size(), 1u);
  EXPECT_LT((points[0] - kArcGait).cwiseAbs().maxCoeff(), 1e-6);
}

// The cell and attractor CSVs of a map, as one string (doubles written with 17 digits).
std::string written_files(const WalkerModel& model, const BasinMap& m) {
  TempDir dir("saunter_cell_test_");
  app::basin_cells_table(model, m).write_csv(dir.path() / "b.csv");
  app::basin_attractors_table(model, m).write_csv(dir.path() / "a.csv");
  std::string text;
  for (const char* name : {"b.csv", "a.csv"}) {
    std::ifstream in(dir.path() / name, std::ios::binary);
    text.append(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return text;
}

TEST(CellMapping, TheThreadCountDoesNotChangeTheMapBitForBit) {
  // The simplest walker's section, and a slice of the arc-foot section in its 3-D box (groups
  // identified in parallel, each walking and polishing against the attractors found before it).
  const ModelPtr simplest = make_model("simplest"), arc = make_model("arc-foot");
  PassiveController ctl;
  for (CellMappingMethod m : {CellMappingMethod::simple, CellMappingMethod::generalized}) {
    CellMappingOptions a = simplest_zoom(20, m);
    CellMappingOptions b;
    b.slope = 0.078;
    b.grid.base = kArcGait;
    b.grid.axes = {axis(0, 0.05, 0.75, 12), axis(1, -3.5, -0.5, 12)};
    b.depth = 3;
    b.samples = 2;
    b.method = m;
    for (auto [model, o] : {std::pair{simplest, a}, std::pair{arc, b}}) {
      o.threads = 1;
      const BasinMap one = cell_mapping_basin_map(model, {}, ctl, o);
      ASSERT_FALSE(one.attractors.empty());
      const std::string files = written_files(*model, one);
      for (int t : {2, 4}) {
        o.threads = t;
        const BasinMap many = cell_mapping_basin_map(model, {}, ctl, o);
        EXPECT_EQ(one.cells, many.cells) << to_string(m) << ", " << model->name() << ", threads " << t;
        EXPECT_EQ(written_files(*model, many), files) << to_string(m) << ", " << model->name() << ", threads " << t;
      }
    }
  }
}

// The images on ensemble lanes (FollowOptions::lanes) are the scalar path's to the lanes' rounding
// (1e-12), so the cells they land in, and the maps, agree: on at least 99.9% of cells, the bar of
// issue 15, and in practice on every cell. Both methods, odd and even sample counts, every lane
// count this processor allows.
TEST(CellMapping, MapsOnEnsembleLanesAgreeWithTheScalarPath) {
  const ModelPtr arc = make_model("arc-foot");
  PassiveController ctl;
  for (CellMappingMethod m : {CellMappingMethod::simple, CellMappingMethod::generalized}) {
    for (int samples : {2, 3}) {
      if (m == CellMappingMethod::simple && samples == 3) continue;
      CellMappingOptions o;
      o.slope = 0.078;
      o.grid.base = kArcGait;
      o.grid.axes = {axis(0, 0.05, 0.75, 16), axis(1, -3.5, -0.5, 16)};
      o.depth = 3;
      o.samples = samples;
      o.method = m;
      o.follow.lanes = 1;
      const BasinMap scalar = cell_mapping_basin_map(arc, {}, ctl, o);
      ASSERT_FALSE(scalar.attractors.empty());
      for (int lanes : allowed_lane_counts()) {
        if (lanes == 1) continue;
        o.follow.lanes = lanes;
        const BasinMap a = cell_mapping_basin_map(arc, {}, ctl, o);
        SCOPED_TRACE(to_string(m) + ", samples " + std::to_string(samples) + ", lanes " + std::to_string(lanes));
        EXPECT_GE(basin_agreement(scalar, a, 1e-6), 0.999);
        EXPECT_EQ(a.attractors.size(), scalar.attractors.size());
        long same = 0;
        for (std::size_t c = 0; c < a.cells.size(); ++c) same += a.cells[c].label == scalar.cells[c].label;
        EXPECT_GE(static_cast<double>(same), 0.999 * static_cast<double>(a.cells.size()));
      }
    }
  }
}

TEST(CellMapping, StepsAreCountedAlongTheChainOfCells) {
  const ModelPtr model = make_model("arc-foot");
  PassiveController ctl;
  CellMappingOptions o;
  o.slope = 0.078;
  o.grid.base = kArcGait;
  o.grid.axes = {axis(0, 0.05, 0.75, 12), axis(1, -3.5, -0.5, 12)};
  const BasinMap m = cell_mapping_basin_map(model, {}, ctl, o);
  StepMap map(model);
  for (long c = 0; c < o.grid.cell_count(); ++c) {
    const CellOutcome& x = m.cells[static_cast<std::size_t>(c)];
    if (x.label != CellLabel::fell) continue;
    PassiveController c2;
    const StepResult r = map.step(o.grid.centre_point(c), o.slope, c2);
    if (!r.walked()) {
      EXPECT_EQ(x.steps_to_fall, 1) << c;  // its own centre falls at the first step
      EXPECT_EQ(x.fall_reason, r.reason) << c;
    } else {
      EXPECT_GE(x.steps_to_fall, 2) << c;
    }
  }
  const BasinCounts n = count_outcomes(m);
  EXPECT_GT(n.converged, 0);
  EXPECT_EQ(n.converged + n.fell + n.walking + n.outside, n.total);
}

TEST(CellMapping, BadOptionsNameTheField) {
  const ModelPtr model = make_model("simplest");
  PassiveController ctl;
  CellMappingOptions o = simplest_zoom(4, CellMappingMethod::generalized);
  o.samples = 0;
  EXPECT_THROW(cell_mapping_basin_map(model, {}, ctl, o), std::invalid_argument);
  CellMappingOptions q = simplest_zoom(4, CellMappingMethod::simple);
  q.depth = 4;
  EXPECT_THROW(cell_mapping_basin_map(model, {}, ctl, q), std::invalid_argument);
  o = simplest_zoom(4, CellMappingMethod::simple);
  o.outside_steps = -1;
  try {
    cell_mapping_basin_map(model, {}, ctl, o);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("outside_steps", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace saunter::analysis
