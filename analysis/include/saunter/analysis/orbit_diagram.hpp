#pragma once
/// Final-state (orbit) diagram over slope: at each slope, iterate the step map until the orbit
/// has settled on a stable cycle (or a cap), record the section states that follow, and give the
/// period and the largest Lyapunov exponent of the map with its uncertainty; falls are told apart
/// by whether a stable period-1 gait exists there. Parallel over slopes; interruptible, with a
/// checkpoint to resume.
#include <atomic>
#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "saunter/sim/step_map.hpp"

namespace saunter {
class PartialResults;
class ItemDistributor;
}

namespace saunter::analysis {

/// Where each slope's walk starts.
enum class OrbitStartMode {
  fixed_start,             ///< every slope starts from OrbitDiagramOptions::start
  continue_from_previous,  ///< from the previous slope's final state (start after a fall)
};
/// "fixed_start" / "continue_from_previous".
std::string to_string(OrbitStartMode m);

struct OrbitDiagramOptions {
  double slope_min = 0.0;  ///< [rad], finite, |slope| < pi/2
  double slope_max = 0.0;  ///< [rad], >= slope_min (equal only with slope_count 1)
  long slope_count = 1;    ///< evenly spaced slopes including both ends, in [1, 10^7]
  /// Steps walked and dropped at least at each slope, in [0, 10^8]. The walk goes on past them
  /// until it has settled on a cycle (see SlopeOrbit::settled), at most max(transient,
  /// transient_max) steps.
  long transient = 200;
  /// The cap of the adaptive transient, in [0, 10^8]; at most `transient` (e.g. 0) gives a fixed
  /// transient of `transient` steps.
  long transient_max = 10000;
  long record = 64;        ///< steps recorded after the transient (M), in [2, 10^6]; slope_count x record <= 5e7
  StateVector start;       ///< section state the walks start from (section_dim values)
  OrbitStartMode mode = OrbitStartMode::fixed_start;
  /// Thread budget, in [0, 4096]; 0 = all cores (resolve_threads). Results do not depend on it.
  int threads = 0;
  /// fixed_start: slopes walked together on SIMD lanes (sim/ensemble_step_map.hpp), 0 = auto (the
  /// default), 1 = one at a time, else one of allowed_lane_counts(). Passive arc-foot walkers only
  /// (others walk one at a time). A lane chains its steps from the post-impact state as the scalar
  /// walk does; its orbit agrees with lanes = 1 to the lanes' rounding (about 1e-13 in the states:
  /// their sin/cos are vectorised) and is the same bits for every lane count > 1, thread count and
  /// rank count. Recorded in meta.json, not part of the checkpoint's parameters.
  int lanes = 0;
  /// Other processes to share the slopes (or chunks) with (MPI ranks); null: this process only.
  /// Results do not depend on it. Not part of the parameters.
  ItemDistributor* distributor = nullptr;
  /// continue_from_previous only: the slope range is split into this many contiguous chunks, each
  /// walked in slope order from its first slope's start (the parallelism of the inherently
  /// sequential continuation), in [1, 10^7]. Results depend on it, never on `threads`.
  long chunks = 1;
  /// Compute the largest Lyapunov exponent: exact for a settled cycle (from its Newton
  /// monodromy matrix), estimated over Jacobian blocks after the record otherwise.
  bool lyapunov = true;
  /// Orbits that did not settle: at most this many steps with Jacobians for the block estimate of
  /// the exponent (a warm-up block and at least kLyapunovMinBlocks blocks of kLyapunovBlock steps),
  /// in [(kLyapunovMinBlocks + 1) kLyapunovBlock, 10^8].
  long lyapunov_steps = 5000;
  /// Max-norm distance in section units, > 0: two section states are one point (period of the
  /// record, distinct points), and an orbit has settled once it is this close to a stable cycle.
  double cluster_tol = 1e-6;
  /// Where the period-1 gait is looked up from: a section state near the gait at `gait_slope`,
  /// continued by Newton from slope to slope over the grid (period_one_gaits). Empty: no lookup
  /// (falls are not told apart, start_on_gait has nothing to start from).
  StateVector gait_guess;
  double gait_slope = 0.0;  ///< [rad], of gait_guess
  /// Each slope (fixed_start) or each restart of a continuation (its first slope, after a fall)
  /// starts on the period-1 gait of that slope (nudged off it where it is unstable, the nearest
  /// slope's gait where it has none), and from `start` where no gait was found at all.
  bool start_on_gait = false;

