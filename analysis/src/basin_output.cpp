#include "saunter/analysis/basin_output.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <stdexcept>


namespace saunter::analysis {

namespace fs = std::filesystem;

namespace {


std::string num(double v) { return format_partial_double(v); }

constexpr Rgb kAttractorColours[] = {{31, 119, 180},  {255, 127, 14}, {44, 160, 44},  {214, 39, 40}, {148, 103, 189},
                                     {140, 86, 75},   {227, 119, 194}, {188, 189, 34}, {23, 190, 207}};
constexpr int kAttractorColourCount = sizeof kAttractorColours / sizeof kAttractorColours[0];
constexpr Rgb kWalking{255, 230, 128}, kOutside{230, 190, 230}, kInvalid{0, 0, 0};
// Cells of an interrupted map (never in a written image: only complete maps are written).
constexpr Rgb kUnfinished{255, 255, 255};
constexpr Rgb kFellHip{205, 205, 205}, kFellBackward{160, 160, 160}, kFellNoStrike{110, 110, 110}, kFellOther{70, 70, 70};

std::string hex(Rgb c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

std::vector<std::string> attractor_fields(const Attractor& a, std::size_t point, int dim) {
  std::vector<std::string> f{std::to_string(a.id), std::to_string(a.period), std::to_string(point)};
  for (int i = 0; i < dim; ++i) f.push_back(num(a.orbit[point][i]));
  f.push_back(num(point < a.step_periods.size() ? a.step_periods[point] : NAN));
  f.push_back(num(a.gait_period));
  f.push_back(num(a.spectral_radius));
  for (int i = 0; i < dim; ++i) {
    const bool have = i < static_cast<int>(a.multipliers.size());
    f.push_back(num(have ? a.multipliers[static_cast<std::size_t>(i)].real() : NAN));
    f.push_back(num(have ? a.multipliers[static_cast<std::size_t>(i)].imag() : NAN));
  }
  return f;
}

std::vector<std::string> attractor_partial_header(const WalkerModel& model) {
  std::vector<std::string> h{"attractor", "period", "point"};
  for (const auto& n : model.section_names()) h.push_back(n);
  for (const char* n : {"step_period", "gait_period", "spectral_radius"}) h.emplace_back(n);
  for (int i = 1; i <= model.section_dim(); ++i) {
    h.push_back("mult_re_" + std::to_string(i));
    h.push_back("mult_im_" + std::to_string(i));
  }
  return h;
}

}  // namespace

// ---- image --------------------------------------------------------------------------------

Rgb outcome_colour(const CellOutcome& o) {
  switch (o.label) {
    case CellLabel::converged:
      return kAttractorColours[(std::max(1, o.attractor) - 1) % kAttractorColourCount];
    case CellLabel::walking: return kWalking;
    case CellLabel::outside: return kOutside;
    case CellLabel::invalid: return kInvalid;
    case CellLabel::unfinished: return kUnfinished;
    case CellLabel::fell:
      switch (o.fall_reason) {
        case FallReason::hip_too_low: return kFellHip;
        case FallReason::walked_backward: return kFellBackward;
        case FallReason::no_heel_strike: return kFellNoStrike;
        default: return kFellOther;
      }
  }
  return kInvalid;
}

nlohmann::json basin_palette_json() {
  nlohmann::json j;
  nlohmann::json a = nlohmann::json::array();
  for (const Rgb& c : kAttractorColours) a.push_back(hex(c));
  j["converged"] = a;
  j["converged_note"] = "attractor id k gets entry (k - 1) mod " + std::to_string(kAttractorColourCount);
  j["walking"] = hex(kWalking);
  j["outside"] = hex(kOutside);
  j["invalid"] = hex(kInvalid);
  j["fell"] = {{"hip_too_low", hex(kFellHip)},
               {"walked_backward", hex(kFellBackward)},
               {"no_heel_strike", hex(kFellNoStrike)},
               {"other", hex(kFellOther)}};
  return j;
}

RgbImage basin_image(const BasinMap& m, int pixel) {
  if (m.grid.dim() > 2) throw std::invalid_argument("a basin image needs a map with 1 or 2 axes, this one has 3");
  if (pixel < 1) throw std::invalid_argument("pixel = " + std::to_string(pixel) + ": must be >= 1");
  const long nx = m.grid.axes[0].cells, ny = m.grid.dim() > 1 ? m.grid.axes[1].cells : 1;
  if (nx * pixel > 65536 || ny * pixel > 65536)
    throw std::invalid_argument("pixel = " + std::to_string(pixel) + ": the image would exceed 65536 pixels a side");
  RgbImage img(static_cast<int>(nx * pixel), static_cast<int>(ny * pixel));
  for (long j = 0; j < ny; ++j)
    for (long i = 0; i < nx; ++i) {
      const CellOutcome& o = m.cells[static_cast<std::size_t>(j * nx + i)];
      img.fill_block(static_cast<int>(i * pixel), static_cast<int>((ny - 1 - j) * pixel), pixel, pixel, outcome_colour(o));
    }
  return img;
}

nlohmann::json basin_image_json(const WalkerModel& model, const BasinMap& m, int pixel, const std::string& file) {
  nlohmann::json j;
  j["file"] = file;
  j["pixel"] = pixel;
  const long nx = m.grid.axes[0].cells, ny = m.grid.dim() > 1 ? m.grid.axes[1].cells : 1;
  j["width"] = nx * pixel;
  j["height"] = ny * pixel;
  const auto names = m.grid.axis_names(model);
  nlohmann::json axes = nlohmann::json::array();
  for (int k = 0; k < m.grid.dim(); ++k) {
    const BasinAxis& a = m.grid.axes[static_cast<std::size_t>(k)];
    axes.push_back({{"name", names[static_cast<std::size_t>(k)]},
                    {"lo", a.lo},
                    {"hi", a.hi},
                    {"cells", a.cells},
                    {"image_direction", k == 0 ? "left to right" : "bottom to top"}});
  }
  j["axes"] = axes;
  j["palette"] = basin_palette_json();
  return j;
}

int auto_pixel(const BasinGrid& grid, int min_side) {
  long longest = 1;
  for (int k = 0; k < std::min(2, grid.dim()); ++k) longest = std::max(longest, grid.axes[static_cast<std::size_t>(k)].cells);
  return static_cast<int>(std::max(1L, (min_side + longest - 1) / longest));
}

// ---- checkpoint ---------------------------------------------------------------------------

std::vector<PartialStream> BasinCheckpoint::streams(const WalkerModel& model) {
  return {{"", {"row", "i", "label", "attractor", "steps_to_converge", "steps_to_fall", "fall_reason"}},
          {"attractors", attractor_partial_header(model)}};
}

bool BasinCheckpoint::exists(const fs::path& out, const WalkerModel& model) {
  return PartialResults::exists(out, streams(model));
}

void BasinCheckpoint::remove(const fs::path& out, const WalkerModel& model) {
  PartialResults::remove(out, streams(model));
}

namespace {

std::vector<std::string> cell_fields(long row, long i, const CellOutcome& o) {
  return {std::to_string(row),         std::to_string(i),           to_string(o.label),
          std::to_string(o.attractor), std::to_string(o.steps_to_converge), std::to_string(o.steps_to_fall),
          std::string(to_string(o.fall_reason))};
}

PartialRows attractor_rows(const Attractor& a, int dim) {
  PartialRows rows;
  for (std::size_t p = 0; p < a.orbit.size(); ++p) rows.push_back(attractor_fields(a, p, dim));
  return rows;
}

}  // namespace

BasinPartial BasinCheckpoint::load(const fs::path& out, const WalkerModel& model, const BasinGrid& grid,
                                   const nlohmann::json& parameters) {
  const auto st = streams(model);
  const std::vector<PartialRows> rows = PartialResults::load(out, st, parameters);
  const fs::path cp = PartialResults::path(out, st[0].suffix), ap = PartialResults::path(out, st[1].suffix);
  const int dim = model.section_dim();

  // Attractors: complete when all `period` points are present.
  std::map<int, Attractor> atts;
  std::map<int, int> points;
  for (const auto& f : rows[1]) {
    const int id = static_cast<int>(parse_partial_long(f[0], ap));
    Attractor& a = atts[id];
    a.id = id;
    a.period = static_cast<int>(parse_partial_long(f[1], ap));
    const long p = parse_partial_long(f[2], ap);
    if (a.period < 1 || p < 0 || p >= a.period) throw std::invalid_argument("checkpoint file " + ap.string() + ": bad orbit point");
    a.orbit.resize(static_cast<std::size_t>(a.period), StateVector::Zero(dim));
    a.step_periods.resize(static_cast<std::size_t>(a.period), NAN);
    for (int i = 0; i < dim; ++i) a.orbit[static_cast<std::size_t>(p)][i] = parse_partial_double(f[3 + static_cast<std::size_t>(i)], ap);
    std::size_t k = 3 + static_cast<std::size_t>(dim);
    a.step_periods[static_cast<std::size_t>(p)] = parse_partial_double(f[k++], ap);
    a.gait_period = parse_partial_double(f[k++], ap);
    a.spectral_radius = parse_partial_double(f[k++], ap);
    a.multipliers.clear();
    for (int i = 0; i < dim; ++i, k += 2) {
      const double re = parse_partial_double(f[k], ap), im = parse_partial_double(f[k + 1], ap);
      if (!std::isnan(re)) a.multipliers.emplace_back(re, im);
    }
    ++points[id];
  }
  BasinPartial part;
  for (auto& [id, a] : atts)
    if (points[id] == a.period) part.attractors.push_back(std::move(a));

  // Rows: complete when every cell is present, each once, and every attractor it names is known.
  const long len = grid.row_length(), nrows = grid.row_count();
  std::map<long, std::vector<CellOutcome>> cells;
  std::map<long, std::vector<char>> seen;
  for (const auto& f : rows[0]) {
    const long row = parse_partial_long(f[0], cp), i = parse_partial_long(f[1], cp);
    if (row < 0 || row >= nrows || i < 0 || i >= len)
      throw std::invalid_argument("checkpoint file " + cp.string() + ": cell (" + f[0] + ", " + f[1] + ") is not on this grid");
    auto& v = cells[row];
    auto& s = seen[row];
    if (v.empty()) v.resize(static_cast<std::size_t>(len)), s.assign(static_cast<std::size_t>(len), 0);
    CellOutcome o;
    const auto label = parse_cell_label(f[2]);
    if (!label) throw std::invalid_argument("checkpoint file " + cp.string() + ": unknown label '" + f[2] + "'");
    o.label = *label;
    o.attractor = static_cast<int>(parse_partial_long(f[3], cp));
    o.steps_to_converge = static_cast<int>(parse_partial_long(f[4], cp));
    o.steps_to_fall = static_cast<int>(parse_partial_long(f[5], cp));
    o.fall_reason = parse_partial_fall_reason(f[6], cp);
    v[static_cast<std::size_t>(i)] = o;
    s[static_cast<std::size_t>(i)] += 1;
  }
  std::map<int, bool> known;
  for (const auto& a : part.attractors) known[a.id] = true;
  for (auto& [row, v] : cells) {
    const auto& s = seen[row];
    if (std::any_of(s.begin(), s.end(), [](char c) { return c != 1; })) continue;
    if (std::any_of(v.begin(), v.end(), [&](const CellOutcome& o) {
          return o.label == CellLabel::converged && !known.count(o.attractor);
        }))
      continue;
    part.rows.emplace_back(row, std::move(v));
  }
  return part;
}

BasinCheckpoint::BasinCheckpoint(const fs::path& out, const WalkerModel& model, const nlohmann::json& meta,
                                 const BasinPartial& finished)
    : dim_(model.section_dim()), files_(out, streams(model), meta, [&] {
        std::vector<PartialRows> init(2);
        for (const auto& [row, cells] : finished.rows)
          for (std::size_t i = 0; i < cells.size(); ++i) init[0].push_back(cell_fields(row, static_cast<long>(i), cells[i]));
        for (const auto& a : finished.attractors)
          for (auto& r : attractor_rows(a, model.section_dim())) init[1].push_back(std::move(r));
        return init;
      }()) {}

void BasinCheckpoint::append_row(long row, const std::vector<CellOutcome>& cells) {
  PartialRows rows;
  rows.reserve(cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) rows.push_back(cell_fields(row, static_cast<long>(i), cells[i]));
  files_.append(0, rows);
}

void BasinCheckpoint::append_attractor(const Attractor& a) { files_.append(1, attractor_rows(a, dim_)); }

}  // namespace saunter::analysis
