#include "saunter/app/metastability_job.hpp"

#include "saunter/app/run_inputs.hpp"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "detail/vocabulary.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/analysis/gait_table.hpp"
#include "saunter/analysis/metastability_walks.hpp"
#include "saunter/app/common_options.hpp"
#include "saunter/app/resumable_run.hpp"
#include "saunter/app/start_state.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/io/partial_results.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/io/sealed_json.hpp"
#include "saunter/sim/step_map.hpp"
#include "saunter/util/atomic_file.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/item_distributor.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/output_path.hpp"
#include "saunter/util/parse_number.hpp"
#include "saunter/util/resources.hpp"

namespace saunter::app {
namespace fs = std::filesystem;

const OptionSpec<MetastabilityOptions>& metastability_options_spec() {
  static const OptionSpec<MetastabilityOptions> spec = [] {
    using O = MetastabilityOptions;
    OptionSpec<O> s;
    s.include(model_options_spec(), [](O& o) -> ModelSpec& { return o.model; });
    s.add("slope", &O::slope, "mean slope of the terrain (default: the terrain's mean, else that of the start)")
        .in_unit("rad");
    s.add("init", &O::init,
          "start of every walk: gait (the passive period-1 gait at {slope}) | a | b | default | v1,v2,... (section "
          "state)");
    s.add("controller", &O::controllers, "a controller (repeat the flag, or a list in Python): " + controller_help())
        .as(OptionRole::controller)
        .repeatable()
        .also("controllers");
    // A recorded profile has no spread to vary, so its wrap option does not apply.
    s.include(terrain_options_spec(), [](O& o) -> TerrainSettings& { return o.terrain; }, {"terrain_wrap"});
    s.at("terrain").help =
        "terrain family whose spread is each {sd}: normal[:mean=M], uniform:lo=A,hi=B (spread about its middle) or "
        "ar1[:mean=M],rho=R (Monte Carlo only); mean defaults to {slope}";
    s.add("sd", &O::sd, "roughness values: the standard deviation of a step's slope").in_unit("rad").in(0, 1);
    s.add("method", &O::method, "mc (Monte Carlo walks), chain (Markov chain) or both").one_of({"mc", "chain", "both"});
    s.add("walks", &O::walks, "Monte Carlo walks per controller and roughness").at_least(1);
    s.add("max_steps", &O::max_steps, "step cap of a walk (a walk that reaches it is censored)").at_least(1);
    s.add("lanes", &O::lanes, "SIMD lanes of the walks (0: automatic, 1: the scalar path)").at_least(0);
    s.add("cells", &O::cells, "chain: cells per section coordinate at the first level").in(1, 4096);
    s.add("box", &O::box, "chain, mesh=box: the mesh spans the start +- box x max(|start_k|, 0.1) along each coordinate")
        .above(0);
    s.add("mesh", &O::mesh,
          "chain: auto (the bounding box of the states a pilot of seeded walks visits, +15% per side), reach "
          "(only the cells reachable from the start, on a lattice over that box +50% per side), box (the "
          "start +- {box}), or bounds lo:hi per section coordinate, comma-separated");
    s.add("nodes", &O::nodes, "chain: terrain quadrature nodes (Gauss-Hermite, Gauss-Legendre)").in(1, 256);
    s.add("levels", &O::levels, "chain: refinement levels at most (cells doubled per coordinate at each)").in(1, 30);
    s.add("tolerance", &O::tolerance, "chain: refinement ends when the MFPT changes by less than this (relative)")
        .above(0);
    s.add_access<bool>(
         "no_extrapolation", [](const O& o) { return !o.extrapolate; }, [](O& o, bool v) { o.extrapolate = !v; },
         "chain: report the finest mesh's MFPT as it is, not extrapolated over the last two meshes")
        .also("extrapolate");
    s.add("out", &O::out, "MFPT CSV: one row per controller, roughness and method").as(OptionRole::output);
    s.add("qsd", &O::qsd, "quasi-stationary distribution CSV of each chain (default: <out stem>_qsd.csv)");
    return s;
  }();
  return spec;
}

void MetastabilityOptions::validate() const {
  metastability_options_spec().check(*this);
  terrain.validate(false);
  const Terrain t = Terrain::parse(terrain.terrain, false);
  require_option(!t.flat() && t.kind != Terrain::Kind::file, "terrain", terrain.terrain,
                 "needs a family with a spread (normal, uniform or ar1): the roughness values are its {sd}");
  require_option(method == "mc" || t.independent(), "method", method,
                 "the chain needs slopes independent from step to step; ar1 takes mc");
  require_option(!sd.empty(), "sd", "", "give at least one roughness value");
  require_option(!controllers.empty(), "controllers", "", "give at least one controller");
  require_option(tolerance < 1, "tolerance", format_g(tolerance), "must be in (0, 1)");
}

std::string MetastabilityOptions::qsd_path() const {
  if (!qsd.empty()) return qsd;
  const fs::path p(out);
  return (p.parent_path() / (p.stem().string() + "_qsd.csv")).string();
}

namespace {

std::string roughness_list(const std::vector<double>& sd) {
  std::string s;
  for (double v : sd) s += (s.empty() ? "" : ", ") + format_g(v, 6);
  return s;
}

bool runs_mc(const MetastabilityOptions& o) { return o.method != "chain"; }
bool runs_chain(const MetastabilityOptions& o) { return o.method != "mc"; }

// What identifies a run: a resumed run must match every entry.
nlohmann::json parameters(const MetastabilityOptions& o, const WalkerModel& m, const StateVector& start, double slope) {
  nlohmann::json p;
  p["model"] = m.parameters_json();
  p["model_name"] = m.name();
  p["start"] = detail::to_vector(start);
  p["slope"] = slope;
  p["controllers"] = o.controllers;
  p["terrain"] = o.terrain.terrain;
  p["terrain_seed"] = o.terrain.terrain_seed;
  p["preview"] = o.terrain.preview;
  p["sd"] = o.sd;
  p["method"] = o.method;
  p["walks"] = o.walks;
  p["max_steps"] = o.max_steps;
  p["cells"] = o.cells;
  p["box"] = o.box;
  p["mesh"] = o.mesh;
  p["nodes"] = o.nodes;
  p["levels"] = o.levels;
  p["tolerance"] = o.tolerance;
  p["extrapolate"] = o.extrapolate;
  return p;
}

nlohmann::json row_to_json(const MfptRow& r) {
  return {{"controller", r.controller}, {"roughness", r.roughness}, {"method", r.method},  {"mfpt", r.mfpt},
          {"lo", r.lo},                 {"hi", r.hi},               {"fall_rate", r.fall_rate}, {"cells", r.cells},
          {"nodes", r.nodes},           {"walks", r.walks},         {"falls", r.falls},     {"censored", r.censored},
          {"steps", r.steps},           {"lambda", r.lambda},       {"mfpt_qsd", r.mfpt_qsd}, {"mfpt_mesh", r.mfpt_mesh}, {"status", r.status}};
}

// JSON has no infinity or NaN: they travel as strings.
nlohmann::json num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}
double unnum(const nlohmann::json& j) {
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    return s == "inf" ? INFINITY : s == "-inf" ? -INFINITY : NAN;
  }
  return j.get<double>();
}

