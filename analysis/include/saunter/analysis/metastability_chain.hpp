#pragma once
/// Metastable walking on rough terrain as a Markov chain (Byl & Tedrake, "Metastable walking
/// machines", IJRR 2009): the section state is meshed into cells, the slope of each step is drawn
/// independently from a terrain quadrature (slopes with weights), and each cell's centre (or a
/// lattice of samples in it) is stepped at every slope. The chain's transient states are the
/// cells; a fall, or an image outside the mesh, goes to the one absorbing state "fallen". From it:
/// the expected steps to a fall from every cell (the mean first-passage time, MFPT), the largest
/// eigenvalue lambda of the transient block Q and its left eigenvector (the quasi-stationary
/// distribution), and a mesh-refinement driver. The interface takes plain inputs (a mesh box, the
/// quadrature as two vectors, a step function), so it knows nothing of how terrain is described.
#include <cmath>
#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "saunter/model/walker_model.hpp"
#include "saunter/sim/integrator_options.hpp"

namespace saunter {
class Controller;
class ItemDistributor;
class MessageChannel;
}

namespace saunter::analysis {

/// A box of cells over the section state: cells[k] equal cells along section coordinate k
/// between lo[k] and hi[k] (every coordinate is an axis, so d = section_dim, 1 to 3).
struct MeshBox {
  StateVector lo, hi;       ///< corners [section units], d values each, lo < hi, finite
  std::vector<long> cells;  ///< cells per coordinate, d values, each >= 1

