// Bad input over every subcommand, as a careless or hostile user would give it: every case must exit
// 2 with one line "saunter: error: ..." naming what was wrong, leave the directory exactly as it was
// (no new, changed or removed file) and end within a time limit (no hang, no work started).
//
// Two sources of cases: each value-taking flag of each subcommand, read from its --help, with values
// that no flag accepts (not a number, NaN, infinity, an empty value); and a hand-written list of
// the classes the generic values cannot reach (files, output paths, sizes, ranges, nonsense).
#include <sys/stat.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"

namespace saunter::test {
namespace {

struct BadCase {
  std::string args;    // after "saunter"
  std::string needle;  // must appear in the error line
};

// Cheap valid arguments per subcommand: a bad flag added to them must be the only problem.
const std::map<std::string, std::string> kBase = {
    {"simulate", "simulate --steps 3"},
    {"fixed-point", "fixed-point --slope 0.078 --starts 5"},
    {"continue", "continue --model simplest --slope-min 0.009 --slope-max 0.0095"},
    {"design-map", "design-map --model arc-foot --parameter r --slope-min 0.12 --slope-max 0.16"},
    {"bifurcation", "bifurcation --model simplest --slope-min 0.009 --slope-max 0.0095 --slopes 2 --transient 5 "
                    "--transient-max 5 --record 2"},
    {"basin", "basin --model simplest --slope 0.009 --cells 3 --steps 3 --no-png"},
    {"basin-sweep", "basin-sweep --model simplest --slope-min 0.009 --slope-max 0.0095 --slopes 2 --cells 3 --steps 3"},
    {"compare", "compare --slopes 2 --basin-cells 0 --walk-steps 3 --effort-starts 1"},
    {"evaluate", "evaluate --controller passive --slopes 2 --per-slope 1 --steps 3 --no-table3"},
    {"train", "train --budget 1-updates --warmup 10 --batch 4 --hidden 4 --eval-slopes 2 --eval-per-slope 1 "
              "--episode-steps 3 --replay-capacity 100"},
    {"learning-study", "learning-study --presets ddpg --seeds 1 --no-intervals --budget 1-updates --warmup 10 --batch 4 --hidden 4 "
                       "--eval-slopes 2 --eval-per-slope 1 --episode-steps 3 --replay-capacity 100"},
    {"study", "study --quick"},
    {"metastability", "metastability --model rimless --slope 0.12 --sd 0.1 --walks 5 --cells 4 --levels 1"},
};

// Values no flag of the kind accepts. A flag taking several values gets the bad one in each place.
std::vector<std::string> bad_values(const std::string& kind) {
  if (kind == "INT" || kind == "UINT") return {"abc", "2.5", "''", "1e999", "nan"};
  if (kind == "FLOAT") return {"abc", "nan", "inf", "-inf", "1e999", "''", "0x"};
  if (kind == "CHOICE") return {"nope", "''"};
  return {"''"};  // TEXT: an empty value (a name, a path, a list, a spec: never meaningful empty)
}

class BadInput : public Cli {
 protected:
  void SetUp() override {
    Cli::SetUp();
    make_fixture_files();
  }

  void write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name, std::ios::binary) << text;
  }