nlohmann::json encode_row(const MfptRow& r) {
  nlohmann::json j = row_to_json(r);
  for (const char* k : {"roughness", "mfpt", "lo", "hi", "fall_rate", "lambda", "mfpt_qsd", "mfpt_mesh"}) j[k] = num(j[k].get<double>());
  return j;
}
MfptRow decode_row(const nlohmann::json& j) {
  MfptRow r;
  r.controller = j.at("controller"), r.method = j.at("method"), r.status = j.at("status");
  r.roughness = unnum(j.at("roughness")), r.mfpt = unnum(j.at("mfpt")), r.lo = unnum(j.at("lo"));
  r.hi = unnum(j.at("hi")), r.fall_rate = unnum(j.at("fall_rate")), r.lambda = unnum(j.at("lambda"));
  r.mfpt_qsd = unnum(j.at("mfpt_qsd")), r.mfpt_mesh = unnum(j.at("mfpt_mesh"));
  r.cells = j.at("cells"), r.nodes = j.at("nodes"), r.walks = j.at("walks"), r.falls = j.at("falls");
  r.censored = j.at("censored"), r.steps = j.at("steps");
  return r;
}

nlohmann::json encode_levels(const std::vector<analysis::ChainLevel>& levels) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& l : levels)
    a.push_back({{"cells", l.cells}, {"cell_count", l.cell_count}, {"mfpt_start", num(l.mfpt_start)},
                 {"lambda", num(l.lambda)}, {"mfpt_lambda", num(l.mfpt_lambda)},
                 {"relative_change", num(l.relative_change)}, {"mfpt_extrapolated", num(l.mfpt_extrapolated)},
                 {"mfpt_lambda_extrapolated", num(l.mfpt_lambda_extrapolated)},
                 {"extrapolation_error", num(l.extrapolation_error)},
                 {"extrapolated_change", num(l.extrapolated_change)}, {"observed_order", num(l.observed_order)},
                 {"eigen_converged", l.eigen_converged}, {"seconds", l.seconds}});
  return a;
}
std::vector<analysis::ChainLevel> decode_levels(const nlohmann::json& a) {
  std::vector<analysis::ChainLevel> v;
  for (const auto& j : a) {
    analysis::ChainLevel l;
    l.cells = j.at("cells").get<std::vector<long>>(), l.cell_count = j.at("cell_count");
    l.mfpt_start = unnum(j.at("mfpt_start")), l.lambda = unnum(j.at("lambda"));
    l.mfpt_lambda = unnum(j.at("mfpt_lambda")), l.relative_change = unnum(j.at("relative_change"));
    l.mfpt_extrapolated = unnum(j.at("mfpt_extrapolated"));
    l.mfpt_lambda_extrapolated = unnum(j.at("mfpt_lambda_extrapolated"));
    l.extrapolation_error = unnum(j.at("extrapolation_error"));
    l.extrapolated_change = unnum(j.at("extrapolated_change")), l.observed_order = unnum(j.at("observed_order"));
    l.eigen_converged = j.at("eigen_converged"), l.seconds = j.at("seconds");
    v.push_back(std::move(l));
  }
  return v;
}

