// The plot job through the library alone: every check is made by run_plot before anything is
// written, bad input is an OptionError naming the option, write() puts the figure and its script in
// place (or nothing, if gnuplot fails).
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>

#include <gtest/gtest.h>

#include "saunter/app/plot_job.hpp"
#include "saunter/app/simulate_job.hpp"
#include "saunter/io/png_image.hpp"
#include "saunter/util/io_error.hpp"
#include "saunter/util/option_error.hpp"
#include "scoped_env.hpp"
#include "test_support.hpp"

namespace saunter::test {
namespace {

namespace fs = std::filesystem;

bool have_gnuplot() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

using test::ScopedEnv;

std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// A walk written by the simulate job: steps.csv and steps.meta.json in `dir`.
void write_steps(const fs::path& dir) {
  app::SimulateOptions s;
  s.init = "a";
  s.steps = 10;
  s.out = (dir / "steps.csv").string();
  app::run_simulate(s, {}).write();
}

std::string refused_field(const app::PlotOptions& o) {
  try {
    (void)app::run_plot(o, {});
  } catch (const OptionError& e) {
    return e.field();
  }
  return "(accepted)";
}

class PlotJob : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed (Debian: gnuplot-nox)";
    write_steps(dir_.path());
  }
  fs::path at(const std::string& name) const { return dir_.path() / name; }
  TempDir dir_{"plot_job"};
};

TEST_F(PlotJob, ChecksEverythingThenWritesTheFigureAndItsScript) {
  app::PlotOptions o;
  o.input = at("steps.csv").string();
  app::RunContext ctx;
  ctx.command_line = "saunter plot steps.csv";
  const auto before = listing(dir_.path());
  const app::PlotResult r = app::run_plot(o, ctx);
  EXPECT_EQ(listing(dir_.path()), before) << "run_plot wrote a file";
  EXPECT_EQ(r.kind, "steps");
  EXPECT_EQ(r.format, "png");
  EXPECT_EQ(r.figure, at("steps.png"));
  EXPECT_EQ(r.script, at("steps.gp"));
  EXPECT_EQ(r.panels, 2);  // angles, rates
  EXPECT_NE(r.script_text.find("# made by: saunter plot steps.csv"), std::string::npos);
  EXPECT_NE(r.script_text.find("datafile = 'steps.csv'"), std::string::npos);

  r.write();
  EXPECT_EQ(listing(dir_.path()), (std::vector<std::string>{"steps.csv", "steps.gp", "steps.meta.json", "steps.png"}));
  std::ifstream in(r.script);
  std::stringstream gp;
  gp << in.rdbuf();
  EXPECT_EQ(gp.str(), r.script_text);
  const RgbImage img = read_png(r.figure);
  EXPECT_EQ(img.width(), static_cast<int>(r.width));
  EXPECT_EQ(img.height(), static_cast<int>(r.height));
  const auto j = r.json();
  EXPECT_EQ(j["kind"], "steps");
  EXPECT_EQ(j["size_unit"], "px");
  std::ostringstream report;
  r.report(report);
  EXPECT_EQ(report.str().rfind("wrote " + r.figure.string(), 0), 0u) << report.str();
}

