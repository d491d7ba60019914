#include "saunter/app/plot_job.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "detail/csv_table.hpp"
#include "detail/figures.hpp"
#include "detail/gnuplot_process.hpp"
#include "detail/gnuplot_script.hpp"
#include "detail/plot_style.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/io_error.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/output_path.hpp"
#include "saunter/util/parse_number.hpp"
#include "saunter/util/resources.hpp"

namespace saunter::app {
namespace {

namespace fs = std::filesystem;
using detail::gp_str;

std::string known_kinds() {
  std::string s;
  for (const auto& k : detail::figure_kinds()) s += (s.empty() ? "" : ", ") + k;
  return s;
}

// The meta.json of a CSV, or nullopt if there is none; throws on one that is not JSON.
std::optional<nlohmann::json> read_meta(const fs::path& csv, const std::string& field) {
  const fs::path mp = meta_path_for(csv);
  std::error_code ec;
  if (!fs::is_regular_file(mp, ec)) return std::nullopt;
  std::ifstream in(mp);
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    throw OptionError(field, csv.string(), "its " + mp.filename().string() + " is not a JSON object");
  return j;
}

std::string meta_kind(const nlohmann::json& j) {
  return j.contains("kind") && j["kind"].is_string() ? j["kind"].get<std::string>() : "";
}

// A file the figure uses beside the input: the one its meta.json names, else the one whose
// meta.json has the wanted kind and the same command line (the same run wrote both).
std::optional<fs::path> find_companion(const fs::path& csv, const nlohmann::json& meta, const detail::Companion& c) {
  const fs::path dir = csv.parent_path().empty() ? fs::path(".") : csv.parent_path();
  std::error_code ec;
  auto fits = [&](const fs::path& p) {
    if (!fs::is_regular_file(p, ec) || fs::equivalent(p, csv, ec)) return false;
    const fs::path mp = meta_path_for(p);
    std::ifstream in(mp);
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    return j.is_object() && meta_kind(j) == c.kind;
  };
  if (meta.contains(c.meta_field) && meta[c.meta_field].is_string()) {
    const fs::path named = dir / fs::path(meta[c.meta_field].get<std::string>()).filename();
    if (fits(named)) return named;
  }
  const std::string line = meta.contains("command_line") && meta["command_line"].is_string()
                               ? meta["command_line"].get<std::string>() : "";
  if (line.empty()) return std::nullopt;
  std::vector<fs::path> found;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() < 10 || name.compare(name.size() - 10, 10, ".meta.json") != 0) continue;
    std::ifstream in(it->path());
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (!j.is_object() || meta_kind(j) != c.kind || !j.contains("file") || !j["file"].is_string()) continue;
    if (!j.contains("command_line") || j["command_line"] != line) continue;
    const fs::path p = dir / fs::path(j["file"].get<std::string>()).filename();
    if (fits(p)) found.push_back(p);
  }
  std::sort(found.begin(), found.end());
  if (found.empty()) return std::nullopt;
  return found.front();
}

// A CSV read whole, refused up front if it would not fit in memory.
detail::CsvTable read_table(const fs::path& p) {
  std::error_code ec;
  const auto bytes = fs::file_size(p, ec);
  if (!ec) require_memory("input", p.string(), detail::CsvTable::memory_estimate(static_cast<double>(bytes)), "reading it");
  return detail::CsvTable::read(p);
}

// How the script's folder names `p`.
std::string relative_to(const fs::path& p, const fs::path& dir) {
  std::error_code ec;
  const fs::path a = fs::weakly_canonical(fs::absolute(p, ec), ec);
  const fs::path b = fs::weakly_canonical(fs::absolute(dir.empty() ? fs::path(".") : dir, ec), ec);
  fs::path rel = a.lexically_relative(b);
  return rel.empty() ? a.string() : rel.string();
}