  // Malformed files of every kind a user passes in, and paths that cannot be outputs.
  void make_fixture_files() const {
    std::ifstream in(SAUNTER_SOURCE_DIR "/data/policies/arc-foot-ddpg-per.json");
    const nlohmann::json good = nlohmann::json::parse(in);
    auto policy = [&](const std::string& name, const std::function<void(nlohmann::json&)>& edit) {
      nlohmann::json j = good;
      edit(j);
      write(name, j.dump());
    };
    policy("p_format_number.json", [](auto& j) { j["format"] = 7; });
    policy("p_model_number.json", [](auto& j) { j["model"] = 3; });
    policy("p_umax_string.json", [](auto& j) { j["u_max"] = "big"; });
    policy("p_layers_object.json", [](auto& j) { j["layers"] = nlohmann::json::object(); });
    policy("p_inputs_short.json", [](auto& j) { j["inputs"].erase(0); });
    policy("p_weights_short.json", [](auto& j) { j["layers"][0]["weights"].erase(0); });
    policy("p_activation.json", [](auto& j) { j["layers"][0]["activation"] = "sigmoid-ish"; });
    policy("p_other_model.json", [](auto& j) { j["model"] = "rimless"; });
    policy("p_no_layers.json", [](auto& j) { j.erase("layers"); });
    policy("p_scale_zero.json", [](auto& j) { j["input_scale"][0] = 0.0; });
    {
      std::string text = good.dump();
      write("p_truncated.json", text.substr(0, text.size() / 2));
      const std::string key = "\"u_max\":";
      text.replace(text.find(key) + key.size(), text.find_first_of(",}", text.find(key)) - text.find(key) - key.size(),
                   "1e999");
      write("p_huge_number.json", text);
    }
    write("p_array.json", "[1, 2, 3]");
    write("p_empty.json", "");
    write("lin_short.json", R"({"type": "linear", "u0": 0, "K": [1, 2], "s_star": [0.1, 0.2, 0.3], "u_max": 1})");
    write("lin_string.json", R"({"type": "linear", "u0": 0, "K": "big", "s_star": [0.1, 0.2, 0.3], "u_max": 1})");
    write("lin_no_star.json", R"({"type": "linear", "u0": 0, "K": [1, 2, 3], "u_max": 1})");
    write("lin_array.json", R"([{"type": "linear"}])");
    write("lin_type.json", R"({"type": "quadratic", "u0": 0, "K": [1, 2, 3], "s_star": [0.1, 0.2, 0.3], "u_max": 1})");
    write("m_negative.toml", "model = \"arc-foot\"\n[parameters]\nm1 = -1.0\n");
    write("m_string.toml", "model = \"arc-foot\"\n[parameters]\nm1 = \"heavy\"\n");
    write("m_unknown_key.toml", "model = \"arc-foot\"\n[parameters]\nmass = 1.0\n");
    write("m_unknown_model.toml", "model = \"hexapod\"\n");
    write("m_garbage.toml", "this is [not toml\n");
    write("t_empty.csv", "slope\n");
    write("t_bad.csv", "slope\n0.07\nbump\n");
    write("t_short.csv", "0.07\n0.08\n");
    write("m_inconsistent.toml", "model = \"arc-foot\"\n[parameters]\nl2 = 0.9\n");
    write("plain.csv", "a,b\n1,2\n");  // a CSV without its meta.json
    // A real output to plot (a few steps' CSV with its meta.json).
    const CliRun sim = run("simulate --steps 3 --out s.csv");
    EXPECT_EQ(sim.code, 0) << sim.err;
    write("plain_kind.csv", "a,b\n1,2\n");
    write("plain_kind.meta.json", R"({"kind": "horoscope"})");
    std::filesystem::create_directories(dir_ / "adir");
    std::filesystem::create_directories(dir_ / "ro");
    ::chmod((dir_ / "ro").c_str(), 0555);
  }

  void TearDown() override {
    ::chmod((dir_ / "ro").c_str(), 0755);
    Cli::TearDown();
  }

