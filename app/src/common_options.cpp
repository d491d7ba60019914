#include "saunter/app/common_options.hpp"

#include "saunter/analysis/closed_loop.hpp"

namespace saunter::app {

std::string controller_help() {
  return std::string(analysis::controller_forms()) + " (Python: also a saunter.Controller or saunter.Policy)";
}

const OptionSpec<RunRequest>& run_options_spec(bool threads, bool resume) {
  const auto make = [](bool t, bool r) {
    OptionSpec<RunRequest> s;
    if (t) s.add("threads", &RunRequest::threads, "worker threads (0: all cores); results never depend on it").at_least(0);
    if (r)
      s.add("resume", &RunRequest::resume,
            "continue an interrupted run from the checkpoint beside the output (same options)");
    return s;
  };
  static const OptionSpec<RunRequest> specs[4] = {make(false, false), make(false, true), make(true, false),
                                                  make(true, true)};
  return specs[(threads ? 2 : 0) + (resume ? 1 : 0)];
}

}  // namespace saunter::app