TEST_F(PlotJob, BadInputIsAnOptionErrorNamingTheOption) {
  app::PlotOptions o;
  o.input = at("steps.csv").string();
  auto with = [&](auto change) {
    app::PlotOptions c = o;
    change(c);
    return refused_field(c);
  };
  EXPECT_EQ(with([](app::PlotOptions& c) { c.input = ""; }), "input");
  EXPECT_EQ(with([&](app::PlotOptions& c) { c.input = at("none.csv").string(); }), "input");
  EXPECT_EQ(with([](app::PlotOptions& c) { c.format = "gif"; }), "format");
  EXPECT_EQ(with([&](app::PlotOptions& c) { c.out = at("f.svg").string(), c.format = "png"; }), "format");
  EXPECT_EQ(with([&](app::PlotOptions& c) { c.out = at("f").string(); }), "out");
  EXPECT_EQ(with([](app::PlotOptions& c) { c.size = "800"; }), "size");
  EXPECT_EQ(with([](app::PlotOptions& c) { c.size = "50,50"; }), "size");
  EXPECT_EQ(with([&](app::PlotOptions& c) { c.out = at("steps.csv").string(), c.format = "png"; }), "out");
  EXPECT_EQ(with([&](app::PlotOptions& c) { c.out = at("steps.meta.json").string(), c.format = "png"; }), "out");

  fs::copy_file(at("steps.csv"), at("bare.csv"));
  EXPECT_EQ(with([&](app::PlotOptions& c) { c.input = at("bare.csv").string(); }), "input");  // no meta.json
  fs::copy_file(at("steps.csv"), at("odd.csv"));
  std::ofstream(at("odd.meta.json")) << R"({"kind": "tea_leaves", "file": "odd.csv"})";
  EXPECT_EQ(with([&](app::PlotOptions& c) { c.input = at("odd.csv").string(); }), "input");  // unknown kind
  std::ofstream(at("odd.meta.json")) << R"({"file": "odd.csv"})";
  EXPECT_EQ(with([&](app::PlotOptions& c) { c.input = at("odd.csv").string(); }), "input");  // no kind
  std::ofstream(at("odd.meta.json")) << "not json";
  EXPECT_EQ(with([&](app::PlotOptions& c) { c.input = at("odd.csv").string(); }), "input");
  std::ofstream(at("odd.meta.json")) << R"({"kind": "steps", "file": "steps.csv"})";
  EXPECT_EQ(with([&](app::PlotOptions& c) { c.input = at("odd.csv").string(); }), "input");  // another file's

  {
    const ScopedEnv memory("SAUNTER_MEMORY_LIMIT", "1000");  // a CSV that would not fit is refused up front
    EXPECT_EQ(refused_field(o), "input");
  }
  {
    const ScopedEnv path("PATH", "/nonexistent");
    EXPECT_EQ(refused_field(o), "gnuplot");
  }
  {
    const ScopedEnv gp("SAUNTER_GNUPLOT", "/nonexistent/gnuplot");
    EXPECT_EQ(refused_field(o), "SAUNTER_GNUPLOT");
  }
}

TEST_F(PlotJob, AFigureTheColumnsDoNotAllowIsRefusedByName) {
  std::ofstream(at("short.csv")) << "step,status\n0,start\n";
  std::ofstream(at("short.meta.json")) << R"({"kind": "steps", "file": "short.csv"})";
  app::PlotOptions o;
  o.input = at("short.csv").string();
  try {
    (void)app::run_plot(o, {});
    FAIL() << "accepted a steps CSV without section columns";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("short.csv"), std::string::npos) << e.what();
  }
}

TEST_F(PlotJob, AFailingGnuplotLeavesNothingBehind) {
  app::PlotOptions o;
  o.input = at("steps.csv").string();
  const fs::path fake = dir_.path().parent_path() / ("failing_gnuplot_" + std::to_string(::getpid()));
  std::ofstream(fake) << "#!/bin/sh\n[ \"$1\" = -e ] && [ $# -eq 2 ] && exit 0\necho 'line 7: boom' >&2\nexit 1\n";
  fs::permissions(fake, fs::perms::owner_all);
  const ScopedEnv gp("SAUNTER_GNUPLOT", fake.string());
  const app::PlotResult r = app::run_plot(o, {});
  const auto before = listing(dir_.path());
  try {
    r.write();
    ADD_FAILURE() << "write() did not report the failure";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("line 7: boom"), std::string::npos) << e.what();
  }
  fs::remove(fake);
  EXPECT_EQ(listing(dir_.path()), before);
}

}  // namespace
}  // namespace saunter::test
