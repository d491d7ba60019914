#include "saunter/learn/ddpg_learner.hpp"

#include <cmath>
#include <istream>
#include <ostream>
#include <stdexcept>

#include "saunter/util/binary_codec.hpp"

namespace saunter::learn {

void DdpgOptions::validate() const {
  if (actor_hidden.empty() || critic_hidden.empty()) throw std::invalid_argument("ddpg: networks need a hidden layer");
  actor_adam.validate();
  critic_adam.validate();
  if (!(tau > 0.0 && tau <= 1.0)) throw std::invalid_argument("ddpg tau must be in (0, 1]");
  if (hard_update_every < 0) throw std::invalid_argument("ddpg hard_update_every must be >= 0 (0: soft updates)");
}

namespace {

// [top; bottom] into out, reusing its storage.
void stack(const Matrix& top, const Matrix& bottom, Matrix& out) {
  out.resize(top.rows() + bottom.rows(), top.cols());
  out.topRows(top.rows()) = top;
  out.bottomRows(bottom.rows()) = bottom;
}

}  // namespace

void NetworkSnapshot::save(std::ostream& os) const {
  actor.save(os, "ACTR");
  critic.save(os, "CRIT");
  target_actor.save(os, "TACT");
  target_critic.save(os, "TCRT");
}

void NetworkSnapshot::load(std::istream& is) {
  actor = Mlp::load(is, "ACTR");
  critic = Mlp::load(is, "CRIT");
  target_actor = Mlp::load(is, "TACT");
  target_critic = Mlp::load(is, "TCRT");
}

Eigen::RowVectorXd td_errors(const NetworkSnapshot& nets, const Matrix& obs, const Matrix& action,
                             const Eigen::RowVectorXf& reward, const Matrix& next_obs,
                             const Eigen::RowVectorXf& discount, MlpWorkspace& ws) {
  Matrix x;
  stack(next_obs, nets.target_actor.forward(next_obs, ws), x);
  const Eigen::RowVectorXf y = reward + discount.cwiseProduct(nets.target_critic.forward(x, ws).row(0));
  stack(obs, action, x);
  return (y - nets.critic.forward(x, ws).row(0)).cwiseAbs().cast<double>();
}

DdpgLearner::DdpgLearner(int obs_dim, int action_dim, const DdpgOptions& opt, Rng& rng)
    : opt_(opt), obs_dim_(obs_dim), action_dim_(action_dim) {
  opt_.validate();
  if (obs_dim < 1 || action_dim < 1) throw std::invalid_argument("ddpg: observation and action dimensions must be >= 1");
  MlpSpec a;
  a.inputs = obs_dim;
  a.hidden = opt_.actor_hidden;
  a.outputs = action_dim;
  a.output_activation = Activation::tanh;
  a.layer_norm = opt_.actor_layer_norm;
  MlpSpec c;
  c.inputs = obs_dim + action_dim;
  c.hidden = opt_.critic_hidden;
  c.outputs = 1;
  nets_.actor = Mlp(a, rng);
  nets_.critic = Mlp(c, rng);
  nets_.target_actor = nets_.actor;
  nets_.target_critic = nets_.critic;
  actor_opt_ = Adam(nets_.actor.parameter_count(), opt_.actor_adam);
  critic_opt_ = Adam(nets_.critic.parameter_count(), opt_.critic_adam);
}

UpdateStats DdpgLearner::update(const ReplayBatch& b, Eigen::RowVectorXd* td_abs) {
  const auto B = static_cast<float>(b.obs.cols());
  UpdateStats st;
  // Critic: minimise mean w (Q(s,a) - y)^2 / 2, y = r + discount Q'(s', mu'(s')).
  stack(b.next_obs, nets_.target_actor.forward(b.next_obs, ws_target_actor_), x_next_);
  const Matrix& q_next = nets_.target_critic.forward(x_next_, ws_target_critic_);
  stack(b.obs, b.action, x_);
  const Matrix& q = nets_.critic.forward(x_, ws_critic_);
  dq_ = q - (b.reward + b.discount.cwiseProduct(q_next.row(0)));  // Q - y
  if (td_abs) *td_abs = dq_.row(0).cwiseAbs().cast<double>();
  st.mean_abs_td = static_cast<double>(dq_.row(0).cwiseAbs().mean());
  st.critic_loss = static_cast<double>((dq_.row(0).array().square() * b.weight.array()).sum() / B);
  st.mean_q = static_cast<double>(q.mean());
  dq_.row(0).array() *= b.weight.array() / B;
  critic_grad_.setZero(nets_.critic.parameter_count());
  nets_.critic.backward(dq_, ws_critic_, &critic_grad_, nullptr);
  st.critic_grad_norm = critic_opt_.step(nets_.critic.parameters(), critic_grad_);

  // Actor: ascend mean Q(s, mu(s)) with the updated critic; dQ/da from the critic's input gradient.
  const Matrix& a = nets_.actor.forward(b.obs, ws_actor_);
  stack(b.obs, a, x_actor_);
  nets_.critic.forward(x_actor_, ws_critic_actor_);
  dq_.setConstant(1, b.obs.cols(), -1.0f / B);
  nets_.critic.backward(dq_, ws_critic_actor_, nullptr, &dx_);
  da_ = dx_.bottomRows(action_dim_);
  actor_grad_.setZero(nets_.actor.parameter_count());
  nets_.actor.backward(da_, ws_actor_, &actor_grad_, nullptr);
  st.actor_grad_norm = actor_opt_.step(nets_.actor.parameters(), actor_grad_);

  ++updates_;
  if (opt_.hard_update_every > 0) {
    if (updates_ % opt_.hard_update_every == 0) {
      nets_.target_actor = nets_.actor;
      nets_.target_critic = nets_.critic;
    }
  } else {
    soft_update(nets_.target_actor, nets_.actor, opt_.tau);
    soft_update(nets_.target_critic, nets_.critic, opt_.tau);
  }
  nets_.version = updates_;
  return st;
}

void DdpgLearner::save(std::ostream& os) const {
  SectionWriter s("LRNR");
  s.pod(static_cast<std::int32_t>(obs_dim_));
  s.pod(static_cast<std::int32_t>(action_dim_));
  s.pod(static_cast<std::int64_t>(updates_));
  s.write_to(os);
  nets_.save(os);
  actor_opt_.save(os, "AOPT");
  critic_opt_.save(os, "COPT");
}

DdpgLearner DdpgLearner::load(std::istream& is, const DdpgOptions& opt) {
  DdpgLearner l;
  l.opt_ = opt;
  l.opt_.validate();
  {
    SectionReader s(is, "LRNR");
    l.obs_dim_ = s.pod<std::int32_t>();
    l.action_dim_ = s.pod<std::int32_t>();
    l.updates_ = static_cast<long>(s.pod<std::int64_t>());
    s.finish();
  }
  l.nets_.load(is);
  l.actor_opt_ = Adam::load(is, "AOPT");
  l.critic_opt_ = Adam::load(is, "COPT");
  l.nets_.version = l.updates_;
  // Each section is intact (checksums); these catch sections that are intact but do not belong together.
  if (l.nets_.actor.inputs() != l.obs_dim_ || l.nets_.actor.outputs() != l.action_dim_ ||
      l.nets_.critic.inputs() != l.obs_dim_ + l.action_dim_ || l.nets_.critic.outputs() != 1 ||
      l.nets_.target_actor.parameter_count() != l.nets_.actor.parameter_count() ||
      l.nets_.target_critic.parameter_count() != l.nets_.critic.parameter_count() ||
      l.actor_opt_.steps() != l.updates_ || l.critic_opt_.steps() != l.updates_ ||
      l.actor_opt_.size() != l.nets_.actor.parameter_count() || l.critic_opt_.size() != l.nets_.critic.parameter_count())
    throw std::invalid_argument("the learner's sections LRNR, ACTR, CRIT, TACT, TCRT, AOPT, COPT do not belong together");
  return l;
}

}  // namespace saunter::learn
