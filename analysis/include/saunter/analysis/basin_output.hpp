#pragma once
/// Files of a basin map: the PNG image and the checkpoint of a running direct map (the cell and
/// attractor CSVs are app::basin_cells_table and app::basin_attractors_table) (rows appended to `<out>.partial`, attractors to
/// `<out>.partial.attractors`, parameters in `<out>.partial.meta.json`).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "saunter/analysis/basin_map.hpp"
#include "saunter/io/partial_results.hpp"
#include "saunter/io/png_image.hpp"

namespace saunter::analysis {

/// The fixed colours: one per attractor id (cycling a 9-colour palette), walking, outside,
/// invalid, and one grey per fall reason.
Rgb outcome_colour(const CellOutcome& o);
/// The palette as JSON (for meta.json): label -> "#rrggbb", attractor colours in id order.
nlohmann::json basin_palette_json();
/// The map as an image, `pixel` x `pixel` pixels per cell (>= 1): the first axis to the right, the
/// second upwards (the top image row is the highest value of axis 2). Maps of 1 or 2 axes only
/// (throws std::invalid_argument for 3).
RgbImage basin_image(const BasinMap& m, int pixel);
/// What a reader of the image needs: file, pixel, width, height, the axes (name, lo, hi, cells,
/// which image direction) and the palette.
nlohmann::json basin_image_json(const WalkerModel& model, const BasinMap& m, int pixel, const std::string& file);
/// The pixel block size that makes the longer side at least `min_side` pixels (1 if it already is).
int auto_pixel(const BasinGrid& grid, int min_side = 400);

/// The checkpoint of a running direct map whose cell CSV is `out`.
class BasinCheckpoint {
 public:
  static std::vector<PartialStream> streams(const WalkerModel& model);
  static bool exists(const std::filesystem::path& out, const WalkerModel& model);
  static void remove(const std::filesystem::path& out, const WalkerModel& model);
  /// The finished rows and the attractors they refer to. Throws std::invalid_argument (one line)
  /// if there is no checkpoint, it cannot be read, or its parameters differ. Torn or incomplete
  /// rows are dropped (they will be recomputed).
  static BasinPartial load(const std::filesystem::path& out, const WalkerModel& model, const BasinGrid& grid,
                           const nlohmann::json& parameters);

  /// Writes `meta` (holding "parameters") and the partial files with `finished`, then appends.
  BasinCheckpoint(const std::filesystem::path& out, const WalkerModel& model, const nlohmann::json& meta,
                  const BasinPartial& finished = {});
  void append_row(long row, const std::vector<CellOutcome>& cells);
  void append_attractor(const Attractor& a);
  void close() { files_.close(); }

 private:
  int dim_;
  PartialResults files_;
};

}  // namespace saunter::analysis
