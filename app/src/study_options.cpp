#include "saunter/app/study_job.hpp"

namespace saunter::app {

const OptionSpec<StudyOptions>& study_options_spec() {
  static const OptionSpec<StudyOptions> spec = [] {
    OptionSpec<StudyOptions> s;
    // Read as "is this the quick study": the quick study's grids differ from the default's.
    s.add_access<bool>(
        "quick", [](const StudyOptions& o) { return o.orbit_slopes == StudyOptions::quick().orbit_slopes; },
        [](StudyOptions& o, bool v) {
          if (v) o = StudyOptions::quick();
        },
        "small grids and few slopes (at most about 2 minutes on 2 cores)");
    s.add("out", &StudyOptions::out, "output folder (report.md, report.html, one folder per stage)")
        .as(OptionRole::output);
    return s;
  }();
  return spec;
}

}  // namespace saunter::app