nlohmann::json encode_qsd(const QsdSlice& q) {
  nlohmann::json st = nlohmann::json::array();
  for (double v : q.steps_to_fall) st.push_back(num(v));
  return {{"controller", q.controller},
          {"roughness", q.roughness},
          {"lo", detail::to_vector(q.mesh.lo)},
          {"hi", detail::to_vector(q.mesh.hi)},
          {"cells", q.mesh.cells},
          {"lattice", q.lattice},
          {"qsd", q.qsd},
          {"steps_to_fall", st}};
}
QsdSlice decode_qsd(const nlohmann::json& j) {
  QsdSlice q;
  q.controller = j.at("controller"), q.roughness = j.at("roughness");
  const auto lo = j.at("lo").get<std::vector<double>>(), hi = j.at("hi").get<std::vector<double>>();
  q.mesh.lo = Eigen::Map<const StateVector>(lo.data(), static_cast<Eigen::Index>(lo.size()));
  q.mesh.hi = Eigen::Map<const StateVector>(hi.data(), static_cast<Eigen::Index>(hi.size()));
  q.mesh.cells = j.at("cells").get<std::vector<long>>();
  q.lattice = j.at("lattice").get<std::vector<long>>();
  q.qsd = j.at("qsd").get<std::vector<double>>();
  for (const auto& v : j.at("steps_to_fall")) q.steps_to_fall.push_back(unnum(v));
  const std::size_t states = q.lattice.empty() ? static_cast<std::size_t>(q.mesh.cell_count()) : q.lattice.size();
  if (q.qsd.size() != states || q.steps_to_fall.size() != q.qsd.size())
    throw std::invalid_argument("a distribution of the wrong size");
  return q;
}

// The checkpoint: every finished (controller, roughness) unit, sealed.
struct Checkpoint {
  fs::path file;
  nlohmann::json description;
  nlohmann::json units = nlohmann::json::array();
  void write() const {
    nlohmann::json j{{"description", description}, {"units", units}};
    seal_json(j);
    write_file_atomically(file, j.dump());
  }
};

fs::path checkpoint_path(const std::string& out) { return fs::path(out + ".partial.json"); }

// The start and its slope: the passive gait at the slope, or a start as simulate takes it.
StartState metastability_start(const MetastabilityOptions& o, const ModelPtr& model, const IntegratorOptions& iopt) {
  const Terrain t = Terrain::parse(o.terrain.terrain, false);
  if (o.init != "gait") {
    std::optional<double> slope = o.slope;
    if (!slope && t.mean_given) slope = t.mean;
    return resolve_start(o.init, slope, *model);
  }
  StartState s;
  s.slope = o.slope ? *o.slope : t.mean_given ? t.mean : default_start(*model).slope;
  const auto gaits = analysis::passive_gait_table(model, {s.slope}, iopt);
  require_option(gaits.front().found, "init", o.init,
                 "no passive period-1 gait at slope " + format_g(s.slope) + "; give a start (a, b or v1,v2,...)");
  s.section = gaits.front().gait;
  s.source = "the passive period-1 gait at slope " + format_g(s.slope);
  return s;
}

analysis::MeshBox chain_mesh(const MetastabilityOptions& o, const StateVector& start) {
  analysis::MeshBox m;
  const auto d = start.size();
  m.lo.resize(d), m.hi.resize(d);
  // "auto" is placed per unit (pilot_mesh); here it counts cells like the box.
  const bool from_box = o.mesh == "box" || o.mesh == "auto" || o.mesh == "reach";
  const std::vector<std::string> bounds = from_box ? std::vector<std::string>{} : split_commas(o.mesh);
  require_option(bounds.empty() || static_cast<Eigen::Index>(bounds.size()) == d, "mesh", o.mesh,
                 "needs lo:hi for each of the " + std::to_string(d) + " section coordinates");
  for (Eigen::Index k = 0; k < d; ++k) {
    if (bounds.empty()) {
      const double half = o.box * std::max(std::abs(start[k]), 0.1);
      m.lo[k] = start[k] - half, m.hi[k] = start[k] + half;
      continue;
    }
    const std::string& b = bounds[static_cast<std::size_t>(k)];
    const auto colon = b.find(':');
    require_option(colon != std::string::npos, "mesh", o.mesh, "'" + b + "' is not lo:hi");
    m.lo[k] = parse_double(b.substr(0, colon), "mesh"), m.hi[k] = parse_double(b.substr(colon + 1), "mesh");
    require_option(m.lo[k] < start[k] && start[k] < m.hi[k], "mesh", o.mesh, "must hold the start inside lo < hi");
  }
  m.cells.assign(static_cast<std::size_t>(d), o.cells);
  return m;
}

