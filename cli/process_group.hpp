#pragma once
// The processes one command runs on: this process alone, or, in a build with MPI started by mpirun
// or srun, the ranks of the MPI job (docs/distributed.md). Every rank parses the same command line
// and runs the same job; rank 0 prints and writes, the others run the items rank 0 hands them and
// stay silent (what they would print is kept, to pass on an error only they saw).
#include <memory>
#include <string>

#include "saunter/util/item_distributor.hpp"

namespace saunter::cli {

class ProcessGroup {
 public:
  /// Starts MPI if an MPI launcher started this process and MPI is built in. Throws
  /// std::runtime_error if MPI cannot start.
  ProcessGroup(int* argc, char*** argv);
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  /// The ranks' distributor; null for a single process.
  ItemDistributor* distributor() const;
  /// Whether this process prints and writes (rank 0, or a single process).
  bool primary() const;
  /// For a command whose loops are not shared: from now on rank 0 runs as a single process (no
  /// distributor), and the others run nothing. Returns whether this process runs the command.
  bool run_alone();
  /// The end of the command on every rank; returns the exit code (rank 0's on every rank, or the
  /// code of a rank that failed where rank 0 did not, whose error rank 0 then prints).
  int finish(int exit_code);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The group main() made (null before and after): what each command's run context shares its loops over.
ItemDistributor* current_distributor();
/// The exit code of a rank that left a loop because rank 0 ended the job: it tells nothing.
inline constexpr int kExitJobEnded = -1;

}  // namespace saunter::cli