  // Every file under the test directory with its contents (stdout.txt and stderr.txt aside).
  std::map<std::string, std::string> snapshot() const {
    std::map<std::string, std::string> files;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir_)) {
      const std::string rel = std::filesystem::relative(e.path(), dir_).string();
      if (rel == "stdout.txt" || rel == "stderr.txt") continue;
      files[rel] = e.is_regular_file() ? slurp(e.path()) : std::string("<dir>");
    }
    return files;
  }

  // Runs every case; returns how many were run.
  std::size_t check(const std::vector<BadCase>& cases) const {
    const auto before = snapshot();
    for (const BadCase& c : cases) {
      // A case that is accepted would start the work: the time limit stops it (exit 124).
      const CliRun r = run_limited(c.args);
      const std::string what = "saunter " + c.args + "\n  -> exit " + std::to_string(r.code) + ": " + r.err;
      EXPECT_NE(r.code, 124) << "no answer within the time limit: " << what;
      EXPECT_EQ(r.code, 2) << what;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << what;
      EXPECT_EQ(r.err.rfind("saunter: error: ", 0), 0u) << what;
      EXPECT_EQ(r.err.find("internal error"), std::string::npos) << what;
      EXPECT_NE(r.err.find(c.needle), std::string::npos) << "the error does not name '" << c.needle << "': " << what;
      const auto after = snapshot();
      if (after != before) {
        for (const auto& [f, text] : after)
          if (!before.count(f) || before.at(f) != text) ADD_FAILURE() << f << " written by: " << what;
        for (const auto& [f, text] : before)
          if (!after.count(f)) ADD_FAILURE() << f << " removed by: " << what;
        std::filesystem::remove_all(dir_);
        std::filesystem::create_directories(dir_);
        make_fixture_files();
      }
    }
    return cases.size();
  }

  CliRun run_limited(const std::string& args) const { return run_with_prefix("timeout -s KILL 30 ", args); }

  CliRun run_with_prefix(const std::string& prefix, const std::string& args) const {
    const std::string cmd = "cd '" + dir_.string() + "' && " + prefix + "'" SAUNTER_EXE "' " + args +
                            " > stdout.txt 2> stderr.txt";
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(dir_ / "stdout.txt");
    r.err = slurp(dir_ / "stderr.txt");
    std::filesystem::remove(dir_ / "stdout.txt");
    std::filesystem::remove(dir_ / "stderr.txt");
    return r;
  }

  // The value-taking flags of a subcommand and their kinds, from its --help ("--rtol FLOAT=1e-10 ...").
  std::vector<std::pair<std::string, std::string>> value_flags(const std::string& sub) const {
    const CliRun help = run(sub + " --help");
    std::vector<std::pair<std::string, std::string>> flags;
    const std::regex line(R"(^\s+(?:-\w,)?(--[\w-]+)(?:,--[\w-]+)?\s+(INT|UINT|FLOAT|TEXT)(\S*))");
    std::istringstream in(help.out);
    for (std::string l; std::getline(in, l);) {
      std::smatch m;
      if (!std::regex_search(l, m, line)) continue;
      std::string kind = m[2];
      const std::string rest = m[3];
      if (rest.rfind(":{", 0) == 0) kind = "CHOICE";
      flags.emplace_back(m[1], kind);
    }
    return flags;
  }

  // The generic cases of one subcommand: each value flag with each value no flag accepts.
  std::vector<BadCase> generic_cases(const std::string& sub) const {
    std::vector<BadCase> cases;
    const std::string base = kBase.at(sub);
    for (const auto& [flag, kind] : value_flags(sub))
      for (const std::string& v : bad_values(kind)) {
        // --range1 and the like take two values; --hidden, --controller, --presets take lists.
        const bool pair = flag.rfind("--range", 0) == 0;
        cases.push_back({base + " " + flag + " " + v + (pair ? " 0.1" : ""), flag});
      }
    cases.push_back({base + " --no-such-flag", "--no-such-flag"});
    cases.push_back({base + " stray-positional", "stray-positional"});
    return cases;
  }
};

class BadInputPerCommand : public BadInput, public ::testing::WithParamInterface<std::string> {
 protected:
  // gtest fixtures with parameters need the Cli fixture's SetUp/TearDown through BadInput.
  void SetUp() override { BadInput::SetUp(); }
  void TearDown() override { BadInput::TearDown(); }
};