// The mesh over the section states a pilot of seeded walks visits (64 walks of up to 500 steps,
// on streams apart from the Monte Carlo walks'), widened by 15% of its width on each side: the
// reachable set's bounding box, where the walker spends its time before it falls. An image
// outside the mesh counts as a fall, so a mesh around the gait alone (box) makes the chain fall
// early; Saglam and Byl grow the mesh over the reachable set for the same reason.
analysis::MeshBox pilot_mesh(const MetastabilityOptions& o, const ModelPtr& model, const IntegratorOptions& iopt,
                             const Controller& prototype, const Terrain& t, const StateVector& start, double slope,
                             double widen = 0.15) {
  StepMap map(model, iopt);
  StateVector lo = start, hi = start;
  for (std::uint64_t w = 0; w < 64; ++w) {
    TerrainStream slopes(t, slope, o.terrain.terrain_seed, (std::uint64_t{1} << 40) + w);
    const auto ctl = prototype.clone();
    double s = slopes.next();
    StateVector x = model->section_to_state(start, s);
    for (long k = 0; k < 500; ++k) {
      if (k > 0) s = slopes.next();
      const StepResult r = map.step_from_state(x, s, *ctl, k);
      if (!r.walked()) break;
      lo = lo.cwiseMin(r.section), hi = hi.cwiseMax(r.section);
      x = r.post_impact;
    }
  }
  analysis::MeshBox m;
  const StateVector margin = (widen * (hi - lo)).cwiseMax(1e-3);
  m.lo = lo - margin, m.hi = hi + margin;
  m.cells.assign(static_cast<std::size_t>(start.size()), o.cells);
  return m;
}

struct UnitSetup {
  const MetastabilityOptions& o;
  const ModelPtr& model;
  const IntegratorOptions& iopt;
  StateVector start;
  double slope;
  int threads;
  const std::atomic<bool>* stop;
  ItemDistributor* distributor;
};

// Monte Carlo walks of one unit; nullopt if stopped.
std::optional<MfptRow> unit_mc(const UnitSetup& u, const Controller& ctl, const Terrain& t, const std::string& name,
                               double sd, const std::function<void(long)>& progress) {
  analysis::MetastabilityWalkOptions w;
  w.walks = u.o.walks, w.max_steps = u.o.max_steps, w.seed = u.o.terrain.terrain_seed;
  w.threads = u.threads, w.lanes = u.o.lanes;
  analysis::MetastabilityWalkHooks h;
  h.stop = u.stop;
  h.progress = progress;
  h.distributor = u.distributor;
  const auto walks = analysis::metastability_walks(u.model, u.iopt, ctl, u.start, t, u.slope, w, h);
  if (static_cast<long>(walks.size()) < u.o.walks) return std::nullopt;
  MfptRow r;
  for (const auto& x : walks) r.censored += !x.fell;
  const analysis::FirstPassageEstimate e = analysis::estimate_first_passage(walks);
  r.controller = name, r.roughness = sd, r.method = "monte-carlo";
  r.mfpt = e.mfpt, r.lo = e.mfpt_lo, r.hi = e.mfpt_hi, r.fall_rate = e.fall_rate;
  r.walks = e.walks, r.falls = e.falls, r.steps = static_cast<long>(e.exposure);
  r.lambda = NAN, r.mfpt_qsd = NAN;
  return r;
}

// What every process of a unit's chain shares (the gatherer builds on it, the others step its
// blocks): the quadrature, the threads, the distributor and its channel (the mesh comes with each
// block).
analysis::MetastabilityChainOptions shared_chain_options(const UnitSetup& u, const Terrain& t) {
  analysis::MetastabilityChainOptions c;
  for (const auto& n : t.quadrature(u.o.nodes)) c.slopes.push_back(n.slope), c.weights.push_back(n.weight);
  c.threads = u.threads;
  c.distributor = u.distributor;
  c.channel = u.distributor ? u.distributor->channel() : nullptr;
  return c;
}

