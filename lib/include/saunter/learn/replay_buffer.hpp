#pragma once
/// Replay memory of the learner: a bounded FIFO of transitions with proportional prioritized sampling
/// (Schaul, Quan, Antonoglou and Silver, "Prioritized Experience Replay", ICLR 2016) or uniform
/// sampling for ablations. Shared by the Ape-X actors (insert) and the learner (sample, update).
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "saunter/learn/seed_sequence.hpp"
#include "saunter/learn/sum_tree.hpp"

namespace saunter::learn {

/// Options of a ReplayBuffer.
struct ReplayOptions {
  std::size_t capacity = 1'000'000;  ///< transitions kept (oldest evicted first), in [1, 2^40]
  bool prioritized = true;           ///< false: uniform sampling, all importance weights 1
  double alpha = 0.6;                ///< priority exponent, in [0, 1] (0 samples uniformly)
  double epsilon = 1e-6;             ///< added to |TD error| so no transition has zero priority, > 0
  /// Throws std::invalid_argument naming the bad field and its allowed range.
  void validate() const;
};

/// B sampled transitions, one per column. Reused between calls: sample() resizes only when the
/// shapes change.
struct ReplayBatch {
  Eigen::MatrixXf obs;       ///< obs_dim x B, the observation the action was taken in
  Eigen::MatrixXf action;    ///< action_dim x B
  Eigen::MatrixXf next_obs;  ///< obs_dim x B, the observation n steps later (bootstrap state)
  Eigen::RowVectorXf reward;    ///< 1 x B, the n-step discounted return sum_{k<n} gamma^k r_k
  Eigen::RowVectorXf discount;  ///< 1 x B, gamma^n, or 0 when the episode ended in a fall
  /// 1 x B importance weights w_i = (N P(i))^-beta / max_j w_j with the maximum taken over this
  /// batch, so the largest weight in every batch is exactly 1. All 1 in uniform mode.
  Eigen::RowVectorXf weight;
  std::vector<std::uint64_t> ids;  ///< B ids of the sampled transitions, for update_priorities()
};

/// Ring buffer of transitions. A transition's id is its insertion count (0 for the first ever
/// inserted); it lives in slot id % capacity until capacity later insertions overwrite it.
/// The priority of transition i is p_i = |delta_i| + epsilon, and it is sampled with probability
/// P(i) = p_i^alpha / sum_k p_k^alpha. New transitions without a TD error get the largest priority
/// currently stored (1 in an empty buffer), as in Schaul et al., so each is sampled soon.
///
/// Thread safety: every public member function may be called concurrently from several threads (one
/// mutex; sample() copies only its B columns under it). The Rng passed to sample() belongs to the
/// caller and must not be shared between threads.
///
/// The importance exponent beta is an argument of sample(): annealing it from beta0 to 1 over
/// training is the caller's (the learner's) job.
class ReplayBuffer {
 public:
  /// obs_dim >= 1 observation entries and action_dim >= 1 action entries per transition. Storage for
  /// `capacity` transitions is allocated at once. Throws std::invalid_argument on bad dimensions or
  /// options.
  ReplayBuffer(int obs_dim, int action_dim, ReplayOptions opt);
  /// The memory a buffer of `capacity` transitions allocates [bytes] (storage and sum tree), for
  /// refusing a capacity that cannot fit before allocating it.
  static double memory_bytes(int obs_dim, int action_dim, double capacity);
  ReplayBuffer(ReplayBuffer&& other) noexcept;
  ReplayBuffer& operator=(ReplayBuffer&& other) noexcept;
  ReplayBuffer(const ReplayBuffer&) = delete;
  ReplayBuffer& operator=(const ReplayBuffer&) = delete;
  ~ReplayBuffer() = default;