TEST_P(BadInputPerCommand, EveryValueFlagRefusesValuesNoFlagAccepts) {
  const std::size_t n = check(generic_cases(GetParam()));
  EXPECT_GE(n, 10u) << "the --help of " << GetParam() << " lists too few flags: the parser of this test is off";
}

INSTANTIATE_TEST_SUITE_P(AllCommands, BadInputPerCommand,
                         ::testing::Values("simulate", "fixed-point", "continue", "design-map", "bifurcation", "basin", "basin-sweep",
                                           "compare", "evaluate", "train", "learning-study", "metastability"),
                         [](const auto& info) {
                           std::string n = info.param;
                           n.erase(std::remove(n.begin(), n.end(), '-'), n.end());
                           return n;
                         });

std::vector<BadCase> file_cases() {
  std::vector<BadCase> cases;
  const std::string sim = kBase.at("simulate");
  for (const char* f : {"p_format_number.json", "p_model_number.json", "p_umax_string.json", "p_layers_object.json",
                        "p_inputs_short.json", "p_weights_short.json", "p_activation.json", "p_other_model.json",
                        "p_no_layers.json", "p_scale_zero.json", "p_truncated.json", "p_huge_number.json",
                        "p_array.json", "p_empty.json", "adir", "missing.json"}) {
    cases.push_back({"evaluate " + std::string(f) + " --slopes 2 --per-slope 1 --steps 3 --window 2", f});
    cases.push_back({sim + " --controller policy:" + f, f});
    cases.push_back({"compare --slopes 2 --basin-cells 0 --walk-steps 3 --controller policy:" + std::string(f), f});
  }
  for (const char* f : {"lin_short.json", "lin_string.json", "lin_no_star.json", "lin_array.json", "lin_type.json",
                        "adir", "missing.json", "p_truncated.json"}) {
    cases.push_back({sim + " --controller linear:" + std::string(f), f});
    cases.push_back({"evaluate --controller linear:" + std::string(f) + " --slopes 2 --per-slope 1 --steps 3 --window 2", f});
  }
  for (const char* f : {"m_negative.toml", "m_string.toml", "m_unknown_key.toml", "m_unknown_model.toml",
                        "m_garbage.toml", "m_inconsistent.toml", "adir", "missing.toml"})
    for (const char* sub : {"simulate", "fixed-point", "bifurcation", "basin", "continue"})
      cases.push_back({kBase.at(sub) + " --params " + f, f});
  for (const char* f : {"plain.csv", "plain_kind.csv", "missing.csv", "adir"}) cases.push_back({"plot " + std::string(f), f});
  return cases;
}

std::vector<BadCase> output_cases() {
  std::vector<BadCase> cases;
  const std::vector<std::pair<std::string, std::string>> outputs = {
      {"simulate", "--out"}, {"simulate", "--trajectory"}, {"fixed-point", "--out"}, {"continue", "--out"},
      {"continue", "--special"}, {"bifurcation", "--out"}, {"bifurcation", "--summary"}, {"basin", "--out"},
      {"basin", "--attractors"}, {"basin-sweep", "--out"}, {"compare", "--out"}, {"evaluate", "--out"},
      {"train", "--out"}, {"train", "--log"}, {"train", "--checkpoint"}, {"learning-study", "--out"},
      {"study", "--out"}};
  for (const auto& [sub, flag] : outputs)
    for (const std::string& path : {std::string("adir"), std::string("/dev/null/x.csv"), std::string("ro/x.csv"),
                                    std::string("/proc/x.csv")}) {
      if (path == "adir" && (sub == "learning-study" || sub == "study")) continue;  // their --out is a folder
      cases.push_back({kBase.at(sub) + " " + flag + " " + path, path});
    }
  // learning-study and study write a folder: a file there, or a folder in a read-only place, is refused.
  cases.push_back({kBase.at("learning-study") + " --out plain.csv", "plain.csv"});
  cases.push_back({kBase.at("study") + " --out plain.csv", "plain.csv"});
  // Two outputs of one run on one file.
  cases.push_back({kBase.at("bifurcation") + " --out o.csv --summary o.csv", "o.csv"});
  cases.push_back({kBase.at("basin") + " --out b.csv --attractors b.csv", "b.csv"});
  cases.push_back({kBase.at("train") + " --out t.json --log t.json", "t.json"});
  cases.push_back({kBase.at("simulate") + " --out s.csv --trajectory s.csv", "s.csv"});
  const std::string basin_png = "basin --model simplest --slope 0.009 --cells 3 --steps 3";
  cases.push_back({basin_png + " --png ro/b.png", "ro/b.png"});
  cases.push_back({basin_png + " --png adir", "adir"});
  cases.push_back({basin_png + " --png /proc/b.png", "/proc"});
  cases.push_back({"plot plain_kind.csv --out ro/f.png", "plain_kind.csv"});
  return cases;
}