// The chain of one unit; nullopt if stopped.
std::optional<MfptRow> unit_chain(const UnitSetup& u, const Controller& ctl, const Terrain& t, const std::string& name,
                                  double sd, std::vector<analysis::ChainLevel>& levels, QsdSlice& qsd) {
  analysis::ChainRefinementOptions ro;
  ro.chain = shared_chain_options(u, t);  // the quadrature, threads and processes; the mesh below
  // A reachable mesh only costs the cells it reaches, so its lattice may span more than the
  // pilot saw: rarer states than the pilot's still belong to the chain instead of falling.
  if (u.o.mesh == "auto" || u.o.mesh == "reach")
    ro.chain.mesh = pilot_mesh(u.o, u.model, u.iopt, ctl, t, u.start, u.slope, u.o.mesh == "reach" ? 0.5 : 0.15);
  else
    ro.chain.mesh = chain_mesh(u.o, u.start);
  if (u.o.mesh == "reach") ro.chain.reach_from = u.start;
  ro.chain.max_memory = std::max(1e6, static_cast<double>(available_memory()) * 0.5);
  ro.chain.stop = u.stop;
  ro.start = u.start;
  ro.tolerance = u.o.tolerance;
  ro.max_levels = std::max(2, u.o.levels);
  ro.extrapolate = u.o.extrapolate;
  if (u.o.levels == 1) ro.cells = {ro.chain.mesh.cells};
  const analysis::ChainRefinement ref =
      analysis::refine_metastability_chain(ro, analysis::step_map_stepper(u.model, u.iopt, ctl));
  analysis::end_remote_chains(ro.chain);
  if (ref.status == "stopped") return std::nullopt;
  const analysis::ChainLevel& last = ref.levels.back();
  MfptRow r;
  r.controller = name, r.roughness = sd, r.method = "chain";
  r.mfpt_mesh = last.mfpt_start;
  if (std::isfinite(last.mfpt_extrapolated)) {
    const double band = last.extrapolation_error;  // in ln(MFPT) (analysis::ChainLevel)
    r.mfpt = last.mfpt_extrapolated;
    r.lo = std::max(1.0, r.mfpt * std::exp(-band)), r.hi = r.mfpt * std::exp(band);
    r.fall_rate = std::isfinite(last.mfpt_lambda_extrapolated) ? 1.0 / last.mfpt_lambda_extrapolated : 1.0 - last.lambda;
  } else {
    r.mfpt = last.mfpt_start;
    const double change = std::isnan(last.relative_change) ? 0.0 : last.relative_change * last.mfpt_start;
    r.lo = std::max(1.0, r.mfpt - change), r.hi = r.mfpt + change;  // a walk takes at least one step
    r.fall_rate = 1.0 - last.lambda;
  }
  r.cells = last.cell_count, r.nodes = ref.finest.nodes;
  r.lambda = last.lambda, r.mfpt_qsd = ref.finest.mfpt_qsd;
  r.status = ref.status;
  levels = ref.levels;
  qsd.controller = name, qsd.roughness = sd, qsd.mesh = ref.finest.mesh, qsd.lattice = ref.finest.lattice;
  qsd.qsd = ref.finest.qsd.empty() ? std::vector<double>(static_cast<std::size_t>(ref.finest.cell_count()), 0.0)
                                   : ref.finest.qsd;
  qsd.steps_to_fall = ref.finest.steps_to_fall;
  return r;
}

void load_units(MetastabilityResult& r, const nlohmann::json& units) {
  for (const auto& u : units) {
    for (const auto& row : u.at("rows")) r.rows.push_back(decode_row(row));
    for (const auto& lv : u.at("levels")) r.refinements.push_back(decode_levels(lv));
    for (const auto& q : u.at("qsd")) r.qsd.push_back(decode_qsd(q));
  }
}

// Checks the outputs and the memory the request needs, before any work.
void check_request(const MetastabilityOptions& o, const WalkerModel& model, const StateVector& start) {
  if (runs_chain(o)) {
    const analysis::MeshBox mesh = chain_mesh(o, start);
    const double cells = static_cast<double>(mesh.cell_count()) * std::pow(2.0, model.section_dim() * (o.levels - 1));
    // A reachable mesh's states are not known before it grows (and it stops at the memory it may
    // use, reporting max_cells): it is held to the pilot's box, the middle half of its lattice
    // per coordinate, where the walker spends its time (measured: 4-6% of the lattice is reached).
    const double states = o.mesh == "reach" ? cells / std::pow(2.0, model.section_dim()) : cells;
    require_memory("cells", std::to_string(o.cells), states * o.nodes * 16.0 * 2.0,
                   "the finest chain's transitions (" + format_g(states, 3) + " cells x " + std::to_string(o.nodes) +
                       " nodes" + (o.mesh == "reach" ? ", if the walk reached every cell of the pilot's box" : "") +
                       ")");
  }
  require_memory("walks", std::to_string(o.walks), static_cast<double>(o.walks) * 64.0, "the walks' outcomes");
}

