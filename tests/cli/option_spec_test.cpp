// Each job's one description of its options (app::OptionSpec) against the CLI made from it: every
// option has its flag with the description's help, default and requiredness, and the subcommand
// has no flag the description does not name (but --help, --json and the run's --threads/--resume).
// And every range of every description is enforced: a value just outside it is an OptionError on
// that option's field, from the job's validate(), before anything runs.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "commands.hpp"
#include "option_flags.hpp"
#include "saunter/app/basin_job.hpp"
#include "saunter/app/basin_sweep_job.hpp"
#include "saunter/app/bifurcation_job.hpp"
#include "saunter/app/compare_job.hpp"
#include "saunter/app/continue_job.hpp"
#include "saunter/app/design_map_job.hpp"
#include "saunter/app/evaluate_job.hpp"
#include "saunter/app/fixed_point_job.hpp"
#include "saunter/app/learning_study_job.hpp"
#include "saunter/app/models_job.hpp"
#include "saunter/app/plot_job.hpp"
#include "saunter/app/simulate_job.hpp"
#include "saunter/app/study_job.hpp"
#include "saunter/app/train_job.hpp"

namespace saunter {
namespace {

const CLI::App& subcommand(const std::string& name) {
  static CLI::App app{"saunter"};
  static const auto commands = cli::add_commands(app);
  for (const auto& [sub, cmd] : commands)
    if (sub->get_name() == name) return *sub;
  throw std::logic_error("no subcommand " + name);
}

template <class O>
void expect_cli_matches(const std::string& command, const app::OptionSpec<O>& spec) {
  SCOPED_TRACE(command);
  const CLI::App& sub = subcommand(command);
  const O defaults{};
  std::set<std::string> described;
  const auto label_of = [](const app::OptionField<O>& g) { return g.cli_label(); };
  for (const auto& f : spec.fields()) {
    if (!f.cli) continue;
    const std::string flag = f.flag();
    described.insert(flag);
    const CLI::Option* opt = sub.get_option_no_throw(flag);
    ASSERT_NE(opt, nullptr) << flag;
    EXPECT_EQ(opt->get_description(), spec.named(f.described(), label_of)) << flag;
    const char sep = f.repeated && f.split ? f.split : ',';  // a list shown as the flag takes it
    std::visit([&](const auto& a) { EXPECT_EQ(opt->get_default_str(), cli::detail::default_text(a.get(defaults), sep)) << flag; },
               f.access);
    EXPECT_EQ(opt->get_required(), f.required) << flag;
    for (const auto& alias : f.aliases) EXPECT_NE(sub.get_option_no_throw(app::flag_for(alias)), nullptr) << alias;
  }
  for (const CLI::Option* opt : sub.get_options()) {
    const std::string name = opt->get_name();
    if (name == "--help" || name == "--json" || name == "--threads" || name == "--resume") {
      // The front end's own, or the run's (app::run_options_spec), unless the job describes it.
      continue;
    }
    EXPECT_TRUE(described.count(name)) << command << " has " << name << ", which its description does not name";
  }
}

TEST(OptionSpec, EveryCommandsFlagsAreItsDescription) {
  expect_cli_matches("simulate", app::simulate_options_spec());
  expect_cli_matches("models", app::models_options_spec());
  expect_cli_matches("fixed-point", app::fixed_point_options_spec());
  expect_cli_matches("continue", app::continue_options_spec());
  expect_cli_matches("design-map", app::design_map_options_spec());
  expect_cli_matches("bifurcation", app::bifurcation_options_spec());
  expect_cli_matches("basin", app::basin_options_spec());
  expect_cli_matches("basin-sweep", app::basin_sweep_options_spec());
  expect_cli_matches("compare", app::compare_options_spec());
  expect_cli_matches("evaluate", app::evaluate_options_spec());
  expect_cli_matches("train", app::train_options_spec());
  expect_cli_matches("learning-study", app::learning_study_options_spec());
  expect_cli_matches("plot", app::plot_options_spec());
  expect_cli_matches("study", app::study_options_spec());
}

// A value just outside the bounds (the bound itself for an open one), for the option's type.
template <class T>
bool set_outside(T& v, const app::OptionBounds& b, bool low) {
  if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
    if (low && b.min) {
      if (std::is_unsigned_v<T> && *b.min <= 0) return false;  // nothing below
      v = static_cast<T>(b.min_open ? *b.min : (std::is_integral_v<T> ? *b.min - 1 : *b.min - 1e-3 * (1 + std::abs(*b.min))));
      return true;
    }
    if (!low && b.max) {
      v = static_cast<T>(b.max_open ? *b.max : (std::is_integral_v<T> ? *b.max + 1 : *b.max + 1e-3 * (1 + std::abs(*b.max))));
      return true;
    }
    return false;
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!low || b.choices.empty()) return false;
    v = "no-such-choice";
    return true;
  } else if constexpr (requires { v.emplace(); }) {
    typename T::value_type x{};
    if (!set_outside(x, b, low)) return false;
    v = x;
    return true;
  } else if constexpr (requires { v.push_back(typename T::value_type{}); }) {
    typename T::value_type x{};
    if (!set_outside(x, b, low)) return false;
    v = T{x};
    return true;
  } else {
    return false;
  }
}

