// saunter learning-study: the seed's Table 2 study. Trains each noise allocation (DDPG+PER and the
// Ape-X DPG presets) for several seeds, and writes the learning curves (success rate against wall
// time and against updates) and a summary: wall time, updates and environment steps to reach the
// success threshold, final and best success, with the paper's learning times beside them.
// Each finished run is kept in <out>/runs/, so an interrupted study resumes where it stopped.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "commands.hpp"
#include "learning_setup.hpp"
#include "sigint_guard.hpp"
#include "saunter/util/atomic_file.hpp"
#include "saunter/io/csv_writer.hpp"
#include "saunter/io/run_metadata.hpp"

namespace saunter::cli {
namespace {

struct StudyArgs {
  TrainingFlags flags;
  std::vector<std::string> presets{"ddpg", "apex-2", "apex-4", "apex-6"};
  int seeds = 3;
  std::uint64_t first_seed = 1;
  double threshold = 0.95;
  bool full_budget = false;
  std::string out = "learning-study";
};

// The seed paper's learning times (Table 2), for the summary.
double paper_hours(const std::string& preset) {
  if (preset == "ddpg") return 6.4;
  if (preset == "apex-2") return 4.2;
  if (preset == "apex-4") return 4.2;
  if (preset == "apex-6") return 4.3;
  return NAN;
}

struct RunRecord {
  std::string preset;
  std::uint64_t seed = 0;
  bool reached = false;
  double time_to_threshold = NAN, updates_to_threshold = NAN, steps_to_threshold = NAN;
  double final_success = NAN, best_success = NAN, wall_time = NAN, updates = NAN, env_steps = NAN;
  std::vector<learn::LogRow> curve;
};

nlohmann::json to_json(const RunRecord& r, const std::string& identity) {
  nlohmann::json curve = nlohmann::json::array();
  for (const auto& row : r.curve)
    curve.push_back({row.wall_time, row.env_steps, row.updates, row.score.success, row.score.walked, row.score.converged,
                     row.mean_return, row.fall_rate, row.param_sigma});
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"identity", identity},
          {"preset", r.preset},
          {"seed", r.seed},
          {"reached", r.reached},
          {"time_to_threshold", num(r.time_to_threshold)},
          {"updates_to_threshold", num(r.updates_to_threshold)},
          {"steps_to_threshold", num(r.steps_to_threshold)},
          {"final_success", num(r.final_success)},
          {"best_success", num(r.best_success)},
          {"wall_time", num(r.wall_time)},
          {"updates", num(r.updates)},
          {"env_steps", num(r.env_steps)},
          {"curve", curve}};
}

RunRecord from_json(const nlohmann::json& j) {
  auto num = [&](const char* k) { return j.at(k).is_null() ? NAN : j.at(k).get<double>(); };
  RunRecord r;
  r.preset = j.at("preset").get<std::string>();
  r.seed = j.at("seed").get<std::uint64_t>();
  r.reached = j.at("reached").get<bool>();
  r.time_to_threshold = num("time_to_threshold");
  r.updates_to_threshold = num("updates_to_threshold");
  r.steps_to_threshold = num("steps_to_threshold");
  r.final_success = num("final_success");
  r.best_success = num("best_success");
  r.wall_time = num("wall_time");
  r.updates = num("updates");
  r.env_steps = num("env_steps");
  for (const auto& c : j.at("curve")) {
    learn::LogRow row;
    row.wall_time = c[0].get<double>();
    row.env_steps = c[1].get<long>();
    row.updates = c[2].get<long>();
    row.score.success = c[3].get<double>();
    row.score.walked = c[4].get<double>();
    row.score.converged = c[5].get<double>();
    row.mean_return = c[6].is_null() ? NAN : c[6].get<double>();
    row.fall_rate = c[7].get<double>();
    row.param_sigma = c[8].get<double>();
    r.curve.push_back(row);
  }
  return r;
}

