// saunter plot: the standard figure of a CSV saunter wrote (chosen by the kind its meta.json
// records), drawn by gnuplot from a script written beside the figure that can be edited and rerun.
#include <memory>

#include "commands.hpp"
#include "saunter/app/plot_job.hpp"

namespace saunter::cli {
namespace {

struct Flags {
  app::PlotOptions o;
  bool json = false;
};

}  // namespace

Command add_plot(CLI::App& app) {
  auto f = std::make_shared<Flags>();
  app::PlotOptions& o = f->o;
  app.add_option("file", o.input, "a CSV written by saunter, with <name>.meta.json beside it")->required();
  app.add_option("--out", o.out, "figure (default: <file stem>.png beside the CSV)");
  app.add_option("--format", o.format, "png, svg or pdf (default: the extension of --out, else png)");
  app.add_option("--size", o.size, "W,H: pixels (png, svg) or inches (pdf); default by the number of panels");
  app.add_flag("--json", f->json, "print one JSON document on stdout instead of the summary");
  return {[f] {
            const Session s(0, false, false);
            return finish(app::run_plot(f->o, s.context()), f->json);
          },
          {{"input", "FILE"}}};
}

}  // namespace saunter::cli
