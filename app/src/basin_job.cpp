#include "saunter/app/basin_job.hpp"

#include "saunter/app/run_inputs.hpp"

#include "saunter/sim/ensemble_step_map.hpp"

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "detail/vocabulary.hpp"
#include "saunter/analysis/basin_output.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/analysis/fixed_point.hpp"
#include "saunter/app/common_options.hpp"
#include "saunter/app/progress_sink.hpp"
#include "saunter/app/resumable_run.hpp"
#include "saunter/io/png_image.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/sim/step_map.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/numerical_failure.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/output_path.hpp"
#include "saunter/util/resources.hpp"

namespace saunter::app {
namespace {

namespace fs = std::filesystem;

std::string pct(long n, long total) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(2) << 100.0 * static_cast<double>(n) / static_cast<double>(std::max(1L, total))
    << "%";
  return s.str();
}

nlohmann::json counts_json(const analysis::BasinCounts& c) {
  nlohmann::json j = {{"total", c.total}, {"converged", c.converged}, {"walking", c.walking},
                      {"fell", c.fell},   {"invalid", c.invalid},     {"outside", c.outside}};
  if (c.unfinished > 0) j["unfinished"] = c.unfinished;  // an interrupted map only
  return j;
}

nlohmann::json attractors_json(const analysis::BasinMap& m, const analysis::BasinCounts& c,
                               const std::vector<std::string>& names) {
  nlohmann::json ja = nlohmann::json::array();
  for (const auto& a : m.attractors) {
    nlohmann::json orbit = nlohmann::json::array();
    for (const auto& p : a.orbit) orbit.push_back(detail::section_json(p, names));
    const long n = c.per_attractor.at(static_cast<std::size_t>(a.id - 1));
    ja.push_back({{"id", a.id},
                  {"period", a.period},
                  {"orbit", orbit},
                  {"gait_period", a.gait_period},
                  {"spectral_radius", a.spectral_radius},
                  {"multipliers", detail::multipliers_json(a.multipliers)},
                  {"cells", n},
                  {"fraction", static_cast<double>(n) / static_cast<double>(std::max(1L, c.total))}});
  }
  return ja;
}

// One basin run in steps, each checking what it can before the next; the members are what the
// steps hand on (the options of the direct and the cell-mapping analysis, the checkpoint).
struct BasinRun {
  const BasinOptions& o;
  const RunContext& ctx;
  BasinResult& r;
  IntegratorOptions iopt{};
  std::unique_ptr<Controller> ctl{};
  bool direct = true;
  analysis::DirectBasinOptions dopt{};
  analysis::CellMappingOptions copt{};
  nlohmann::json params{};
  analysis::BasinPartial finished{};
  std::optional<ResumableRun> run{};

  // The model, the controller and the base state (polished to its gait if asked).
  void resolve_base() {
    r.model = o.model.make();
    iopt = o.model.integrator_options();
    r.method = o.method.method_kind();
    r.base = resolve_start(o.init, o.slope, *r.model, true);
    ctl = analysis::make_closed_loop(o.controller, r.model, iopt, r.base.slope);
    r.controller = ctl->name();
    if (!o.polish) return;
    StepMap map(r.model, iopt);
    const analysis::FixedPoint fp = analysis::find_fixed_point(map, r.base.section, r.base.slope, *ctl);
    if (!fp.converged())
      throw OptionError("polish", "", "Newton from the {init} state found no period-1 gait at slope " +
                                          format_g(r.base.slope) + " (" + fp.message + ")");
    r.base.section = fp.state;
    r.base.source += ", polished to its period-1 gait by Newton";
  }

  // The options of both analyses; the chosen one checks its own.
  void set_method_options() {
    direct = r.method == analysis::BasinMethod::direct;
    dopt.grid = r.grid;
    dopt.slope = r.base.slope;
    dopt.follow = r.follow;
    dopt.threads = ctx.threads;
    dopt.distributor = ctx.distributor;
    dopt.terrain = o.terrain.walk_terrain();  // flat: attractor labels, the map of before
    r.by_survival = dopt.by_survival();
    copt.grid = r.grid;
    copt.slope = r.base.slope;
    copt.method = r.method == analysis::BasinMethod::gcm ? analysis::CellMappingMethod::generalized
                                                          : analysis::CellMappingMethod::simple;
    o.method.set_cell_mapping(copt);
    copt.follow = r.follow;
    copt.threads = ctx.threads;
    if (direct) dopt.validate(*r.model);
    else copt.validate(*r.model);
  }

