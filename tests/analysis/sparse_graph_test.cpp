// The SuiteSparse layer of the cell mappings: a solve against a direct computation, and a singular
// system reported as a numerical failure (a status of the job), not as an internal error.
#include <gtest/gtest.h>

#include "../../analysis/src/detail/sparse_graph.hpp"
#include "saunter/util/numerical_failure.hpp"

namespace saunter::analysis::detail {
namespace {

TEST(SparseLuSolve, SolvesTwoRightHandSides) {
  // A = [[2, 1], [1, 3]]; B columns (3, 5) and (1, 0): X = A^-1 B.
  Triplets a;
  a.n = 2;
  a.row = {0, 0, 1, 1};
  a.col = {0, 1, 0, 1};
  a.val = {2, 1, 1, 3};
  const std::vector<double> x = sparse_lu_solve(a, {3, 5, 1, 0}, 2);
  ASSERT_EQ(x.size(), 4u);
  EXPECT_NEAR(x[0], 0.8, 1e-14);
  EXPECT_NEAR(x[1], 1.4, 1e-14);
  EXPECT_NEAR(x[2], 0.6, 1e-14);
  EXPECT_NEAR(x[3], -0.2, 1e-14);
}

TEST(SparseLuSolve, ASingularSystemIsANumericalFailure) {
  Triplets a;
  a.n = 2;
  a.row = {0, 0, 1, 1};
  a.col = {0, 1, 0, 1};
  a.val = {1, 2, 2, 4};
  EXPECT_THROW(sparse_lu_solve(a, {1, 1}, 1), NumericalFailure);
}

}  // namespace
}  // namespace saunter::analysis::detail