std::string json_str(const nlohmann::json& j, std::initializer_list<const char*> path) {
  const nlohmann::json* p = &j;
  for (const char* k : path) {
    if (!p->is_object() || !p->contains(k)) return "";
    p = &(*p)[k];
  }
  return p->is_string() ? p->get<std::string>() : "";
}

std::string format_of_extension(const fs::path& p) {
  std::string e = p.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (e == ".png" || e == ".svg" || e == ".pdf") return e.substr(1);
  return "";
}

// The gnuplot to run, checked to have the cairo terminal of `format` (Debian's gnuplot-nox has
// them; a gnuplot built without cairo would fail only after the script had been written).
fs::path usable_gnuplot(const std::string& format) {
  const char* env = std::getenv("SAUNTER_GNUPLOT");
  const bool from_env = env && *env;
  const auto gp = detail::find_gnuplot();
  if (!gp) {
    if (from_env) throw OptionError("SAUNTER_GNUPLOT", env, "is not an executable gnuplot");
    throw OptionError("gnuplot", "",
                      "not found on PATH: install gnuplot-nox (Debian: apt-get install gnuplot-nox) or set "
                      "SAUNTER_GNUPLOT to its path");
  }
  const std::string terminal = format == "pdf" ? "pdfcairo" : format == "svg" ? "svg" : "pngcairo";
  const detail::ProcessOutcome probe = detail::run_process(*gp, {"-e", "set terminal " + terminal}, {});
  if (probe.exit_code != 0)
    throw OptionError(from_env ? "SAUNTER_GNUPLOT" : "gnuplot", gp->string(),
                      "cannot draw " + format + " ('set terminal " + terminal +
                          "' failed: " + detail::gnuplot_error_line(probe.errors) +
                          "); install gnuplot-nox, which has the cairo terminals");
  return *gp;
}

std::string terminal_line(const std::string& format, double w, double h) {
  std::ostringstream s;
  if (format == "pdf")
    s << "set terminal pdfcairo size " << format_g(w, 4) << "in," << format_g(h, 4)
      << "in noenhanced font 'Sans,9' linewidth 1 background rgb 'white'";
  else
    s << "set terminal " << (format == "svg" ? "svg" : "pngcairo") << " size " << std::lround(w) << ","
      << std::lround(h) << " noenhanced font 'Sans,13' linewidth 1.2 background rgb 'white'";
  return s.str();
}

// The input's meta.json, checked to describe this CSV with a kind that has a figure.
nlohmann::json checked_input_meta(const PlotOptions& o, const fs::path& input) {
  std::error_code ec;
  if (o.input.empty()) throw OptionError("input", "", "must name a CSV file written by saunter");
  if (!fs::exists(input, ec)) throw OptionError("input", o.input, "no such file");
  if (!fs::is_regular_file(input, ec)) throw OptionError("input", o.input, "is not a regular file");
  const auto meta = read_meta(input, "input");
  if (!meta)
    throw OptionError("input", o.input,
                      "has no " + meta_path_for(input).filename().string() +
                          " beside it (saunter plot draws the CSV files saunter writes, by the kind their meta.json records)");
  const std::string kind = meta_kind(*meta);
  if (kind.empty())
    throw OptionError("input", o.input,
                      "its " + meta_path_for(input).filename().string() +
                          " has no \"kind\" (written by an older saunter? rerun the command that made it)");
  const auto& kinds = detail::figure_kinds();
  if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end())
    throw OptionError("input", o.input,
                      "its " + meta_path_for(input).filename().string() + " has kind '" + kind +
                          "', which has no figure (kinds with one: " + known_kinds() + ")");
  // The set the CSV was written in, as its meta.json records it: a crash between two renames or an
  // edit would make the figure show other numbers than the record says.
  if (const std::string why = check_output_set(meta_path_for(input)); !why.empty())
    throw OptionError("input", o.input,
                      "does not match its " + meta_path_for(input).filename().string() + ": " + why +
                          " (an interrupted write or an edit; rerun the command that made it)");
  // basin.png and basin.csv share basin.meta.json: the kind is the CSV's, not the image's.
  if (const std::string file = json_str(*meta, {"file"}); !file.empty() && file != input.filename().string())
    throw OptionError("input", o.input,
                      "its " + meta_path_for(input).filename().string() + " describes " + file + ", not " +
                          input.filename().string() + " (plot the CSV it names)");
  return *meta;
}

