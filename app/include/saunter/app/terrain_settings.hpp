#pragma once
/// The rough-terrain options of every job that walks (--terrain, --terrain-seed, --preview,
/// --terrain-wrap; docs/metastability.md), described once.
#include <cstdint>
#include <memory>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "saunter/analysis/walk_terrain.hpp"
#include "saunter/app/option_spec.hpp"
#include "saunter/control/controller.hpp"
#include "saunter/sim/terrain.hpp"

namespace saunter::app {

struct TerrainSettings {
  std::string terrain = "flat";     ///< a terrain family (saunter::Terrain::parse)
  std::uint64_t terrain_seed = 1;   ///< seed of the slope draws (walk w draws from its own stream)
  std::string preview = "step";     ///< step: a controller sees the slope of the step it takes; none: the mean
  bool terrain_wrap = false;        ///< a file profile shorter than a walk starts again

  bool flat() const { return terrain == "flat"; }
  /// Parses the terrain (reading a profile in full): OptionError("terrain") if it is bad.
  void validate(bool need_sd = true) const { (void)Terrain::parse(terrain, need_sd); }
  /// The terrain, parsed (a profile read in full) and resolved: its mean is `slope` unless given.
  /// Bad input throws OptionError("terrain").
  Terrain make(double slope, bool need_sd = true) const;
  /// The terrain, parsed and not resolved (each walk of an analysis resolves it at its own slope),
  /// with its seed and preview. Bad input throws OptionError("terrain").
  analysis::WalkTerrain walk_terrain(bool need_sd = true) const;
  /// The controller a walk on `t` runs: `ctl` itself with preview, else one that sees only the
  /// terrain's mean slope.
  std::unique_ptr<Controller> controller_view(std::unique_ptr<Controller> ctl, const Terrain& t, double slope) const;
  /// meta.json's record of the terrain (kind, parameters, seed, preview).
  nlohmann::json json(const Terrain& t) const;
};

/// The four options, included by each job that walks.
const OptionSpec<TerrainSettings>& terrain_options_spec();

}  // namespace saunter::app
