#pragma once
// The results of distributed loops in the binary codec: orbits of a slope, the cells of a basin
// row and the attractors found, the comparison rows of a slope, bit for bit (a result taken in from another process must be the
// one computed here).
#include <vector>

#include "saunter/analysis/attractor_registry.hpp"
#include "saunter/analysis/basin_map.hpp"
#include "saunter/analysis/basin_sweep.hpp"
#include "saunter/analysis/controller_comparison.hpp"
#include "saunter/analysis/orbit_diagram.hpp"
#include "saunter/analysis/policy_evaluation.hpp"
#include "saunter/util/binary_codec.hpp"

namespace saunter::analysis::detail {

void put(SectionWriter& w, const StateVector& v);
StateVector get_state(SectionReader& r);
void put(SectionWriter& w, const Attractor& a);
Attractor get_attractor(SectionReader& r);
void put(SectionWriter& w, const std::vector<Attractor>& v);
std::vector<Attractor> get_attractors(SectionReader& r);
void put(SectionWriter& w, const CellOutcome& c);
CellOutcome get_cell(SectionReader& r);
void put(SectionWriter& w, const SlopeOrbit& o);
SlopeOrbit get_orbit(SectionReader& r);
void put(SectionWriter& w, const CaseResult& c);
CaseResult get_case(SectionReader& r);
void put(SectionWriter& w, const SlopeComparison& c);
SlopeComparison get_slope_comparison(SectionReader& r);
void put(SectionWriter& w, const SlopeBasins& s);
SlopeBasins get_slope_basins(SectionReader& r);

}  // namespace saunter::analysis::detail