  /// Throws std::invalid_argument whose message starts with the bad field's name.
  void validate() const;
  /// validate(), and that `start` has the model's section dimension and can start a step at every
  /// slope of the grid (message starting with "start").
  void validate(const WalkerModel& model) const;
  /// Slope i of the grid [rad], i in [0, slope_count).
  double slope(long i) const;
  /// Threads that will run (resolves 0, never more than there are work items).
  int resolved_threads() const;
  /// Lanes that will run: resolve_lanes(lanes) where the ensemble takes these walkers in fixed
  /// mode, else 1.
  int resolved_lanes(const WalkerModel& model, const Controller& ctl, const IntegratorOptions& integrator) const;
  /// Chunks of continue_from_previous (at most slope_count); 0 in fixed_start mode.
  long resolved_chunks() const;
  /// The most steps walked before the record: max(transient, transient_max).
  long transient_cap() const;
};

/// Block length and minimum block count of the Lyapunov estimate of an unsettled orbit.
inline constexpr long kLyapunovBlock = 100;
inline constexpr long kLyapunovMinBlocks = 10;
/// An exponent is told from zero when it is this many standard errors away from it, and when a
/// perturbation growing (or shrinking) at that rate changes by at least kLyapunovMinEFolds
/// e-folds over the blocks behind it: a slow departure from an unstable cycle has a positive
/// exponent of 1e-5 that is many standard errors from zero and still says nothing of chaos.
inline constexpr double kLyapunovSigmas = 3.0;
inline constexpr double kLyapunovMinEFolds = 10.0;
/// Whether a block estimate `mean` +- `error` over `blocks` blocks (warm-up not counted) is
/// positive (or negative, `sign` -1) beyond its uncertainty by the rules above.
bool lyapunov_beyond_zero(double mean, double error, long blocks, int sign = 1);

/// The period-1 gait at one slope of the grid, as period_one_gaits found it.
enum class GaitStatus {
  not_looked_up,  ///< no lookup was made (no gait_guess)
  none,           ///< Newton, continued from the neighbouring slope, found no period-1 gait here
  stable,         ///< a period-1 gait exists here and is stable (spectral radius < 1)
  unstable,       ///< a period-1 gait exists here and is unstable
};
/// "" (not looked up), "none", "stable", "unstable".
std::string to_string(GaitStatus g);

struct SlopeGait {
  GaitStatus status = GaitStatus::not_looked_up;
  StateVector state;             ///< the gait's section state (found only)
  double spectral_radius = NAN;  ///< of its multipliers (found only)
  bool found() const { return status == GaitStatus::stable || status == GaitStatus::unstable; }
};

/// The final-state data of one slope.
struct SlopeOrbit {
  long index = 0;      ///< position on the slope grid
  double slope = 0.0;  ///< [rad]
  FallReason fall_reason = FallReason::none;
  bool fell() const { return fall_reason != FallReason::none; }
  long fall_step = 0;              ///< 1-based step of this slope's walk that fell (transient included)
  double fall_step_period = 0.0;   ///< how long the falling step lasted before the fall
  /// Step index of states[0] (transient steps + 1); 0 if the walk fell before the record began.
  long first_step = 0;
  bool recorded() const { return first_step > 0; }
  long transient_steps() const { return recorded() ? first_step - 1 : 0; }
  /// The walk came within cluster_tol of a stable cycle (confirmed by Newton) before the
  /// transient cap; if not, the record is what the walk reached at the cap.
  bool settled = false;
  std::vector<StateVector> states; ///< recorded section states, after steps first_step, first_step + 1, ...
  std::vector<double> step_periods;///< the recorded steps' periods
  int distinct_points = 0;         ///< clusters of the recorded states (0 if it fell)
  /// The minimal period of the stable cycle the walk settled on; nothing if it fell or did not settle.
  std::optional<int> period;
  /// Largest Lyapunov exponent per step (natural log). Settled: exact, log(spectral radius of the
  /// cycle's monodromy matrix) / period. Not settled: the mean of the block estimates (see
  /// lyapunov_error). NaN if not computed (lyapunov off, or a fall).
  double lyapunov = NAN;
  /// Standard error of `lyapunov` from the spread of its block means (unsettled orbits; NaN otherwise).
  double lyapunov_error = NAN;
  long lyapunov_steps = 0;         ///< steps with Jacobians behind the block estimate (warm-up included)
  double lyapunov_benettin = NAN;  ///< Benettin's estimate over all those steps (warm-up included)
  double mean_step_period = NAN;   ///< over the recorded steps walked
  GaitStatus gait = GaitStatus::not_looked_up;  ///< the period-1 gait at this slope
  double gait_spectral_radius = NAN;            ///< of that gait, if found
  /// The last section state reached (where a continuation goes on), if the walk did not fall.
  const StateVector* final_state() const { return fell() || states.empty() ? nullptr : &states.back(); }
};

/// How a slope is classified in summaries.
enum class OrbitRegime {
  periodic,     ///< settled on a stable cycle
  chaotic,      ///< did not settle; exponent positive beyond its uncertainty (lyapunov_beyond_zero)
  unsettled,    ///< did not settle; exponent not positive beyond its uncertainty (or not computed)
  fell,         ///< fell, and no stable period-1 gait was found at this slope
  missed_gait,  ///< fell, though a stable period-1 gait exists here: the start is outside its basin
};
/// "period" (the periodic regime), "chaotic", "unsettled", "fell", "missed_gait".
std::string to_string(OrbitRegime r);
OrbitRegime regime(const SlopeOrbit& o);

/// Running estimate of the largest Lyapunov exponent from a stream of step Jacobians: one tangent
/// vector carried through them (Benettin), its log growth averaged over blocks of `block` steps
/// after one warm-up block (the vector aligning with the leading direction); the uncertainty is
/// the standard error of the block means.
class LyapunovBlocks {
 public:
  explicit LyapunovBlocks(long block = kLyapunovBlock);
  void add(const StateMatrix& J);
  long steps() const { return steps_; }
  long blocks() const { return static_cast<long>(means_.size()); }
  /// Mean of the block means (NaN before the first block after warm-up).
  double mean() const;
  /// Standard error of the mean (NaN with fewer than 2 blocks).
  double error() const;
  /// Benettin's estimate over every step added (warm-up included).
  double benettin() const;
  /// The sign is known (lyapunov_beyond_zero either way).
  bool decided() const;
  /// Whether the tangent vector has stayed finite.
  bool ok() const { return ok_; }