// The finished units of an interrupted run, into r and the checkpoint.
void resume_units(MetastabilityResult& r, Checkpoint& cp, const nlohmann::json& params) {
  const nlohmann::json saved = read_sealed_json(cp.file);
  try {
    require_same_parameters(cp.file, saved.at("description").at("parameters"), params, cp.file.string());
    load_units(r, saved.at("units"));
    cp.units = saved.at("units");
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument("checkpoint " + cp.file.string() + ": not a metastability checkpoint (" + e.what() + ")");
  }
  r.resumed_units = r.units_done = static_cast<long>(cp.units.size());
  if (r.units_done > r.units)
    throw std::invalid_argument("checkpoint " + cp.file.string() + ": more units than the run has");
}

nlohmann::json run_meta(const MetastabilityResult& r, const Terrain& family, const StartState& start,
                        const RunContext& ctx) {
  const MetastabilityOptions& o = r.options;
  nlohmann::json m = make_run_metadata(ctx.command_line, *r.model, PassiveController{}, o.model.integrator_options(),
                                       o.terrain.terrain_seed);
  m["command"] = "metastability";
  m.erase("controller");  // one run, several controllers: listed below
  m["controllers"] = o.controllers;
  m["slope"] = r.slope;
  m["start"] = detail::section_json(r.start, r.model->section_names());
  m["start_source"] = start.source;
  m["terrain"] = o.terrain.json(family);
  m["terrain"].erase("sd");  // the family's spread is each roughness value
  m["terrain"]["spec"] = o.terrain.terrain;
  m["terrain"]["mean"] = family.mean_slope(r.slope);
  m["roughness"] = o.sd;
  m["method"] = o.method;
  m["monte_carlo"] = {{"walks", o.walks}, {"max_steps", o.max_steps}, {"confidence", 0.95},
                      {"interval", "Clopper-Pearson on the per-step fall probability"}};
  m["chain"] = {{"cells", o.cells}, {"box", o.box}, {"mesh_bounds", o.mesh}, {"nodes", o.nodes}, {"levels", o.levels},
                {"tolerance", o.tolerance}, {"mesh_rule", o.mesh == "auto" ? "the bounding box of 64 pilot walks of up to 500 steps, +15% of its width per side"
                                   : o.mesh == "reach" ? "the cells reachable from the start without falling, on a lattice over the bounding box of 64 pilot walks of up to 500 steps, +50% of its width per side"
                                   : o.mesh == "box" ? "the start +- box x max(|start_k|, 0.1) per coordinate" : "given"},
                {"extrapolate", o.extrapolate},
                {"interval", o.extrapolate ? "extrapolated over the last two meshes (Richardson, order 2 in ln MFPT): x/ exp(band), "
                                             "the band the larger of 1.25 x the correction and the extrapolation's last change "
                                             "(3 x the correction with two levels); without two levels, +- the last change"
                                           : "+- the MFPT change of the last refinement"}};
  m["resumed_units"] = r.resumed_units;
  if (ctx.distributor) m["ranks"] = ctx.distributor->processes();
  return m;
}

// Unit k (controller k / sd count, roughness k % sd count) into r and `unit`; false if stopped.
bool run_unit(MetastabilityResult& r, const UnitSetup& setup, const Controller& ctl, const Terrain& family, long k,
              ScopedProgress& progress, nlohmann::json& unit) {
  const MetastabilityOptions& o = r.options;
  const std::size_t ci = static_cast<std::size_t>(k) / o.sd.size(), si = static_cast<std::size_t>(k) % o.sd.size();
  const Terrain t = family.with_roughness(o.sd[si]);
  unit = {{"rows", nlohmann::json::array()}, {"levels", nlohmann::json::array()}, {"qsd", nlohmann::json::array()}};
  std::optional<MfptRow> mc;  // into r with the chain's row, so that a stopped unit leaves no trace
  if (runs_mc(o)) {
    long before = 0;
    mc = unit_mc(setup, ctl, t, o.controllers[ci], o.sd[si], [&](long done) {
      progress.advance(done - before);
      before = done;
    });
    if (!mc) return false;
  }
  const auto keep_mc = [&] {
    if (!mc) return;
    r.rows.push_back(*mc);
    unit["rows"].push_back(encode_row(*mc));
  };
  // The chain is built and solved by the process that writes; the others step the blocks of its
  // reachable mesh's rounds (a box is stepped there alone).
  if (runs_chain(o) && setup.distributor && !setup.distributor->gathers()) {
    analysis::serve_metastability_chains(shared_chain_options(setup, t), analysis::step_map_stepper(setup.model, setup.iopt, ctl));
    keep_mc();
    return true;
  }
  if (!runs_chain(o)) {
    keep_mc();
    return true;
  }
  std::vector<analysis::ChainLevel> levels;
  QsdSlice q;
  const std::optional<MfptRow> chain = unit_chain(setup, ctl, t, o.controllers[ci], o.sd[si], levels, q);
  if (!chain) return false;
  keep_mc();
  r.rows.push_back(*chain);
  r.refinements.push_back(levels);
  r.qsd.push_back(q);
  unit["rows"].push_back(encode_row(*chain));
  unit["levels"].push_back(encode_levels(levels));
  unit["qsd"].push_back(encode_qsd(q));
  if (!runs_mc(o)) progress.advance();
  return true;
}

}  // namespace

