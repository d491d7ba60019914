// The learning jobs' CSVs (app::learning_curve_table, LearningStudyResult::summary_table and
// curves_table): what train and learning-study write is the tables' CSV, with the columns they
// always had.
#include <gtest/gtest.h>

#include "saunter/app/learning_study_job.hpp"
#include "saunter/app/train_job.hpp"
#include "test_support.hpp"

namespace saunter::app {
namespace {

// A tiny training budget: two evaluations of a few cases.
TrainingSpec tiny_training() {
  TrainingSpec t;
  t.budget = "200-updates";
  t.trainer.warmup = 100;
  t.trainer.eval_every = 100;
  t.eval.slopes = 2;
  t.eval.per_slope = 1;
  t.eval_threads = 2;
  return t;
}

TEST(LearningTables, TrainWritesTheCurveTable) {
  const test::TempDir dir("saunter_curve_table_");
  TrainOptions o;
  o.training = tiny_training();
  o.out = (dir.path() / "p.json").string();
  o.log = (dir.path() / "curve.csv").string();
  const TrainResult r = run_train(o, RunContext{});
  r.write();
  const ResultTable t = learning_curve_table(r.result.log);
  t.write_csv(dir.path() / "table.csv");
  EXPECT_EQ(test::file_text(dir.path() / "curve.csv"), test::file_text(dir.path() / "table.csv"));
  const auto c = test::read_csv(dir.path() / "curve.csv");
  EXPECT_EQ(c.header, (std::vector<std::string>{"wall_time", "env_steps", "updates", "episodes", "mean_return",
                                                "fall_rate", "success_rate", "walked_rate", "converged_rate",
                                                "critic_loss", "mean_q", "actor_grad_norm", "critic_grad_norm",
                                                "mean_abs_td", "param_sigma"}));
  ASSERT_EQ(c.rows.size(), 2u);
  EXPECT_EQ(c.text(1, "updates"), "200");
}

TEST(LearningTables, LearningStudyWritesItsSummaryAndCurvesTables) {
  const test::TempDir dir("saunter_study_tables_");
  LearningStudyOptions o;
  o.training = tiny_training();
  o.presets = {"ddpg"};
  o.seeds = 2;
  o.threshold = 0.01;  // reached at once: the threshold columns are filled
  o.out = (dir.path() / "ls").string();
  const LearningStudyResult r = run_learning_study(o, RunContext{});
  ASSERT_TRUE(r.complete());
  r.write();
  r.summary_table().write_csv(dir.path() / "summary.csv");
  r.curves_table().write_csv(dir.path() / "curves.csv");
  EXPECT_EQ(test::file_text(dir.path() / "ls" / "summary.csv"), test::file_text(dir.path() / "summary.csv"));
  EXPECT_EQ(test::file_text(dir.path() / "ls" / "curves.csv"), test::file_text(dir.path() / "curves.csv"));
  const auto s = test::read_csv(dir.path() / "ls" / "summary.csv");
  EXPECT_EQ(s.header, (std::vector<std::string>{"preset", "seed", "reached", "time_to_threshold",
                                                "updates_to_threshold", "steps_to_threshold",
                                                "best_validation_success", "best_evaluation_success",
                                                "final_validation_success", "final_evaluation_success", "wall_time",
                                                "updates", "env_steps", "paper_hours"}));
  ASSERT_EQ(s.rows.size(), 2u);
  EXPECT_EQ(s.text(1, "seed"), "2");
  EXPECT_EQ(s.text(0, "reached"), "1");  // whole numbers, as they always were
  EXPECT_EQ(s.num(0, "updates_to_threshold"), r.runs[0].updates_to_threshold);
  EXPECT_EQ(s.text(0, "updates_to_threshold").find('.'), std::string::npos);
  const auto c = test::read_csv(dir.path() / "ls" / "curves.csv");
  EXPECT_EQ(c.header, (std::vector<std::string>{"preset", "seed", "wall_time", "updates", "env_steps", "success_rate",
                                                "walked_rate", "converged_rate", "mean_return", "fall_rate",
                                                "param_sigma", "critic_loss", "mean_q", "actor_grad_norm",
                                                "critic_grad_norm", "mean_abs_td"}));
  EXPECT_EQ(c.rows.size(), r.runs[0].curve.size() + r.runs[1].curve.size());
}

}  // namespace
}  // namespace saunter::app