  // The cell CSV, the attractor CSV and the image: paths, and the image's size.
  void check_outputs() {
    r.attractor_path = o.attractors.empty() ? sibling_path(o.out, "_attractors.csv").string() : o.attractors;
    const bool want_png = !o.no_png && r.grid.dim() <= 2;
    if (!o.png.empty() && r.grid.dim() > 2) throw OptionError("png", o.png, "a 3-axis map has no image (use a 2-D slice)");
    r.pixel = o.pixel > 0 ? o.pixel : analysis::auto_pixel(r.grid);
    if (want_png) r.png_path = o.png.empty() ? sibling_path(o.out, ".png").string() : o.png;
    const std::vector<RunInput> inputs = run_inputs(basin_options_spec(), o);
    check_output("out", o.out, inputs);
    if (ctx.writes()) r.lock_output("out", o.out);
    check_output("attractors", r.attractor_path, inputs);
    if (want_png) check_output("png", r.png_path, inputs);
    check_distinct_outputs("out", o.out, "attractors", r.attractor_path);
    if (want_png) {
      check_distinct_outputs("out", o.out, "png", r.png_path);
      check_distinct_outputs("attractors", r.attractor_path, "png", r.png_path);
      check_image_size();
    }
    if (!ctx.writes()) return;
    r.lock_output("attractors", r.attractor_path);
    if (want_png) r.lock_output("png", r.png_path);
  }

  void check_image_size() const {
    const long nx = r.grid.axes[0].cells, ny = r.grid.dim() > 1 ? r.grid.axes[1].cells : 1;
    // Beyond this an image takes minutes to encode and no viewer shows it whole.
    if (nx * r.pixel > 16384 || ny * r.pixel > 16384)
      throw OptionError("pixel", std::to_string(r.pixel),
                        "the image would be " + std::to_string(nx * r.pixel) + " x " + std::to_string(ny * r.pixel) +
                            " pixels; at most 16384 a side (fewer --cells or a smaller {pixel})");
    // The raster and libpng's copy of it.
    require_memory("pixel", std::to_string(r.pixel), 2.0 * 3.0 * nx * r.pixel * static_cast<double>(ny) * r.pixel,
                   "a " + std::to_string(nx * r.pixel) + " x " + std::to_string(ny * r.pixel) + " image");
  }

  // The cells mapped (a cell mapping's embedding box), and the memory and disk they take.
  void prepare_cells() {
    if (!direct && copt.depth > 0 && r.grid.dim() < r.model->section_dim()) {
      // The embedding must hold the attractors the slice's starts reach, or cell mapping cannot see
      // them (their basins would map "outside").
      copt.hold = analysis::slice_attractor_points(r.model, iopt, *ctl, copt);
    }
    if (!direct) r.mapped_grid = analysis::cell_mapping_grid(*r.model, copt);
    if (!direct) r.unheld = analysis::points_outside(r.mapped_grid, copt.hold);
    const double cells = static_cast<double>(direct ? r.grid.cell_count() : 4 * r.mapped_grid.cell_count());
    // Named as the user typed it (--cells 300), with the count it makes (90000 cells).
    std::string typed;
    for (const long c : o.grid.cells) typed += (typed.empty() ? "" : ",") + std::to_string(c);
    const std::string count = std::to_string(r.grid.cell_count()) + " cells";
    require_memory("cells", typed, cells * 200.0, "the map's " + count);
    require_disk("cells", typed, o.out, cells * 120.0, "the cell CSV of " + count);
    require_option(!ctx.resume || direct, "resume", "",
                   "only the direct method keeps a checkpoint (a cell mapping is rerun whole)");
  }

  // The parameters a checkpoint must match, and (direct method) the rows finished before.
  void open_checkpoint() {
    params = direct ? analysis::direct_basin_parameters(*r.model, *ctl, iopt, dopt)
                    : analysis::cell_mapping_parameters(*r.model, *ctl, iopt, copt);
    if (direct) {
      // Only the process that writes keeps (and reads) the checkpoint; the others run what it sends.
      run.emplace(ctx, "out", o.out, PartialResults::path(o.out),
                  ctx.writes() ? analysis::BasinCheckpoint::exists(o.out, *r.model) : ctx.resume);
      if (run->resuming() && ctx.writes()) finished = analysis::BasinCheckpoint::load(o.out, *r.model, r.grid, params);
    }
    r.resumed_rows = static_cast<long>(finished.rows.size());
  }

