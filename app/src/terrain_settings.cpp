#include "saunter/app/terrain_settings.hpp"

#include <nlohmann/json.hpp>

namespace saunter::app {

const OptionSpec<TerrainSettings>& terrain_options_spec() {
  static const OptionSpec<TerrainSettings> spec = [] {
    using O = TerrainSettings;
    OptionSpec<O> s;
    s.add("terrain", &O::terrain,
          "slope of each step: flat (every step at {slope}), normal:mean=M,sd=S, uniform:lo=A,hi=B, "
          "ar1:mean=M,sd=S,rho=R or file:PATH (a CSV of slopes, one per step); mean defaults to {slope}");
    s.add("terrain_seed", &O::terrain_seed, "seed of the terrain's slope draws (each walk has its own stream)");
    s.add("preview", &O::preview, "step: a controller sees the slope of the step it takes; none: only the terrain's mean")
        .one_of({"step", "none"});
    s.add("terrain_wrap", &O::terrain_wrap, "repeat a file profile that is shorter than a walk");
    return s;
  }();
  return spec;
}

analysis::WalkTerrain TerrainSettings::walk_terrain(bool need_sd) const {
  analysis::WalkTerrain w;
  w.terrain = Terrain::parse(terrain, need_sd);
  w.terrain.wrap = terrain_wrap;
  w.seed = terrain_seed;
  w.preview = preview == "step";
  return w;
}

Terrain TerrainSettings::make(double slope, bool need_sd) const { return walk_terrain(need_sd).terrain.resolve(slope); }

std::unique_ptr<Controller> TerrainSettings::controller_view(std::unique_ptr<Controller> ctl, const Terrain& t,
                                                             double slope) const {
  return analysis::WalkTerrain{t, terrain_seed, preview == "step"}.view(std::move(ctl), slope);
}

nlohmann::json TerrainSettings::json(const Terrain& t) const {
  return analysis::WalkTerrain{t, terrain_seed, preview == "step"}.json();
}

}  // namespace saunter::app
