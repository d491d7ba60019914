#pragma once
/// Exact first derivatives of a model's scalar-generic kernels by forward-mode automatic
/// differentiation (Eigen's AutoDiffScalar with a fixed-size derivative vector: no allocation).
#include <cmath>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

namespace saunter::model_detail {

template <int K>
using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, K, 1>>;

/// The vector field f(x, u, slope) of a model with its Jacobians: A = df/dx (N x N), fu = df/du,
/// fs = df/dslope. `ss`, `cs` are sin and cos of the slope.
template <class Model, class XV, class FV, class AM, class PV>
void vector_field_jacobian(const Model& m, const XV& x, double u, double ss, double cs, FV& f, AM& A, PV& fu,
                           PV& fs) {
  constexpr int N = Model::kStateDim;
  using D = Dual<N + 2>;
  Eigen::Matrix<D, N, 1> xd, fd;
  for (int i = 0; i < N; ++i) xd[i] = D(x[i], N + 2, i);
  const D ud(u, N + 2, N);
  D sd(ss, N + 2, N + 1), cd(cs, N + 2, N + 1);
  sd.derivatives()[N + 1] = cs;   // d sin(slope) / d slope
  cd.derivatives()[N + 1] = -ss;  // d cos(slope) / d slope
  m.rhs(xd, ud, sd, cd, fd);
  for (int i = 0; i < N; ++i) {
    f[i] = fd[i].value();
    for (int j = 0; j < N; ++j) A(i, j) = fd[i].derivatives()[j];
    fu[i] = fd[i].derivatives()[N];
    fs[i] = fd[i].derivatives()[N + 1];
  }
}

/// Jacobian (rows: outputs) of y = g(x) for a kernel g(x, y) with NI inputs and NO outputs.
template <int NI, int NO, class Kernel, class XV, class JM>
void kernel_jacobian(const Kernel& g, const XV& x, JM& J) {
  using D = Dual<NI>;
  Eigen::Matrix<D, NI, 1> xd;
  Eigen::Matrix<D, NO, 1> yd;
  for (int i = 0; i < NI; ++i) xd[i] = D(x[i], NI, i);
  g(xd, yd);
  J.resize(NO, NI);
  for (int i = 0; i < NO; ++i)
    for (int j = 0; j < NI; ++j) J(i, j) = yd[i].derivatives()[j];
}

}  // namespace saunter::model_detail
