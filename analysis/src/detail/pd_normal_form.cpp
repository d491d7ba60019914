#include "pd_normal_form.hpp"

#include <cmath>
#include <complex>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

namespace saunter::analysis::detail {

namespace {

// The real eigenvector of M for its eigenvalue nearest -1, unit length; nothing if that one is complex.
std::optional<Eigen::VectorXd> eigenvector_at_minus_one(const Eigen::MatrixXd& M) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(M);
  if (es.info() != Eigen::Success) return std::nullopt;
  Eigen::Index best = 0;
  for (Eigen::Index i = 1; i < M.rows(); ++i)
    if (std::abs(es.eigenvalues()[i] + 1.0) < std::abs(es.eigenvalues()[best] + 1.0)) best = i;
  if (std::abs(es.eigenvalues()[best].imag()) > 1e-9) return std::nullopt;
  // The eigenvector of a real eigenvalue is real up to a complex factor: take its larger part.
  const Eigen::VectorXcd v = es.eigenvectors().col(best);
  Eigen::VectorXd re = v.real(), im = v.imag();
  Eigen::VectorXd u = re.norm() >= im.norm() ? re : im;
  if (!(u.norm() > 0)) return std::nullopt;
  return Eigen::VectorXd(u.normalized());
}

}  // namespace

std::optional<PdNormalForm> pd_normal_form(const Eigen::MatrixXd& J, const Eigen::VectorXd& x, const JacobianAt& jacobian_at,
                                           double h) {
  const Eigen::Index n = J.rows();
  const auto q = eigenvector_at_minus_one(J);
  const auto p0 = eigenvector_at_minus_one(J.transpose());
  if (!q || !p0) return std::nullopt;
  const double pq = p0->dot(*q);
  // A double -1 (Jordan block) makes the left and right eigenvectors orthogonal: no normal form.
  if (!(std::abs(pq) > 1e-6)) return std::nullopt;
  const Eigen::VectorXd p = *p0 / pq;
  const auto Jp = jacobian_at(x + h * *q), Jm = jacobian_at(x - h * *q);
  if (!Jp || !Jm) return std::nullopt;
  const Eigen::MatrixXd dJ = (*Jp - *Jm) / (2.0 * h), d2J = (*Jp - 2.0 * J + *Jm) / (h * h);
  const Eigen::VectorXd Bqq = dJ * *q, Cqqq = d2J * *q;
  const Eigen::MatrixXd IJ = Eigen::MatrixXd::Identity(n, n) - J;
  // A multiplier at +1 beside the -1 (fold-flip): (I - J) has no inverse.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(IJ, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const auto& sv = svd.singularValues();
  if (!(sv[n - 1] > 1e-10 * sv[0])) return std::nullopt;
  const Eigen::VectorXd w = svd.solve(Bqq);
  PdNormalForm nf;
  nf.q = *q;
  nf.p = p;
  nf.c = p.dot(Cqqq) / 6.0 + p.dot(dJ * w) / 2.0;
  if (!std::isfinite(nf.c)) return std::nullopt;
  return nf;
}

}  // namespace saunter::analysis::detail