// The format, the figure's and the script's paths, checked as outputs.
void set_figure_paths(PlotResult& r, const PlotOptions& o, const fs::path& input, const nlohmann::json& meta) {
  require_option(o.format.empty() || o.format == "png" || o.format == "svg" || o.format == "pdf", "format", o.format,
                 "must be png, svg or pdf");
  if (!o.out.empty()) {
    const std::string ext = format_of_extension(o.out);
    if (!o.format.empty() && !ext.empty() && ext != o.format)
      throw OptionError("format", o.format, "differs from the extension of {out} " + o.out);
    if (o.format.empty() && ext.empty())
      throw OptionError("out", o.out, "has no .png, .svg or .pdf extension (or give {format})");
    r.format = o.format.empty() ? ext : o.format;
    r.figure = o.out;
  } else {
    r.format = o.format.empty() ? "png" : o.format;
    r.figure = sibling_path(input, "." + r.format);
    // Keep the basin command's own image (basin.png beside basin.csv).
    if (json_str(meta, {"image", "file"}) == r.figure.filename().string())
      r.figure = sibling_path(input, "_figure." + r.format);
  }
  r.script = sibling_path(r.figure, ".gp");
  check_output_path("out", r.figure);
  check_output_path("script", r.script);
  check_distinct_outputs("input", input, "out", r.figure);
  check_distinct_outputs("input", input, "script", r.script);
  check_distinct_outputs("input", meta_path_for(input), "out", r.figure);
}

// The data: the CSV, and the files beside it that its figure uses.
detail::FigureRequest figure_request(PlotResult& r, const fs::path& input, const nlohmann::json& meta) {
  const fs::path dir = r.figure.parent_path();
  detail::FigureRequest req;
  req.kind = r.kind;
  req.data = {"datafile", relative_to(input, dir), read_table(input), meta};
  for (const auto& c : detail::figure_companions(r.kind)) {
    const auto p = find_companion(input, meta, c);
    if (!p) continue;
    check_distinct_outputs("input", *p, "out", r.figure);
    auto m = read_meta(*p, "input");
    req.beside[c.kind] = {c.var, relative_to(*p, dir), read_table(*p), m ? *m : nlohmann::json::object()};
    r.uses.push_back(p->lexically_normal().string());
  }
  req.model = json_str(meta, {"model", "name"});
  if (req.model.empty()) req.model = json_str(meta, {"parameters", "model"});
  if (req.model.empty()) req.model = json_str(meta, {"parameters", "training", "model"});
  req.controller = detail::controller_label(json_str(meta, {"controller", "name"}));
  return req;
}

// Size: given, or by the panels.
void set_figure_size(PlotResult& r, const PlotOptions& o, const detail::Figure& fig) {
  const bool pdf = r.format == "pdf";
  if (!o.size.empty()) {
    std::string s = o.size;
    for (char& c : s)
      if (c == 'x' || c == 'X') c = ',';
    const std::vector<double> wh = parse_double_list(s, "size");
    require_option(wh.size() == 2, "size", o.size, "must be W,H");
    const double lo = pdf ? 1 : 100, hi = pdf ? 100 : 20000;
    require_option(wh[0] >= lo && wh[0] <= hi && wh[1] >= lo && wh[1] <= hi, "size", o.size,
                   pdf ? "must be in [1, 100] inches a side for pdf" : "must be in [100, 20000] pixels a side");
    r.width = wh[0];
    r.height = wh[1];
  } else {
    r.width = fig.scale * (pdf ? (fig.cols > 1 ? 9.0 : 5.5) : (fig.cols > 1 ? 1300 : 820));
    r.height = fig.scale * (pdf ? (fig.rows == 1 ? 3.8 : fig.rows == 2 ? 6.0 : fig.rows == 3 ? 8.0 : 10.0)
                                : (fig.rows == 1 ? 580 : fig.rows == 2 ? 900 : fig.rows == 3 ? 1250 : 1550));
    if (fig.aspect > 0) r.height = r.width * fig.aspect;
    if (!pdf) r.width = std::round(r.width), r.height = std::round(r.height);  // whole pixels, as drawn
  }
}

