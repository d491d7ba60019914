#pragma once
/// Exploration noise of an interaction unit: additive Gaussian or Ornstein-Uhlenbeck noise on the
/// action, or parameter-space noise on a copy of the actor with the adaptive scale of Plappert et al.
/// 2017 (the scale grows while the perturbed policy's actions stay closer than a target distance to
/// the unperturbed ones, and shrinks otherwise). Actions are the actor's normalised outputs in [-1, 1].
#include <iosfwd>
#include <string>

#include "saunter/learn/mlp.hpp"

namespace saunter::learn {

enum class NoiseKind { gaussian, ou, parameter };
std::string to_string(NoiseKind k);
/// "gaussian", "ou" or "parameter"; throws std::invalid_argument otherwise.
NoiseKind parse_noise_kind(const std::string& s);

struct NoiseOptions {
  NoiseKind kind = NoiseKind::ou;
  /// Std of the action noise in normalised action units (u / u_max): Gaussian, and the stationary
  /// std of OU. Small, because a hip torque held over a whole step moves the walker a lot: at
  /// u_max = 1 N m, sigma = 0.1 makes 98% of episodes from the passive gaits fall (docs/learning.md).
  double sigma = 0.02;
  double ou_theta = 0.15;       ///< OU mean reversion per step (one step = one decision)
  double param_target = 0.02;   ///< target action-space distance of parameter noise (as sigma)
  double param_initial = 0.005; ///< initial parameter std
  double param_adapt = 1.01;    ///< multiplicative adaptation factor
  void validate() const;        ///< throws std::invalid_argument naming the field
};

/// Additive noise (Gaussian or OU); for parameter noise it is identically zero.
class ActionNoise {
 public:
  explicit ActionNoise(const NoiseOptions& opt = {});
  void reset() { x_ = 0.0; }  ///< at an episode start (OU restarts from its mean)
  double sample(Rng& rng);
  double state() const { return x_; }
  void set_state(double x) { x_ = x; }

 private:
  NoiseOptions opt_;
  double x_ = 0.0;
};

class ParameterNoise {
 public:
  explicit ParameterNoise(const NoiseOptions& opt = {});
  /// perturbed = actor + N(0, sigma^2) on every parameter (resampled once per episode).
  void perturb(const Mlp& actor, Mlp& perturbed, Rng& rng) const;
  /// Plappert et al.'s rule from a measured action distance d = sqrt(mean((pi - pi~)^2)).
  void adapt(double distance);
  double sigma() const { return sigma_; }
  void set_sigma(double s) { sigma_ = s; }
  double target() const { return opt_.param_target; }

 private:
  NoiseOptions opt_;
  double sigma_;
};

/// The action-space distance between two actors on a batch of observations (columns).
double action_distance(const Mlp& a, const Mlp& b, const Matrix& observations, MlpWorkspace& ws);

}  // namespace saunter::learn
