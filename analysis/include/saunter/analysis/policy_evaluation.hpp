#pragma once
/// The evaluation set of hip-torque controllers (docs/learning.md, "The evaluation set"): a fixed,
/// seeded set of (slope, start) cases over the training range, each walked for a fixed number of
/// steps; success is walking all of them and settling on a period-1 gait (on rough terrain, where
/// the section never settles: walking all of them). Any controller can be evaluated (learned
/// policies, energy shaping, the passive walker), so the figures compare.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "saunter/analysis/gait_table.hpp"
#include "saunter/analysis/walk_terrain.hpp"
#include "saunter/control/controller.hpp"

namespace saunter {
class ItemDistributor;
}

namespace saunter::analysis {

struct EvaluationSetOptions {
  double slope_min = 0.02, slope_max = 0.16;  ///< [rad]
  int slopes = 15;                ///< evenly spaced, both ends included (1: slope_min), >= 1
  int per_slope = 10;             ///< random starts per slope, >= 0
  double perturbation = 0.2;      ///< relative, per coordinate, uniform in [-p, p], in [0, 1)
  std::uint64_t seed = 1;         ///< of the random starts (the gait centres do not depend on it)
  long steps = 100;               ///< steps walked per case, >= 2
  /// Converged: max over the last `window` steps of max_i |s_{k+1} - s_k|_i below `convergence_tol`.
  double convergence_tol = 1e-3;
  int window = 10;                ///< in [1, steps]
  bool include_table3 = true;     ///< seed Table 3 states a and b at their own slopes (arc-foot only)
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

struct EvaluationCase {
  std::string label;   ///< "a", "b" (Table 3) or "s<slope index>-<k>" (perturbed)
  bool table3 = false;
  int slope_index = -1;  ///< index into EvaluationSet::slopes (-1 for Table 3 cases)
  double slope = 0.0;    ///< [rad]
  StateVector start;     ///< section state
};

struct EvaluationSet {
  EvaluationSetOptions options;
  std::vector<double> slopes;          ///< the grid
  std::vector<GaitTableEntry> gaits;   ///< the passive period-1 gait per grid slope (the centres)
  std::vector<EvaluationCase> cases;   ///< Table 3 first, then slope by slope
  /// The ground of every case: case i walks on TerrainStream(terrain at the case's slope, seed, i).
  /// Not flat: success is walking all the steps (a section on rough ground does not settle).
  WalkTerrain terrain;
};

/// The set for `model`. Perturbed starts that cannot start a step (model invalid_start) are drawn
/// again from the same stream; nothing else about a start is checked, so a set may hold starts no
/// controller saves. Throws std::invalid_argument on bad options, or if no slope of the grid has a
/// passive period-1 gait to centre the perturbations on (with per_slope > 0); OptionError("steps")
/// if the cases would walk past a terrain profile that does not wrap.
EvaluationSet build_evaluation_set(const ModelPtr& model, const IntegratorOptions& iopt,
                                   const EvaluationSetOptions& opt = {}, const WalkTerrain& terrain = {});

struct CaseResult {
  long steps_walked = 0;
  bool fell = false;
  FallReason fall_reason = FallReason::none;
  bool converged = false;        ///< walked all steps and the convergence criterion holds
  /// Flat terrain: converged; rough terrain: walked all steps (the convergence criterion cannot
  /// hold there but on the gentlest ground, so it says nothing about the controller).
  bool succeeded = false;
  bool success() const { return succeeded; }
  long converged_at = -1;        ///< first step k after which every change is below the tolerance (-1: none)
  double final_change = NAN;     ///< max-norm of s_N - s_{N-1} over the last two walked states
  double window_change = NAN;    ///< max over the last `window` steps of that max-norm
  double mean_abs_u = 0.0;       ///< mean over walked steps of sqrt(int u^2 dt / T) [N m] (|u| for per-step laws)
  double mean_step_period = 0.0; ///< over walked steps [s]
  StateVector final_state;       ///< the last section state reached
};

struct SlopeSuccess {
  double slope = 0.0;
  int cases = 0, successes = 0, walked = 0;
  double rate() const { return cases ? static_cast<double>(successes) / cases : 0.0; }
};

/// "converged", "walking" (all steps, not converged) or the fall reason.
std::string outcome(const CaseResult& r);

struct Table3Outcome {
  std::string label;
  double slope = 0.0;
  std::string outcome;  ///< as outcome()
  long steps_walked = 0;
  long converged_at = -1;
};

struct EvaluationSummary {
  int cases = 0, successes = 0, walked = 0, converged = 0;
  double success_rate = 0.0;    ///< successes (CaseResult::success) over all cases
  double walked_rate = 0.0;     ///< walked all steps (no fall), over all cases
  double converged_rate = 0.0;  ///< converged among the cases that walked all steps
  double mean_converged_at = NAN;  ///< mean converged_at over the successes that converged
  std::vector<SlopeSuccess> per_slope;  ///< the perturbed cases of each grid slope
  std::vector<Table3Outcome> table3;    ///< the Table 3 cases, in the order of the set
};

struct EvaluationReport {
  std::string controller;             ///< the controller's name()
  std::vector<CaseResult> results;    ///< one per case, in the order of the set
  EvaluationSummary summary;
  double seconds = 0.0;               ///< wall time of evaluate()
  int lanes = 1;                      ///< SIMD lanes the cases walked on (1: the scalar path)
};

struct EvaluationHooks {
  /// Called once per finished case (from the worker threads, never concurrently).
  std::function<void()> on_case_done;
  /// Other processes to share the cases with (MPI ranks); null: this process only.
  ItemDistributor* distributor = nullptr;
};

/// Walks every case of `set` with a clone of `prototype` (one per case), on a budget of `threads`
/// threads (>= 0; 0: all cores; 1: in the calling thread). Results do not depend on the thread count.
/// `lanes` (as --lanes: 0 auto, 1 the scalar path, else a count of allowed_lane_counts()) walks the
/// cases together on SIMD lanes where the model, controller and integrator allow it
/// (EnsembleStepMap::supports); each case then agrees with the scalar walk to the integrator's
/// rounding, and does not depend on the lane count above 1 either.
EvaluationReport evaluate(const EvaluationSet& set, const Controller& prototype, const ModelPtr& model,
                          const IntegratorOptions& iopt, int threads = 2, const EvaluationHooks& hooks = {},
                          int lanes = 0);

/// The lanes evaluate() walks on for `lanes` (validated; throws OptionError naming "lanes").
int evaluation_lanes(int lanes, const WalkerModel& model, const Controller& ctl, const IntegratorOptions& iopt);

/// Summary of `results` for `set` (what evaluate() puts in the report).
EvaluationSummary summarize_evaluation(const EvaluationSet& set, const std::vector<CaseResult>& results);

}  // namespace saunter::analysis
