#pragma once
/// Adam (Kingma & Ba 2015) on a flat parameter vector, with optional clipping of the gradient's
/// global 2-norm (a few huge TD errors early in training otherwise throw the critic far off).
#include <iosfwd>
#include <string_view>

#include <Eigen/Core>

namespace saunter::learn {

struct AdamOptions {
  double learning_rate = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-8;
  double weight_decay = 0.0;  ///< L2 coefficient added to the gradient (Lillicrap et al. use 1e-2 on the critic)
  double clip_norm = 0.0;     ///< rescale gradients with a larger 2-norm to this; 0: off
  void validate() const;      ///< throws std::invalid_argument naming the field
};

class Adam {
 public:
  Adam() = default;
  Adam(Eigen::Index size, const AdamOptions& opt);
  /// One step: params -= lr * mhat / (sqrt(vhat) + eps), using (a clipped copy of) grad.
  /// Returns the gradient's 2-norm before clipping.
  double step(Eigen::VectorXf& params, const Eigen::VectorXf& grad);
  const AdamOptions& options() const { return opt_; }
  long steps() const { return t_; }
  Eigen::Index size() const { return m_.size(); }  ///< parameters it steps

  /// One checkpoint section tagged `tag` (4 characters); load() throws std::invalid_argument naming
  /// the section on a truncated, corrupt or foreign stream.
  void save(std::ostream& os, std::string_view tag) const;
  static Adam load(std::istream& is, std::string_view tag);

 private:
  AdamOptions opt_;
  Eigen::VectorXf m_, v_, g_;
  long t_ = 0;
};

}  // namespace saunter::learn
