// ModelSpec: the model a job walks, as the user names it (--model, --params).
#include "saunter/app/model_spec.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace saunter::app {
namespace {

TEST(ModelSpec, WithoutANameWalksTheFilesModelAndANamedModelMustBeTheFiles) {
  ModelSpec spec;
  EXPECT_EQ(spec.make()->name(), "arc-foot");
  spec.params = (test::source_dir() / "data/models/compass_gait.toml").string();
  EXPECT_EQ(spec.make()->name(), "compass-gait");
  spec.model = "compass-gait";
  EXPECT_EQ(spec.make()->name(), "compass-gait");
  spec.model = "arc-foot";  // the compass gait's file under the arc-foot's name: refused, not substituted
  EXPECT_THROW(spec.make(), std::invalid_argument);
}

}  // namespace
}  // namespace saunter::app
