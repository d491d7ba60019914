#pragma once
/// Job `basin`: a basin-of-attraction map over a slice (or box) of the section state, by direct
/// simulation of every cell or by simple / generalized cell mapping; cell CSV, attractor CSV, PNG.
/// The direct method is interruptible and resumable by rows, and takes rough terrain (--terrain:
/// cell c walks terrain stream c, labelled by survival); the cell mappings take only flat ground.
#include <optional>
#include <string>

#include "saunter/app/basin_settings.hpp"
#include "saunter/app/job_result.hpp"
#include "saunter/app/model_spec.hpp"
#include "saunter/app/result_table.hpp"
#include "saunter/app/run_context.hpp"
#include "saunter/app/start_state.hpp"
#include "saunter/app/terrain_settings.hpp"

namespace saunter::app {

struct BasinOptions {
  ModelSpec model;
  BasinGridSpec grid;
  BasinMethodSettings method;
  std::string init = "default";       ///< base section state: default | a | b | v1,v2,...
  std::optional<double> slope;        ///< [rad]; default: the init state's (required with values)
  bool polish = false;                ///< move the base to the period-1 gait Newton finds from init
  std::string controller = "passive";
  std::string out = "basin.csv";      ///< cell CSV
  std::string attractors;             ///< attractor CSV (default: <out stem>_attractors.csv)
  std::string png;                    ///< image (default: <out stem>.png)
  bool no_png = false;                ///< write no image
  int pixel = 0;                      ///< image pixels per cell, in [0, 64] (0: at least 400 pixels a side)
  TerrainSettings terrain;            ///< not flat: direct method only, cells labelled by survival

  /// Every option's range that needs no model (OptionError naming the field); runs nothing. A
  /// terrain that is not flat with a cell mapping is refused (OptionError "terrain").
  void validate() const;
};

/// The options of `basin`, for every front end.
const OptionSpec<BasinOptions>& basin_options_spec();

class BasinResult final : public JobResult {
 public:
  BasinOptions options;
  ModelPtr model;
  std::string controller;
  analysis::BasinMethod method = analysis::BasinMethod::direct;
  StartState base;
  analysis::BasinGrid grid;
  analysis::BasinGrid mapped_grid;   ///< cell mappings: the grid actually mapped (a thin box around a slice)
  std::vector<StateVector> unheld;   ///< cell mappings: orbit points reached from the slice outside mapped_grid
  analysis::FollowOptions follow;
  analysis::BasinMap map;
  analysis::BasinCounts counts;
  bool by_survival = false;          ///< rough terrain: cells labelled walking / fell, no attractors
  long resumed_rows = 0;
  double elapsed_seconds = 0.0;
  std::string attractor_path, png_path;  ///< resolved; png_path "" when no image is written
  int pixel = 1;
  nlohmann::json meta;
  std::string interrupted_note;
  std::string failure_note;  ///< a cell mapping whose numerics failed (NumericalFailure)

  bool complete() const override { return !failure_note.empty() || map.complete(); }
  std::string failure() const override { return failure_note; }
  void write_files() const override;
  nlohmann::json json() const override;
  void report(std::ostream& os) const override;
  std::string interruption() const override { return interrupted_note; }
};

BasinResult run_basin(const BasinOptions& options, const RunContext& ctx);

/// The cell CSV's columns: one row per cell (first axis fastest): its indices, its centre, its
/// coordinates along the directions (direction mode), label, attractor, steps to converge or fall,
/// fall reason, probability (gcm); blanks (NaN) where a value does not apply.
ResultTable basin_cells_table(const WalkerModel& model, const analysis::BasinMap& map);
/// The attractor CSV's columns: one row per orbit point of each attractor, with its multipliers
/// and the cells and share of its basin.
ResultTable basin_attractors_table(const WalkerModel& model, const analysis::BasinMap& map);

}  // namespace saunter::app
