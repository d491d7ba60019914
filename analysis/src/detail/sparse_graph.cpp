#include "sparse_graph.hpp"

#include <algorithm>
#include <cstddef>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>

#include <cs.h>
#include <umfpack.h>

#include "saunter/util/numerical_failure.hpp"

namespace saunter::analysis::detail {

namespace {

struct CsFree {
  void operator()(cs_dl* a) const { cs_dl_spfree(a); }
  void operator()(cs_dld* d) const { cs_dl_dfree(d); }
};
using CsMatrix = std::unique_ptr<cs_dl, CsFree>;
using CsDm = std::unique_ptr<cs_dld, CsFree>;

// Compressed-column matrix from triplets (duplicates summed).
CsMatrix compress(long n, const std::vector<long>& row, const std::vector<long>& col, const std::vector<double>* val) {
  CsMatrix t(cs_dl_spalloc(n, n, static_cast<cs_long_t>(std::max<std::size_t>(1, row.size())), 1, 1));
  if (!t) throw std::runtime_error("CSparse: out of memory");
  for (std::size_t k = 0; k < row.size(); ++k)
    if (!cs_dl_entry(t.get(), row[k], col[k], val ? (*val)[k] : 1.0)) throw std::runtime_error("CSparse: out of memory");
  CsMatrix c(cs_dl_compress(t.get()));
  if (!c || !cs_dl_dupl(c.get())) throw std::runtime_error("CSparse: out of memory");
  // UMFPACK wants the row indices of each column sorted: transposing twice sorts them.
  CsMatrix ct(cs_dl_transpose(c.get(), 1));
  if (!ct) throw std::runtime_error("CSparse: out of memory");
  CsMatrix s(cs_dl_transpose(ct.get(), 1));
  if (!s) throw std::runtime_error("CSparse: out of memory");
  return s;
}

}  // namespace

Components strongly_connected_components(const DirectedGraph& g) {
  // Column j of A holds the successors of node j (A(i, j) != 0 for an edge j -> i).
  std::vector<long> row, col;
  row.reserve(g.succ.size());
  col.reserve(g.succ.size());
  for (long j = 0; j < g.n; ++j)
    for (long k = g.ptr[static_cast<std::size_t>(j)]; k < g.ptr[static_cast<std::size_t>(j) + 1]; ++k) {
      row.push_back(g.succ[static_cast<std::size_t>(k)]);
      col.push_back(j);
    }
  const CsMatrix a = compress(g.n, row, col, nullptr);
  const CsDm d(cs_dl_scc(a.get()));
  if (!d) throw std::runtime_error("CSparse cs_dl_scc failed (out of memory)");
  Components c;
  c.count = d->nb;
  c.component.assign(static_cast<std::size_t>(g.n), -1);
  for (cs_long_t b = 0; b < d->nb; ++b)
    for (cs_long_t k = d->r[b]; k < d->r[b + 1]; ++k) c.component[static_cast<std::size_t>(d->p[k])] = b;
  return c;
}

struct SparseLu::Impl {
  CsMatrix a;
  void* numeric = nullptr;
  double control[UMFPACK_CONTROL];
  ~Impl() {
    if (numeric) umfpack_dl_free_numeric(&numeric);
  }
};

SparseLu::SparseLu(const Triplets& t) : n_(t.n), impl_(std::make_unique<Impl>()) {
  if (n_ == 0) return;
  impl_->a = compress(n_, t.row, t.col, &t.val);
  const cs_dl* a = impl_->a.get();
  double info[UMFPACK_INFO];
  umfpack_dl_defaults(impl_->control);
  void* symbolic = nullptr;
  long st = umfpack_dl_symbolic(n_, n_, a->p, a->i, a->x, &symbolic, impl_->control, info);
  if (st == UMFPACK_ERROR_out_of_memory) throw std::bad_alloc();
  if (st != UMFPACK_OK) throw NumericalFailure("UMFPACK symbolic factorisation failed (status " + std::to_string(st) + ")");
  st = umfpack_dl_numeric(a->p, a->i, a->x, symbolic, &impl_->numeric, impl_->control, info);
  umfpack_dl_free_symbolic(&symbolic);
  if (st != UMFPACK_OK) {
    if (st == UMFPACK_ERROR_out_of_memory) throw std::bad_alloc();
    throw NumericalFailure(st == UMFPACK_WARNING_singular_matrix
                               ? std::string("the absorption system is singular (UMFPACK numeric factorisation)")
                               : "UMFPACK numeric factorisation failed (status " + std::to_string(st) + ")");
  }
  factor_nnz_ = static_cast<long>(info[UMFPACK_LNZ] + info[UMFPACK_UNZ]);
}

SparseLu::~SparseLu() = default;

std::vector<double> SparseLu::solve_(int sys, const std::vector<double>& b) const {
  if (static_cast<long>(b.size()) != n_) throw std::logic_error("SparseLu: right-hand side size");
  std::vector<double> x(b.size(), 0.0);
  if (n_ == 0) return x;
  const cs_dl* a = impl_->a.get();
  double info[UMFPACK_INFO];
  const long st = umfpack_dl_solve(sys, a->p, a->i, a->x, x.data(), b.data(), impl_->numeric, impl_->control, info);
  if (st != UMFPACK_OK) throw NumericalFailure("UMFPACK solve failed (status " + std::to_string(st) + ")");
  return x;
}

std::vector<double> SparseLu::solve(const std::vector<double>& b) const { return solve_(UMFPACK_A, b); }
std::vector<double> SparseLu::solve_transpose(const std::vector<double>& b) const { return solve_(UMFPACK_At, b); }

std::vector<double> sparse_lu_solve(const Triplets& t, const std::vector<double>& b, int m) {
  const long n = t.n;
  if (static_cast<long>(b.size()) != n * m) throw std::logic_error("sparse_lu_solve: right-hand side size");
  std::vector<double> x(b.size(), 0.0);
  if (n == 0) return x;
  const SparseLu lu(t);
  std::vector<double> bk(static_cast<std::size_t>(n));
  for (int k = 0; k < m; ++k) {
    const auto off = static_cast<std::ptrdiff_t>(k) * n;
    std::copy(b.begin() + off, b.begin() + off + n, bk.begin());
    const std::vector<double> xk = lu.solve(bk);
    std::copy(xk.begin(), xk.end(), x.begin() + off);
  }
  return x;
}

}  // namespace saunter::analysis::detail
