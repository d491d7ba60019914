#pragma once
/// Basins of attraction by direct simulation: every cell centre of a grid over the section state
/// (basin_grid.hpp) is walked for up to N steps and labelled converged (to which attractor), walking
/// (neither converged nor fell), fell (with the reason) or invalid (model.invalid_start). Attractors
/// are found on the fly: a recurrence |s_k - s_{k-p}| < tol (p <= max_period) is polished by Newton
/// at period p; a stable orbit joins the map's AttractorRegistry. Parallel over rows of cells
/// (util/parallel, one CellFollower per worker), with the results of mapping the rows one after
/// another (OrderedAttractorDiscovery); interruptible and resumable by rows. On rough terrain
/// (DirectBasinOptions::terrain) cell c walks its own slope stream c and is labelled by survival.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "saunter/analysis/attractor_registry.hpp"
#include "saunter/analysis/basin_grid.hpp"
#include "saunter/analysis/fixed_point.hpp"
#include "saunter/analysis/walk_terrain.hpp"
#include "saunter/sim/ensemble_step_map.hpp"
#include "saunter/sim/step_map.hpp"

namespace saunter {
class ItemDistributor;
}

namespace saunter::analysis {

/// What became of a start.
enum class CellLabel : std::uint8_t {
  converged,  ///< came within the convergence tolerance of an attractor
  walking,    ///< still walking after the step limit without converging (chaotic or slow walking)
  fell,       ///< fell (reason in CellOutcome::fall_reason)
  invalid,    ///< not a valid start (model.invalid_start)
  outside,    ///< cell mapping only: the image left the grid and did not come back
  unfinished, ///< an interrupted map: the cell was not labelled (its row, or a cell map's analysis, did not finish)
};
/// "converged", "walking", "fell", "invalid", "outside", "unfinished".
std::string to_string(CellLabel l);
std::optional<CellLabel> parse_cell_label(const std::string& s);

/// The outcome of one cell.
struct CellOutcome {
  CellLabel label = CellLabel::walking;
  int attractor = 0;          ///< id (>= 1) of the attractor for converged cells, else 0
  int steps_to_converge = -1; ///< converged: first step within the tolerance (0: the start itself); else -1
  int steps_to_fall = -1;     ///< fell: 1-based step that fell; else -1
  FallReason fall_reason = FallReason::none;
  double probability = NAN;   ///< generalized cell mapping: probability of the labelled outcome
  friend bool operator==(const CellOutcome& a, const CellOutcome& b) {
    return a.label == b.label && a.attractor == b.attractor && a.steps_to_converge == b.steps_to_converge &&
           a.steps_to_fall == b.steps_to_fall && a.fall_reason == b.fall_reason &&
           ((std::isnan(a.probability) && std::isnan(b.probability)) || a.probability == b.probability);
  }
};

/// How one start is followed (direct maps; the identification of cell-mapping groups).
struct FollowOptions {
  long max_steps = 50;           ///< steps per start, in [1, 10^6]
  double convergence_tol = 1e-6; ///< max-norm distance to an orbit point that counts as converged, in (0, 1)
  int max_period = 8;            ///< longest period detected by recurrence, in [1, 64]
  NewtonOptions newton;          ///< polishing of a recurrence (its period is set per recurrence)
  /// Walkers stepped together on SIMD lanes (sim/ensemble_step_map.hpp): 0 = auto (the default:
  /// the widest that pays on this processor), 1 = one at a time on StepMap (the reference), else one of
  /// allowed_lane_counts(). Arc-foot maps use lanes when passive or under a controller that holds
  /// its torque over a step (per-step laws, policies); others run one at a time.
  /// Labels agree with lanes = 1 on >= 99.9% of cells (a walk's rounding differs by ~1e-12).
  int lanes = 0;
  /// Throws std::invalid_argument whose message starts with the field name.
  void validate() const;
  /// Tolerance under which two polished orbits are one attractor: max(convergence_tol, 1e-8).
  double match_tol() const { return std::max(convergence_tol, 1e-8); }
};

/// Follows starts at one slope: a per-worker object (its own StepMap and controller clones)
/// looking up and registering attractors in a registry.
class CellFollower {
 public:
  CellFollower(const ModelPtr& model, const IntegratorOptions& integrator, const Controller& ctl, double slope,
               const FollowOptions& opt, AttractorRegistry& registry);
  ~CellFollower();
  CellFollower(const CellFollower&) = delete;
  CellFollower& operator=(const CellFollower&) = delete;

