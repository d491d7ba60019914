// No output of a run replaces one of its inputs: the parameter file, a controller's or evaluate's
// policy, a recorded terrain, under any name (issue 31, item 6).
#include "saunter/app/run_inputs.hpp"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "saunter/app/evaluate_job.hpp"
#include "saunter/app/simulate_job.hpp"
#include "saunter/util/option_error.hpp"
#include "test_support.hpp"

namespace saunter::test {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(RunInputs, EveryFileTheOptionsNameIsAnInput) {
  app::SimulateOptions o;
  o.model.params = "p.toml";
  o.controller = "policy:net.json";
  o.terrain.terrain = "file:slopes.csv";
  const auto in = app::run_inputs(app::simulate_options_spec(), o);
  ASSERT_EQ(in.size(), 3u);
  EXPECT_EQ(in[0].field, "params");
  EXPECT_EQ(in[0].path, "p.toml");
  EXPECT_EQ(in[1].field, "controller");
  EXPECT_EQ(in[1].path, "net.json");
  EXPECT_EQ(in[2].field, "terrain");
  EXPECT_EQ(in[2].path, "slopes.csv");
  EXPECT_EQ(app::controller_input_file("linear:K.json"), "K.json");
  EXPECT_EQ(app::controller_input_file("energy:k=2"), "");
  EXPECT_EQ(app::terrain_input_file("normal:sd=0.01"), "");
}

// Runs `job`, which must refuse option "out" as the file of input `input`, and leave `file` as it was.
template <class Job>
void expect_input_kept(Job job, const fs::path& file, const std::string& input) {
  const std::string before = slurp(file);
  try {
    job();
    ADD_FAILURE() << "an output replaced input " << input;
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "out") << e.what();
    EXPECT_NE(e.reason().find("{" + input + "} file of this run"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(file), before);
}

TEST(RunInputs, AnOutputNamingAnInputIsRefusedUnderAnyName) {
  const TempDir dir("run_inputs");
  const fs::path d = fs::canonical(dir.path());
  const fs::path params = d / "walker.toml";
  fs::copy_file(source_dir() / "data/models/arc_foot.toml", params);
  app::SimulateOptions s;
  s.steps = 3;
  s.model.params = params.string();
  s.out = (d / "sub" / ".." / "walker.toml").string();  // another spelling
  expect_input_kept([&] { (void)app::run_simulate(s, {}); }, params, "params");
  fs::create_hard_link(params, d / "hard.toml");
  s.out = (d / "hard.toml").string();
  expect_input_kept([&] { (void)app::run_simulate(s, {}); }, params, "params");

  const fs::path lqr = d / "lqr.json";
  fs::copy_file(source_dir() / "data/controllers/arc-foot-lqr-0.078.json", lqr);
  s.model.params.clear();
  s.controller = "linear:" + lqr.string();
  s.out = lqr.string();
  expect_input_kept([&] { (void)app::run_simulate(s, {}); }, lqr, "controller");

  const fs::path policy = d / "p.json";
  fs::copy_file(source_dir() / "data/policies/arc-foot-ddpg-per.json", policy);
  app::EvaluateOptions e;
  e.policy = policy.string();
  e.out = policy.string();
  expect_input_kept([&] { (void)app::run_evaluate(e, {}); }, policy, "policy");
}

}  // namespace
}  // namespace saunter::test
