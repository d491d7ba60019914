#pragma once
/// Rough terrain under the walks of an analysis (evaluate, compare, direct basin maps;
/// docs/metastability.md, "Terrain on every command"): walk w of a run takes its step slopes from TerrainStream(the terrain
/// at the walk's own slope, seed, w), so no result depends on how the walks are split among
/// threads, SIMD lanes or ranks.
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "saunter/control/controller.hpp"
#include "saunter/sim/terrain.hpp"

namespace saunter::analysis {

struct WalkTerrain {
  /// Not resolved: a mean left out is each walk's own slope. Flat: every step at the walk's slope.
  Terrain terrain;
  std::uint64_t seed = 1;  ///< of the slope draws
  bool preview = true;     ///< false: a controller sees only the terrain's mean slope

  bool flat() const { return terrain.flat(); }
  /// `ctl` as a walk at `slope` [rad] runs it: itself with preview or on flat ground, else one that
  /// sees only the terrain's mean slope (SlopeBlindController).
  std::unique_ptr<Controller> view(std::unique_ptr<Controller> ctl, double slope) const;
  /// For meta.json and checkpoints: the terrain (Terrain::json), its seed and the preview ("step", "none").
  nlohmann::json json() const;
};

/// The terrain resolved at each of a run's walk slopes, kept for the whole run (a TerrainStream
/// points at its terrain); one copy per distinct slope, and one in all where the slope changes
/// nothing (a given mean, uniform, file), so a long profile is not copied per walk.
class ResolvedTerrains {
 public:
  ResolvedTerrains(const Terrain& terrain, const std::vector<double>& slopes);
  /// The terrain at `slope` [rad], one of the slopes given (std::logic_error otherwise).
  const Terrain& at(double slope) const;

 private:
  std::vector<std::pair<double, Terrain>> by_slope_;  // sorted by slope
  bool single_ = false;  // one entry, for every slope
};

}  // namespace saunter::analysis
