#pragma once
/// Basins by cell mapping (Hsu) over a BasinGrid: a 2-D slice or a 3-D box of the section.
///
/// Simple cell mapping: each cell's centre is mapped one step; the image's cell is its successor. A
/// slice of a higher-dimensional section is embedded in a box a few cells deep (`depth`), so that
/// images keep their off-slice coordinates, and read off the box's middle layer. Falls go to a sink
/// node, invalid starts to another; an image outside the grid is followed for up to
/// `outside_steps` more steps until it re-enters (else an "outside" sink). The cell-to-cell graph
/// is a CSparse matrix; its strongly connected components (cs_dl_scc) that no edge leaves are the
/// periodic groups, and each cell's domain is the group its chain of images ends in.
///
/// Generalized cell mapping: samples^dim points per cell give transition probabilities (a sparse
/// Markov matrix); the closed communicating classes (again cs_dl_scc) are the persistent groups,
/// and the probabilities of absorption into each are solved with UMFPACK from (I - Q) X = R.
///
/// Groups are identified with attractors by walking (CellFollower, as a direct map does) from up to
/// 8 of their cells, and failing that by Newton polishing from the group at periods 1..max_period
/// (accepted if the orbit lies within one cell of the group). Cells then get the same labels as in
/// a direct map.
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "saunter/analysis/basin_map.hpp"

namespace saunter::analysis {

enum class CellMappingMethod { simple, generalized };
/// "cell" / "gcm" (the --method names).
std::string to_string(CellMappingMethod m);

struct CellMappingOptions {
  BasinGrid grid;
  double slope = 0.0;  ///< [rad], finite, |slope| < pi/2
  CellMappingMethod method = CellMappingMethod::simple;
  /// Generalized: sample points per axis and cell, on a regular sub-grid (samples^dim per cell),
  /// in [1, 16]. Deterministic: no random draws.
  int samples = 3;
  /// Steps an image outside the grid is followed to see whether it re-enters, in [0, 10^4].
  long outside_steps = 10;
  /// A grid with fewer axes than the section (a 2-D slice of a 3-D section) is embedded in a box
  /// `depth` cells deep along each left-out direction (the missing coordinates, or the normals of a
  /// plane), centred on the slice, and the map is read off the box's middle layer; images keep
  /// their off-slice coordinates instead of being projected onto the slice. Odd, in [1, 99]; 0:
  /// no embedding (images are projected onto the slice: a cruder approximation).
  int depth = 5;
  /// Half-width of the embedding along each left-out direction (> 0); default: 1/8 of the model's
  /// plausible section box along it.
  std::optional<double> depth_span;
  /// Section states the embedding must contain (the attractors seen from the slice, see
  /// slice_attractor_points): the box is widened symmetrically along a left-out direction, at the
  /// same cell width, up to 99 cells, until it holds them. An attractor outside the box is
  /// invisible to cell mapping: its basin would map "outside".
  std::vector<StateVector> hold;
  FollowOptions follow;  ///< walks and polishing that identify the groups
  int threads = 0;       ///< thread budget, in [0, 4096]; 0 = all cores. Results do not depend on it.
  void validate(const WalkerModel& model) const;
  int resolved_threads() const;
};

/// Graph nodes beyond the cells: sinks, each mapping to itself.
struct CellSinks {
  long fell, invalid, outside;
  explicit CellSinks(long cells) : fell(cells), invalid(cells + 1), outside(cells + 2) {}
};

/// Simple cell mapping on a graph: node i has the one successor image[i] (sinks map to themselves),
/// reached in weight[i] steps of the underlying map.
struct SimpleCellAnalysis {
  std::vector<std::vector<long>> groups;  ///< the periodic groups (closed SCCs), nodes ascending
  std::vector<long> group;                ///< per node: the group its chain ends in
  std::vector<long> steps;                ///< per node: weight summed along the chain to its group
  std::vector<long> last;                 ///< per node: the last node of its chain before the group (itself in a group)
};
SimpleCellAnalysis analyze_simple_cell_map(const std::vector<long>& image, const std::vector<int>& weight);

/// One transition of a Markov chain.
struct Transition {
  long from = 0, to = 0;
  double p = 0.0;
};
/// A finite Markov chain on nodes 0..n-1 (the probabilities out of each node sum to 1).
struct MarkovAnalysis {
  std::vector<std::vector<long>> persistent;  ///< closed communicating classes, nodes ascending
  std::vector<long> persistent_of;            ///< per node: its persistent group, or -1 (transient)
};
MarkovAnalysis analyze_markov_chain(long n, const std::vector<Transition>& t);
/// Probabilities of absorption of every node into each of `classes` (each a set of persistent
/// groups merged into one outcome): result[k * n + i]. One UMFPACK factorisation of I - Q over the
/// transient nodes.
std::vector<double> absorption_probabilities(long n, const std::vector<Transition>& t, const MarkovAnalysis& a,
                                             const std::vector<std::vector<long>>& classes);

/// Run control of cell_mapping_basin_map().
struct CellMappingHooks {
  /// Checked before each row of cells is mapped: once true, the run returns an incomplete map.
  const std::atomic<bool>* stop = nullptr;
  /// Called with the number of cells of each row once it is mapped (progress), never concurrently.
  std::function<void(long cells)> on_cells_mapped;
  /// Other processes (MPI ranks) that map rows of cells too; null: this process alone. Every
  /// process calls cell_mapping_basin_map with the same options; the others return an incomplete
  /// map, the gathering one the map of a single process.
  ItemDistributor* distributor = nullptr;
};

/// The grid actually cell-mapped: opt.grid, or the box it is embedded in (see `depth` and `hold`),
/// whose middle layer along the added axes is opt.grid.
BasinGrid cell_mapping_grid(const WalkerModel& model, const CellMappingOptions& opt);

/// The orbit points of the stable attractors reached by walks (opt.follow) from up to
/// `per_axis` evenly spaced cell centres along each axis of the slice opt.grid: what the embedding
/// must hold for cell mapping to see the attractors that the slice's starts converge to.
/// Deterministic (sequential walks in a fixed order).
std::vector<StateVector> slice_attractor_points(const ModelPtr& model, const IntegratorOptions& integrator,
                                                const Controller& ctl, const CellMappingOptions& opt,
                                                int per_axis = 8);

/// The points of `points` that lie outside `grid` (the mapped box).
std::vector<StateVector> points_outside(const BasinGrid& grid, const std::vector<StateVector>& points);

/// The basin map by simple or generalized cell mapping (method "cell" or "gcm"). Steps to converge
/// or fall are counted along the chain of cells (simple); generalized maps give the probability
/// of the labelled outcome instead (steps empty). Throws std::invalid_argument for bad options.
BasinMap cell_mapping_basin_map(const ModelPtr& model, const IntegratorOptions& integrator, const Controller& ctl,
                                const CellMappingOptions& opt, const CellMappingHooks& hooks = {});

nlohmann::json cell_mapping_parameters(const WalkerModel& model, const Controller& ctl,
                                       const IntegratorOptions& integrator, const CellMappingOptions& opt);

}  // namespace saunter::analysis