MetastabilityResult run_metastability(const MetastabilityOptions& o, const RunContext& ctx) {
  o.validate();
  const std::vector<RunInput> inputs = run_inputs(metastability_options_spec(), o);
  check_output("out", o.out, inputs);
  if (runs_chain(o)) {
    check_output("qsd", o.qsd_path(), inputs);
    check_distinct_outputs("out", o.out, "qsd", o.qsd_path());
  }
  MetastabilityResult r;
  if (ctx.writes()) r.lock_output("out", o.out);
  if (ctx.writes() && runs_chain(o)) r.lock_output("qsd", o.qsd_path());
  r.options = o;
  r.model = o.model.make();
  const IntegratorOptions iopt = o.model.integrator_options();
  // Every controller before the gait search and the first tuning (the slope is one: any value).
  for (const auto& c : o.controllers) analysis::check_closed_loop(c, r.model, 0.0);
  const StartState start = metastability_start(o, r.model, iopt);
  r.start = start.section, r.slope = start.slope;
  const Terrain family = o.terrain.make(r.slope, false);
  std::vector<std::unique_ptr<Controller>> ctls;
  for (const auto& c : o.controllers)
    ctls.push_back(o.terrain.controller_view(analysis::make_closed_loop(c, r.model, iopt, r.slope), family, r.slope));
  check_request(o, *r.model, r.start);
  r.units = static_cast<long>(o.controllers.size() * o.sd.size());

  const nlohmann::json params = parameters(o, *r.model, r.start, r.slope);
  const fs::path ckpt = checkpoint_path(o.out);
  std::error_code ec;
  // Only the process that writes keeps (and reads) the checkpoint; the others run what it sends.
  const ResumableRun run(ctx, "out", o.out, ckpt, ctx.writes() ? fs::exists(ckpt, ec) : ctx.resume);
  Checkpoint cp{ckpt, run.description(params)};
  if (run.resuming() && ctx.writes()) resume_units(r, cp, params);
  r.meta = run_meta(r, family, start, ctx);

  const UnitSetup setup{o, r.model, iopt, r.start, r.slope, ctx.threads, ctx.stop, ctx.distributor};
  {  // the other processes start at the first unit: step their loops past the resumed ones
    analysis::MetastabilityWalkHooks skip;
    skip.distributor = ctx.distributor;
    analysis::MetastabilityChainOptions remote;
    remote.distributor = ctx.distributor;
    remote.channel = ctx.distributor ? ctx.distributor->channel() : nullptr;
    for (long k = 0; k < r.units_done; ++k) {
      if (runs_mc(o)) analysis::skip_metastability_walks(skip);
      if (runs_chain(o)) analysis::end_remote_chains(remote);
    }
  }
  const long per_unit = runs_mc(o) ? o.walks : 1;
  ScopedProgress progress(ctx.progress, r.units * per_unit, runs_mc(o) ? "walks" : "chains", r.units_done * per_unit);
  for (long k = r.units_done; k < r.units && !ctx.stop_requested(); ++k) {
    nlohmann::json unit;
    if (!run_unit(r, setup, *ctls[static_cast<std::size_t>(k) / o.sd.size()], family, k, progress, unit)) break;
    cp.units.push_back(std::move(unit));
    ++r.units_done;
    if (r.units_done < r.units && ctx.writes()) cp.write();
  }
  if (!r.complete())
    r.interrupted_note =
        run.interruption(std::to_string(r.units_done) + " of " + std::to_string(r.units) + " units finished");
  return r;
}

ResultTable MetastabilityResult::table() const {
  std::vector<std::string> ctl, method, status;
  std::vector<double> rough, mfpt, lo, hi, rate, lambda, mq, mesh;
  std::vector<long> cells, nodes, walks, falls, censored, steps;
  for (const MfptRow& x : rows) {
    ctl.push_back(x.controller), method.push_back(x.method), status.push_back(x.status);
    rough.push_back(x.roughness), mfpt.push_back(x.mfpt), lo.push_back(x.lo), hi.push_back(x.hi);
    rate.push_back(x.fall_rate), lambda.push_back(x.lambda), mq.push_back(x.mfpt_qsd), mesh.push_back(x.mfpt_mesh);
    cells.push_back(x.cells), nodes.push_back(x.nodes), walks.push_back(x.walks), falls.push_back(x.falls);
    censored.push_back(x.censored), steps.push_back(x.steps);
  }
  ResultTable t;
  t.add("controller", std::move(ctl));
  t.add("roughness", std::move(rough));
  t.add("method", std::move(method));
  t.add("mfpt", std::move(mfpt));
  t.add("mfpt_lo", std::move(lo));
  t.add("mfpt_hi", std::move(hi));
  t.add("fall_rate", std::move(rate));
  t.add("cells", std::move(cells));
  t.add("nodes", std::move(nodes));
  t.add("walks", std::move(walks));
  t.add("falls", std::move(falls));
  t.add("censored", std::move(censored));
  t.add("steps", std::move(steps));
  t.add("lambda", std::move(lambda));
  t.add("mfpt_qsd", std::move(mq));
  t.add("mfpt_mesh", std::move(mesh));
  t.add("status", std::move(status));
  return t;
}

