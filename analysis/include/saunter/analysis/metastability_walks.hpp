#pragma once
/// The Monte Carlo half of the mean first-passage time (docs/metastability.md): many walks from one
/// start on rough terrain, each until it falls or reaches a step cap. Walk w draws its slopes from
/// its own TerrainStream (seed, w), so every walk's outcome is the same for any number of threads
/// or SIMD lanes, and however the walks are grouped.
#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "saunter/analysis/first_passage_estimate.hpp"
#include "saunter/control/controller.hpp"
#include "saunter/model/fall_reason.hpp"
#include "saunter/model/walker_model.hpp"
#include "saunter/sim/integrator_options.hpp"
#include "saunter/sim/terrain.hpp"

namespace saunter {
class ItemDistributor;
}

namespace saunter::analysis {

struct MetastabilityWalkOptions {
  long walks = 1000;         ///< walks, >= 1
  long max_steps = 10000;    ///< step cap: a walk that reaches it is censored, >= 1
  std::uint64_t seed = 1;    ///< terrain seed (walk w draws from stream w)
  int threads = 0;           ///< 0: all cores
  int lanes = 0;             ///< SIMD lanes (0: automatic, 1: the scalar path; validate_lanes)
  /// Throws OptionError naming the field.
  void validate() const;
};

/// One walk: the steps it walked before it fell (a fall at step k means k - 1 steps walked), or
/// max_steps if it reached the cap.
struct FirstPassage {
  long steps = 0;
  bool fell = false;
  FallReason reason = FallReason::none;
};

struct MetastabilityWalkHooks {
  const std::atomic<bool>* stop = nullptr;       ///< once true no further block of walks starts
  std::function<void(long walks_done)> progress; ///< after each block (serialised)
  /// Other processes (MPI ranks) that share the blocks of walks; null: this process alone. On a
  /// process that does not gather, the returned outcomes are not meaningful (all walks, zeros).
  ItemDistributor* distributor = nullptr;
};

/// The walks [0, walks) from section state `start` under clones of `prototype` (one per walk) on
/// `terrain` (resolved; its flat slope `slope`). Returns one entry per walk that ran: all of them
/// unless stopped, else a prefix 0 .. n-1 (blocks start in order). Runs on SIMD lanes where the
/// ensemble supports the model and controller, else on the scalar step map. Throws OptionError on
/// bad options, std::invalid_argument if `start` cannot start a step.
std::vector<FirstPassage> metastability_walks(const ModelPtr& model, const IntegratorOptions& iopt,
                                              const Controller& prototype, const StateVector& start,
                                              const Terrain& terrain, double slope,
                                              const MetastabilityWalkOptions& opt,
                                              const MetastabilityWalkHooks& hooks = {});

/// The MFPT estimate of those walks (first_passage_estimate.hpp), whose convention counts the
/// step that fell among a walk's steps, where FirstPassage counts the steps walked before it.
FirstPassageEstimate estimate_first_passage(const std::vector<FirstPassage>& walks, double confidence = 0.95);

/// The empty loop a gathering process runs in place of the walks of a unit it has already (a
/// resumed run), so that the loops of the other processes, which do not read checkpoints, stay in
/// step with its own. Nothing without a distributor.
void skip_metastability_walks(const MetastabilityWalkHooks& hooks);

/// The lane count metastability_walks uses for this model, controller and request (1: scalar).
int metastability_lanes(int lanes, const WalkerModel& model, const Controller& ctl, const IntegratorOptions& iopt);

}  // namespace saunter::analysis
