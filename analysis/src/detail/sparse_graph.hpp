#pragma once
// The SuiteSparse calls of the cell mappings, behind plain C++ types (cs.h defines macros such as
// `cs`, so it is included in one source file only).
#include <memory>
#include <vector>

namespace saunter::analysis::detail {

/// A directed graph on nodes 0..n-1 in compressed form: the successors of node i are
/// succ[ptr[i]] .. succ[ptr[i+1]-1].
struct DirectedGraph {
  long n = 0;
  std::vector<long> ptr, succ;
};

/// Strongly connected components (CSparse cs_dl_scc): component[i] for every node, and the count.
struct Components {
  std::vector<long> component;
  long count = 0;
};
Components strongly_connected_components(const DirectedGraph& g);

/// A sparse square matrix as triplets; duplicates are summed.
struct Triplets {
  long n = 0;
  std::vector<long> row, col;
  std::vector<double> val;
};

/// Solves A X = B with UMFPACK (one factorisation, m right-hand sides stored column after column in
/// B, n values each). Throws NumericalFailure if A is singular or UMFPACK fails, std::bad_alloc
/// if it runs out of memory.
std::vector<double> sparse_lu_solve(const Triplets& a, const std::vector<double>& b, int m);

/// One UMFPACK factorisation of a square sparse matrix A, kept for many solves with A or its
/// transpose (the Markov chains' expected times and their inverse iterations). Not copyable; solves
/// do not modify it, but UMFPACK's solve is not promised to be reentrant, so use it from one thread.
class SparseLu {
 public:
  /// Factorises A (triplets, duplicates summed). Throws NumericalFailure if A is singular or
  /// UMFPACK fails, std::bad_alloc if it runs out of memory.
  explicit SparseLu(const Triplets& a);
  ~SparseLu();
  SparseLu(const SparseLu&) = delete;
  SparseLu& operator=(const SparseLu&) = delete;

  long n() const { return n_; }
  /// x with A x = b (n values each).
  std::vector<double> solve(const std::vector<double>& b) const;
  /// x with A^T x = b.
  std::vector<double> solve_transpose(const std::vector<double>& b) const;
  /// Nonzeros of the factors L and U (UMFPACK's count, diagonal included): the fill, for reports.
  long factor_nonzeros() const { return factor_nnz_; }

 private:
  struct Impl;
  std::vector<double> solve_(int sys, const std::vector<double>& b) const;
  long n_ = 0;
  long factor_nnz_ = 0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace saunter::analysis::detail
