#include "saunter/learn/adam.hpp"

#include <cmath>
#include <stdexcept>

#include "saunter/util/binary_codec.hpp"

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

void Adam::save(std::ostream& os, std::string_view tag) const {
  SectionWriter s(tag);
  s.pod(opt_);
  s.pod(static_cast<std::int64_t>(t_));
  s.array(m_);
  s.array(v_);
  s.write_to(os);
}

Adam Adam::load(std::istream& is, std::string_view tag) {
  SectionReader s(is, tag);
  Adam a;
  a.opt_ = s.pod<AdamOptions>();
  try {
    a.opt_.validate();
  } catch (const std::invalid_argument& e) {
    s.corrupt(e.what());
  }
  a.t_ = static_cast<long>(s.pod<std::int64_t>());
  a.m_ = s.array<Eigen::VectorXf>();
  a.v_ = s.array<Eigen::VectorXf>();
  if (a.m_.size() != a.v_.size() || a.t_ < 0) s.corrupt("moment sizes or step count");
  s.finish();
  a.g_.setZero(a.m_.size());
  return a;
}

}  // namespace saunter::learn
