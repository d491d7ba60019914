// End-to-end: `saunter plot` on small outputs of the saunter executable, one figure per kind of
// CSV; the basin figure's colours against the cells' labels; the script beside the figure redraws
// it; bad input is one line, exit 2 and no file. Skipped where gnuplot is not installed.
#include <algorithm>
#include <cstdlib>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_fixture.hpp"
#include "saunter/io/png_image.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

namespace fs = std::filesystem;
using test::Cli;
using test::CliRun;
using test::slurp;

bool have_gnuplot() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

#define SKIP_WITHOUT_GNUPLOT() \
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed (Debian: gnuplot-nox)"

Rgb hex(const std::string& h) {
  const long v = std::stol(h.substr(1), nullptr, 16);
  return {static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>((v >> 8) & 255), static_cast<std::uint8_t>(v & 255)};
}

long count_colour(const RgbImage& img, Rgb c) {
  long n = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) n += img.at(x, y) == c;
  return n;
}

std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir)) names.push_back(fs::relative(e.path(), dir).string());
  std::sort(names.begin(), names.end());
  return names;
}

class PlotCli : public Cli {
 protected:
  // Runs saunter with `env` (e.g. "PATH=/nonexistent") set for it alone.
  CliRun run_with(const std::string& env, const std::string& args) const {
    const std::string cmd = "cd '" + dir_.string() + "' && " + env + " '" SAUNTER_EXE "' " + args + " > ../plot_stdout_" +
                            std::to_string(::getpid()) + " 2> ../plot_stderr_" + std::to_string(::getpid());
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    const fs::path out = dir_.parent_path() / ("plot_stdout_" + std::to_string(::getpid()));
    const fs::path err = dir_.parent_path() / ("plot_stderr_" + std::to_string(::getpid()));
    r.out = slurp(out);
    r.err = slurp(err);
    fs::remove(out);
    fs::remove(err);
    return r;
  }
  // Bad input to plot: exit 2, one line naming `needle`, and the folder as it was.
  void expect_refused(const std::string& env, const std::string& args, const std::string& needle) const {
    const auto before = listing(dir_);
    const CliRun r = run_with(env, args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind("saunter: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << args << " -> " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(listing(dir_), before) << args << " wrote a file";
  }
  void make(const std::string& command) const {
    const CliRun r = run(command);
    ASSERT_EQ(r.code, 0) << command << "\n" << r.err;
  }
};

// One figure kind: the command that writes its CSV (small and quick), the CSV, and a colour the
// figure draws its data in (Okabe-Ito, docs/plotting.md), so that a figure with axes but no data fails.
struct Kind {
  const char* kind;
  const char* command;
  const char* csv;
  const char* data_colour;
};

// The arc-foot's PD and fold curves over r near the seed's value, with a turning point and a 1:2
// resonance (about 1 s).
constexpr const char* kDesignMap =
    "design-map --model arc-foot --parameter r,l2:-1,l1:-1 --param-min 0.25 --param-max 0.42 --slope-min 0.05 "
    "--slope-max 0.3 --chart-points 6 --out c.csv --codim2 k.csv --chart ch.csv";

const Kind kKinds[] = {
    {"steps", "simulate --init a --steps 20 --out steps.csv", "steps.csv", "#0072B2"},
    {"trajectory", "simulate --init a --steps 5 --out steps.csv --trajectory traj.csv --dt 0.01", "traj.csv", "#0072B2"},
    {"fixed_points", "fixed-point --model simplest --slope 0.009 --out fp.csv", "fp.csv", "#0072B2"},
    {"branches", "continue --model simplest --slope-min 0.009 --slope-max 0.019 --out br.csv --special sp.csv", "br.csv",
     "#D55E00"},
    {"special_points", "continue --model simplest --slope-min 0.009 --slope-max 0.019 --out br.csv --special sp.csv",
     "sp.csv", "#0072B2"},
    {"orbit_diagram",
     "bifurcation --model simplest --slope-min 0.009 --slope-max 0.0195 --slopes 30 --mode continue --chunks 1 "
     "--out orbit.csv --summary summary.csv",
     "orbit.csv", "#0072B2"},
    {"orbit_summary",
     "bifurcation --model simplest --slope-min 0.009 --slope-max 0.0195 --slopes 30 --mode continue --chunks 1 "
     "--out orbit.csv --summary summary.csv",
     "summary.csv", "#D55E00"},
    {"basin_cells",
     "basin --model simplest --slope 0.009 --init 0.20031090049483,-0.19983247291764 --span1 0.1 --span2 0.05 "
     "--cells 31,21 --out basin.csv",
     "basin.csv", "#0072B2"},
    {"basin_attractors",
     "basin --model simplest --slope 0.009 --init 0.20031090049483,-0.19983247291764 --span1 0.1 --span2 0.05 "
     "--cells 31,21 --out basin.csv",
     "basin_attractors.csv", "#0072B2"},
    {"basin_sweep",
     "basin-sweep --model simplest --init 0.20031090049483,-0.19983247291764 --span1 0.1 --span2 0.05 --cells 15,11 "
     "--slope-min 0.005 --slope-max 0.012 --slopes 4 --out sweep.csv",
     "sweep.csv", "#0072B2"},
    {"comparison",
     "compare --model compass-gait --controller passive --controller torque:0.2 --slope-min 0.04 --slope-max 0.06 "
     "--slopes 2 --basin-cells 4 --basin-steps 10 --walk-steps 20 --effort-starts 2 --out compare.csv",
     "compare.csv", "#CC79A7"},
    {"evaluation", "evaluate --controller torque:0.05 --slopes 3 --per-slope 2 --steps 30 --out eval.csv", "eval.csv",
     "#CC79A7"},
    {"learning_curve",
     "train --algo ddpg --seed 1 --budget 300-updates --warmup 100 --eval-every 100 --eval-slopes 1 "
     "--eval-per-slope 1 --batch 16 --hidden 8 8 --out policy.json --log curve.csv",
     "curve.csv", "#0072B2"},
    {"study_curves",
     "learning-study --presets ddpg --seeds 2 --budget 200-updates --warmup 100 --eval-every 100 "
     "--eval-slopes 1 --eval-per-slope 1 --batch 16 --hidden 8 8 --out study",
     "study/curves.csv", "#0072B2"},
    {"study_summary",
     "learning-study --presets ddpg --seeds 2 --budget 200-updates --warmup 100 --eval-every 100 "
     "--eval-slopes 1 --eval-per-slope 1 --batch 16 --hidden 8 8 --out study",
     "study/summary.csv", "#7F7F7F"},
    {"study_statistics",
     "learning-study --presets ddpg apex-2 --lockstep --seeds 2 --budget 200-updates --warmup 100 --eval-every 100 "
     "--eval-slopes 1 --eval-per-slope 1 --batch 16 --hidden 8 8 --bootstrap 1000 --out study",
     "study/statistics.csv", "#0072B2"},
    {"study_profiles",
     "learning-study --task rough --presets ddpg --seeds 2 --budget 200-updates --warmup 100 --eval-every 100 "
     "--eval-slopes 1 --eval-per-slope 2 --batch 16 --hidden 8 8 --bootstrap 1000 --mfpt-walks 20 --mfpt-steps 200 "
     "--out study",
     "study/profiles.csv", "#0072B2"},
    {"study_curve_statistics",
     "learning-study --presets ddpg --seeds 2 --budget 200-updates --warmup 100 --eval-every 100 "
     "--eval-slopes 1 --eval-per-slope 1 --batch 16 --hidden 8 8 --bootstrap 1000 --out study",
     "study/curve_statistics.csv", "#0072B2"},
    {"mfpt", "metastability --controller torque:0.05 --method mc --sd 0.04,0.05 --walks 40 --max-steps 2000 --out mfpt.csv",
     "mfpt.csv", "#CC79A7"},
    {"quasi_stationary_distribution",
     "metastability --model rimless --slope 0.12 --sd 0.05 --method chain --cells 60 --levels 1 --nodes 8 --out mfpt.csv",
     "mfpt_qsd.csv", "#0072B2"},
    {"design_map_curves", kDesignMap, "c.csv", "#D55E00"},
    {"design_map_codim2", kDesignMap, "k.csv", "#CC79A7"},
    {"design_map_chart", kDesignMap, "ch.csv", "#0072B2"},
};

// gtest_discover_tests names a case by its parameter: the kind, not the bytes of the struct.
void PrintTo(const Kind& k, std::ostream* os) { *os << k.kind; }

class PlotKind : public PlotCli, public ::testing::WithParamInterface<Kind> {};

TEST_P(PlotKind, DrawsANonBlankFigureWithItsScript) {
  SKIP_WITHOUT_GNUPLOT();
  const Kind& k = GetParam();
  make(std::string(k.command) + " > /dev/null");
  const CliRun r = run(std::string("plot ") + k.csv + " --out fig.png --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // throws if anything else is printed
  EXPECT_EQ(j["kind"], k.kind);
  EXPECT_EQ(j["figure"], "fig.png");
  EXPECT_EQ(j["script"], "fig.gp");
  EXPECT_EQ(j["format"], "png");

  const RgbImage img = read_png(dir_ / "fig.png");
  EXPECT_EQ(img.width(), j["size"][0].get<double>());
  EXPECT_EQ(img.height(), j["size"][1].get<double>());
  const long white = count_colour(img, {255, 255, 255});
  const long pixels = static_cast<long>(img.width()) * img.height();
  EXPECT_GT(pixels - white, pixels / 100) << "nearly blank";
  EXPECT_GE(count_colour(img, hex(k.data_colour)), 50) << "no data drawn in " << k.data_colour;

  // The script names the CSV relative to its own folder and reads columns by name.
  const std::string gp = slurp(dir_ / "fig.gp");
  EXPECT_NE(gp.find(std::string("datafile = '") + k.csv + "'"), std::string::npos) << gp.substr(0, 1200);
  EXPECT_NE(gp.find("column('"), std::string::npos);
  EXPECT_NE(gp.find("set datafile columnheaders"), std::string::npos);
  for (const auto& f : listing(dir_)) EXPECT_EQ(f.find(".tmp."), std::string::npos) << f;
}

INSTANTIATE_TEST_SUITE_P(EveryKind, PlotKind, ::testing::ValuesIn(kKinds),
                         [](const ::testing::TestParamInfo<Kind>& i) { return std::string(i.param.kind); });

TEST_F(PlotCli, EveryKindTheToolkitWritesHasAFigure) {
  // A kind written by a job (write_metadata_beside in app/src) and missing here would be an
  // output `saunter plot` refuses; the basin image is a PNG, not a CSV.
  std::set<std::string> tested;
  for (const auto& k : kKinds) tested.insert(k.kind);
  std::set<std::string> written;
  for (const auto& e : fs::directory_iterator(fs::path(SAUNTER_SOURCE_DIR) / "app" / "src")) {
    const std::string text = slurp(e.path());
    for (std::size_t at = 0; (at = text.find("write_metadata_beside(", at)) != std::string::npos; ++at) {
      const std::size_t close = text.find(");", at);
      const std::size_t q2 = text.rfind('"', close), q1 = text.rfind('"', q2 - 1);
      written.insert(text.substr(q1 + 1, q2 - q1 - 1));
    }
  }
  written.erase("basin_image");
  ASSERT_GE(written.size(), 10u);
  for (const auto& w : written) EXPECT_TRUE(tested.count(w)) << "kind " << w << " has no figure test";
}

TEST_F(PlotCli, BasinColoursMatchTheLabelCounts) {
  SKIP_WITHOUT_GNUPLOT();
  // Three outcomes on one map: converged to the gait, still walking after 12 steps, fell.
  make("basin --init a --cells 30,20 --steps 12 --out basin.csv > /dev/null");
  const CliRun r = run("plot basin.csv --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["figure"], "basin_figure.png") << "the basin command's own basin.png is kept";
  EXPECT_TRUE(fs::exists(dir_ / "basin.png"));

  const auto cells = test::read_csv(dir_ / "basin.csv");
  std::map<std::string, long> labels;  // converged cells by attractor: "attractor 1", ...
  for (std::size_t i = 0; i < cells.rows.size(); ++i) {
    const std::string& l = cells.text(i, "label");
    ++labels[l == "converged" ? "attractor " + cells.text(i, "attractor") : l];
  }
  ASSERT_GE(labels.size(), 3u) << "the map should have three outcomes";
  const std::map<std::string, std::string> colour{{"attractor 1", "#0072B2"}, {"attractor 2", "#D55E00"},
                                                  {"attractor 3", "#009E73"}, {"walking", "#F0E442"},
                                                  {"fell", "#DDDDDD"},        {"outside", "#8C8C8C"}};
  const RgbImage img = read_png(dir_ / "basin_figure.png");
  std::map<std::string, long> pixels;
  long drawn = 0;
  for (const auto& [name, hexcode] : colour) drawn += pixels[name] = count_colour(img, hex(hexcode));
  const double total = static_cast<double>(cells.rows.size());
  for (const auto& [name, hexcode] : colour) {
    const long n = labels.count(name) ? labels[name] : 0;
    if (n == 0) {
      // No cell of this outcome: its colour is nowhere (not even in the key).
      EXPECT_LT(pixels[name], 30) << name;
      continue;
    }
    // Pixel share against cell share; the key's sample boxes and the gait marker move it a little.
    EXPECT_NEAR(static_cast<double>(pixels[name]) / static_cast<double>(drawn), static_cast<double>(n) / total, 0.005)
        << name << ": " << pixels[name] << " of " << drawn << " pixels, " << n << " of " << total << " cells";
  }
}

TEST_F(PlotCli, ABasinOnRoughGroundIsTitledBySurvival) {
  SKIP_WITHOUT_GNUPLOT();
  make("basin --init a --cells 12 --steps 20 --terrain normal:sd=0.01 --no-png --out rough.csv > /dev/null");
  const CliRun r = run("plot rough.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string script = slurp(dir_ / "rough.gp");
  EXPECT_NE(script.find("survival over 20 steps on normal:sd=0.01 at slope 0.078 rad, direct"), std::string::npos);
  EXPECT_EQ(script.find("basin of attraction"), std::string::npos);
}

TEST_F(PlotCli, TheScriptRedrawsTheFigureFromAnyFolder) {
  SKIP_WITHOUT_GNUPLOT();
  make("bifurcation --model simplest --slope-min 0.009 --slope-max 0.0195 --slopes 20 --out orbit.csv --summary "
       "summary.csv > /dev/null");
  fs::create_directories(dir_ / "figs");
  ASSERT_EQ(run("plot orbit.csv --out figs/orbit.png").code, 0);
  const RgbImage first = read_png(dir_ / "figs" / "orbit.png");
  fs::remove(dir_ / "figs" / "orbit.png");
  const std::string cmd = "cd / && gnuplot '" + (dir_ / "figs" / "orbit.gp").string() + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const RgbImage again = read_png(dir_ / "figs" / "orbit.png");
  EXPECT_TRUE(again.bytes() == first.bytes()) << "the script draws another figure than saunter plot did";
  const std::string gp = slurp(dir_ / "figs" / "orbit.gp");
  EXPECT_NE(gp.find("'../orbit.csv'"), std::string::npos) << "the CSV relative to the script's folder";
  EXPECT_NE(gp.find("'../summary.csv'"), std::string::npos) << "the Lyapunov panel reads the summary beside it";
}

TEST_F(PlotCli, SvgAndPdfByFormatOrExtension) {
  SKIP_WITHOUT_GNUPLOT();
  make("simulate --init a --steps 10 --out steps.csv > /dev/null");
  ASSERT_EQ(run("plot steps.csv --format svg").code, 0);
  EXPECT_NE(slurp(dir_ / "steps.svg").find("<svg"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "steps.gp"));
  ASSERT_EQ(run("plot steps.csv --out paper/steps.pdf").code, 0);
  EXPECT_EQ(slurp(dir_ / "paper" / "steps.pdf").rfind("%PDF", 0), 0u);
  EXPECT_NE(slurp(dir_ / "paper" / "steps.gp").find("pdfcairo"), std::string::npos);
}

TEST_F(PlotCli, BadInputIsOneLineExitTwoAndNoFile) {
  SKIP_WITHOUT_GNUPLOT();
  make("simulate --init a --steps 10 --out steps.csv > /dev/null");
  make("basin --model simplest --slope 0.009 --init 0.20031090049483,-0.19983247291764 --cells 8 --out b.csv > /dev/null");
  fs::copy_file(dir_ / "steps.csv", dir_ / "bare.csv");
  fs::copy_file(dir_ / "steps.csv", dir_ / "odd.csv");
  {
    std::ofstream(dir_ / "odd.meta.json") << R"({"kind": "tea_leaves", "file": "odd.csv"})";
  }
  expect_refused("", "plot bare.csv", "bare.meta.json");                      // a CSV without its meta.json
  expect_refused("", "plot odd.csv", "tea_leaves");                           // an unknown kind
  expect_refused("", "plot nothing.csv", "nothing.csv");                      // no such file
  expect_refused("", "plot b.png", "describes b.csv");                        // the basin image shares b.meta.json
  expect_refused("", "plot steps.csv --format jpg", "--format");              // a bad format
  expect_refused("", "plot steps.csv --out f.png --format pdf", "--format");  // format and extension differ
  expect_refused("", "plot steps.csv --out f.jpg", "--out");                  // no format from the extension
  expect_refused("", "plot steps.csv --size 10,10", "--size");
  expect_refused("PATH=/nonexistent", "plot steps.csv", "gnuplot");           // gnuplot missing
  expect_refused("SAUNTER_GNUPLOT=/nonexistent/gnuplot", "plot steps.csv", "SAUNTER_GNUPLOT");
  // A gnuplot without the cairo terminals.
  {
    std::ofstream(dir_.parent_path() / ("nocairo_" + std::to_string(::getpid()))) << "#!/bin/sh\necho 'unknown terminal type' >&2\nexit 1\n";
  }
  const fs::path fake = dir_.parent_path() / ("nocairo_" + std::to_string(::getpid()));
  fs::permissions(fake, fs::perms::owner_all);
  expect_refused("SAUNTER_GNUPLOT=" + fake.string(), "plot steps.csv", "cannot draw png");
  fs::remove(fake);
}

TEST_F(PlotCli, AGnuplotThatFailsLeavesNothingBehind) {
  SKIP_WITHOUT_GNUPLOT();
  make("simulate --init a --steps 10 --out steps.csv > /dev/null");
  // Passes the terminal check, fails on the script.
  const fs::path fake = dir_.parent_path() / ("failing_gnuplot_" + std::to_string(::getpid()));
  {
    std::ofstream(fake) << "#!/bin/sh\n[ \"$1\" = -e ] && [ $# -eq 2 ] && exit 0\necho '\"steps.gp\" line 3: boom' >&2\nexit 1\n";
  }
  fs::permissions(fake, fs::perms::owner_all);
  const auto before = listing(dir_);
  const CliRun r = run_with("SAUNTER_GNUPLOT=" + fake.string(), "plot steps.csv");
  fs::remove(fake);
  EXPECT_EQ(r.code, 1) << "a figure that could not be written";
  EXPECT_EQ(r.err.rfind("saunter: error: cannot write steps.png: gnuplot", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("boom"), std::string::npos) << r.err;
  EXPECT_EQ(listing(dir_), before);
}

}  // namespace
}  // namespace saunter
