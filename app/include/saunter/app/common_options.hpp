#pragma once
/// What the jobs' option descriptions share: the controller option's help, and the settings of a
/// run that every front end takes beside a job's options (threads, resume).
#include <string>

#include "saunter/app/option_spec.hpp"

namespace saunter::app {

/// The help of a controller option: every spec form (docs/control.md).
std::string controller_help();

/// How a job is run, beside its options: the front ends' --threads and --resume (threads=,
/// resume= in Python), described once.
struct RunRequest {
  int threads = 0;      ///< worker threads (0: all cores)
  bool resume = false;  ///< continue from the checkpoint beside the output
};

/// `threads` and/or `resume`, for the jobs that have them.
const OptionSpec<RunRequest>& run_options_spec(bool threads, bool resume);

}  // namespace saunter::app
