#pragma once
/// Final-state (orbit) diagram over slope: at each slope, iterate the step map, drop a transient,
/// record the section states that remain, estimate the period (distinct points) and the largest
/// Lyapunov exponent of the map. Parallel over slopes; interruptible, with a checkpoint to resume.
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
  long transient = 200;    ///< steps walked and dropped at each slope, in [0, 10^8]
  long record = 64;        ///< steps recorded after the transient (M), in [2, 10^6]; slope_count x record <= 5e7
  StateVector start;       ///< section state the walks start from (section_dim values)
  OrbitStartMode mode = OrbitStartMode::fixed_start;
  /// Thread budget, in [0, 4096]; 0 = all cores (resolve_threads). Results do not depend on it
  /// (but `chunks` = 0 takes its resolved value).
  int threads = 0;
  /// continue_from_previous only: the slope range is split into this many contiguous chunks, each
  /// walked in slope order and seeded from `start` (the parallelism of the inherently sequential
  /// continuation). 0 = one chunk per thread. Results depend on it, not on `threads`.
  long chunks = 0;
  bool lyapunov = true;      ///< compute the largest Lyapunov exponent (needs step-map Jacobians)
  double cluster_tol = 1e-6; ///< max-norm distance below which two section states are one point, > 0

  /// Throws std::invalid_argument whose message starts with the bad field's name.
  void validate() const;
  /// validate(), and that `start` has the model's section dimension and can start a step at every
  /// slope of the grid (message starting with "start").
  void validate(const WalkerModel& model) const;
  /// Slope i of the grid [rad], i in [0, slope_count).
  double slope(long i) const;
  /// Threads that will run (resolves 0, never more than there are work items).
  int resolved_threads() const;
  /// Chunks of continue_from_previous (resolves 0; at most slope_count); 0 in fixed_start mode.
  long resolved_chunks() const;
};

/// The final-state data of one slope.
struct SlopeOrbit {
  long index = 0;      ///< position on the slope grid
  double slope = 0.0;  ///< [rad]
  FallReason fall_reason = FallReason::none;
  bool fell() const { return fall_reason != FallReason::none; }
  long fall_step = 0;              ///< 1-based step of this slope's walk that fell (transient included)
  double fall_step_period = 0.0;   ///< how long the falling step lasted before the fall
  long first_step = 0;             ///< step index of states[0]: transient + 1
  std::vector<StateVector> states; ///< recorded section states, after steps first_step, first_step + 1, ...
  std::vector<double> step_periods;///< the recorded steps' periods
  int distinct_points = 0;         ///< clusters of the recorded states (0 if it fell)
  /// The period: the smallest p <= record/2 with |s[k+p] - s[k]| <= cluster_tol (max-norm) along
  /// the whole record; nothing if it fell, is chaotic or is unresolved.
  std::optional<int> period;
  /// Largest Lyapunov exponent per step (natural log): exact for a resolved period-p orbit,
  /// log(spectral radius of the product of the last p Jacobians) / p; otherwise the Benettin
  /// estimate. NaN if not computed (lyapunov off, or a fall).
  double lyapunov = NAN;
  double lyapunov_benettin = NAN;  ///< the Benettin estimate over all recorded steps
  double mean_step_period = NAN;   ///< over the recorded steps walked
  /// The last section state reached (where a continuation goes on), if the walk did not fall.
  const StateVector* final_state() const { return fell() || states.empty() ? nullptr : &states.back(); }
};

/// How a slope is classified in summaries.
enum class OrbitRegime { periodic, chaotic, unresolved, fell };
/// "period" (the periodic regime), "chaotic", "unresolved", "fell".
std::string to_string(OrbitRegime r);
/// fell; periodic if a period was resolved; chaotic if not, with more than record/2 distinct
/// points and a Lyapunov exponent > 0; unresolved otherwise (e.g. slow convergence near a
/// bifurcation, or no exponent computed).
OrbitRegime regime(const SlopeOrbit& o);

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

/// The diagram at one slope from section state `start` (uses a clone of `ctl`).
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
  long finished() const;
  bool complete() const { return finished() == static_cast<long>(slopes.size()); }
};

/// The diagram over opt's slope grid. `previous`: slopes finished by an interrupted run with the
/// same options (kept, not recomputed; in continue mode they seed the next slope of their chunk).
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

/// Orbit CSV: slope, step, <section names>, step_period, status, fall_reason. One row per recorded
/// step (status walked); a fall adds one row (status fell, the step that fell, its duration until
/// the fall, empty section columns).
std::vector<std::string> orbit_csv_header(const WalkerModel& model);
void write_orbit_csv(const std::filesystem::path& path, const WalkerModel& model, const OrbitDiagram& d);
/// Summary CSV: slope, status, fall_reason, fall_step, period_estimate, lyapunov, mean_step_period,
/// distinct_points (empty fields where a value does not apply).
std::vector<std::string> orbit_summary_header();
void write_orbit_summary_csv(const std::filesystem::path& path, const OrbitDiagram& d);

/// The checkpoint of a running diagram whose output is `out`: `out.partial` (orbit CSV rows),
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
