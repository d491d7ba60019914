#include "saunter/model/parameter_direction.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

namespace saunter {
namespace {

TEST(ParameterDirection, ParsesOneNameOrARelation) {
  const auto one = ParameterDirection::parse("r");
  ASSERT_EQ(one.weights.size(), 1u);
  EXPECT_EQ(one.name(), "r");
  EXPECT_EQ(one.weights[0].second, 1.0);
  const auto rel = ParameterDirection::parse(" r , l2:-1, l1 : -1");
  ASSERT_EQ(rel.weights.size(), 3u);
  EXPECT_EQ(rel.weights[1], (std::pair<std::string, double>{"l2", -1.0}));
  EXPECT_EQ(rel.weights[2], (std::pair<std::string, double>{"l1", -1.0}));
  EXPECT_EQ(rel.str(), "r,l2:-1,l1:-1");
  EXPECT_EQ(ParameterDirection::parse(rel.str()).weights, rel.weights);
}

std::string error_of(const std::string& text) {
  try {
    (void)ParameterDirection::parse(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ParameterDirection, RefusesRepeatsBadWeightsAndEmptyNames) {
  EXPECT_NE(error_of("r,l2:-1,r:2").find("names r twice"), std::string::npos) << error_of("r,l2:-1,r:2");
  EXPECT_NE(error_of("r,l2:x").find("weight of l2"), std::string::npos);
  EXPECT_NE(error_of("r,l2:inf").find("weight of l2"), std::string::npos);
  EXPECT_NE(error_of("").find("empty"), std::string::npos);
  EXPECT_NE(error_of("r,,l2").find("empty"), std::string::npos);
  EXPECT_NE(error_of("r:2").find("weight is 1"), std::string::npos);
  EXPECT_NO_THROW(ParameterDirection::parse("r").check_names({"r", "m1"}, "arc-foot"));
  EXPECT_THROW(ParameterDirection::parse("m3").check_names({"r", "m1"}, "arc-foot"), std::invalid_argument);
}

}  // namespace
}  // namespace saunter
