#include "saunter/learn/walking_env.hpp"

#include <istream>
#include <ostream>

#include "saunter/util/binary_codec.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <iterator>
#include <stdexcept>

namespace saunter::learn {
namespace {

// Uniform in [0, 1) from the top 53 bits: portable, unlike std::uniform_real_distribution.
double uniform01(Rng& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

void require_nonnegative(double v, const char* field) {
  if (!(std::isfinite(v) && v >= 0.0))
    throw std::invalid_argument(std::string("walking env: ") + field + " must be finite and >= 0, got " + std::to_string(v));
}

}  // namespace

void RewardOptions::validate() const {
  require_nonnegative(alive_bonus, "reward.alive_bonus");
  require_nonnegative(convergence_weight, "reward.convergence_weight");
  require_nonnegative(torque_weight, "reward.torque_weight");
  require_nonnegative(fall_penalty, "reward.fall_penalty");
}

IntegratorOptions learning_integrator_options() {
  IntegratorOptions o;
  o.kind = IntegratorKind::fast;
  o.rtol = 1e-8;
  o.atol = 1e-10;
  return o;
}

void WalkingEnvOptions::validate() const {
  if (!(std::isfinite(slope_min) && std::isfinite(slope_max) && slope_min <= slope_max &&
        std::abs(slope_min) < 1.5 && std::abs(slope_max) < 1.5))
    throw std::invalid_argument("walking env: need finite slope_min <= slope_max within (-1.5, 1.5) rad, got [" +
                                std::to_string(slope_min) + ", " + std::to_string(slope_max) + "]");
  if (max_steps < 1) throw std::invalid_argument("walking env: max_steps must be >= 1, got " + std::to_string(max_steps));
  if (!(std::isfinite(u_max) && u_max > 0.0))
    throw std::invalid_argument("walking env: u_max must be finite and > 0, got " + std::to_string(u_max));
  if (!(perturbation >= 0.0 && perturbation < 1.0))
    throw std::invalid_argument("walking env: perturbation must be in [0, 1), got " + std::to_string(perturbation));
  if (!(fixed_start_probability >= 0.0 && fixed_start_probability <= 1.0))
    throw std::invalid_argument("walking env: fixed_start_probability must be in [0, 1], got " +
                                std::to_string(fixed_start_probability));
  if (max_start_attempts < 1)
    throw std::invalid_argument("walking env: max_start_attempts must be >= 1, got " + std::to_string(max_start_attempts));
  reward.validate();
  integrator.validate();
  terrain.check_length(static_cast<long>(max_steps) + 1);  // the slope after the last step too (a bootstrap sees it)
}

WalkingEnv::WalkingEnv(ModelPtr model, std::vector<StartAnchor> anchors, std::vector<StartState> fixed_starts,
                       WalkingEnvOptions opt)
    : opt_(std::move(opt)), anchors_(std::move(anchors)), fixed_(std::move(fixed_starts)),
      map_((opt_.validate(), std::move(model)), opt_.integrator) {
  const WalkerModel& m = map_.model();
  if (!m.has_actuator()) throw std::invalid_argument("walking env: model " + m.name() + " has no hip actuator");
  if (anchors_.empty()) throw std::invalid_argument("walking env: needs at least one start anchor (a gait)");
  const int d = m.section_dim();
  for (const StartAnchor& a : anchors_) {
    const std::string where = "walking env: anchor at slope " + std::to_string(a.slope);
    if (a.gait.size() != d)
      throw std::invalid_argument(where + ": the gait has " + std::to_string(a.gait.size()) + " values, model " +
                                  m.name() + " has " + std::to_string(d));
    if (!std::isfinite(a.slope)) throw std::invalid_argument(where + ": slope is not finite");
    if (auto why = m.invalid_start(a.gait, a.slope)) throw std::invalid_argument(where + ": " + *why);
  }
  for (const StartState& f : fixed_) {
    const std::string where = "walking env: fixed start '" + f.label + "'";
    if (f.state.size() != d)
      throw std::invalid_argument(where + ": has " + std::to_string(f.state.size()) + " values, model " + m.name() +
                                  " has " + std::to_string(d));
    if (!std::isfinite(f.slope)) throw std::invalid_argument(where + ": slope is not finite");
    if (auto why = m.invalid_start(f.state, f.slope)) throw std::invalid_argument(where + ": " + *why);
  }
  std::stable_sort(anchors_.begin(), anchors_.end(),
                   [](const StartAnchor& x, const StartAnchor& y) { return x.slope < y.slope; });

  // Normalisation: the box holding every start reset() can produce maps onto [-1, 1].
  Eigen::VectorXd lo(d + 1), hi(d + 1);
  lo.setConstant(INFINITY);
  hi.setConstant(-INFINITY);
  const double p = opt_.perturbation;
  for (const StartAnchor& a : anchors_)
    for (int i = 0; i < d; ++i) {
      lo[i] = std::min(lo[i], a.gait[i] - p * std::abs(a.gait[i]));
      hi[i] = std::max(hi[i], a.gait[i] + p * std::abs(a.gait[i]));
    }
  lo[d] = opt_.slope_min, hi[d] = opt_.slope_max;
  if (opt_.fixed_start_probability > 0.0)
    for (const StartState& f : fixed_) {
      for (int i = 0; i < d; ++i) lo[i] = std::min(lo[i], f.state[i]), hi[i] = std::max(hi[i], f.state[i]);
      lo[d] = std::min(lo[d], f.slope), hi[d] = std::max(hi[d], f.slope);
    }
  offset_ = 0.5 * (lo + hi);
  scale_.resize(d + 1);
  for (int i = 0; i <= d; ++i) {
    const double half = 0.5 * (hi[i] - lo[i]);
    // A coordinate that never varies (one anchor, no perturbation): keep it O(1) by its magnitude.
    scale_[i] = half > 1e-9 * (1.0 + std::abs(offset_[i])) ? 1.0 / half : 1.0 / std::max(std::abs(offset_[i]), 1.0);
  }
  section_ = anchors_.front().gait;
  state_ = m.section_to_state(section_, anchors_.front().slope);
  slope_ = mean_ = mean_seen_ = anchors_.front().slope;
  if (rough()) base_ground_ = std::make_shared<const Terrain>(opt_.terrain);
}

double WalkingEnv::begin_ground(double mean) {
  mean_ = mean_seen_ = mean;
  if (!rough()) return mean;
  const Terrain& t = *base_ground_;
  const bool resolve = (t.kind == Terrain::Kind::normal || t.kind == Terrain::Kind::ar1) && !t.mean_given;
  ground_ = resolve ? std::make_shared<const Terrain>(t.resolve(mean)) : base_ground_;
  mean_seen_ = ground_->mean_slope(mean);
  stream_.emplace(*ground_, mean, opt_.terrain_seed, walk_);
  return stream_->next();
}

std::vector<std::string> WalkingEnv::input_names() const {
  std::vector<std::string> n = map_.model().section_names();
  n.emplace_back("slope");
  return n;
}

void WalkingEnv::normalise(const StateVector& section, double slope, Eigen::Ref<Eigen::VectorXf> obs) const {
  const Eigen::Index d = section.size();
  assert(obs.size() == d + 1 && d + 1 == offset_.size());
  for (Eigen::Index i = 0; i < d; ++i) obs[i] = static_cast<float>((section[i] - offset_[i]) * scale_[i]);
  obs[d] = static_cast<float>((slope - offset_[d]) * scale_[d]);
}

bool WalkingEnv::viable_start(const StateVector& s, double slope) {
  const WalkerModel& m = map_.model();
  if (m.invalid_start(s, slope)) return false;
  const StateVector x0 = m.section_to_state(s, slope);
  for (const double u : {0.0, opt_.u_max, -opt_.u_max}) {
    torque_ = ConstantTorqueController(u);
    if (map_.step_from_state(x0, slope, torque_, 0).walked()) return true;
  }
  return false;
}

void WalkingEnv::start_at(const StateVector& s, double slope, Eigen::Ref<Eigen::VectorXf> obs) {
  section_ = s;
  slope_ = slope;
  state_ = map_.model().section_to_state(s, slope);
  steps_ = 0;
  done_ = false;
  begun_ = false;
  normalise(section_, observed_slope(), obs);
}

void WalkingEnv::reset(Rng& rng, Eigen::Ref<Eigen::VectorXf> obs) {
  check_buffer(obs);
  const int d = map_.model().section_dim();
  const StartAnchor* anchor = &anchors_.front();
  if (rough()) walk_ = rng();  // the episode's slope stream
  for (int attempt = 0; attempt < opt_.max_start_attempts; ++attempt) {
    if (!fixed_.empty() && uniform01(rng) < opt_.fixed_start_probability) {
      const std::size_t i = static_cast<std::size_t>(rng() % fixed_.size());
      fixed_index_ = static_cast<int>(i);
      start_at(fixed_[i].state, begin_ground(fixed_[i].slope), obs);
      return;  // fixed starts are taken as they are, even if no torque saves them
    }
    const double slope = opt_.slope_min + (opt_.slope_max - opt_.slope_min) * uniform01(rng);
    // The anchor of nearest slope (the lower one on a tie).
    auto it = std::lower_bound(anchors_.begin(), anchors_.end(), slope,
                               [](const StartAnchor& a, double v) { return a.slope < v; });
    if (it == anchors_.end()) --it;
    else if (it != anchors_.begin() && slope - std::prev(it)->slope <= it->slope - slope) --it;
    anchor = &*it;
    StateVector s = anchor->gait;
    for (int i = 0; i < d; ++i) s[i] *= 1.0 + opt_.perturbation * (2.0 * uniform01(rng) - 1.0);
    const double first = begin_ground(slope);
    if (viable_start(s, first)) {
      fixed_index_ = -1;
      start_at(s, first, obs);
      return;
    }
  }
  fixed_index_ = -1;
  start_at(anchor->gait, begin_ground(anchor->slope), obs);
}

void WalkingEnv::check_buffer(Eigen::Ref<Eigen::VectorXf> obs) const {
  if (obs.size() != observation_dim())
    throw std::invalid_argument("walking env: observation buffer has " + std::to_string(obs.size()) +
                                " entries, expected " + std::to_string(observation_dim()));
}

WalkingEnv::Step WalkingEnv::step(double u, Eigen::Ref<Eigen::VectorXf> next_obs) {
  check_buffer(next_obs);  // before the step is walked: a refused buffer leaves no step begun
  return finish_step(walk(begin_step(u)), next_obs);
}

LaneStart WalkingEnv::begin_step(double u) {
  if (done_) throw std::logic_error("walking env: step() after the episode ended; call reset()");
  if (begun_) throw std::logic_error("walking env: begin_step() twice without finish_step()");
  if (!std::isfinite(u)) throw std::invalid_argument("walking env: the action (hip torque) is not finite");
  u_ = std::clamp(u, -opt_.u_max, opt_.u_max);
  torque_ = ConstantTorqueController(u_);
  begun_ = true;
  LaneStart s{section_, slope_, &torque_};
  s.state = state_;
  s.step_index = steps_;
  return s;
}

StepResult WalkingEnv::walk(const LaneStart& start) {
  return map_.step_from_state(start.state, start.slope, *start.controller, start.step_index);
}

WalkingEnv::Step WalkingEnv::finish_step(const StepResult& r, Eigen::Ref<Eigen::VectorXf> next_obs) {
  if (!begun_) throw std::logic_error("walking env: finish_step() without begin_step()");
  check_buffer(next_obs);
  begun_ = false;
  Step st;
  st.u = u_;
  ++steps_;
  st.duration = r.duration;
  st.reason = r.reason;
  const RewardOptions& w = opt_.reward;
  if (!r.walked()) {
    st.fell = true;
    st.reward = -w.fall_penalty;
    done_ = true;
    normalise(section_, observed_slope(), next_obs);
    return st;
  }
  const Eigen::Index d = section_.size();
  double change = 0.0;
  for (Eigen::Index i = 0; i < d; ++i) {
    const double z = (r.section[i] - section_[i]) * scale_[i];
    change += z * z;
  }
  const double un = st.u / opt_.u_max;
  st.change = std::sqrt(change);
  st.reward = w.alive_bonus - w.convergence_weight * st.change - w.torque_weight * un * un;
  section_ = r.section;
  state_ = r.post_impact;
  if (steps_ >= opt_.max_steps) {
    st.truncated = true;
    done_ = true;
  }
  if (stream_) slope_ = stream_->next();  // the coming step's (after a truncation: what a bootstrap sees)
  normalise(section_, observed_slope(), next_obs);
  return st;
}

void WalkingEnv::save(std::ostream& os) const {
  SectionWriter w("WENV");
  w.pod(slope_);
  w.pod(static_cast<std::int32_t>(steps_));
  w.flag(done_);
  w.pod(static_cast<std::int32_t>(fixed_index_));
  w.array(section_);
  w.array(state_);
  if (rough()) {  // flat ground: the section of before
    w.pod(mean_);
    w.pod(walk_);
    w.pod(static_cast<std::int64_t>(stream_ ? stream_->drawn() : 0));
  }
  w.write_to(os);
}

void WalkingEnv::load(std::istream& is) {
  SectionReader r(is, "WENV");
  const auto slope = r.pod<double>();
  const auto steps = r.pod<std::int32_t>();
  const bool done = r.flag();
  const auto fixed_index = r.pod<std::int32_t>();
  const auto s = r.array<StateVector>();  // at most 8 entries by its type
  const auto x = r.array<StateVector>();
  double mean = slope;
  std::uint64_t walk = 0;
  std::int64_t drawn = 0;
  if (rough()) {
    mean = r.pod<double>();
    walk = r.pod<std::uint64_t>();
    drawn = r.pod<std::int64_t>();
  }
  r.finish();
  if (s.size() != map_.model().section_dim() || x.size() < s.size() || steps < 0 || fixed_index < -1 ||
      fixed_index >= static_cast<int>(fixed_.size()) || !std::isfinite(slope))
    throw std::invalid_argument("section 'WENV': the environment state does not match this run's model");
  if (rough()) {  // the episode's stream again, drawn as far as it was
    if (!std::isfinite(mean) || drawn < 0 || drawn > static_cast<std::int64_t>(steps) + 1 ||
        drawn > static_cast<std::int64_t>(opt_.max_steps) + 1)
      throw std::invalid_argument("section 'WENV': the terrain stream does not match this run's terrain");
    walk_ = walk;
    stream_.reset();
    mean_ = mean_seen_ = slope_ = mean;
    if (drawn > 0) {
      double last = begin_ground(mean);
      for (std::int64_t k = 1; k < drawn; ++k) last = stream_->next();
      if (last != slope)
        throw std::invalid_argument("section 'WENV': the terrain stream does not match this run's terrain");
    }
  } else {
    mean_ = mean_seen_ = slope;
  }
  slope_ = slope;
  steps_ = steps;
  done_ = done;
  fixed_index_ = fixed_index;
  section_ = s;
  state_ = x;
}

}  // namespace saunter::learn
