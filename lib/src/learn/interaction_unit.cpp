#include "saunter/learn/interaction_unit.hpp"

#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "saunter/util/binary_codec.hpp"

namespace saunter::learn {

void TransitionBatch::clear(int obs_dim, int action_dim) {
  obs.resize(obs_dim, 0);
  action.resize(action_dim, 0);
  next_obs.resize(obs_dim, 0);
  reward.resize(0);
  discount.resize(0);
  td_errors.resize(0);
}

void TransitionBatch::push(const Eigen::VectorXf& o, float a, float r, const Eigen::VectorXf& next, float disc) {
  const Eigen::Index k = obs.cols();
  // conservativeResize keeps the columns; batches are small (tens to hundreds of transitions).
  obs.conservativeResize(o.size(), k + 1);
  next_obs.conservativeResize(next.size(), k + 1);
  action.conservativeResize(1, k + 1);
  reward.conservativeResize(k + 1);
  discount.conservativeResize(k + 1);
  obs.col(k) = o;
  next_obs.col(k) = next;
  action(0, k) = a;
  reward[k] = r;
  discount[k] = disc;
}

InteractionUnit::InteractionUnit(WalkingEnv env, const NoiseOptions& noise, double gamma, int n_step,
                                 std::uint64_t seed, bool computes_priorities)
    : env_(std::move(env)), noise_opt_(noise), action_noise_(noise), param_noise_(noise), gamma_(gamma),
      n_step_(n_step), computes_priorities_(computes_priorities), rng_(seed) {
  if (!(gamma > 0.0 && gamma <= 1.0)) throw std::invalid_argument("gamma must be in (0, 1]");
  if (n_step < 1 || n_step > 100) throw std::invalid_argument("n-step must be in [1, 100]");
  obs_.setZero(env_.observation_dim());
  next_obs_.setZero(env_.observation_dim());
}

void InteractionUnit::refresh(const NetworkSnapshot& nets) {
  nets_.actor = nets.actor;
  nets_.version = nets.version;
  if (computes_priorities_) {
    nets_.critic = nets.critic;
    nets_.target_actor = nets.target_actor;
    nets_.target_critic = nets.target_critic;
  }
}

void InteractionUnit::begin_episode() {
  env_.reset(rng_, obs_);
  action_noise_.reset();
  if (noise_opt_.kind == NoiseKind::parameter) param_noise_.perturb(nets_.actor, perturbed_, rng_);
  episode_obs_.clear();
  pending_.clear();
  current_ = {};
  need_reset_ = false;
}

float InteractionUnit::act() {
  obs_col_ = obs_;
  const bool param = noise_opt_.kind == NoiseKind::parameter;
  const Mlp& net = param ? perturbed_ : nets_.actor;
  double a = static_cast<double>(net.forward(obs_col_, ws_)(0, 0));
  if (!param) a += action_noise_.sample(rng_);
  return static_cast<float>(std::clamp(a, -1.0, 1.0));
}

// Emit the oldest pending transition (or all of them): n-step return over what is pending,
// bootstrapping from next_obs_ unless the episode ended in a fall.
void InteractionUnit::flush(bool all, bool fell, TransitionBatch& out) {
  while (!pending_.empty()) {
    const std::size_t m = pending_.size();
    double ret = 0.0, g = 1.0;
    for (std::size_t k = 0; k < m; ++k) {
      ret += g * static_cast<double>(pending_[k].reward);
      g *= gamma_;
    }
    out.push(pending_.front().obs, pending_.front().action, static_cast<float>(ret), next_obs_,
             fell ? 0.0f : static_cast<float>(g));
    pending_.pop_front();
    if (!all) break;
  }
}

void InteractionUnit::collect(int steps, TransitionBatch& out, std::vector<EpisodeRecord>& episodes) {
  for (int i = 0; i < steps; ++i) finish_step(env_.walk(begin_step()), out, episodes);
}

LaneStart InteractionUnit::begin_step() {
  if (need_reset_) begin_episode();
  action_ = act();
  if (noise_opt_.kind == NoiseKind::parameter) episode_obs_.push_back(obs_);
  return env_.begin_step(static_cast<double>(action_) * env_.options().u_max);
}

void InteractionUnit::finish_step(const StepResult& r, TransitionBatch& out, std::vector<EpisodeRecord>& episodes) {
  if (out.obs.rows() != env_.observation_dim()) out.clear(env_.observation_dim(), 1);
  const WalkingEnv::Step st = env_.finish_step(r, next_obs_);
  ++steps_taken_;
  pending_.push_back({obs_, action_, static_cast<float>(st.reward)});
  current_.episode_return += st.reward;
  ++current_.steps;
  if (st.fell || st.truncated) {
    current_.fell = st.fell;
    flush(true, st.fell, out);
    episodes.push_back(current_);
    if (noise_opt_.kind == NoiseKind::parameter && !episode_obs_.empty()) {
      Matrix o(obs_.size(), static_cast<Eigen::Index>(episode_obs_.size()));
      for (std::size_t k = 0; k < episode_obs_.size(); ++k) o.col(static_cast<Eigen::Index>(k)) = episode_obs_[k];
      last_distance_ = action_distance(nets_.actor, perturbed_, o, ws_);
      param_noise_.adapt(last_distance_);
    }
    need_reset_ = true;
  } else {
    if (static_cast<int>(pending_.size()) == n_step_) flush(false, false, out);
    obs_ = next_obs_;
  }
}

void InteractionUnit::compute_priorities(TransitionBatch& out) {
  if (!computes_priorities_) throw std::logic_error("interaction unit: built without priorities, its critics are stale");
  if (out.size() == 0) {
    out.td_errors.resize(0);
    return;
  }
  out.td_errors = td_errors(nets_, out.obs, out.action, out.reward, out.next_obs, out.discount, ws_);
}

void InteractionUnit::save(std::ostream& os) const {
  SectionWriter w("UNIT");
  std::ostringstream r;
  r << rng_;
  w.string(r.str());
  w.pod(action_noise_.state());
  w.pod(param_noise_.sigma());
  w.pod(last_distance_);
  w.pod(static_cast<std::int64_t>(steps_taken_));
  w.flag(need_reset_);
  w.pod(current_.episode_return);  // field by field: the struct's padding is not state
  w.pod(static_cast<std::int32_t>(current_.steps));
  w.flag(current_.fell);
  w.array(obs_);
  w.pod(static_cast<std::uint64_t>(pending_.size()));
  for (const Pending& p : pending_) {
    w.array(p.obs);
    w.pod(p.action);
    w.pod(p.reward);
  }
  w.pod(static_cast<std::uint64_t>(episode_obs_.size()));
  for (const auto& o : episode_obs_) w.array(o);
  w.pod(static_cast<std::int64_t>(nets_.version));
  const bool has_perturbed = perturbed_.parameter_count() > 0;
  w.flag(has_perturbed);
  w.write_to(os);
  if (computes_priorities_)
    nets_.save(os);
  else
    nets_.actor.save(os, "ACTR");  // the critics are never copied into a unit that computes no priorities
  if (has_perturbed) perturbed_.save(os, "PERT");
  env_.save(os);
}

void InteractionUnit::load(std::istream& is) {
  bool has_perturbed = false;
  {
    SectionReader s(is, "UNIT");
    std::istringstream r(s.string());
    r >> rng_;
    if (!r) s.corrupt("generator state");
    action_noise_.set_state(s.pod<double>());
    param_noise_.set_sigma(s.pod<double>());
    last_distance_ = s.pod<double>();
    steps_taken_ = static_cast<long>(s.pod<std::int64_t>());
    need_reset_ = s.flag();
    current_.episode_return = s.pod<double>();
    current_.steps = s.pod<std::int32_t>();
    current_.fell = s.flag();
    obs_ = s.array<Eigen::VectorXf>();
    // Each array takes at least its 20-byte shape, which bounds the counts by the section's length.
    constexpr std::size_t kArrayHead = 2 * sizeof(std::int64_t) + sizeof(std::uint32_t);
    const auto np = s.count(kArrayHead + 2 * sizeof(float));
    if (np > 100) s.corrupt(std::to_string(np) + " pending steps");
    pending_.clear();
    for (std::uint64_t k = 0; k < np; ++k) {
      Pending p;
      p.obs = s.array<Eigen::VectorXf>();
      p.action = s.pod<float>();
      p.reward = s.pod<float>();
      if (p.obs.size() != obs_.size()) s.corrupt("a pending observation of another size");
      pending_.push_back(std::move(p));
    }
    const auto ne = s.count(kArrayHead);
    episode_obs_.clear();
    for (std::uint64_t k = 0; k < ne; ++k) {
      episode_obs_.push_back(s.array<Eigen::VectorXf>());
      if (episode_obs_.back().size() != obs_.size()) s.corrupt("an episode observation of another size");
    }
    nets_.version = static_cast<long>(s.pod<std::int64_t>());
    has_perturbed = s.flag();
    s.finish();
  }
  if (computes_priorities_)
    nets_.load(is);
  else
    nets_.actor = Mlp::load(is, "ACTR");
  perturbed_ = has_perturbed ? Mlp::load(is, "PERT") : Mlp();
  env_.load(is);
  if (obs_.size() != env_.observation_dim() || nets_.actor.inputs() != env_.observation_dim() ||
      (has_perturbed && perturbed_.parameter_count() != nets_.actor.parameter_count()))
    throw std::invalid_argument("the unit's sections UNIT, ACTR, PERT, WENV do not belong together");
  next_obs_.setZero(env_.observation_dim());
}

}  // namespace saunter::learn