  nlohmann::json metadata() const {
    // The controller as the walks run it (on rough ground without preview: blind to each step's slope).
    const std::unique_ptr<Controller> walked = r.by_survival ? dopt.terrain.view(ctl->clone(), r.base.slope) : nullptr;
    nlohmann::json meta = make_run_metadata(ctx.command_line, *r.model, walked ? *walked : *ctl, iopt, std::nullopt);
    meta["command"] = "basin";
    meta["method"] = to_string(r.method);
    meta["slope"] = r.base.slope;
    meta["grid"] = r.grid.to_json(*r.model);
    meta["follow"] = analysis::follow_options_json(r.follow);
    if (!direct) {
      meta["samples_per_axis"] = params["samples_per_axis"];
      meta["outside_steps"] = copt.outside_steps;
      meta["mapped_grid"] = params["mapped_grid"];
    }
    meta["threads"] = direct ? dopt.resolved_threads() : copt.resolved_threads();
    // Lanes round differently from one walker at a time (about 1e-13): the file says which ran.
    meta["lanes"] = EnsembleStepMap::supports(*r.model, *ctl, iopt, resolve_lanes(r.follow.lanes)) ? resolve_lanes(r.follow.lanes) : 1;
    if (ctx.distributor) meta["ranks"] = ctx.distributor->processes();
    meta["base_section"] = detail::to_vector(r.base.section);
    meta["base_section_names"] = r.model->section_names();
    meta["base_source"] = r.base.source;
    meta["resumed_rows"] = r.resumed_rows;
    meta["cell_csv"] = fs::path(o.out).filename().string();
    meta["attractor_csv"] = fs::path(r.attractor_path).filename().string();
    if (r.by_survival) add_terrain(meta);  // flat: the meta.json of before
    return meta;
  }

  // Rough ground: the terrain as simulate records it (its mean resolved) and how cells are labelled.
  void add_terrain(nlohmann::json& meta) const {
    meta["terrain"] = o.terrain.json(o.terrain.make(r.base.slope));
    meta["labelling"] = {
        {"by", "survival"},
        {"steps", r.follow.max_steps},
        {"definition",
         "cell c (its linear index, first axis fastest) walks from its centre on its own slopes (terrain stream c "
         "of seed terrain.seed); walking: it walked every one of the steps; fell: it fell before (steps_to_fall, "
         "fall_reason); no attractor is sought, since no walk on rough ground converges to one of the flat map"}};
  }

  // Maps the cells into r.map; false if the cell mapping failed (r.failure_note says why).
  bool map_cells() {
    const long cells_done = r.resumed_rows * r.grid.row_length();
    const long to_map = direct ? r.grid.cell_count() : r.mapped_grid.cell_count();
    ScopedProgress progress(ctx.progress, to_map, "cells", cells_done);
    if (direct) {
      map_directly(progress);
      return true;
    }
    // Rows of cells on every rank; the analysis on rank 0.
    analysis::CellMappingHooks hooks;
    hooks.stop = ctx.stop;
    hooks.distributor = ctx.distributor;
    hooks.on_cells_mapped = [&](long n) { progress.advance(n); };
    try {
      r.map = analysis::cell_mapping_basin_map(r.model, iopt, *ctl, copt, hooks);
    } catch (const NumericalFailure& e) {
      r.failure_note = std::string("the ") + to_string(r.method) + " map could not be computed: " + e.what();
      return false;
    }
    return true;
  }

  // Each finished row and each new attractor goes to the checkpoint as it comes.
  void map_directly(ScopedProgress& progress) {
    std::optional<analysis::BasinCheckpoint> checkpoint;
    if (ctx.writes()) checkpoint.emplace(o.out, *r.model, run->description(params), finished);
    analysis::BasinHooks hooks;
    hooks.stop = ctx.stop;
    hooks.on_row_done = [&](long row, const std::vector<analysis::CellOutcome>& cells) {
      if (checkpoint) checkpoint->append_row(row, cells);
      progress.advance(static_cast<long>(cells.size()));
    };
    hooks.on_attractor = [&](const analysis::Attractor& att) {
      if (checkpoint) checkpoint->append_attractor(att);
    };
    r.map = analysis::direct_basin_map(r.model, iopt, *ctl, dopt, finished, hooks);
    if (checkpoint) checkpoint->close();
  }
};

}  // namespace