std::vector<BadCase> size_cases() {
  return {
      {"simulate --model rimless --steps 2e9", "--steps"},
      {"simulate --steps 3 --dt 1e-9 --trajectory t.csv --t-max 1000", "--dt"},
      {"train --replay-capacity 1e9 --budget 1-updates", "replay"},
      {"compare --slopes 100000000", "--slopes"},
      {"evaluate --controller passive --slopes 1000000000", "--slopes"},
      {"evaluate --controller passive --per-slope 1000000000", "--per-slope"},
      {"train --eval-slopes 1000000000 --budget 1-updates", "eval"},
      {"fixed-point --slope 0.078 --starts 2000000000", "--starts"},
      {"fixed-point --slope 0.078 --period 2000000000", "--period"},
      {"basin --pixel 64 --cells 700", "--pixel"},
      {"basin --cells 100000", "--cells"},
      {"basin --cells 2000,2000,2000 --axes theta1,dtheta1,dtheta2 --method cell", "--cells"},
      {"bifurcation --slope-min 0.08 --slope-max 0.09 --slopes 10000000", "--slopes"},
      {"bifurcation --slope-min 0.08 --slope-max 0.09 --slopes 10 --record 1000000000", "--record"},
      {"basin-sweep --slope-min 0.08 --slope-max 0.09 --slopes 10000000", "--slopes"},
      {"learning-study --seeds 1000000", "--seeds"},
      {"metastability --cells 2000 --levels 3", "--cells"},  // 5e11 cells x 32 nodes at the finest level
      {"train --hidden 100000 100000 --budget 1-updates", "--hidden"},
  };
}