template <class O>
int expect_ranges_enforced(const std::string& job, const app::OptionSpec<O>& spec, const O& valid) {
  SCOPED_TRACE(job);
  EXPECT_NO_THROW(valid.validate());
  int checked = 0;
  for (const auto& f : spec.fields()) {
    if (f.bounds.empty()) continue;
    for (bool low : {true, false}) {
      std::visit(
          [&](const auto& a) {
            using T = typename std::remove_cvref_t<decltype(a)>::value_type;
            O o = valid;
            T v = a.get(o);
            if (!set_outside(v, f.bounds, low)) return;
            a.set(o, v);
            ++checked;
            try {
              o.validate();
              ADD_FAILURE() << f.name << (low ? " below its range" : " above its range") << " was accepted";
            } catch (const OptionError& e) {
              EXPECT_EQ(e.field(), f.field()) << f.name << ": " << e.what();
            }
          },
          f.access);
    }
  }
  return checked;
}

TEST(OptionSpec, EveryRangeIsEnforcedByTheJobsValidate) {
  int checked = 0;
  checked += expect_ranges_enforced("simulate", app::simulate_options_spec(), app::SimulateOptions{});
  app::FixedPointOptions fp;
  fp.slope = 0.078;
  checked += expect_ranges_enforced("fixed-point", app::fixed_point_options_spec(), fp);
  checked += expect_ranges_enforced("continue", app::continue_options_spec(), app::ContinueOptions{});
  checked += expect_ranges_enforced("design-map", app::design_map_options_spec(), app::DesignMapOptions{});
  checked += expect_ranges_enforced("bifurcation", app::bifurcation_options_spec(), app::BifurcationOptions{});
  checked += expect_ranges_enforced("basin", app::basin_options_spec(), app::BasinOptions{});
  app::BasinSweepJobOptions sw;
  sw.slope_min = 0.07;
  sw.slope_max = 0.08;
  sw.slope_count = 3;
  checked += expect_ranges_enforced("basin-sweep", app::basin_sweep_options_spec(), sw);
  checked += expect_ranges_enforced("compare", app::compare_options_spec(), app::CompareOptions{});
  app::EvaluateOptions ev;
  ev.controller = "passive";
  checked += expect_ranges_enforced("evaluate", app::evaluate_options_spec(), ev);
  checked += expect_ranges_enforced("train", app::train_options_spec(), app::TrainOptions{});
  checked += expect_ranges_enforced("learning-study", app::learning_study_options_spec(), app::LearningStudyOptions{});
  // So that the test cannot pass by checking nothing: the descriptions state ranges.
  EXPECT_GE(checked, 15);
}

TEST(OptionSpec, HelpNamesOtherOptionsAsEachFrontEndDoes) {
  const auto& spec = app::bifurcation_options_spec();
  const auto* f = spec.find("transient");
  ASSERT_NE(f, nullptr);
  EXPECT_NE(spec.named(f->help, [](const auto& g) { return g.flag(); }).find("--transient-max"), std::string::npos);
  EXPECT_NE(spec.named(f->help, [](const auto& g) { return g.name; }).find("up to transient_max"), std::string::npos);
  // Braces that name no option stay as they are.
  const auto* tol = app::simulate_options_spec().find("convergence_tol");
  ASSERT_NE(tol, nullptr);
  EXPECT_NE(app::simulate_options_spec().named(tol->help, [](const auto& g) { return g.flag(); }).find("s_{k+1}"),
            std::string::npos);
}

TEST(OptionSpec, ARangeIsShownInTheHelpAndRefusedInItsWords) {
  app::OptionBounds b;
  b.min = 0;
  b.max = 64;
  b.note = "0: automatic";
  EXPECT_EQ(b.refusal(), "must be in [0, 64] (0: automatic)");
  const auto* pixel = app::basin_options_spec().find("pixel");
  ASSERT_NE(pixel, nullptr);
  EXPECT_NE(pixel->described().find("(in [0, 64]; 0: automatic"), std::string::npos) << pixel->described();
  app::BasinOptions o;
  o.pixel = 65;
  try {
    o.validate();
    FAIL() << "pixel 65 accepted";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "pixel");
    EXPECT_EQ(e.value(), "65");
  }
  app::SimulateOptions s;
  s.dt = INFINITY;
  EXPECT_THROW(s.validate(), OptionError);  // no quantity is infinite
}

// Python's own default of an option (train's budget) is Python's alone: the struct's default, the
// CLI's flag and the specs that include the same options keep theirs.
TEST(OptionSpec, APythonDefaultIsPythonsAlone) {
  const app::OptionField<app::TrainOptions>* budget = app::train_options_spec().find("budget");
  ASSERT_NE(budget, nullptr);
  ASSERT_TRUE(budget->python_default);
  app::TrainOptions python;
  budget->python_default(python);
  EXPECT_EQ(python.training.budget, "1m");
  EXPECT_EQ(app::TrainOptions{}.training.budget, "10m");
  EXPECT_EQ(subcommand("train").get_option("--budget")->get_default_str(), "10m");
  const auto* study_budget = app::learning_study_options_spec().find("budget");
  ASSERT_NE(study_budget, nullptr);
  EXPECT_FALSE(study_budget->python_default);

  struct X {
    std::string text = "a";
    int n = 1;
  };
  app::OptionSpec<X> spec;
  spec.add("text", &X::text, "a text");
  spec.add("n", &X::n, "a count");
  spec.at("n").default_in_python(7);
  X x;
  spec.find("n")->python_default(x);
  EXPECT_EQ(x.n, 7);
  EXPECT_EQ(x.text, "a");
  EXPECT_THROW(spec.at("n").default_in_python(std::string("seven")), std::logic_error);  // not of the option's type
}

}  // namespace
}  // namespace saunter