  /// Starts a unit of work (a row of cells, a cell group) against `registry`, with fresh controller
  /// clones, so that what the unit computes depends on nothing this follower did before.
  void restart(AttractorRegistry& registry);

  /// Walks from section state s0 and labels it.
  CellOutcome follow(const StateVector& s0);
  /// Labels starts start(0 .. count-1), calling done(i, outcome) for each (in any order): on
  /// ensemble lanes when FollowOptions::lanes allows it, else one after another with follow().
  /// The outcomes depend only on the starts and the registry's attractors, not on timing.
  void follow_all(const std::function<StateVector(long)>& start, long count,
                  const std::function<void(long, const CellOutcome&)>& done);
  /// Rough terrain: walks start(i) for up to FollowOptions::max_steps steps on
  /// TerrainStream(terrain, slope, seed, first_stream + i) as walk() does (each step's slope drawn
  /// before it, the steps chained from the post-impact state) and labels it by survival: walking
  /// (every step walked), fell (steps_to_fall, fall_reason) or invalid; no attractor is sought.
  /// `terrain` resolved (its mean set). On ensemble lanes when FollowOptions::lanes allows it;
  /// calls done(i, outcome) for each start, in any order.
  void survive_all(const std::function<StateVector(long)>& start, long count, const Terrain& terrain,
                   std::uint64_t seed, std::uint64_t first_stream,
                   const std::function<void(long, const CellOutcome&)>& done);
  /// One step from s (for cell mapping); a next state that is not a valid start counts as a fall.
  StepResult step(const StateVector& s, long step_index);
  /// Steps from each start(0 .. count-1) (valid starts) as step() does, calling on_step(i, w, r)
  /// after its w-th step (w = 1, 2, ...); true steps it again from r.section. On ensemble lanes
  /// when FollowOptions::lanes allows it (starts interleaved, in no promised order), else one
  /// start after another. What on_step sees depends only on the start, to the lanes' rounding.
  void step_all(const std::function<StateVector(long)>& start, long count,
                const std::function<bool(long i, int w, const StepResult& r)>& on_step);
  /// Newton from s at `period` (reduced to the orbit's minimal period); registers a stable orbit
  /// and returns its id, or 0 if Newton fails or the orbit is unstable.
  int polish(const StateVector& s, int period);
  StepMap& step_map() { return map_; }

 private:
  // One start's walk in progress: its section states so far, the periods polished, the steps.
  struct Walk {
    std::vector<StateVector> hist;
    std::uint64_t tried = 0;
    long k = 0;
  };
  // Labels at once (invalid, or on a known attractor), else starts w.
  std::optional<CellOutcome> begin(Walk& w, const StateVector& s0);
  // After step k of w: the label if the walk ends here.
  std::optional<CellOutcome> advance(Walk& w, StepResult r);
  int near_known(const StateVector& s, double* dist = nullptr);
  // A step whose next state is not a valid start ends there, as a fall (step() and step_all()).
  void end_outside_starts(StepResult& r) const;
  // survive_all's outcome after step k of a walk, or nullopt if it walks on.
  std::optional<CellOutcome> survival(const StepResult& r, long k) const;