ResultTable MetastabilityResult::qsd_table() const {
  std::vector<std::string> ctl;
  std::vector<double> rough, q, st;
  std::vector<long> cell;
  std::vector<StateVector> centre;
  for (const QsdSlice& s : qsd)
    for (std::size_t i = 0; i < s.qsd.size(); ++i) {
      if (s.qsd[i] <= 0.0) continue;  // cells the quasi-stationary walker never visits
      const long c = s.lattice.empty() ? static_cast<long>(i) : s.lattice[i];
      ctl.push_back(s.controller), rough.push_back(s.roughness), cell.push_back(c);
      centre.push_back(s.mesh.centre(c));
      q.push_back(s.qsd[i]), st.push_back(s.steps_to_fall[i]);
    }
  ResultTable t;
  t.add("controller", std::move(ctl));
  t.add("roughness", std::move(rough));
  t.add("cell", std::move(cell));
  t.add_states(model->section_names(), centre);
  t.add("qsd", std::move(q));
  t.add("steps_to_fall", std::move(st));
  return t;
}

void MetastabilityResult::write_files() const {
  if (!complete()) return;
  const ResultTable main = table();
  nlohmann::json m = meta;
  m["refinement"] = nlohmann::json::array();
  for (const auto& lv : refinements) m["refinement"].push_back(encode_levels(lv));
  if (options.method == "mc") {
    main.write_csv(options.out);
  } else {
    const ResultTable q = qsd_table();
    ResultTable::write_csvs({{&main, options.out}, {&q, options.qsd_path()}});
    write_metadata_beside(options.qsd_path(), meta, "quasi_stationary_distribution");
  }
  write_metadata_beside(options.out, m, "mfpt");
  OutputSet::after_commit([this] {
    std::error_code ec;
    fs::remove(checkpoint_path(options.out), ec);
  });
}

nlohmann::json MetastabilityResult::json() const {
  nlohmann::json j;
  j["model"] = model->name();
  j["slope"] = slope;
  j["start"] = detail::section_json(start, model->section_names());
  j["terrain"] = meta["terrain"];
  j["rows"] = nlohmann::json::array();
  const ResultTable t = table();
  for (std::size_t i = 0; i < t.rows(); ++i)
    j["rows"].push_back(t.row_json(i, {"controller", "roughness", "method", "mfpt", "mfpt_lo", "mfpt_hi", "fall_rate",
                                       "cells", "walks", "falls", "censored", "lambda", "mfpt_mesh", "status"}));
  j["out"] = options.out;
  return j;
}

void MetastabilityResult::report(std::ostream& os) const {
  os << "model " << model->name() << ", mean slope " << format_g(slope) << " rad, terrain "
     << meta["terrain"]["spec"].get<std::string>() << " with sd " << roughness_list(options.sd) << " (seed " << options.terrain.terrain_seed << "), start: "
     << meta["start_source"].get<std::string>() << "\n";
  os << std::left << std::setw(24) << "controller" << std::setw(11) << "roughness" << std::setw(13) << "method"
     << std::setw(14) << "MFPT [steps]" << std::setw(26) << "interval" << "detail\n";
  for (const MfptRow& x : rows) {
    std::ostringstream iv, det;
    iv << "[" << format_g(x.lo, 4) << ", " << format_g(x.hi, 4) << "]";
    if (x.method == "chain")
      det << x.cells << " cells, finest mesh " << format_g(x.mfpt_mesh, 5) << ", lambda " << format_g(x.lambda, 8) << ", "
          << x.status;
    else
      det << x.falls << " falls in " << x.walks << " walks, " << x.censored << " censored";
    os << std::setw(24) << x.controller.substr(0, 23) << std::setw(11) << format_g(x.roughness, 4) << std::setw(13)
       << x.method << std::setw(14) << format_g(x.mfpt, 5) << std::setw(26) << iv.str() << det.str() << "\n";
  }
  os << "wrote " << options.out << (options.method == "mc" ? "" : " and " + options.qsd_path()) << "\n";
}

}  // namespace saunter::app
