#include "saunter/learn/adam.hpp"

#include <cmath>
#include <stdexcept>

#include "saunter/learn/detail/binary_io.hpp"

namespace saunter::learn {

void AdamOptions::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) throw std::invalid_argument(std::string("adam ") + name + " must be positive");
  };
  positive(learning_rate, "learning_rate");
  positive(epsilon, "epsilon");
  if (!(beta1 >= 0.0 && beta1 < 1.0)) throw std::invalid_argument("adam beta1 must be in [0, 1)");
  if (!(beta2 >= 0.0 && beta2 < 1.0)) throw std::invalid_argument("adam beta2 must be in [0, 1)");
  if (!(weight_decay >= 0.0) || !std::isfinite(weight_decay)) throw std::invalid_argument("adam weight_decay must be >= 0");
  if (!(clip_norm >= 0.0) || !std::isfinite(clip_norm)) throw std::invalid_argument("adam clip_norm must be >= 0 (0: off)");
}

Adam::Adam(Eigen::Index size, const AdamOptions& opt) : opt_(opt) {
  opt_.validate();
  m_.setZero(size);
  v_.setZero(size);
  g_.setZero(size);
}

double Adam::step(Eigen::VectorXf& params, const Eigen::VectorXf& grad) {
  g_ = grad;
  if (opt_.weight_decay > 0.0) g_ += static_cast<float>(opt_.weight_decay) * params;
  const double norm = static_cast<double>(g_.norm());
  if (opt_.clip_norm > 0.0 && norm > opt_.clip_norm) g_ *= static_cast<float>(opt_.clip_norm / norm);
  ++t_;
  const auto b1 = static_cast<float>(opt_.beta1), b2 = static_cast<float>(opt_.beta2);
  m_ = b1 * m_ + (1.0f - b1) * g_;
  v_ = b2 * v_ + (1.0f - b2) * g_.cwiseAbs2();
  // Bias corrections folded into the step size (the paper's efficient form).
  const double c1 = 1.0 - std::pow(opt_.beta1, static_cast<double>(t_));
  const double c2 = 1.0 - std::pow(opt_.beta2, static_cast<double>(t_));
  const auto lr = static_cast<float>(opt_.learning_rate * std::sqrt(c2) / c1);
  const auto eps = static_cast<float>(opt_.epsilon * std::sqrt(c2));
  params.array() -= lr * m_.array() / (v_.array().sqrt() + eps);
  return norm;
}

void Adam::save(std::ostream& os) const {
  detail::write_tag(os, "adm1");
  detail::write_pod(os, opt_);
  detail::write_pod(os, static_cast<std::int64_t>(t_));
  detail::write_vector(os, m_);
  detail::write_vector(os, v_);
}

Adam Adam::load(std::istream& is) {
  detail::read_tag(is, "adm1");
  Adam a;
  a.opt_ = detail::read_pod<AdamOptions>(is);
  a.opt_.validate();
  a.t_ = static_cast<long>(detail::read_pod<std::int64_t>(is));
  a.m_ = detail::read_vector<Eigen::VectorXf>(is);
  a.v_ = detail::read_vector<Eigen::VectorXf>(is);
  if (a.m_.size() != a.v_.size() || a.t_ < 0) throw std::invalid_argument("checkpoint: corrupt optimiser state");
  a.g_.setZero(a.m_.size());
  return a;
}

}  // namespace saunter::learn