std::vector<BadCase> range_cases() {
  const std::string sim = kBase.at("simulate"), ev = kBase.at("evaluate") + " --window 2",
                    cmp = kBase.at("compare");
  return {
      {sim + " --seed -1", "--seed"},
      {sim + " --rtol 0", "--rtol"},
      {sim + " --rtol 1", "--rtol"},
      {sim + " --rtol -1e-10", "--rtol"},
      {sim + " --t-max 1e300", "--t-max"},
      {sim + " --t-max -1", "--t-max"},
      {sim + " --steps -3", "--steps"},
      {sim + " --slope 2", "--slope"},
      {sim + " --dt 0 --trajectory t.csv", "--dt"},
      {sim + " --init 1,2", "--init"},
      {sim + " --init c", "--init"},
      {sim + " --init 1,x,3", "--init"},
      {sim + " --model hexapod", "--model"},
      {sim + " --integrator rk4", "--integrator"},
      {sim + " --controller torque:", "--controller"},
      {sim + " --controller torque:abc", "--controller"},
      {sim + " --controller energy:k=", "--controller"},
      {sim + " --controller energy:q=1", "--controller"},
      {sim + " --controller wobble", "--controller"},
      {sim + " --torque 1 --controller energy:k=1", "--torque"},
      {sim + " --convergence-tol -1", "--convergence-tol"},
      {"fixed-point --slope 0.078 --period 0", "--period"},
      {"fixed-point --slope 0.078 --starts 0", "--starts"},
      {"fixed-point --slope 0.078 --tol 0", "--tol"},
      {"fixed-point --slope 0.078 --guess 1,2", "--guess"},
      {"continue --step inf", "--step"},
      {"continue --step 0", "--step"},
      {"continue --step -0.01", "--step"},
      {"continue --slope-min 0.1 --slope-max 0.05", "slope"},
      {"continue --max-period 0", "--max-period"},
      {"bifurcation --slope-min 0.09 --slope-max 0.08 --slopes 5", "slope"},
      {"bifurcation --slope-min 0.08 --slope-max 0.09 --slopes 0", "--slopes"},
      {"bifurcation --slope-min 0.08 --slope-max 0.09 --slopes 5 --record 0", "--record"},
      {"bifurcation --slope-min 0.08 --slope-max 0.09 --slopes 5 --mode sideways", "--mode"},
      {"bifurcation --slope-min 0.08 --slope-max 0.09 --slopes 5 --threads -2", "--threads"},
      {"bifurcation --slope-min 0.08 --slope-max 0.09 --slopes 5 --chunks 0", "--chunks"},
      {"bifurcation --slope-min 0.08 --slope-max 0.09 --slopes 5 --summary ''", "--summary"},
      {"bifurcation --slope-min 0.08 --slope-max 0.09 --slopes 5 --cluster-tol 0", "--cluster-tol"},
      {"basin --axes ''", "--axes"},
      {"basin --axes theta9", "--axes"},
      {"basin --axes theta1,theta1", "--axes"},
      {"basin --axes a,b,c,d", "--axes"},
      {"basin --cells 0", "--cells"},
      {"basin --cells 10,x", "--cells"},
      {"basin --cells 10,10,10,10", "--cells"},
      {"basin --method fancy", "--method"},
      {"basin --range1 0.3 0.1", "--range1"},
      {"basin --span1 -1", "--span1"},
      {"basin --steps 0", "--steps"},
      {"basin --samples 0 --method gcm", "--samples"},
      {"basin --max-period 0", "--max-period"},
      {"basin --dir1 1,2", "--dir1"},
      {"basin --slope 0.08 --init 1,2,3,4,5", "--init"},
      {"basin --no-png --png b.png", "--png"},
      {"evaluate p.json --controller passive", "--controller"},
      {"basin-sweep --slope-min 0.08 --slope-max 0.09 --slopes 3 --branch-tol -1", "--branch-tol"},
      {"basin-sweep --slope-min 0.08 --slope-max 0.07 --slopes 3", "slope"},
      {"compare --controller wobble", "--controller"},
      {"compare --slopes 0", "--slopes"},
      {"compare --perturbation -0.1", "--perturbation"},
      {"compare --slope-min 0.2 --slope-max 0.1", "slope"},
      {"evaluate", "policy"},
      {"evaluate --controller passive --window 0", "--window"},
      {"evaluate --controller passive --steps 0", "--steps"},
      {"evaluate --controller passive --perturbation 2", "--perturbation"},
      {"train --budget 10x", "--budget"},
      {"train --budget 0-updates", "--budget"},
      {"train --budget -5m", "--budget"},
      {"train --hidden 0", "--hidden"},
      {"train --gamma 1 --budget 1-updates", "gamma"},
      {"train --batch 0 --budget 1-updates", "batch"},
      {"train --n-step 0 --budget 1-updates", "n-step"},
      {"train --tau 2 --budget 1-updates", "tau"},
      {"train --actor-lr -1 --budget 1-updates", "actor"},
      {"train --u-max 0 --budget 1-updates", "u-max"},
      {"train --model rimless --budget 1-updates", "--model"},
      {"train --first-seed 1", "--first-seed"},
      {"train --train-slope-min 0.2 --train-slope-max 0.1 --budget 1-updates", "slope"},
      {"learning-study --budget xyz", "--budget"},
      {"learning-study --hidden 0", "--hidden"},
      {"learning-study --seeds 0", "--seeds"},
      {"learning-study --first-seed -1", "--first-seed"},
      {"learning-study --presets ''", "--presets"},
      {"learning-study --threshold 0", "--threshold"},
      {"learning-study --threshold 1.5", "--threshold"},
      {"learning-study --seeds 1", "--seeds"},  // intervals (the default) need two
      {"learning-study --bootstrap 999", "--bootstrap"},
      {"learning-study --statistic mean", "--statistic"},
      {"plot", "file"},
      {"plot s.csv --format bmp", "--format"},
      {"plot s.csv --size 0,0", "--size"},
      {"plot s.csv --size 10", "--size"},
      {"plot s.csv --out s.bmp", "--out"},
      {"study --no-such-flag", "--no-such-flag"},
      {"no-such-command", "no-such-command"},
  };
}