const OptionSpec<BasinOptions>& basin_options_spec() {
  static const OptionSpec<BasinOptions> spec = [] {
    using O = BasinOptions;
    OptionSpec<O> s;
    s.include(model_options_spec(), [](O& o) -> ModelSpec& { return o.model; });
    add_basin_map_options(s);
    s.add("slope", &O::slope, "slope (default: the {init} state's; required with {init} v1,...)").in_unit("rad");
    s.add("polish", &O::polish, "move the base to the period-1 gait found by Newton from {init}");
    s.add("controller", &O::controller, controller_help()).as(OptionRole::controller);
    s.add("out", &O::out, "cell CSV (one row per cell; the attractor CSV and the image beside it)").as(OptionRole::output);
    s.add("attractors", &O::attractors, "attractor CSV (default: <out stem>_attractors.csv)");
    s.add("png", &O::png, "image of the map (default: <out stem>.png)");
    s.add("no_png", &O::no_png, "write no image");
    s.add("pixel", &O::pixel, "image pixels per cell").in(0, 64).note("0: automatic, at least 400 pixels a side");
    // Not flat: --method direct only, cell c on terrain stream c, labelled walking or fell.
    s.include(terrain_options_spec(), [](O& o) -> TerrainSettings& { return o.terrain; });
    return s;
  }();
  return spec;
}

void BasinOptions::validate() const {
  basin_options_spec().check(*this);
  method.follow.validate();
  require_option(!(no_png && !png.empty()), "png", png, "contradicts {no_png}: give one of them");
  // A cell map is the image of one deterministic step map: rough ground has no such map.
  require_option(terrain.walk_terrain().flat() || method.method_kind() == analysis::BasinMethod::direct, "terrain",
                 terrain.terrain,
                 "{method} " + method.method +
                     " maps cells by one deterministic step map and takes only flat ground ({method} direct labels "
                     "cells by survival on rough ground)");
}

BasinResult run_basin(const BasinOptions& o, const RunContext& ctx) {
  // Every input is checked before anything runs or is written.
  o.validate();
  BasinResult r;
  r.options = o;
  BasinRun b{o, ctx, r};
  b.resolve_base();
  r.grid = o.grid.resolve(*r.model, r.base.section);
  r.follow = o.method.follow;
  b.set_method_options();
  b.check_outputs();
  b.prepare_cells();
  b.open_checkpoint();
  r.meta = b.metadata();
  const auto t0 = std::chrono::steady_clock::now();
  if (!b.map_cells()) return r;
  r.elapsed_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Also for an interrupted map (its cells not labelled count as unfinished): json() and the
  // attractors' cell counts read them.
  r.counts = count_outcomes(r.map);
  if (!r.map.complete()) {
    r.interrupted_note = b.direct ? b.run->interruption(std::to_string(r.map.finished_rows()) + " of " +
                                                        std::to_string(r.grid.row_count()) + " rows finished")
                                  : "interrupted: a cell mapping keeps no checkpoint; nothing was written";
    return r;
  }
  r.meta["counts"] = counts_json(r.counts);
  r.meta["attractors"] = r.map.attractors.size();
  if (!r.png_path.empty())
    r.meta["image"] = analysis::basin_image_json(*r.model, r.map, r.pixel, fs::path(r.png_path).filename().string());
  return r;
}

void BasinResult::write_files() const {
  if (!complete() || !failure_note.empty()) return;
  const ResultTable cells = basin_cells_table(*model, map), attractors = basin_attractors_table(*model, map);
  ResultTable::write_csvs({{&cells, options.out}, {&attractors, attractor_path}});
  write_metadata_beside(options.out, meta, "basin_cells");
  write_metadata_beside(attractor_path, meta, "basin_attractors");
  if (!png_path.empty()) {
    const nlohmann::json img = meta["image"];
    write_png(png_path, analysis::basin_image(map, pixel),
              {{"Software", std::string("saunter ") + saunter_version()}, {"saunter-basin", img.dump()}});
    if (meta_path_for(png_path) != meta_path_for(options.out)) write_metadata_beside(png_path, meta, "basin_image");
  }
  if (method == analysis::BasinMethod::direct)
    OutputSet::after_commit([this] { analysis::BasinCheckpoint::remove(options.out, *model); });
}