  int dim() const { return static_cast<int>(cells.size()); }
  long cell_count() const;
  /// Cell number of per-coordinate indices (first coordinate fastest) and back.
  long cell(const long* index) const;
  void index(long cell, long* index) const;
  double width(int k) const { return (hi[k] - lo[k]) / static_cast<double>(cells[static_cast<std::size_t>(k)]); }
  /// The section state at cell coordinates u (d values; u[k] in [0, 1] spans cell `cell` along k).
  StateVector point(long cell, const double* u) const;
  StateVector centre(long cell) const;
  /// The cell containing s (half-open cells [lo, lo + width)), or nothing outside the box or if
  /// s is not finite.
  std::optional<long> locate(const StateVector& s) const;
  /// The same box with cells[k] * factor cells along every coordinate.
  MeshBox refined(long factor) const;
  /// Throws OptionError: "mesh.cells" (1 to 3 coordinates, each >= 1, at most max_cells cells:
  /// 10^9 for a box whose every cell is a state, 2^62 for a lattice a reachable mesh picks its
  /// cells from), "mesh.lo"/"mesh.hi" (d finite values, lo < hi).
  void validate(double max_cells = 1e9) const;
};

/// Steps a batch of section states, each on its own slope: the chain's step function. One per
/// worker thread (made by a ChainStepperFactory), so it may keep its own integrator.
class ChainStepper {
 public:
  virtual ~ChainStepper() = default;
  /// For every i: images[i] = the section state after one step from starts[i] on slope
  /// slopes[i] [rad], or nothing if the walker fell (or starts[i] is not a valid start). images
  /// has the size of starts on return. Each image must depend only on its own (start, slope),
  /// never on the batch, so the chain is the same whatever the threads.
  virtual void step(const std::vector<StateVector>& starts, const std::vector<double>& slopes,
                    std::vector<std::optional<StateVector>>& images) = 0;
};
/// Makes a stepper for one worker; called lazily from that worker's thread.
using ChainStepperFactory = std::function<std::unique_ptr<ChainStepper>()>;

/// A stepper calling `step(section, slope)` for each point; `step` must be thread-safe.
ChainStepperFactory pointwise_stepper(std::function<std::optional<StateVector>(const StateVector&, double)> step);
/// One StepMap step per point, each worker with its own StepMap and a clone of `controller`
/// (which must hold no per-walk state: the chain's state is the section state alone). A start the
/// model refuses (invalid_start), a fall, or a next state that is not a valid start is a fall.
ChainStepperFactory step_map_stepper(const ModelPtr& model, const IntegratorOptions& integrator, const Controller& controller);

struct MetastabilityChainOptions {
  /// Without reach_from: the box whose every cell is a state of the chain (Byl & Tedrake).
  /// With it: the lattice the chain's cells are taken from.
  MeshBox mesh;
  /// A section state inside the mesh: the chain's states are then only the cells reachable from
  /// its cell through transitions that do not fall (Saglam & Byl's mesh grown over the
  /// reachable set), found breadth first. A strongly contracting walker's reachable set is thin
  /// (the arc-foot gait's third multiplier is 0.02: the set is nearly a surface), so the same
  /// number of states buys a lattice many times finer than a box over the same region.
  std::optional<StateVector> reach_from;
  /// A reachable mesh's states at most, >= 1; it also stops where its transitions would pass
  /// max_memory. Cells found beyond either are not added, their transitions count as falls,
  /// and the chain says it was truncated.
  long max_cells = 1L << 40;
  /// Terrain quadrature: the slope [rad] of each node and its probability (weights >= 0, summing
  /// to 1 within 1e-9); at least one node.
  std::vector<double> slopes, weights;
  /// Samples per coordinate inside each cell, in [1, 16]: a k^d lattice at (j + 1/2)/k of the
  /// cell, each sample taking 1/k^d of each node's weight. 1 (the default) steps the centre only,
  /// Byl & Tedrake's cell mapping. k > 1 is Ulam's method (the chain of a state spread uniformly
  /// over its cell): a cell whose fall boundary or image boundary cuts through it gets the
  /// fraction it should, instead of all or nothing, so the MFPT varies smoothly with the mesh;
  /// it costs k^d steps per cell and node, which at equal cost buys k more cells per
  /// coordinate, so refinement stays the main lever and k = 1 the default.
  int samples = 1;
  /// Thread budget, >= 0, 0 = all cores. Results are bit for bit the same for every budget.
  int threads = 0;
  /// Bytes the transition lists may take, > 0: cells x nodes x samples^d x 16 (a target index
  /// and a probability per image) before duplicates merge. The LU factors of (I - Q) come on top;
  /// their fill depends on how far the images spread, is reported as factor_nonzeros, and is
  /// left to UMFPACK (std::bad_alloc if it runs out).
  double max_memory = 4.0e9;
  /// How (I - Q) is solved: automatic (BiCGSTAB above 2,000 cells, falling back to the LU as
  /// MetastabilityChain::solver says), or always the one named (lu, bicgstab: BiCGSTAB still
  /// falls back to the LU where it fails, so that a result is always given).
  enum class Solver { automatic, lu, bicgstab };
  Solver solver = Solver::automatic;
  /// Other processes (MPI ranks) to share the stepping of a reachable mesh's rounds with, and the
  /// channel on which this process, the gatherer, announces each round to them (they wait in
  /// serve_metastability_chains). Null: this process alone. A box is stepped here alone. The chain
  /// is the same bits for any number of processes: a block's transitions travel as bytes.
  ItemDistributor* distributor = nullptr;
  MessageChannel* channel = nullptr;
  /// Once true, the chain gives up (and says `stopped`) before its next block of a box, round of
  /// a reachable mesh or linear solve, and a refinement before its next level: a long chain
  /// answers an interrupt within one round or solve.
  const std::atomic<bool>* stop = nullptr;
  /// Inverse iteration for lambda: at most this many solves, in [1, 10^5].
  int max_iterations = 500;
  /// Converged when ||Q^T q - lambda q||_1 <= eigen_tol * (1 - lambda) with ||q||_1 = 1 (so that
  /// 1/(1 - lambda) is good to about eigen_tol relative), or when the residual reaches its
  /// rounding floor (64 eps: 1 - lambda then good to about 1e-14 absolutely), in (0, 1).
  double eigen_tol = 1e-10;

