#pragma once
// The fields of an orbit diagram's rows, shared by its CSV files (orbit_output.cpp) and its
// checkpoint (orbit_checkpoint.cpp), so that both write a slope the same way.
#include <string>
#include <vector>

#include "saunter/analysis/orbit_diagram.hpp"

namespace saunter::analysis::detail {

/// Empty field for "does not apply" (NaN), otherwise 17 significant digits (round-trips exactly).
std::string orbit_field(double v);

/// A slope's row of the summary CSV (orbit_summary_header()).
std::vector<std::string> orbit_summary_fields(const SlopeOrbit& o);

/// A slope's rows of the orbit CSV (orbit_csv_header()): one per recorded step, and the fall.
std::vector<std::vector<std::string>> orbit_rows(const SlopeOrbit& o, int dim);

}  // namespace saunter::analysis::detail