// The script: what made it, how to rerun it, the names it reads and writes, the common look,
// then the figure.
std::string gnuplot_script(const PlotResult& r, const RunContext& ctx, const fs::path& input,
                           const nlohmann::json& meta, const detail::FigureRequest& req, const detail::Figure& fig) {
  std::ostringstream s;
  s << "# saunter plot: the " << r.kind << " figure of " << input.filename().string() << " (saunter " << saunter_version()
    << ")\n";
  if (!ctx.command_line.empty()) s << "# made by: " << ctx.command_line << "\n";
  if (const std::string made = json_str(meta, {"command_line"}); !made.empty()) s << "# data made by: " << made << "\n";
  s << "#\n# Redraw: gnuplot " << r.script.filename().string() << "   (from any folder: names are relative to this one)\n";
  s << "# Another file: gnuplot -e \"outfile='other." << r.format << "'\" " << r.script.filename().string()
    << "; another format: change 'set terminal' below\n";
  s << "# (pngcairo, svg, pdfcairo) and the extension of outfile. Columns are read by name: column('slope').\n\n";
  s << "script_dir = ''\n";
  s << "if (exists('ARG0')) { do for [i = strlen(ARG0):1:-1] { if (script_dir eq '' && ARG0[i:i] eq '/') { script_dir = ARG0[1:i] } } }\n";
  s << "if (script_dir ne '') { cd script_dir }\n";
  s << "if (!exists('datafile')) { datafile = " << gp_str(req.data.ref) << " }\n";
  for (const auto& [k, d] : req.beside) s << "if (!exists('" << d.var << "')) { " << d.var << " = " << gp_str(d.ref) << " }\n";
  s << "if (!exists('outfile')) { outfile = " << gp_str(r.figure.filename().string()) << " }\n\n";
  s << terminal_line(r.format, r.width, r.height) << "\n";
  s << "set output outfile\nset encoding utf8\n";
  s << "set datafile separator comma\nset datafile columnheaders\n";
  s << "# A curve selects its rows by giving the others NaN: skipped, so curves of interleaved rows stay joined.\n";
  s << "set datafile missing NaN\n";
  s << "set grid back lc rgb '#E0E0E0' lw 1\nset border lw 1.2\nset key noautotitle\n\n";
  s << "# ---- the figure ----\n" << fig.body;
  s << "unset output\n";
  return s.str();
}

}  // namespace

const std::vector<std::string>& plot_kinds() { return detail::figure_kinds(); }

const OptionSpec<PlotOptions>& plot_options_spec() {
  static const OptionSpec<PlotOptions> spec = [] {
    using O = PlotOptions;
    OptionSpec<O> s;
    s.add("input", &O::input, "a CSV written by saunter (or a job's out=), with <name>.meta.json beside it")
        .without_flag()
        .flag("file")
        .needed();
    s.add("out", &O::out, "figure (default: <input stem>.png beside the CSV)");
    s.add("format", &O::format, "png, svg or pdf (default: the extension of {out}, else png)");
    s.add("size", &O::size, "W,H: pixels (png, svg) or inches (pdf); default by the number of panels");
    return s;
  }();
  return spec;
}