// Rough terrain (issue 26): each refusal names --terrain (or --steps for a profile too short).
std::vector<BadCase> terrain_cases() {
  const std::string sim = kBase.at("simulate"), ev = kBase.at("evaluate") + " --window 2",
                    cmp = kBase.at("compare"), bas = kBase.at("basin");
  return {
      {sim + " --terrain bumpy", "--terrain bumpy: unknown terrain"},
      {sim + " --terrain normal:mean=0.08", "needs sd"},
      {sim + " --terrain normal:sd=-0.01", "sd >= 0"},
      {sim + " --terrain normal:sd=nan", "not finite"},
      {sim + " --terrain normal:sd=inf", "not finite"},
      {sim + " --terrain ar1:sd=0.01,rho=1", "rho in (-1, 1)"},
      {sim + " --terrain ar1:sd=0.01,rho=-1.5", "rho in (-1, 1)"},
      {sim + " --terrain normal:sd=0.01,sd=0.02", "twice"},
      {sim + " --terrain uniform:lo=0.1", "needs hi"},
      {sim + " --terrain file:t_empty.csv", "no slopes"},
      {sim + " --terrain file:t_bad.csv", "profile line 3"},
      {sim + " --terrain file:missing.csv", "does not exist"},
      {sim + " --terrain file:adir", "not a regular file"},
      {sim + " --terrain file:t_short.csv", "--terrain-wrap"},
      {sim + " --preview maybe", "--preview"},
      {kBase.at("metastability") + " --terrain flat", "--terrain flat: needs a family"},
      {kBase.at("metastability") + " --terrain ar1:rho=0.5", "--method"},
      {kBase.at("metastability") + " --sd -0.1", "--sd"},
      {kBase.at("metastability") + " --method exact", "--method"},
      {kBase.at("metastability") + " --resume", "no checkpoint"},
      {ev + " --terrain bumpy", "--terrain bumpy: unknown terrain"},
      {ev + " --terrain normal:sd=-0.01", "sd >= 0"},
      {ev + " --terrain ar1:sd=0.01,rho=1", "rho in (-1, 1)"},
      {ev + " --terrain file:missing.csv", "does not exist"},
      {ev + " --terrain file:t_short.csv", "--terrain-wrap"},
      {ev + " --preview maybe", "--preview"},
      {cmp + " --terrain bumpy", "--terrain bumpy: unknown terrain"},
      {cmp + " --terrain uniform:lo=0.1", "needs hi"},
      {cmp + " --terrain file:t_bad.csv", "profile line 3"},
      {cmp + " --terrain file:t_short.csv", "--terrain-wrap"},
      {cmp + " --preview maybe", "--preview"},
      {kBase.at("train") + " --terrain bumpy", "--terrain bumpy: unknown terrain"},
      {kBase.at("train") + " --terrain normal:sd=-0.01", "sd >= 0"},
      {kBase.at("train") + " --terrain ar1:sd=0.01,rho=1", "rho in (-1, 1)"},
      {kBase.at("train") + " --terrain file:missing.csv", "does not exist"},
      {kBase.at("train") + " --terrain file:t_short.csv", "--terrain-wrap"},
      {kBase.at("train") + " --preview maybe", "--preview"},
      {"study --quick --terrain bumpy", "--terrain bumpy: unknown terrain"},
      {"study --quick --terrain normal:sd=-0.01", "sd >= 0"},
      {"study --quick --terrain file:t_bad.csv", "profile line 3"},
      {"study --quick --terrain file:t_short.csv", "--terrain-wrap"},
      {"study --quick --preview maybe", "--preview"},
      {kBase.at("learning-study") + " --terrain bumpy", "--terrain bumpy: unknown terrain"},
      {kBase.at("learning-study") + " --terrain file:t_short.csv", "--terrain-wrap"},
      {bas + " --terrain bumpy", "--terrain bumpy: unknown terrain"},
      {bas + " --terrain normal:sd=-0.01", "sd >= 0"},
      {bas + " --terrain ar1:sd=0.01,rho=1", "rho in (-1, 1)"},
      {bas + " --terrain file:t_bad.csv", "profile line 3"},
      {bas + " --terrain file:t_short.csv", "--terrain-wrap"},
      {bas + " --preview maybe", "--preview"},
      // A cell map is the image of one deterministic step map: no rough ground.
      {bas + " --method cell --terrain normal:sd=0.001", "--terrain normal:sd=0.001: --method cell"},
      {bas + " --method gcm --terrain uniform:lo=0.008,hi=0.01", "--terrain uniform:lo=0.008,hi=0.01: --method gcm"},
      {bas + " --terrain normal:sd=0.001 --resume", "no checkpoint"},
  };
}