  /// The memory estimate above [bytes]; for a reachable mesh, min(max_cells, lattice cells)
  /// stand for the cells.
  double memory_estimate() const;
  /// Throws OptionError naming the field: mesh.*, "slopes" (finite, one per weight, at least
  /// one), "weights" (>= 0, sum 1), "samples", "threads", "max_memory" (with the estimate, when
  /// the chain would exceed it; not checked for a reachable mesh, whose size is found as it
  /// grows: max_cells bounds it), "max_iterations", "eigen_tol", "reach_from" (inside the mesh),
  /// "max_cells".
  void validate() const;
};

/// How the inverse iteration for lambda ended. Not converging is a result, not an exception.
struct ChainEigenReport {
  bool converged = false;
  int iterations = 0;      ///< solves with (I - Q)^T done
  double residual = NAN;   ///< ||Q^T q - lambda q||_1 at the end, q the QSD (sum 1)
  /// "" or what to know: "some cells never fall" (lambda = 1, nothing iterated), that the
  /// iteration lost positivity (solves beyond double precision, lambda NaN), or that 1 - lambda
  /// is below 1e-12 (its order of magnitude only).
  std::string note;
};

/// The chain and what it gives.
struct MetastabilityChain {
  MeshBox mesh;
  /// A reachable mesh's cells (mesh cell numbers, increasing): state i is cell lattice[i].
  /// Empty for a box, where state i is cell i.
  std::vector<long> lattice;
  bool truncated = false;  ///< a reachable mesh reached max_cells (its MFPT is then a lower bound)
  bool stopped = false;    ///< options.stop ended the solve: the times and lambda are not to be used
  long nodes = 0;    ///< terrain nodes
  int samples = 1;   ///< samples per coordinate per cell
  /// Transitions between cells, by source cell: cell i goes to to[k] with probability prob[k] for
  /// k in [ptr[i], ptr[i+1]), targets increasing; fall[i] is its probability of falling (or of
  /// leaving the mesh) in one step. Per cell, fall[i] + sum of prob = 1 to rounding.
  std::vector<long> ptr, to;
  std::vector<double> prob, fall;

  /// Expected steps to a fall from each cell [steps], the step that falls counted (a cell that
  /// falls at once has 1). +infinity where a fall is not certain: the cell can reach cells from
  /// which no fall is reachable (a closed set of the mesh, e.g. on gentle terrain).
  std::vector<double> steps_to_fall;
  long never_fall_cells = 0;  ///< cells with infinite steps_to_fall
  /// Whether every finite steps_to_fall is at least 1 and at most 10^12: the condition of
  /// (I - Q) is about the largest MFPT, so beyond that double precision leaves few digits (on very
  /// gentle terrain the solve even turns negative). lambda, from the QSD's fall flux, stays
  /// accurate further (to 1 - lambda ~ 1e-13, below which the eigen report says so).
  bool times_resolved = true;
  /// Largest eigenvalue of Q (1 if some cells never fall), the per-step survival of the
  /// quasi-stationary walker; 1 - lambda is computed as sum_i qsd_i fall_i (no cancellation).
  double lambda = NAN;
  /// The quasi-stationary distribution, the left eigenvector of Q for lambda, sum 1 (empty if
  /// lambda = 1).
  std::vector<double> qsd;
  double mfpt_qsd = NAN;     ///< sum of qsd_i steps_to_fall_i [steps] (infinity if lambda = 1)
  double mfpt_lambda = NAN;  ///< 1 / (1 - lambda) [steps]; equals mfpt_qsd for an exact eigenvector
  ChainEigenReport eigen;
  /// How (I - Q) was solved: "bicgstab" (Eigen's BiCGSTAB, Jacobi preconditioned, relative
  /// residual 1e-13, for chains above 2,000 cells whose times stay below 10^7) or "lu" (UMFPACK:
  /// small chains, and wherever BiCGSTAB did not converge or its times were too long to trust).
  std::string solver;
  long solver_iterations = 0;  ///< BiCGSTAB iterations in all solves (0 for the LU)
  long factor_nonzeros = 0;  ///< nonzeros of the LU factors of (I - Q) (their memory: about 12 bytes each); 0 without LU
  double build_seconds = 0.0, solve_seconds = 0.0;  ///< wall time of stepping and of the solves

