// saunter study: the seed paper's study in one run (a pipeline of the other jobs), written as
// DIR/report.md and a self-contained DIR/report.html; finished stages are reused on a rerun.
#include <memory>

#include "commands.hpp"
#include "saunter/app/study_job.hpp"

namespace saunter::cli {
namespace {

struct Flags {
  std::string out = app::StudyOptions{}.out;
  bool quick = false;
  int threads = 0;
  bool json = false;
};

}  // namespace

Command add_study(CLI::App& app) {
  auto f = std::make_shared<Flags>();
  app.add_option("--out", f->out, "output folder (report.md, report.html, one folder per stage)")->capture_default_str();
  app.add_flag("--quick", f->quick, "small grids and few slopes (at most about 2 minutes on 2 cores)");
  app.add_option("--threads", f->threads, "worker threads (0: all cores)")->capture_default_str();
  app.add_flag("--json", f->json, "print one JSON document on stdout");
  return {[f] {
            // --quick swaps in the small study; the folder is the user's either way.
            app::StudyOptions o = f->quick ? app::StudyOptions::quick() : app::StudyOptions{};
            o.out = f->out;
            const Session s(f->threads, false, true);
            return finish(app::run_study(o, s.context()), f->json);
          },
          {}};
}

}  // namespace saunter::cli
