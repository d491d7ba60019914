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

namespace saunter::analysis::detail {
namespace {

TEST(SparseLu, OneFactorisationServesManySolvesWithAAndItsTranspose) {
  // A = [[4, 1, 0], [2, 5, 1], [0, 3, 6]] (unsymmetric), with a duplicate entry summed.
  Triplets a;
  a.n = 3;
  a.row = {0, 0, 1, 1, 1, 2, 2, 2};
  a.col = {0, 1, 0, 1, 2, 1, 2, 2};
  a.val = {4, 1, 2, 5, 1, 3, 2, 4};
  const SparseLu lu(a);
  EXPECT_EQ(lu.n(), 3);
  EXPECT_GE(lu.factor_nonzeros(), 7);
  const double A[3][3] = {{4, 1, 0}, {2, 5, 1}, {0, 3, 6}};
  for (const std::vector<double>& b : {std::vector<double>{1, 2, 3}, std::vector<double>{-1, 0, 4}}) {
    const std::vector<double> x = lu.solve(b), y = lu.solve_transpose(b);
    for (int i = 0; i < 3; ++i) {
      double ax = 0, aty = 0;
      for (int j = 0; j < 3; ++j) ax += A[i][j] * x[static_cast<std::size_t>(j)], aty += A[j][i] * y[static_cast<std::size_t>(j)];
      EXPECT_NEAR(ax, b[static_cast<std::size_t>(i)], 1e-14);
      EXPECT_NEAR(aty, b[static_cast<std::size_t>(i)], 1e-14);
    }
  }
  EXPECT_THROW(lu.solve({1, 2}), std::logic_error);
}

TEST(SparseLu, ASingularMatrixIsANumericalFailure) {
  Triplets a;
  a.n = 2;
  a.row = {0, 0, 1, 1};
  a.col = {0, 1, 0, 1};
  a.val = {1, 2, 2, 4};
  EXPECT_THROW(SparseLu{a}, NumericalFailure);
}

}  // namespace
}  // namespace saunter::analysis::detail