std::vector<BadCase> resume_cases() {
  return {
      {kBase.at("bifurcation") + " --resume", "no checkpoint"},
      {kBase.at("basin") + " --resume", "no checkpoint"},
      {kBase.at("basin-sweep") + " --resume", "no checkpoint"},
      {kBase.at("train") + " --resume", "no checkpoint"},
      {kBase.at("basin") + " --method cell --resume", "--resume"},
  };
}

TEST_F(BadInput, FilesGivenAsInputAreCheckedAndNamed) { check(file_cases()); }
TEST_F(BadInput, OutputPathsAreCheckedBeforeAnyWork) { check(output_cases()); }
TEST_F(BadInput, SizesThatCannotBeHonouredAreRefusedWithWhatTheyWouldTake) {
  ::setenv("SAUNTER_MEMORY_LIMIT", "2G", 1);  // the same answer on any machine
  check(size_cases());
  ::unsetenv("SAUNTER_MEMORY_LIMIT");
}
TEST_F(BadInput, ValuesOutOfTheirRangeOrMeaninglessAreRefused) { check(range_cases()); }
TEST_F(BadInput, ResumingWithoutACheckpointIsRefusedBeforeAnyWork) { check(resume_cases()); }
TEST_F(BadInput, TerrainsThatCannotBeWalkedAreRefused) { check(terrain_cases()); }

TEST_F(BadInput, TheSuiteCoversAtLeast300Cases) {
  std::size_t n = 0;
  for (const char* sub : {"simulate", "fixed-point", "continue", "bifurcation", "basin", "basin-sweep", "compare",
                          "evaluate", "train", "learning-study"})
    n += generic_cases(sub).size();
  n += file_cases().size() + output_cases().size() + size_cases().size() + range_cases().size() + resume_cases().size();
  EXPECT_GE(n, 300u);
  RecordProperty("cases", static_cast<int>(n));
}

}  // namespace
}  // namespace saunter::test