nlohmann::json BasinResult::json() const {
  const auto names = model->section_names();
  nlohmann::json j;
  j["model"] = model->name();
  j["controller"] = controller;
  j["method"] = to_string(method);
  j["slope"] = base.slope;
  j["grid"] = grid.to_json(*model);
  j["base"] = detail::section_json(base.section, names);
  j["base_source"] = base.source;
  j["counts"] = counts_json(counts);
  j["attractors"] = attractors_json(map, counts, names);
  j["resumed_rows"] = resumed_rows;
  if (by_survival) {  // flat: the JSON of before
    j["terrain"] = meta["terrain"];
    j["labelling"] = meta["labelling"];
  }
  if (method != analysis::BasinMethod::direct && mapped_grid.dim() > grid.dim()) {  // an embedded slice
    j["mapped_grid"] = mapped_grid.to_json(*model);
    j["attractor_points_outside_mapped_box"] = static_cast<long>(unheld.size());
  }
  j["elapsed_seconds"] = elapsed_seconds;
  j["out"] = options.out;
  j["attractor_csv"] = attractor_path;
  j["png"] = png_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(png_path);
  return j;
}

void BasinResult::report(std::ostream& os) const {
  const auto axis_names = grid.axis_names(*model);
  os << "model " << model->name() << ", controller " << controller << ", slope " << base.slope << ", "
     << to_string(method) << " map of ";
  for (int k = 0; k < grid.dim(); ++k) {
    const auto& ax = grid.axes[static_cast<std::size_t>(k)];
    os << (k ? " x " : "") << ax.cells << " " << axis_names[static_cast<std::size_t>(k)] << " in [" << ax.lo << ", "
       << ax.hi << "]";
  }
  if (method == analysis::BasinMethod::direct) {
    os << " (" << counts.total << " cells, up to " << follow.max_steps << " steps each)\n";
  } else {
    os << " (" << counts.total << " cells";
    if (mapped_grid.dim() > grid.dim()) os << ", the middle layer of " << mapped_grid.cell_count() << " mapped cells";
    os << ")\n";
    const auto mapped_names = mapped_grid.axis_names(*model);
    for (int k = grid.dim(); k < mapped_grid.dim(); ++k) {
      const auto& ax = mapped_grid.axes[static_cast<std::size_t>(k)];
      if (ax.cells > options.method.depth)
        os << "  the mapped box was widened to " << ax.cells << " cells along " << mapped_names[static_cast<std::size_t>(k)]
           << " ([" << ax.lo << ", " << ax.hi << "]) to hold the attractors reached from the slice\n";
    }
    if (!unheld.empty())
      os << "  warning: " << unheld.size() << " orbit point(s) reached from the slice lie outside the mapped box "
         << "even so; cell mapping cannot see those attractors (--method direct follows every start)\n";
  }
  if (by_survival)
    os << "terrain " << meta["terrain"]["spec"].get<std::string>() << " (seed " << options.terrain.terrain_seed
       << ", preview " << options.terrain.preview << "): cells labelled by survival, cell c on terrain stream c; "
       << "walking = walked all " << follow.max_steps << " steps, fell = fell before (no attractors on rough ground)\n";
  if (resumed_rows > 0) os << "resumed: " << resumed_rows << " rows were taken from the checkpoint\n";
  if (!by_survival) os << "  converged " << counts.converged << " (" << pct(counts.converged, counts.total) << ")\n";
  for (const auto& att : map.attractors) {
    os << "    attractor " << att.id << ": period " << att.period << " at (";
    for (Eigen::Index i = 0; i < att.orbit[0].size(); ++i) os << (i ? ", " : "") << att.orbit[0][i];
    const long n = counts.per_attractor[static_cast<std::size_t>(att.id - 1)];
    os << "), spectral radius " << att.spectral_radius << ", " << n << " cells (" << pct(n, counts.total) << ")\n";
  }
  os << "  walking " << counts.walking << " (" << pct(counts.walking, counts.total) << ")\n";
  os << "  fell " << counts.fell << " (" << pct(counts.fell, counts.total) << ")\n";
  if (counts.invalid) os << "  invalid " << counts.invalid << " (" << pct(counts.invalid, counts.total) << ")\n";
  if (counts.outside) {
    os << "  outside " << counts.outside << " (" << pct(counts.outside, counts.total) << ")";
    if (method != analysis::BasinMethod::direct)
      os << ": these starts leave the mapped box and do not come back within " << options.method.outside_steps
         << " steps; where they end is not known";
    os << "\n";
  }
  os << "wrote " << options.out << ", " << attractor_path << (png_path.empty() ? std::string() : ", " + png_path)
     << " in " << std::setprecision(3) << elapsed_seconds << " s\n";
}

}  // namespace saunter::app
