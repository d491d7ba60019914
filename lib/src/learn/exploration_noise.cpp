#include "saunter/learn/exploration_noise.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

namespace saunter::learn {

std::string to_string(NoiseKind k) {
  switch (k) {
    case NoiseKind::gaussian: return "gaussian";
    case NoiseKind::ou: return "ou";
    case NoiseKind::parameter: return "parameter";
  }
  return "?";
}

NoiseKind parse_noise_kind(const std::string& s) {
  if (s == "gaussian") return NoiseKind::gaussian;
  if (s == "ou") return NoiseKind::ou;
  if (s == "parameter") return NoiseKind::parameter;
  throw std::invalid_argument("noise kind '" + s + "': expected gaussian, ou or parameter");
}

void NoiseOptions::validate() const {
  auto check = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) throw std::invalid_argument(std::string("noise ") + name + " must be positive");
  };
  if (!(sigma >= 0.0) || !std::isfinite(sigma)) throw std::invalid_argument("noise sigma must be >= 0");
  check(ou_theta, "ou_theta");
  if (ou_theta > 1.0) throw std::invalid_argument("noise ou_theta must be in (0, 1]");
  check(param_target, "param_target");
  check(param_initial, "param_initial");
  if (!(param_adapt > 1.0) || !std::isfinite(param_adapt)) throw std::invalid_argument("noise param_adapt must be > 1");
}

ActionNoise::ActionNoise(const NoiseOptions& opt) : opt_(opt) { opt_.validate(); }

double ActionNoise::sample(Rng& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  switch (opt_.kind) {
    case NoiseKind::gaussian: return opt_.sigma * n(rng);
    case NoiseKind::ou:
      // One decision per step: x += theta (0 - x) + c N(0,1), with c chosen so that the stationary
      // std is sigma, as for Gaussian noise (the kinds then compare at equal sigma).
      x_ += -opt_.ou_theta * x_ + opt_.sigma * std::sqrt(opt_.ou_theta * (2.0 - opt_.ou_theta)) * n(rng);
      return x_;
    case NoiseKind::parameter: return 0.0;
  }
  return 0.0;
}

ParameterNoise::ParameterNoise(const NoiseOptions& opt) : opt_(opt), sigma_(opt.param_initial) { opt_.validate(); }

void ParameterNoise::perturb(const Mlp& actor, Mlp& perturbed, Rng& rng) const {
  perturbed = actor;
  std::normal_distribution<float> n(0.0f, static_cast<float>(sigma_));
  for (Eigen::Index i = 0; i < perturbed.parameter_count(); ++i) perturbed.parameters()[i] += n(rng);
}

void ParameterNoise::adapt(double distance) {
  if (distance > opt_.param_target)
    sigma_ /= opt_.param_adapt;
  else
    sigma_ *= opt_.param_adapt;
}

double action_distance(const Mlp& a, const Mlp& b, const Matrix& observations, MlpWorkspace& ws) {
  const Matrix ya = a.forward(observations, ws);
  const Matrix& yb = b.forward(observations, ws);
  return std::sqrt(static_cast<double>((ya - yb).squaredNorm()) / static_cast<double>(ya.size()));
}

}  // namespace saunter::learn
