#include <cmath>

#include "detail/orbit_rows.hpp"
#include "saunter/analysis/orbit_diagram.hpp"
#include "saunter/io/csv_writer.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/util/format.hpp"

// The orbit diagram's outputs: the parameters its meta.json records, and its two CSV files.
namespace saunter::analysis {

namespace fs = std::filesystem;

nlohmann::json orbit_diagram_parameters(const WalkerModel& model, const Controller& ctl,
                                        const IntegratorOptions& integrator, const OrbitDiagramOptions& opt) {
  nlohmann::json j = run_identity(model, ctl, integrator);
  j["slope_min"] = opt.slope_min;
  j["slope_max"] = opt.slope_max;
  j["slope_count"] = opt.slope_count;
  j["transient"] = opt.transient;
  j["transient_max"] = opt.transient_max;
  j["record"] = opt.record;
  j["start"] = std::vector<double>(opt.start.data(), opt.start.data() + opt.start.size());
  j["start_on_gait"] = opt.start_on_gait;
  j["gait_guess"] = std::vector<double>(opt.gait_guess.data(), opt.gait_guess.data() + opt.gait_guess.size());
  j["gait_slope"] = opt.gait_guess.size() > 0 ? nlohmann::json(opt.gait_slope) : nlohmann::json(nullptr);
  j["mode"] = to_string(opt.mode);
  j["chunks"] = opt.mode == OrbitStartMode::continue_from_previous ? nlohmann::json(opt.resolved_chunks())
                                                                   : nlohmann::json(nullptr);
  j["lyapunov"] = opt.lyapunov;
  j["lyapunov_steps"] = opt.lyapunov_steps;
  j["cluster_tol"] = opt.cluster_tol;
  return j;
}

// ---- CSV files ------------------------------------------------------------------------------

namespace detail {

std::string orbit_field(double v) { return std::isnan(v) ? std::string() : format_exact(v); }

std::vector<std::string> orbit_summary_fields(const SlopeOrbit& o) {
  return {format_exact(o.slope),
          o.fell() ? "fell" : "walked",
          std::string(to_string(o.fall_reason)),
          o.fell() ? std::to_string(o.fall_step) : std::string(),
          o.period ? std::to_string(*o.period) : std::string(),
          orbit_field(o.lyapunov),
          orbit_field(o.mean_step_period),
          o.fell() ? std::string() : std::to_string(o.distinct_points),
          to_string(regime(o)),
          o.recorded() ? std::to_string(o.transient_steps()) : std::string(),
          o.recorded() ? (o.settled ? "true" : "false") : std::string(),
          orbit_field(o.lyapunov_error),
          o.lyapunov_steps > 0 ? std::to_string(o.lyapunov_steps) : std::string(),
          to_string(o.gait),
          orbit_field(o.gait_spectral_radius)};
}

std::vector<std::vector<std::string>> orbit_rows(const SlopeOrbit& o, int dim) {
  std::vector<std::vector<std::string>> rows;
  for (std::size_t j = 0; j < o.states.size(); ++j) {
    std::vector<std::string> f{format_exact(o.slope), std::to_string(o.first_step + static_cast<long>(j))};
    for (int i = 0; i < dim; ++i) f.push_back(format_exact(o.states[j][i]));
    f.push_back(format_exact(o.step_periods[j]));
    f.emplace_back("walked");
    f.emplace_back("");
    rows.push_back(std::move(f));
  }
  if (o.fell()) {
    std::vector<std::string> f{format_exact(o.slope), std::to_string(o.fall_step)};
    for (int i = 0; i < dim; ++i) f.emplace_back("");
    f.push_back(format_exact(o.fall_step_period));
    f.emplace_back("fell");
    f.emplace_back(to_string(o.fall_reason));
    rows.push_back(std::move(f));
  }
  return rows;
}

}  // namespace detail

namespace {

using detail::orbit_rows;

void put_row(CsvWriter& csv, const std::vector<std::string>& f) {
  for (const auto& x : f) csv << x;
  csv.end_row();
}

}  // namespace

std::vector<std::string> orbit_csv_header(const WalkerModel& model) {
  std::vector<std::string> h{"slope", "step"};
  for (const auto& n : model.section_names()) h.push_back(n);
  for (const char* n : {"step_period", "status", "fall_reason"}) h.emplace_back(n);
  return h;
}

std::vector<std::string> orbit_summary_header() {
  // New columns go at the end: scripts and `saunter plot` read the others by name.
  return {"slope",          "status",          "fall_reason", "fall_step",      "period_estimate",
          "lyapunov",       "mean_step_period", "distinct_points", "regime",      "transient_steps",
          "settled",        "lyapunov_error",  "lyapunov_steps", "gait",          "gait_spectral_radius"};
}

void write_orbit_csv(const fs::path& path, const WalkerModel& model, const OrbitDiagram& d) {
  CsvWriter csv(path, orbit_csv_header(model));
  for (const auto& s : d.slopes)
    if (s)
      for (const auto& row : orbit_rows(*s, model.section_dim())) put_row(csv, row);
  csv.commit();
}

void write_orbit_summary_csv(const fs::path& path, const OrbitDiagram& d) {
  CsvWriter csv(path, orbit_summary_header());
  for (const auto& s : d.slopes)
    if (s) put_row(csv, detail::orbit_summary_fields(*s));
  csv.commit();
}

}  // namespace saunter::analysis