// Median of the finite values (NaN if none); with infinite entries kept, runs that never reached
// the threshold count as slower than every run that did.
double median(std::vector<double> v, bool drop_infinite = true) {
  v.erase(std::remove_if(v.begin(), v.end(), [&](double x) { return std::isnan(x) || (drop_infinite && std::isinf(x)); }),
          v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int run_study(StudyArgs& a) {
  if (a.seeds < 1 || a.seeds > 100) throw std::invalid_argument("--seeds must be in [1, 100]");
  if (!(a.threshold > 0.0 && a.threshold <= 1.0)) throw std::invalid_argument("--threshold must be in (0, 1]");
  if (a.presets.empty()) throw std::invalid_argument("--presets: give at least one noise allocation");
  for (const auto& p : a.presets) {
    try {
      learn::unit_allocation(p);
    } catch (const std::invalid_argument&) {
      throw std::invalid_argument("--presets '" + p +
                                  "': expected ddpg, apex-2, apex-4, apex-6 or a list like gaussian:2,ou:1,parameter:1");
    }
  }
  if (a.out.empty()) throw std::invalid_argument("--out must name a directory");
  const std::filesystem::path dir(a.out), runs = dir / "runs";
  std::filesystem::create_directories(runs);

  std::vector<RunRecord> records;
  SigintGuard guard;
  bool interrupted = false;
  for (const std::string& preset : a.presets) {
    for (int k = 0; k < a.seeds && !interrupted; ++k) {
      TrainingFlags f = a.flags;
      f.seed = a.first_seed + static_cast<std::uint64_t>(k);
      f.algo = preset == "ddpg" ? "ddpg" : "apex";
      f.actors = preset == "ddpg" ? "" : preset;
      f.stop_at = a.full_budget ? 0.0 : a.threshold;
      f.finalize();
      const std::string name = preset + "-seed" + std::to_string(f.seed);
      const std::filesystem::path result = runs / (name + ".json"), ckpt = runs / (name + ".ckpt");
      const std::string identity = f.describe().dump() + " threshold=" + std::to_string(a.threshold) +
                                   (a.full_budget ? " full" : "");
      if (std::filesystem::exists(result)) {
        std::ifstream in(result);
        const auto j = nlohmann::json::parse(in, nullptr, false);
        if (j.is_discarded() || !j.contains("identity"))
          throw std::invalid_argument("learning-study: " + result.string() + " is corrupt; delete it to rerun that run");
        if (j.at("identity").get<std::string>() != identity)
          throw std::invalid_argument("learning-study: " + a.out +
                                      " holds runs made with other flags; use another --out or the same flags");
        records.push_back(from_json(j));
        std::cerr << name << ": done before, kept\n";
        continue;
      }
      const LearningSetup setup(f);
      learn::Trainer trainer(f.trainer, [&](int) { return setup.make_env(); });
      trainer.set_identity(identity);
      trainer.set_checkpoint(ckpt);
      if (std::filesystem::exists(ckpt)) {
        trainer.resume(ckpt);
        std::cerr << name << ": resuming from its checkpoint\n";
      }
      std::cerr << name << ": training (" << f.budget << " budget, threshold " << a.threshold << ")\n";
      const learn::TrainingResult res = trainer.run(setup.evaluator(), {}, guard.flag());
      if (res.interrupted) {
        interrupted = true;
        break;
      }
      RunRecord r;
      r.preset = preset;
      r.seed = f.seed;
      r.curve = res.log;
      for (const auto& row : res.log)
        if (row.score.success >= a.threshold) {
          r.reached = true;
          r.time_to_threshold = row.wall_time;
          r.updates_to_threshold = static_cast<double>(row.updates);
          r.steps_to_threshold = static_cast<double>(row.env_steps);
          break;
        }
      if (!res.log.empty()) {
        r.final_success = res.log.back().score.success;
        r.wall_time = res.log.back().wall_time;
        r.updates = static_cast<double>(res.log.back().updates);
        r.env_steps = static_cast<double>(res.log.back().env_steps);
      }
      r.best_success = res.best.success;
      setup.to_policy(res.best_actor, training_record(f, res, trainer.env_steps())).save(runs / (name + ".policy.json"));
      write_file_atomically(result, to_json(r, identity).dump(1) + "\n");
      std::filesystem::remove(ckpt);
      records.push_back(std::move(r));
      std::cerr << name << ": " << (records.back().reached ? "reached the threshold" : "did not reach the threshold")
                << ", best success " << records.back().best_success << "\n";
    }
    if (interrupted) break;
  }

  // Curves and summary over every run finished so far.
  nlohmann::json meta = {{"command", command_line()},
                         {"version", saunter_version()},
                         {"seed", a.first_seed},
                         {"parameters", {{"presets", a.presets}, {"seeds", a.seeds}, {"threshold", a.threshold},
                                         {"full_budget", a.full_budget}, {"training", a.flags.describe()}}}};
  {
    const auto path = dir / "curves.csv";
    CsvWriter csv(path, {"preset", "seed", "wall_time", "updates", "env_steps", "success_rate", "walked_rate",
                         "converged_rate", "mean_return", "fall_rate", "param_sigma"});
    for (const auto& r : records)
      for (const auto& row : r.curve) {
        csv << r.preset << static_cast<long>(r.seed) << row.wall_time << row.updates << row.env_steps << row.score.success
            << row.score.walked << row.score.converged << row.mean_return << row.fall_rate << row.param_sigma;
        csv.end_row();
      }
    csv.commit();
    write_metadata_beside(path, meta);
  }
  {
    const auto path = dir / "summary.csv";
    CsvWriter csv(path, {"preset", "seed", "reached", "time_to_threshold", "updates_to_threshold", "steps_to_threshold",
                         "final_success", "best_success", "wall_time", "updates", "env_steps", "paper_hours"});
    for (const auto& r : records) {
      csv << r.preset << static_cast<long>(r.seed) << (r.reached ? 1L : 0L) << r.time_to_threshold << r.updates_to_threshold
          << r.steps_to_threshold << r.final_success << r.best_success << r.wall_time << r.updates << r.env_steps
          << paper_hours(r.preset);
      csv.end_row();
    }
    csv.commit();
    write_metadata_beside(path, meta);
  }
  std::cout << "preset   runs reached  median time [s]  median updates  median steps  median best  paper [h]\n";
  for (const std::string& preset : a.presets) {
    std::vector<double> t, u, s, b;
    int n = 0, reached = 0;
    for (const auto& r : records)
      if (r.preset == preset) {
        ++n;
        reached += r.reached ? 1 : 0;
        // Runs that never reached it count as the whole budget spent (a lower bound on their time).
        t.push_back(r.reached ? r.time_to_threshold : INFINITY);
        u.push_back(r.reached ? r.updates_to_threshold : INFINITY);
        s.push_back(r.reached ? r.steps_to_threshold : INFINITY);
        b.push_back(r.best_success);
      }
    auto med_inf = [](const std::vector<double>& v) { return median(v, false); };
    std::cout << std::left << std::setw(9) << preset << std::setw(5) << n << std::setw(9) << reached << std::fixed
              << std::setprecision(1) << std::setw(17) << med_inf(t) << std::setprecision(0) << std::setw(16) << med_inf(u)
              << std::setw(14) << med_inf(s) << std::setprecision(3) << std::setw(13) << median(b) << std::setprecision(1)
              << paper_hours(preset) << "\n";
  }
  std::cout << "wrote " << (dir / "summary.csv").string() << " and " << (dir / "curves.csv").string() << "\n";
  if (interrupted) {
    std::cerr << "saunter: interrupted; rerun the same command to resume (finished runs are kept)\n";
    return kExitInterrupted;
  }
  return 0;
}

}  // namespace

Action add_learning_study(CLI::App& app) {
  auto a = std::make_shared<StudyArgs>();
  a->flags.add_to(app);
  app.remove_option(app.get_option("--algo"));
  app.remove_option(app.get_option("--actors"));
  app.remove_option(app.get_option("--seed"));
  app.remove_option(app.get_option("--stop-at"));
  app.remove_option(app.get_option("--lockstep"));
  app.add_option("--presets", a->presets, "noise allocations: ddpg, apex-2, apex-4, apex-6 or custom lists")
      ->delimiter(' ')
      ->capture_default_str();
  app.add_option("--seeds", a->seeds, "seeds per preset")->capture_default_str();
  app.add_option("--first-seed", a->first_seed, "seeds are first-seed, first-seed + 1, ...")->capture_default_str();
  app.add_option("--threshold", a->threshold, "success rate that counts as learned")->capture_default_str();
  app.add_flag("--full-budget", a->full_budget, "keep training after the threshold (final success over the whole budget)");
  app.add_option("--out", a->out, "output directory (summary.csv, curves.csv, runs/)")->capture_default_str();
  return [a] { return run_study(*a); };
}

}  // namespace saunter::cli
