#pragma once
/// What a job gets from the front end that runs it, besides its options: when to stop, where to
/// report progress, how many threads it may use, whether to resume, and what to record as the
/// command that made its outputs.
#include <atomic>
#include <functional>
#include <string>

#include "saunter/app/progress_sink.hpp"
#include "saunter/util/item_distributor.hpp"

namespace saunter::app {

struct RunContext {
  /// Set (by a signal handler, another thread, Python's Ctrl-C) to stop a long job between units of
  /// work; finished work stays in its checkpoint. Null: never stop.
  const std::atomic<bool>* stop = nullptr;
  /// Progress of long jobs; null: silent.
  ProgressSink* progress = nullptr;
  /// Worker threads, >= 0; 0: all cores. Results never depend on it.
  int threads = 0;
  /// Other processes (MPI ranks) that share the job's parallel loops; null: this process alone.
  /// Every process runs the job with the same options; only the one that gathers() reads
  /// checkpoints and writes files. Results never depend on it.
  ItemDistributor* distributor = nullptr;
  /// Continue from the checkpoint an interrupted run left (the same options are required).
  bool resume = false;
  /// Recorded in every meta.json as the command that made the file ("" for a library call).
  std::string command_line;
  /// How the user continues an interrupted run (the CLI: the command line with --resume); shown
  /// in the job's interruption message.
  std::string resume_hint = "run the job again with RunContext::resume set";
  /// Notes on the run's course for a person (a piece taken from a checkpoint, a finished run of a
  /// study); null: dropped. The CLI prints them on stderr.
  std::function<void(const std::string&)> log;
  /// A test hook: called by a job made of jobs (the study) at every boundary between two of its
  /// jobs or stages, with the moment's name ("before stage orbit", "after job orbit/orbit.csv",
  /// "before the report"), so that a test can stop the run at each moment without a timer; null:
  /// nothing. The CLI sets it from SAUNTER_TEST_SIGNAL_AT (cli/cli_common.cpp).
  std::function<void(const std::string&)> at_boundary;

  /// Whether this process writes the job's files and checkpoints (false on the other MPI ranks).
  bool writes() const { return !distributor || distributor->gathers(); }
  bool stop_requested() const { return stop && stop->load(); }
  void note(const std::string& line) const {
    if (log) log(line);
  }
  void boundary(const std::string& moment) const {
    if (at_boundary) at_boundary(moment);
  }
};

}  // namespace saunter::app