 private:
  long block_, steps_ = 0, in_block_ = 0;
  double block_sum_ = 0.0, total_ = 0.0;
  bool ok_ = true;
  Eigen::VectorXd v_, w_;
  std::vector<double> means_;
};

/// The period-1 gait at every grid slope: Newton at opt.gait_slope from opt.gait_guess, then
/// continued slope by slope up and down the grid (tangent predictor, smaller slope steps when
/// Newton fails; the first slope where it fails ends the branch on that side). All not_looked_up
/// without a gait_guess; all none if Newton fails at gait_slope. Stops early (returning what it
/// has) once `stop` is set.
std::vector<SlopeGait> period_one_gaits(StepMap& map, const Controller& ctl, const OrbitDiagramOptions& opt,
                                        const std::atomic<bool>* stop = nullptr);

/// Where slope i starts when opt.start_on_gait: its gait if stable; its gait moved by 1e-4 (a
/// fixed generic direction) if unstable, so that the walk leaves it; the gait of the nearest slope
/// with one if it has none; opt.start if there is no gait at all or the state cannot start a step.
StateVector gait_start(const std::vector<SlopeGait>& gaits, long i, const WalkerModel& model,
                       const OrbitDiagramOptions& opt);

/// Number of clusters of `states` (greedy: a state joins the first cluster whose first member is
/// within `tol` in the max-norm).
int count_distinct_points(const std::vector<StateVector>& states, double tol);
/// The period of `states` as described at SlopeOrbit::period (nothing for fewer than 2 states).
std::optional<int> orbit_period(const std::vector<StateVector>& states, double tol);
/// Benettin's largest-exponent estimate: mean log growth per step of one tangent vector carried
/// through the Jacobians (in order of application), renormalised at each step.
double benettin_exponent(const std::vector<StateMatrix>& jacobians);
/// log(spectral radius of J[n-1] ... J[n-p]) / p: the exponent of a period-p orbit.
double periodic_orbit_exponent(const std::vector<StateMatrix>& jacobians, int p);

/// The diagram at one slope from section state `start` (uses a clone of `ctl`): walks at least
/// opt.transient steps and on until the last `record` states repeat with a period within
/// cluster_tol and Newton finds a stable cycle within cluster_tol of the current state (or until
/// the cap), records `record` steps, then either takes the exact exponent of that cycle or, if
/// it did not settle, walks on with Jacobians for the block estimate (a fall there is a fall).
SlopeOrbit orbit_at_slope(StepMap& map, const Controller& ctl, long index, double slope,
                          const StateVector& start, const OrbitDiagramOptions& opt);

/// Run control of orbit_diagram().
struct OrbitDiagramHooks {
  /// Checked before each slope starts: once true, the slopes in progress finish and the run returns.
  const std::atomic<bool>* stop = nullptr;
  /// Called once per finished slope, in completion order, never concurrently.
  std::function<void(const SlopeOrbit&)> on_slope_done;
};

struct OrbitDiagram {
  std::vector<std::optional<SlopeOrbit>> slopes;  ///< by grid index; empty where not computed
  std::vector<SlopeGait> gaits;                   ///< period_one_gaits over the grid (all not_looked_up without a gait_guess)
  long finished() const;
  bool complete() const { return finished() == static_cast<long>(slopes.size()); }
};

/// The diagram over opt's slope grid. First the period-1 gaits (period_one_gaits, one thread: it
/// is a continuation), then the slopes in parallel. `previous`: slopes finished by an interrupted
/// run with the same options (kept, not recomputed; in continue mode they seed the next slope of
/// their chunk).
/// Throws std::invalid_argument for bad options or a start that is invalid at some slope.
OrbitDiagram orbit_diagram(const ModelPtr& model, const IntegratorOptions& integrator, const Controller& ctl,
                           const OrbitDiagramOptions& opt, std::vector<SlopeOrbit> previous = {},
                           const OrbitDiagramHooks& hooks = {});

/// A run of consecutive computed slopes in one regime (and one period).
struct RegimeRange {
  OrbitRegime regime = OrbitRegime::periodic;
  int period = 0;  ///< for periodic
  double slope_from = 0.0, slope_to = 0.0;
  long count = 0;
};
std::vector<RegimeRange> regime_ranges(const OrbitDiagram& d);

/// The options and everything else the results depend on (model, controller, integrator), as
/// stored in meta.json and compared when resuming.
nlohmann::json orbit_diagram_parameters(const WalkerModel& model, const Controller& ctl,
                                        const IntegratorOptions& integrator, const OrbitDiagramOptions& opt);

/// The checkpoint of a running diagram whose output is `out`: `out.partial` (the orbit CSV's rows),
/// `out.partial.summary` (one row per finished slope, the summary columns plus
/// lyapunov_benettin) and `out.partial.meta.json` (its "parameters" must match to resume).
/// A slope is finished once its summary row is written; both files are flushed once per slope.
class OrbitCheckpoint {
 public:
  static std::filesystem::path orbit_path(const std::filesystem::path& out);
  static std::filesystem::path summary_path(const std::filesystem::path& out);
  static std::filesystem::path meta_path(const std::filesystem::path& out);
  /// Whether any of the three files exists.
  static bool exists(const std::filesystem::path& out);
  static void remove(const std::filesystem::path& out);
  /// The finished slopes of the checkpoint of `out`. Throws std::invalid_argument (one line) if
  /// there is none, it cannot be read, or its parameters differ from `parameters`. A torn last
  /// row or a slope without its summary row is dropped (it will be recomputed).
  static std::vector<SlopeOrbit> load(const std::filesystem::path& out, const WalkerModel& model,
                                      const OrbitDiagramOptions& opt, const nlohmann::json& parameters);

  /// Starts the checkpoint: writes `meta` (must hold "parameters") and the partial files holding
  /// `finished` (atomically), then keeps them open for appending. Throws std::invalid_argument if a
  /// file cannot be created.
  OrbitCheckpoint(const std::filesystem::path& out, const WalkerModel& model, const nlohmann::json& meta,
                  const std::vector<SlopeOrbit>& finished = {});
  ~OrbitCheckpoint();
  OrbitCheckpoint(const OrbitCheckpoint&) = delete;
  OrbitCheckpoint& operator=(const OrbitCheckpoint&) = delete;
  /// Appends one finished slope and flushes; throws std::runtime_error on a write failure.
  void append(const SlopeOrbit& o);
  /// Closes the files (they stay on disk).
  void close();

 private:
  std::unique_ptr<PartialResults> files_;  // the io/partial_results scheme, with two streams
  int section_dim_;
};

}  // namespace saunter::analysis
