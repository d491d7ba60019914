#include "saunter/learn/replay_buffer.hpp"

#include "saunter/util/format.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <istream>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "saunter/util/binary_codec.hpp"

namespace saunter::learn {
namespace {

constexpr std::size_t max_capacity = std::size_t{1} << 40;
constexpr int max_dim = 1 << 20;

// A double in [0, 1) from the top 53 bits of one draw: fully specified, unlike
// std::uniform_real_distribution, so a seeded sample is the same batch with every standard library.
double uniform01(Rng& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

std::string num(double v) { return format_exact(v); }

// Checkpoint sections (util/binary_codec.hpp):
//   RPLY  i32 obs_dim, i32 action_dim, u64 capacity, flag prioritized, f64 alpha, f64 epsilon, u64 inserted
//   RPLD  f32 obs[obs_dim*n], f32 action[action_dim*n], f32 next_obs[obs_dim*n], f32 reward[n],
//         f32 discount[n], f64 priority[n]          (n = stored transitions, slots 0..n-1)

// Bytes of one stored transition in RPLD.
std::uint64_t transition_bytes(int obs_dim, int action_dim) {
  return (2 * static_cast<std::uint64_t>(obs_dim) + static_cast<std::uint64_t>(action_dim) + 2) * sizeof(float) +
         sizeof(double);
}

}  // namespace

double ReplayBuffer::memory_bytes(int obs_dim, int action_dim, double capacity) {
  // Columns of floats per transition, and the sum tree's two doubles per leaf.
  return capacity * static_cast<double>((2 * obs_dim + action_dim + 2) * sizeof(float) + 2 * sizeof(double));
}

namespace {

std::size_t validated_capacity(const ReplayOptions& opt) {
  opt.validate();
  return opt.capacity;
}

}  // namespace

void ReplayOptions::validate() const {
  if (capacity < 1 || capacity > max_capacity)
    throw std::invalid_argument("replay capacity = " + std::to_string(capacity) + ": must be in [1, 2^40]");
  if (!(std::isfinite(alpha) && alpha >= 0.0 && alpha <= 1.0))
    throw std::invalid_argument("replay alpha = " + num(alpha) + ": must be in [0, 1]");
  if (!(std::isfinite(epsilon) && epsilon > 0.0))
    throw std::invalid_argument("replay epsilon = " + num(epsilon) + ": must be finite and > 0");
}

ReplayBuffer::ReplayBuffer(int obs_dim, int action_dim, ReplayOptions opt)
    : obs_dim_(obs_dim), action_dim_(action_dim), opt_(opt), tree_(validated_capacity(opt)) {
  if (obs_dim < 1 || obs_dim > max_dim)
    throw std::invalid_argument("replay obs_dim = " + std::to_string(obs_dim) + ": must be in [1, 2^20]");
  if (action_dim < 1 || action_dim > max_dim)
    throw std::invalid_argument("replay action_dim = " + std::to_string(action_dim) + ": must be in [1, 2^20]");
  const auto cap = static_cast<Eigen::Index>(opt_.capacity);
  obs_.setZero(obs_dim_, cap);
  action_.setZero(action_dim_, cap);
  next_obs_.setZero(obs_dim_, cap);
  reward_.setZero(cap);
  discount_.setZero(cap);
}

// The lock on `other` is a temporary of the delegating call, held until the members are moved.
ReplayBuffer::ReplayBuffer(ReplayBuffer&& other) noexcept
    : ReplayBuffer(std::move(other), std::lock_guard<std::mutex>(other.mutex_)) {}

ReplayBuffer::ReplayBuffer(ReplayBuffer&& other, const std::lock_guard<std::mutex>& /*held*/) noexcept
    : obs_dim_(other.obs_dim_),
      action_dim_(other.action_dim_),
      opt_(other.opt_),
      obs_(std::move(other.obs_)),
      action_(std::move(other.action_)),
      next_obs_(std::move(other.next_obs_)),
      reward_(std::move(other.reward_)),
      discount_(std::move(other.discount_)),
      tree_(std::move(other.tree_)),
      inserted_(other.inserted_) {}

ReplayBuffer& ReplayBuffer::operator=(ReplayBuffer&& other) noexcept {
  if (this == &other) return *this;
  const std::scoped_lock lock(mutex_, other.mutex_);
  obs_dim_ = other.obs_dim_;
  action_dim_ = other.action_dim_;
  opt_ = other.opt_;
  obs_ = std::move(other.obs_);
  action_ = std::move(other.action_);
  next_obs_ = std::move(other.next_obs_);
  reward_ = std::move(other.reward_);
  discount_ = std::move(other.discount_);
  tree_ = std::move(other.tree_);
  inserted_ = other.inserted_;
  return *this;
}

double ReplayBuffer::priority_of(double td_error) const {
  // alpha <= 1 and a finite error keep this finite; epsilon > 0 keeps it positive.
  return std::pow(std::abs(td_error) + opt_.epsilon, opt_.alpha);
}

void ReplayBuffer::insert(const Eigen::MatrixXf& obs, const Eigen::MatrixXf& action,
                          const Eigen::RowVectorXf& reward, const Eigen::MatrixXf& next_obs,
                          const Eigen::RowVectorXf& discount, const Eigen::RowVectorXd* td_errors) {
  const Eigen::Index k = obs.cols();
  auto shape = [&](const char* name, Eigen::Index rows, Eigen::Index cols, Eigen::Index want_rows) {
    if (rows != want_rows || cols != k)
      throw std::invalid_argument("replay insert: " + std::string(name) + " is " + std::to_string(rows) + " x " +
                                  std::to_string(cols) + ", expected " + std::to_string(want_rows) + " x " +
                                  std::to_string(k));
  };
  shape("obs", obs.rows(), obs.cols(), obs_dim_);
  shape("action", action.rows(), action.cols(), action_dim_);
  shape("reward", reward.rows(), reward.cols(), 1);
  shape("next_obs", next_obs.rows(), next_obs.cols(), obs_dim_);
  shape("discount", discount.rows(), discount.cols(), 1);
  if (td_errors) shape("td_errors", td_errors->rows(), td_errors->cols(), 1);
  // A non-finite value would poison every batch it is sampled into; reject it at the door.
  auto finite = [](const char* name, bool ok) {
    if (!ok) throw std::invalid_argument("replay insert: " + std::string(name) + " has a non-finite entry");
  };
  finite("obs", obs.allFinite());
  finite("action", action.allFinite());
  finite("reward", reward.allFinite());
  finite("next_obs", next_obs.allFinite());
  finite("td_errors", !td_errors || td_errors->allFinite());
  if (!((discount.array() >= 0.0f) && (discount.array() <= 1.0f)).all())
    throw std::invalid_argument("replay insert: discount has an entry outside [0, 1]");
  if (k == 0) return;

  const auto cap = static_cast<std::uint64_t>(opt_.capacity);
  const std::lock_guard lock(mutex_);
  const double max_priority = inserted_ == 0 ? 1.0 : tree_.max();
  // Columns that would be overwritten within this same batch are counted but never written.
  const auto count = static_cast<std::uint64_t>(k);
  const auto skip = static_cast<Eigen::Index>(count > cap ? count - cap : 0);
  inserted_ += static_cast<std::uint64_t>(skip);
  for (Eigen::Index j = skip; j < k; ++j, ++inserted_) {
    const auto slot = static_cast<Eigen::Index>(inserted_ % cap);
    obs_.col(slot) = obs.col(j);
    action_.col(slot) = action.col(j);
    next_obs_.col(slot) = next_obs.col(j);
    reward_(slot) = reward(j);
    discount_(slot) = discount(j);
    tree_.set(static_cast<std::size_t>(slot), td_errors ? priority_of((*td_errors)(j)) : max_priority);
  }
}

void ReplayBuffer::sample(int batch_size, double beta, Rng& rng, ReplayBatch& out) const {
  if (batch_size < 1)
    throw std::invalid_argument("replay sample: batch_size = " + std::to_string(batch_size) + ": must be >= 1");
  if (!(beta >= 0.0 && beta <= 1.0))
    throw std::invalid_argument("replay sample: beta = " + num(beta) + ": must be in [0, 1]");
  const Eigen::Index b = batch_size;
  // Eigen's resize() and vector::resize() keep the storage when the shape is unchanged.
  out.obs.resize(obs_dim_, b);
  out.action.resize(action_dim_, b);
  out.next_obs.resize(obs_dim_, b);
  out.reward.resize(b);
  out.discount.resize(b);
  out.weight.resize(b);
  out.ids.resize(static_cast<std::size_t>(batch_size));

  const auto cap = static_cast<std::uint64_t>(opt_.capacity);
  const std::lock_guard lock(mutex_);
  const std::uint64_t n = std::min(inserted_, cap);
  assert(n > 0 && "ReplayBuffer::sample on an empty buffer; check size() first");
  if (n == 0) throw std::logic_error("ReplayBuffer::sample on an empty buffer");
  // Slot s holds the newest id congruent to s: before the first wrap that is s itself.
  const std::uint64_t head = inserted_ % cap;
  auto id_of = [&](std::uint64_t s) { return inserted_ <= cap ? s : inserted_ - cap + (s + cap - head) % cap; };

  const double total = tree_.total();
  const double segment = total / static_cast<double>(batch_size);
  for (Eigen::Index k = 0; k < b; ++k) {
    std::uint64_t slot = 0;
    if (opt_.prioritized) {
      slot = tree_.find_prefix((static_cast<double>(k) + uniform01(rng)) * segment);
    } else {
      slot = std::min(static_cast<std::uint64_t>(uniform01(rng) * static_cast<double>(n)), n - 1);
    }
    assert(slot < n);
    const auto s = static_cast<Eigen::Index>(slot);
    out.obs.col(k) = obs_.col(s);
    out.action.col(k) = action_.col(s);
    out.next_obs.col(k) = next_obs_.col(s);
    out.reward(k) = reward_(s);
    out.discount(k) = discount_(s);
    out.ids[static_cast<std::size_t>(k)] = id_of(slot);
  }
  if (!opt_.prioritized) {
    out.weight.setOnes();
    return;
  }
  // w_i / max_j w_j = (P_i / P_min)^-beta with P_min over the batch; N and the total cancel.
  double min_leaf = tree_.get(static_cast<std::size_t>(out.ids[0] % cap));
  for (const std::uint64_t id : out.ids) min_leaf = std::min(min_leaf, tree_.get(static_cast<std::size_t>(id % cap)));
  for (Eigen::Index k = 0; k < b; ++k) {
    const double leaf = tree_.get(static_cast<std::size_t>(out.ids[static_cast<std::size_t>(k)] % cap));
    out.weight(k) = static_cast<float>(std::pow(min_leaf / leaf, beta));
  }
}

void ReplayBuffer::update_priorities(const std::vector<std::uint64_t>& ids, const Eigen::RowVectorXd& td_errors) {
  if (static_cast<std::size_t>(td_errors.size()) != ids.size())
    throw std::invalid_argument("replay update_priorities: " + std::to_string(ids.size()) + " ids but " +
                                std::to_string(td_errors.size()) + " td_errors");
  if (!td_errors.allFinite())
    throw std::invalid_argument("replay update_priorities: td_errors has a non-finite entry");
  const auto cap = static_cast<std::uint64_t>(opt_.capacity);
  const std::lock_guard lock(mutex_);
  const std::uint64_t n = std::min(inserted_, cap);
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const std::uint64_t id = ids[i];
    assert(id < inserted_ && "update_priorities for an id never inserted");
    if (id >= inserted_ || inserted_ - id > n) continue;  // evicted: its slot holds a newer transition
    tree_.set(static_cast<std::size_t>(id % cap), priority_of(td_errors(static_cast<Eigen::Index>(i))));
  }
}

std::size_t ReplayBuffer::size() const {
  const std::lock_guard lock(mutex_);
  return static_cast<std::size_t>(std::min<std::uint64_t>(inserted_, opt_.capacity));
}

std::uint64_t ReplayBuffer::inserted() const {
  const std::lock_guard lock(mutex_);
  return inserted_;
}

std::optional<double> ReplayBuffer::priority(std::uint64_t id) const {
  const std::lock_guard lock(mutex_);
  const std::uint64_t n = std::min<std::uint64_t>(inserted_, opt_.capacity);
  if (id >= inserted_ || inserted_ - id > n) return std::nullopt;
  return tree_.get(static_cast<std::size_t>(id % opt_.capacity));
}

std::string ReplayBuffer::check_invariants() const {
  const std::lock_guard lock(mutex_);
  if (std::string tree = tree_.check_invariants(); !tree.empty()) return "sum tree: " + tree;
  const std::uint64_t n = std::min<std::uint64_t>(inserted_, opt_.capacity);
  for (std::size_t s = 0; s < opt_.capacity; ++s) {
    const double p = tree_.get(s);
    if (s < n && !(std::isfinite(p) && p > 0.0))
      return "slot " + std::to_string(s) + " priority " + num(p) + " is not finite and > 0";
    if (s >= n && p != 0.0) return "empty slot " + std::to_string(s) + " has priority " + num(p);
  }
  return {};
}

void ReplayBuffer::save(std::ostream& os) const {
  const std::lock_guard lock(mutex_);
  const std::uint64_t n = std::min<std::uint64_t>(inserted_, opt_.capacity);
  SectionWriter h("RPLY");
  h.pod(static_cast<std::int32_t>(obs_dim_));
  h.pod(static_cast<std::int32_t>(action_dim_));
  h.pod(static_cast<std::uint64_t>(opt_.capacity));
  h.flag(opt_.prioritized);
  h.pod(opt_.alpha);
  h.pod(opt_.epsilon);
  h.pod(inserted_);
  h.write_to(os);
  // Slots 0..n-1 are exactly the stored transitions, and columns are contiguous (column-major).
  SectionWriter d("RPLD");
  d.reserve(static_cast<std::size_t>(n * transition_bytes(obs_dim_, action_dim_)));
  const auto floats = [&](const float* p, std::uint64_t count) { d.bytes(p, count * sizeof(float)); };
  floats(obs_.data(), n * static_cast<std::uint64_t>(obs_dim_));
  floats(action_.data(), n * static_cast<std::uint64_t>(action_dim_));
  floats(next_obs_.data(), n * static_cast<std::uint64_t>(obs_dim_));
  floats(reward_.data(), n);
  floats(discount_.data(), n);
  for (std::size_t s = 0; s < n; ++s) d.pod(tree_.get(s));
  d.write_to(os);
}

ReplayBuffer ReplayBuffer::load(std::istream& is, const ReplayBuffer* like) {
  int obs_dim = 0, action_dim = 0;
  ReplayOptions opt;
  std::uint64_t inserted = 0;
  {
    SectionReader h(is, "RPLY");
    obs_dim = h.pod<std::int32_t>();
    action_dim = h.pod<std::int32_t>();
    opt.capacity = static_cast<std::size_t>(h.pod<std::uint64_t>());
    opt.prioritized = h.flag();
    opt.alpha = h.pod<double>();
    opt.epsilon = h.pod<double>();
    inserted = h.pod<std::uint64_t>();
    h.finish();
    if (like) {
      const ReplayOptions& o = like->options();
      if (obs_dim != like->obs_dim() || action_dim != like->action_dim())
        h.corrupt("dimensions " + std::to_string(obs_dim) + " x " + std::to_string(action_dim) + ", this run's " +
                  std::to_string(like->obs_dim()) + " x " + std::to_string(like->action_dim()));
      if (opt.capacity != o.capacity)
        h.corrupt("capacity " + std::to_string(opt.capacity) + ", this run's " + std::to_string(o.capacity));
      if (opt.prioritized != o.prioritized || !(opt.alpha == o.alpha) || !(opt.epsilon == o.epsilon))
        h.corrupt("prioritisation options other than this run's");
    }
  }
  // An intact header (its checksum) of a buffer this run could have made: without `like`, its
  // capacity is allocated as written (a round trip); a resumed trainer passes its own buffer.
  ReplayBuffer buf = [&] {
    try {
      return ReplayBuffer(obs_dim, action_dim, opt);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("section 'RPLY': ") + e.what());
    }
  }();
  buf.inserted_ = inserted;
  const std::uint64_t n = std::min<std::uint64_t>(inserted, opt.capacity);
  SectionReader d(is, "RPLD");
  // Exactly the bytes for n transitions, checked before reading any.
  const std::uint64_t per = transition_bytes(obs_dim, action_dim);
  if (d.remaining() / per != n || d.remaining() % per != 0)
    d.corrupt(std::to_string(d.remaining()) + " bytes for " + std::to_string(n) + " transitions");
  const auto floats = [&](float* p, std::uint64_t count) { d.bytes(p, count * sizeof(float)); };
  floats(buf.obs_.data(), n * static_cast<std::uint64_t>(obs_dim));
  floats(buf.action_.data(), n * static_cast<std::uint64_t>(action_dim));
  floats(buf.next_obs_.data(), n * static_cast<std::uint64_t>(obs_dim));
  floats(buf.reward_.data(), n);
  floats(buf.discount_.data(), n);
  std::vector<double> priorities(static_cast<std::size_t>(n));
  d.bytes(priorities.data(), priorities.size() * sizeof(double));
  d.finish();
  for (std::size_t s = 0; s < priorities.size(); ++s)
    if (!(std::isfinite(priorities[s]) && priorities[s] > 0.0))
      d.corrupt("priority of slot " + std::to_string(s) + " = " + num(priorities[s]) + " is not finite and > 0");
  buf.tree_.assign(priorities);
  return buf;
}

}  // namespace saunter::learn
