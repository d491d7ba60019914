#pragma once
/// Basin size over slope ("basin continuation"): at each slope of a grid, a basin map over the same
/// cell grid (direct, simple or generalized cell mapping) and the fraction of its cells in each
/// attractor's basin (an area fraction of a 2-D slice, a volume fraction of a 3-D box) and in each
/// other outcome. Attractors of consecutive slopes are joined into branches. Resumable by slope.
#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "saunter/analysis/basin_map.hpp"
#include "saunter/analysis/cell_mapping.hpp"
#include "saunter/io/partial_results.hpp"
#include "saunter/util/item_distributor.hpp"

namespace saunter::analysis {

enum class BasinMethod { direct, cell, gcm };
/// "direct", "cell", "gcm".
std::string to_string(BasinMethod m);
/// Throws OptionError on "method" unless s is direct, cell or gcm.
BasinMethod parse_basin_method(const std::string& s);

struct BasinSweepOptions {
  BasinGrid grid;          ///< the same cells at every slope
  double slope_min = 0.0;  ///< [rad], finite, |slope| < pi/2
  double slope_max = 0.0;  ///< >= slope_min (equal only with slope_count 1)
  long slope_count = 1;    ///< evenly spaced slopes including both ends, in [1, 10^5]
  BasinMethod method = BasinMethod::direct;
  FollowOptions follow;
  int samples = 3;          ///< gcm: sample points per axis and cell
  long outside_steps = 10;  ///< cell mappings
  int depth = 5;            ///< cell mappings of a slice: see CellMappingOptions::depth
  std::optional<double> depth_span;
  int threads = 0;          ///< slopes at a time (each map on one thread), or a lone slope's map; 0 = all cores
  /// Attractors of consecutive slopes are one branch when Newton from the earlier one's orbit at
  /// the later slope lands on the later one; failing that, when they have the same period and
  /// their orbits lie within this max-norm distance of each other. > 0.
  double branch_tol = 0.05;
  void validate(const WalkerModel& model) const;
  double slope(long i) const;
  /// The options of the cell mapping at slope i.
  CellMappingOptions cell_mapping(long i) const;
  /// Cells computed per slope (a cell mapping of a slice maps its embedding box).
  long cells_per_map(const WalkerModel& model) const;
};

/// One attractor at one slope.
struct SweepAttractor {
  Attractor attractor;  ///< id: local to the slope (1..K, attractor_less order)
  long cells = 0;
  int branch = 0;       ///< >= 1, assigned over the whole sweep (see join_branches)
};

/// The basin sizes at one slope.
struct SlopeBasins {
  long index = 0;
  double slope = 0.0;
  long total = 0, walking = 0, fell = 0, invalid = 0, outside = 0;
  std::vector<SweepAttractor> attractors;
};

/// The counts of one map.
SlopeBasins slope_basins(long index, const BasinMap& m);

/// Run control of basin_sweep().
struct BasinSweepHooks {
  /// Checked between slopes and inside each map; a slope stopped mid-way is dropped.
  const std::atomic<bool>* stop = nullptr;
  /// Each finished slope (branch ids not yet assigned), never concurrently. Slopes run `threads`
  /// at a time, so they may finish out of grid order.
  std::function<void(const SlopeBasins&)> on_slope_done;
  /// Progress: cells (or rows' cells) finished, from one thread at a time.
  std::function<void(long cells)> on_cells;
  /// Shares the slopes over processes (MPI ranks); every process calls basin_sweep alike, and only
  /// the gatherer passes the finished slopes of a checkpoint.
  ItemDistributor* distributor = nullptr;
};

/// The sweep over opt's slopes; `previous`: slopes finished by an interrupted run with the same
/// options (kept). Slopes in order of the grid; an interrupted sweep returns the finished ones.
/// Branches are joined when the sweep completes. Throws std::invalid_argument for bad options.
std::vector<SlopeBasins> basin_sweep(const ModelPtr& model, const IntegratorOptions& integrator, const Controller& ctl,
                                     const BasinSweepOptions& opt, std::vector<SlopeBasins> previous = {},
                                     const BasinSweepHooks& hooks = {});

/// Continues an orbit (an attractor at slope `from`) to slope `to`, if it can.
using OrbitContinuation = std::function<std::optional<Attractor>(const Attractor& orbit, double from, double to)>;

/// Assigns branch ids in slope order. An attractor continues the branch of an attractor of the
/// previous slope whose continuation (if `continuation` is given) is the same attractor, else of the
/// nearest one with the same period within `tol`; each branch is continued once; otherwise it starts
/// a new branch.
void join_branches(std::vector<SlopeBasins>& slopes, double tol, const OrbitContinuation& continuation = {});

nlohmann::json basin_sweep_parameters(const WalkerModel& model, const Controller& ctl,
                                      const IntegratorOptions& integrator, const BasinSweepOptions& opt);

/// The checkpoint of a running sweep whose output is `out`: one block of rows per finished slope
/// in `out.partial`, the last one marking the slope complete.
class BasinSweepCheckpoint {
 public:
  static std::vector<PartialStream> streams(const WalkerModel& model);
  static bool exists(const std::filesystem::path& out, const WalkerModel& model);
  static void remove(const std::filesystem::path& out, const WalkerModel& model);
  static std::vector<SlopeBasins> load(const std::filesystem::path& out, const WalkerModel& model,
                                       const BasinSweepOptions& opt, const nlohmann::json& parameters);
  BasinSweepCheckpoint(const std::filesystem::path& out, const WalkerModel& model, const nlohmann::json& meta,
                       const std::vector<SlopeBasins>& finished = {});
  void append(const SlopeBasins& s);
  void close() { files_.close(); }

 private:
  int dim_;
  PartialResults files_;
};

}  // namespace saunter::analysis