  StepMap map_;
  std::unique_ptr<Controller> proto_, ctl_, polish_ctl_;
  double slope_;
  FollowOptions opt_;
  AttractorRegistry* registry_;
  std::vector<Attractor> known_;
  long known_version_ = -1;
  Walk walk_;
  std::unique_ptr<EnsembleStepMap> ensemble_;  // when lanes allow it for this model and controller
  std::vector<Walk> walks_;                    // one per lane
  std::vector<long> job_;                      // the start each lane walks
};

struct DirectBasinOptions {
  BasinGrid grid;
  double slope = 0.0;  ///< [rad], finite, |slope| < pi/2
  FollowOptions follow;
  int threads = 0;     ///< thread budget, in [0, 4096]; 0 = all cores. Results do not depend on it.
  /// Other processes to share the rows with (MPI ranks); null: this process only. Results do not depend on it.
  ItemDistributor* distributor = nullptr;
  /// The ground (not resolved: a mean left out is `slope`). Flat (the default): cells labelled by
  /// attractor. Otherwise cell c (its BasinGrid::cell number) walks TerrainStream(terrain, slope,
  /// terrain.seed, c) and is labelled by survival (CellFollower::survive_all), since no walk on rough
  /// ground converges to an attractor of the flat map; the controller sees each step's slope, or
  /// without preview the terrain's mean (WalkTerrain::view).
  WalkTerrain terrain;
  /// Cells labelled by survival (a terrain that is not flat), not by attractor.
  bool by_survival() const { return !terrain.flat(); }
  /// Also checks that a terrain profile holds a walk (OptionError "steps").
  void validate(const WalkerModel& model) const;
  /// Threads that will run (resolves 0; never more than there are rows).
  int resolved_threads() const;
};

/// A basin map by any method.
struct BasinMap {
  std::string method;               ///< "direct", "cell" (simple cell mapping), "gcm"
  BasinGrid grid;
  double slope = 0.0;
  std::vector<CellOutcome> cells;   ///< by cell number (BasinGrid::cell)
  std::vector<Attractor> attractors;///< ids 1..K in attractor_less order; attractors[id - 1]
  std::vector<char> row_done;       ///< which rows were computed (all, unless interrupted)
  long finished_rows() const;
  bool complete() const;
  /// Labels CellLabel::unfinished every cell of a row not done (`all`: every cell, for a cell
  /// mapping, whose labels come from the whole map's analysis), so that an interrupted map says
  /// which cells it did not label instead of leaving them at CellOutcome's default.
  void mark_unfinished(bool all = false);
  const Attractor* attractor(int id) const {
    return id >= 1 && id <= static_cast<int>(attractors.size()) ? &attractors[static_cast<std::size_t>(id - 1)] : nullptr;
  }
};

/// Cells of each outcome.
struct BasinCounts {
  long total = 0, converged = 0, walking = 0, fell = 0, invalid = 0, outside = 0;
  long unfinished = 0;  ///< cells of an interrupted map that were not labelled (0 for a complete map)
  std::vector<long> per_attractor;  ///< by id - 1
};
BasinCounts count_outcomes(const BasinMap& m);

/// Rows finished by an interrupted run (provisional attractor ids as in `attractors`).
struct BasinPartial {
  std::vector<Attractor> attractors;
  std::vector<std::pair<long, std::vector<CellOutcome>>> rows;
};

/// Run control of direct_basin_map().
struct BasinHooks {
  /// Checked before each row starts: once true, the rows in progress finish and the run returns
  /// with the rows before the first unfinished one (finished rows after it are dropped: they may
  /// depend on it).
  const std::atomic<bool>* stop = nullptr;
  /// Each finished row with its cells (provisional attractor ids), in row order, never concurrently.
  std::function<void(long row, const std::vector<CellOutcome>& cells)> on_row_done;
  /// The attractors a row found (provisional id), just before that row's on_row_done.
  std::function<void(const Attractor&)> on_attractor;
};

/// The direct map over opt.grid. The result, attractor orbits included, is that of mapping the
/// rows one after another in order (cells in order within a row) with one registry: it does not
/// depend on the number of threads or on their timing, and a run resumed from the rows before its
/// first unfinished one (what an interrupted run keeps) gives it too. Final ids follow
/// attractor_less. Throws std::invalid_argument for bad options.
BasinMap direct_basin_map(const ModelPtr& model, const IntegratorOptions& integrator, const Controller& ctl,
                          const DirectBasinOptions& opt, const BasinPartial& previous = {},
                          const BasinHooks& hooks = {});

/// Renumbers the registry's attractors by attractor_less, dropping those no cell refers to, and
/// rewrites the cells' ids (used by every method at the end of a map).
void finalize_attractor_ids(BasinMap& m, const std::vector<Attractor>& registered);

/// Fraction of cells of two maps on the same grid with the same outcome: the same label, and for
/// converged cells attractors that are the same (same_attractor with `tol`).
double basin_agreement(const BasinMap& a, const BasinMap& b, double tol);

/// The options and everything else a map depends on, as stored in meta.json and compared when
/// resuming: model, controller, integrator, slope, grid, follow options, and a terrain that is not
/// flat (with its seed and preview; flat adds nothing, as before terrains).
nlohmann::json direct_basin_parameters(const WalkerModel& model, const Controller& ctl,
                                       const IntegratorOptions& integrator, const DirectBasinOptions& opt);
nlohmann::json follow_options_json(const FollowOptions& f);

}  // namespace saunter::analysis