  /// States of the chain: the mesh's cells, or a reachable mesh's.
  long cell_count() const { return lattice.empty() ? mesh.cell_count() : static_cast<long>(lattice.size()); }
  /// The mesh cell of state i.
  long cell_of(long i) const { return lattice.empty() ? i : lattice[static_cast<std::size_t>(i)]; }
  /// The state of the cell holding s (a section state, d values), nothing outside the mesh or
  /// (reachable mesh) outside the reached cells.
  std::optional<long> state_of(const StateVector& s) const;
  /// steps_to_fall of the state holding `start`, nothing where state_of has none.
  std::optional<double> mfpt_from(const StateVector& start) const;
};

/// Builds the chain (every cell's points stepped at every node, in parallel over blocks of cells)
/// and solves it: (I - Q) t = 1 by one UMFPACK factorisation, which the inverse iteration for
/// lambda reuses. Throws OptionError (options.validate()), NumericalFailure if UMFPACK fails.
MetastabilityChain build_metastability_chain(const MetastabilityChainOptions& options, const ChainStepperFactory& stepper);

/// On a process other than the gatherer: steps the blocks of the reachable meshes the gatherer
/// builds, every round it announces on opt.channel, until it calls end_remote_chains. opt holds
/// the gatherer's slopes, weights, samples, threads, distributor and channel (its mesh comes with
/// each block); `stepper` steps the same walker and controller.
void serve_metastability_chains(const MetastabilityChainOptions& opt, const ChainStepperFactory& stepper);
/// On the gatherer: tells every other process that no more rounds follow (one call per
/// serve_metastability_chains they run). Does nothing without a distributor and channel.
void end_remote_chains(const MetastabilityChainOptions& opt);

/// Mesh refinement: chains on finer and finer meshes until the MFPT from `start` changes by
/// less than `tolerance` (relative) from one level to the next, or (with `extrapolate`) its
/// extrapolation over the mesh does (mfpt_extrapolation.hpp).
struct ChainRefinementOptions {
  MetastabilityChainOptions chain;  ///< its mesh is the first level
  StateVector start;                ///< the gait's section state [section units], inside the mesh
  double tolerance = 0.02;          ///< relative change of the MFPT from start, in (0, 1)
  int max_levels = 6;               ///< levels at most, in [2, 30] (without `cells`)
  /// Extrapolate each level's MFPTs with the previous level's (Richardson, order 2 in ln MFPT),
  /// and end the refinement also when the extrapolated MFPT from start settles.
  bool extrapolate = true;
  /// Explicit cells per coordinate of each level (each a mesh.cells for the same box); empty:
  /// the first level's doubled per coordinate at every level.
  /// cells[k] of a reachable mesh is its lattice (chain.reach_from, if set, is the start).
  std::vector<std::vector<long>> cells;
  /// Throws OptionError: chain.* (for the first level), "start", "tolerance", "max_levels", "cells".
  void validate() const;
};

struct ChainLevel {
  std::vector<long> cells;      ///< cells per coordinate
  long cell_count = 0;
  double mfpt_start = NAN;      ///< steps_to_fall of the start's cell [steps]
  double lambda = NAN;
  double mfpt_lambda = NAN;     ///< 1 / (1 - lambda) [steps]
  double relative_change = NAN; ///< |mfpt_start - previous| / previous (NaN at the first level)
  /// With the previous level (ChainRefinementOptions::extrapolate; NaN at the first level, where
  /// the spacing does not shrink by one ratio in every coordinate, or the level is truncated):
  double mfpt_extrapolated = NAN;         ///< mfpt_start extrapolated to a zero spacing [steps]
  double mfpt_lambda_extrapolated = NAN;  ///< mfpt_lambda extrapolated likewise [steps]
  /// The band of mfpt_extrapolated in ln(MFPT): the larger of 1.25 x the correction
  /// (MfptExtrapolation::log_error) and ln(1 + extrapolated_change); 3 x the correction where
  /// there is no previous extrapolation to confirm the order.
  double extrapolation_error = NAN;
  double extrapolated_change = NAN;       ///< |mfpt_extrapolated - previous| / previous
  double observed_order = NAN;            ///< observed_mesh_order over this level and the two before
  bool eigen_converged = false;
  bool truncated = false;       ///< a reachable mesh stopped at max_cells
  double seconds = 0.0;         ///< build and solve [s]
};

struct ChainRefinement {
  std::vector<ChainLevel> levels;
  /// Why it ended: "converged", "max_levels", "cells" (the given sequence ran out), "max_memory"
  /// (the next level would exceed chain.max_memory), "max_cells" (a reachable mesh reached
  /// chain.max_cells; that level is the last), "infinite" (two levels never fall from start),
  /// "stopped" (chain.stop: the levels finished before it are kept, `finest` is not to be used).
  std::string status;
  bool converged() const { return status == "converged"; }
  MetastabilityChain finest;  ///< the last level's chain
};

/// Runs the refinement; OptionError from options.validate(), a first level over max_memory
/// included.
ChainRefinement refine_metastability_chain(const ChainRefinementOptions& options, const ChainStepperFactory& stepper);

}  // namespace saunter::analysis
