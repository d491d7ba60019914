#pragma once
/// Job `metastability`: the mean first-passage time (MFPT, the expected steps before a fall) of a
/// gait on rough terrain, over a list of roughness values, for one or more controllers, by Monte
/// Carlo walks and by the Markov chain on a meshed section (docs/metastability.md).
#include <optional>
#include <string>
#include <vector>

#include "saunter/analysis/first_passage_estimate.hpp"
#include "saunter/analysis/metastability_chain.hpp"
#include "saunter/app/job_result.hpp"
#include "saunter/app/model_spec.hpp"
#include "saunter/app/option_spec.hpp"
#include "saunter/app/result_table.hpp"
#include "saunter/app/run_context.hpp"
#include "saunter/app/terrain_settings.hpp"

namespace saunter::app {

struct MetastabilityOptions {
  ModelSpec model;
  std::optional<double> slope;  ///< mean slope [rad]; default: that of the start
  /// Start of every walk, and the cell the chain's MFPT is read at: "gait" (the passive period-1
  /// gait at the slope), or a start as simulate takes it (default | a | b | v1,v2,...).
  std::string init = "gait";
  std::vector<std::string> controllers{"passive"};  ///< one MFPT curve each
  TerrainSettings terrain{.terrain = "normal"};      ///< the family; its spread comes from `sd`
  std::vector<double> sd{0.025, 0.03, 0.04};         ///< roughness values [rad]
  std::string method = "both";  ///< mc | chain | both
  // Monte Carlo
  long walks = 1000;        ///< walks per roughness and controller
  long max_steps = 10000;   ///< step cap of a walk (then censored)
  int lanes = 0;            ///< SIMD lanes (0: automatic, 1: scalar)
  // Markov chain
  long cells = 32;          ///< cells per section coordinate at the first level
  double box = 0.4;         ///< mesh: the start +- box x max(|start_k|, 0.1) per coordinate
  std::string mesh = "reach"; ///< auto (a pilot's reachable box) | reach (cells grown from the start) | box | "lo:hi,..." per section coordinate
  int nodes = 32;           ///< terrain quadrature nodes
  int levels = 3;           ///< refinement levels at most (cells doubled per coordinate each)
  double tolerance = 0.02;  ///< refinement ends when the MFPT changes by less than this
  /// Report each chain's MFPT extrapolated over its last two meshes (mfpt_extrapolation.hpp), and
  /// end the refinement also when that settles; false: the finest mesh's own MFPT.
  bool extrapolate = true;
  std::string out = "mfpt.csv";  ///< one row per controller, roughness and method
  std::string qsd;               ///< quasi-stationary distribution CSV ("": <out stem>_qsd.csv)

  /// Every option's range and how they combine (OptionError naming the field); runs nothing.
  void validate() const;
  /// The qsd file the run writes.
  std::string qsd_path() const;
};

const OptionSpec<MetastabilityOptions>& metastability_options_spec();

/// One MFPT figure: a controller at a roughness by one method.
struct MfptRow {
  std::string controller;
  double roughness = 0.0;
  std::string method;   ///< "monte-carlo" or "chain"
  /// [steps]; MC: the 95% interval. Chain: the MFPT extrapolated over the last two meshes and its
  /// band (with `extrapolate` and two levels), else the finest mesh's and +- its last change.
  double mfpt = 0.0, lo = 0.0, hi = 0.0;
  double fall_rate = 0.0;                  ///< per step
  long cells = 0, nodes = 0, walks = 0, falls = 0, censored = 0;
  long steps = 0;                          ///< MC: steps walked in all
  double lambda = 0.0;                     ///< chain: largest eigenvalue of the transient block
  double mfpt_qsd = 0.0;                   ///< chain: MFPT from the quasi-stationary distribution
  double mfpt_mesh = NAN;                  ///< chain: the finest mesh's own MFPT from the start [steps]
  std::string status;                      ///< chain: refinement status; MC: ""
};

/// The quasi-stationary distribution of one chain, for the qsd CSV.
struct QsdSlice {
  std::string controller;
  double roughness = 0.0;
  analysis::MeshBox mesh;
  std::vector<long> lattice;  ///< a reachable mesh's cells (state i is mesh cell lattice[i]); empty: every cell
  std::vector<double> qsd, steps_to_fall;
};

class MetastabilityResult final : public JobResult {
 public:
  MetastabilityOptions options;
  ModelPtr model;
  StateVector start;
  double slope = 0.0;
  std::vector<MfptRow> rows;
  std::vector<std::vector<analysis::ChainLevel>> refinements;  ///< per chain row, its levels
  std::vector<QsdSlice> qsd;
  nlohmann::json meta;
  long units_done = 0, units = 0, resumed_units = 0;
  std::string interrupted_note;

  ResultTable table() const;
  ResultTable qsd_table() const;
  bool complete() const override { return units_done == units; }
  void write_files() const override;
  nlohmann::json json() const override;
  void report(std::ostream& os) const override;
  std::string interruption() const override { return interrupted_note; }
};

/// Validates everything, then runs every (controller, roughness) unit in order, each kept in the
/// checkpoint <out>.partial.json as it finishes.
MetastabilityResult run_metastability(const MetastabilityOptions& options, const RunContext& ctx);

}  // namespace saunter::app
