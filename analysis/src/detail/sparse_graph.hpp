#pragma once
// The SuiteSparse calls of the cell mappings, behind plain C++ types (cs.h defines macros such as
// `cs`, so it is included in one source file only).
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

}  // namespace saunter::analysis::detail
