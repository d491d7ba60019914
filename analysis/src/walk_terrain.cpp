#include "saunter/analysis/walk_terrain.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "saunter/control/slope_blind_controller.hpp"

namespace saunter::analysis {

std::unique_ptr<Controller> WalkTerrain::view(std::unique_ptr<Controller> ctl, double slope) const {
  if (preview || flat()) return ctl;
  return std::make_unique<SlopeBlindController>(std::move(ctl), terrain.mean_slope(slope));
}

nlohmann::json WalkTerrain::json() const {
  nlohmann::json j = terrain.json();
  j["seed"] = seed;
  j["preview"] = preview ? "step" : "none";
  return j;
}

ResolvedTerrains::ResolvedTerrains(const Terrain& terrain, const std::vector<double>& slopes) {
  const bool per_slope = (terrain.kind == Terrain::Kind::normal || terrain.kind == Terrain::Kind::ar1) && !terrain.mean_given;
  if (!per_slope) {
    single_ = true;
    by_slope_.emplace_back(0.0, terrain);
    return;
  }
  std::vector<double> s = slopes;
  std::sort(s.begin(), s.end());
  s.erase(std::unique(s.begin(), s.end()), s.end());
  for (double v : s) by_slope_.emplace_back(v, terrain.resolve(v));
}

const Terrain& ResolvedTerrains::at(double slope) const {
  if (single_) return by_slope_.front().second;
  const auto it = std::lower_bound(by_slope_.begin(), by_slope_.end(), slope,
                                   [](const std::pair<double, Terrain>& e, double v) { return e.first < v; });
  if (it == by_slope_.end() || it->first != slope)
    throw std::logic_error("ResolvedTerrains: slope " + std::to_string(slope) + " was not resolved");
  return it->second;
}

}  // namespace saunter::analysis
