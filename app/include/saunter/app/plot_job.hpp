#pragma once
/// Job `plot`: the standard figure of a CSV saunter wrote, chosen by the "kind" in the meta.json
/// beside it, drawn by gnuplot from a script written beside the figure (`<figure stem>.gp`) that
/// reads the CSV by column name, so the figure can be edited and redrawn with `gnuplot fig.gp`.
#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

#include "saunter/app/job_result.hpp"
#include "saunter/app/option_spec.hpp"
#include "saunter/app/run_context.hpp"

namespace saunter::app {

struct PlotOptions {
  std::string input;    ///< a CSV written by saunter, with <name>.meta.json beside it
  std::string out;      ///< figure; default: <input stem>.<format> beside the input (<stem>_figure.png
                        ///< if that name is the basin image the basin command wrote)
  std::string format;   ///< png | svg | pdf; default: out's extension, else png
  std::string size;     ///< "W,H": pixels for png and svg, inches for pdf; "": by the number of panels
};

/// The options of `plot`, for every front end.
const OptionSpec<PlotOptions>& plot_options_spec();

class PlotResult final : public JobResult {
 public:
  PlotOptions options;
  std::string kind;                 ///< the CSV's kind (meta.json "kind")
  std::string format;               ///< png | svg | pdf
  std::filesystem::path figure;     ///< the figure written
  std::filesystem::path script;     ///< the gnuplot script beside it
  std::filesystem::path gnuplot;    ///< the gnuplot executable run
  std::vector<std::string> uses;    ///< files beside the input the figure also reads
  std::string script_text;          ///< what is written to `script`
  std::string note;                 ///< what the figure leaves out (e.g. the layers of a 3-axis box)
  int panels = 1;
  double width = 0, height = 0;     ///< pixels (png, svg) or inches (pdf)
  mutable double elapsed_seconds = 0;  ///< gnuplot's run, measured by write()

  /// Runs gnuplot on the script into a temporary beside the figure, then renames the figure and the
  /// script into place. A gnuplot failure throws IoError naming the figure with gnuplot's message
  /// (nothing is left behind), as does a failed rename.
  void write_files() const override { write(nullptr); }
  using JobResult::write;
  /// The same; `stop` (null: never) is looked at while gnuplot runs: once set, gnuplot is killed and
  /// an IoError says the figure was not written (nothing is left behind).
  void write(const std::atomic<bool>* stop) const;
  nlohmann::json json() const override;
  void report(std::ostream& os) const override;
};

/// Checks the input (the CSV, its meta.json and kind, the files the figure uses), the figure and
/// script paths, the format and size, and that gnuplot can be run, then writes the script text.
/// Throws OptionError or std::invalid_argument on bad input, before anything is written.
PlotResult run_plot(const PlotOptions& options, const RunContext& ctx);

/// The kinds of CSV that have a figure.
const std::vector<std::string>& plot_kinds();

}  // namespace saunter::app