PlotResult run_plot(const PlotOptions& o, const RunContext& ctx) {
  // Every input is checked, and the script made, before gnuplot runs or anything is written.
  PlotResult r;
  r.options = o;
  const fs::path input(o.input);
  const nlohmann::json meta = checked_input_meta(o, input);
  r.kind = meta_kind(meta);
  set_figure_paths(r, o, input, meta);
  r.lock_output("out", r.figure);
  r.lock_output("script", r.script);
  const detail::FigureRequest req = figure_request(r, input, meta);
  const detail::Figure fig = detail::make_figure(req);
  r.panels = fig.rows * fig.cols;
  r.note = fig.note;
  set_figure_size(r, o, fig);
  r.gnuplot = usable_gnuplot(r.format);
  r.script_text = gnuplot_script(r, ctx, input, meta, req, fig);
  return r;
}

void PlotResult::write(const std::atomic<bool>* stop) const {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string suffix = ".tmp." + std::to_string(::getpid());
  fs::path fig_tmp = figure, script_tmp = script;
  fig_tmp += suffix;
  script_tmp += suffix;
  std::error_code ec;
  const fs::path dir = figure.parent_path();
  if (!dir.empty()) fs::create_directories(dir, ec);
  struct Cleanup {
    std::vector<fs::path> paths;
    ~Cleanup() {
      std::error_code e;
      for (const auto& p : paths) fs::remove(p, e);
    }
  } cleanup{{fig_tmp, script_tmp}};
  {
    std::ofstream out(script_tmp);
    out << script_text;
    out.close();
    if (!out) throw IoError(script, "cannot be written");
  }
  const detail::ProcessOutcome run = detail::run_process(
      gnuplot, {"-e", "outfile = " + gp_str(fig_tmp.filename().string()), script_tmp.filename().string()}, dir, {},
      stop);
  if (run.stopped) throw IoError(figure, "not written: stopped while gnuplot ran");
  if (run.exit_code != 0 || !fs::is_regular_file(fig_tmp, ec) || fs::file_size(fig_tmp, ec) == 0) {
    std::string why = run.exit_code == 0 ? "it wrote no figure" : detail::gnuplot_error_line(run.errors);
    for (std::size_t at; (at = why.find(script_tmp.filename().string())) != std::string::npos;)
      why.replace(at, script_tmp.filename().string().size(), script.filename().string());
    // The request was valid and checked; the figure could not be made: a failed write (exit 1).
    throw IoError(figure, "gnuplot (" + gnuplot.string() + ") failed on the " + kind + " figure of " + options.input +
                              ": " + why);
  }
  if (OutputSet* set = OutputSet::current()) {  // renamed with the run's other files
    set->stage(figure, fig_tmp);
    set->stage(script, script_tmp);
    cleanup.paths.clear();
  } else {
    fs::rename(fig_tmp, figure, ec);
    if (ec) throw IoError(figure, "cannot replace it with " + fig_tmp.filename().string() + ": " + ec.message());
    fs::rename(script_tmp, script, ec);
    if (ec) throw IoError(script, "cannot replace it with " + script_tmp.filename().string() + ": " + ec.message());
  }
  elapsed_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

nlohmann::json PlotResult::json() const {
  nlohmann::json j;
  j["input"] = options.input;
  j["kind"] = kind;
  j["figure"] = figure.string();
  j["script"] = script.string();
  j["format"] = format;
  j["panels"] = panels;
  j["size"] = {width, height};
  j["size_unit"] = format == "pdf" ? "in" : "px";
  j["uses"] = uses;
  j["note"] = note.empty() ? nlohmann::json(nullptr) : nlohmann::json(note);
  j["gnuplot"] = gnuplot.string();
  j["elapsed_seconds"] = elapsed_seconds;
  return j;
}

void PlotResult::report(std::ostream& os) const {
  os << "wrote " << figure.string() << " (" << kind << " figure of " << options.input;
  for (const auto& u : uses) os << " and " << u;
  if (!note.empty()) os << "; " << note;
  os << ") and its script " << script.string() << " in " << std::fixed << std::setprecision(2) << elapsed_seconds
     << " s\n";
}

}  // namespace saunter::app