  /// Appends k transitions, one per column: obs and next_obs obs_dim x k, action action_dim x k,
  /// reward and discount 1 x k (discount = gamma^n in [0, 1], 0 at a fall). `td_errors` (1 x k, if
  /// given) are the actors' TD errors, giving initial priorities |delta| + epsilon; without them each
  /// transition gets the current maximum priority. The oldest transitions are evicted beyond capacity.
  /// Throws std::invalid_argument (and inserts nothing) on mismatched shapes or non-finite values.
  void insert(const Eigen::MatrixXf& obs, const Eigen::MatrixXf& action, const Eigen::RowVectorXf& reward,
              const Eigen::MatrixXf& next_obs, const Eigen::RowVectorXf& discount,
              const Eigen::RowVectorXd* td_errors = nullptr);

  /// Draws batch_size transitions into `out`. Prioritized: stratified, one draw in each of batch_size
  /// equal segments of the total priority mass, so transitions may repeat; importance exponent
  /// beta in [0, 1]. Uniform: independent uniform draws, weights 1 (beta unused). Uses batch_size
  /// draws of `rng`. Precondition: size() > 0 (asserted; sampling an empty buffer is a bug).
  /// Throws std::invalid_argument if batch_size < 1 or beta is outside [0, 1].
  void sample(int batch_size, double beta, Rng& rng, ReplayBatch& out) const;

  /// New priorities |delta| + epsilon for the transitions `ids` (as returned in ReplayBatch::ids)
  /// from their new TD errors (1 x ids.size()). Ids whose slot has since been overwritten are
  /// ignored; ids never inserted are a bug (asserted). A repeated id takes the last of its values.
  /// Throws std::invalid_argument (and updates nothing) on a size mismatch or a non-finite error.
  void update_priorities(const std::vector<std::uint64_t>& ids, const Eigen::RowVectorXd& td_errors);

  /// Transitions currently stored: min(inserted(), capacity).
  std::size_t size() const;
  /// Transitions ever inserted; the next insertion gets this id.
  std::uint64_t inserted() const;
  std::size_t capacity() const { return opt_.capacity; }
  int obs_dim() const { return obs_dim_; }
  int action_dim() const { return action_dim_; }
  const ReplayOptions& options() const { return opt_; }

  /// The sampling priority p_i^alpha of transition `id`, or nothing if it has been evicted or not
  /// yet inserted.
  std::optional<double> priority(std::uint64_t id) const;

  /// Empty when consistent (sum tree invariants hold, stored priorities are finite and > 0, empty
  /// slots have priority 0), otherwise a description of the first violation. O(capacity); for tests.
  std::string check_invariants() const;

  /// Binary checkpoint of everything: options, dimensions, counters, the stored transitions and their
  /// priorities (the maximum priority is the maximum of the stored ones, so it is restored with them),
  /// as the checkpoint sections RPLY (header) and RPLD (data) of util/binary_codec.hpp, each with its
  /// checksum. Holds the lock while writing. Throws std::runtime_error if the stream fails.
  void save(std::ostream& os) const;
  /// Reads a checkpoint written by save(); the result equals the saved buffer bit for bit, so the same
  /// seeded sample() gives the same batch. Reads exactly the bytes save() wrote. Throws
  /// std::invalid_argument naming the section on a truncated, corrupt or foreign stream. With `like`,
  /// the saved buffer must also have like's dimensions and options, checked before its capacity is
  /// allocated (a resumed run's own buffer: a damaged or crafted header never sizes the allocation).
  static ReplayBuffer load(std::istream& is, const ReplayBuffer* like = nullptr);

 private:
  ReplayBuffer(ReplayBuffer&& other, const std::lock_guard<std::mutex>& held) noexcept;
  double priority_of(double td_error) const;

  int obs_dim_;
  int action_dim_;
  ReplayOptions opt_;
  mutable std::mutex mutex_;
  // Guarded by mutex_:
  Eigen::MatrixXf obs_, action_, next_obs_;  // columns are slots
  Eigen::RowVectorXf reward_, discount_;
  SumTree tree_;  // leaf = slot, value p^alpha (0 for empty slots)
  std::uint64_t inserted_ = 0;
};

}  // namespace saunter::learn
