#pragma once
/// What every job returns: its numbers (members of the concrete result), and the three ways to
/// hand them on, in the spirit of Ceres' Solver::Summary.
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "saunter/util/output_lock.hpp"
#include "saunter/util/output_set.hpp"

namespace saunter::app {

class JobResult {
 public:
  virtual ~JobResult() = default;
  /// False if the run was stopped (RunContext::stop) before the end; its finished work is kept in
  /// its checkpoint and interruption() says how to go on.
  virtual bool complete() const { return true; }
  /// Writes the job's files (CSV, meta.json, images, policies) as one set and clears its
  /// checkpoint. An incomplete result writes what it can stand behind (training: the best policy so
  /// far), or nothing. Throws IoError naming a file that could not be written; every earlier file
  /// of the run, and the checkpoint, are then as they were (OutputSet).
  void write() const {
    OutputSet set;
    write_files();
    set.commit();
  }
  /// The job's JSON document (the CLI's --json).
  virtual nlohmann::json json() const = 0;
  /// The brief report for a person.
  virtual void report(std::ostream& os) const = 0;
  /// Whether report() and json() mean something for an incomplete run.
  virtual bool reports_when_incomplete() const { return false; }
  /// For an incomplete run: what is finished, where it is kept, how to resume.
  virtual std::string interruption() const { return {}; }
  /// Non-empty if the numerics could not produce a result (a NumericalFailure inside the job): why.
  /// Such a result is complete() but write() writes nothing and report() says only this.
  virtual std::string failure() const { return {}; }

  /// The files of write(), each through AtomicFile (so that they join the set) and a checkpoint
  /// removed through OutputSet::after_commit.
  virtual void write_files() const = 0;

  /// Takes the lock of the job's output `out` (option `field`) until the result, and every copy of
  /// it, is gone: a second run on the same output is refused (OptionError) before work. A job takes
  /// one for every file (or folder) it writes, its main output, attractors, summaries, images,
  /// logs and checkpoints alike.
  void lock_output(const std::string& field, const std::filesystem::path& out) {
    output_locks_.push_back(std::make_shared<OutputLock>(field, out));
  }

 private:
  std::vector<std::shared_ptr<OutputLock>> output_locks_;
};

}  // namespace saunter::app
