#pragma once
/// Floquet multipliers of a periodic gait: eigenvalues of D P^k at its fixed point.
#include <complex>
#include <string>
#include <vector>

#include "saunter/model/state_vector.hpp"

namespace saunter::analysis {

/// How the dominant multiplier sits: real negative (loses stability by period doubling through
/// -1), real positive (fold through +1), complex pair (torus / Neimark-Sacker through |mu| = 1).
enum class MultiplierKind { period_doubling, fold, torus };
std::string to_string(MultiplierKind k);

struct FloquetAnalysis {
  std::vector<std::complex<double>> multipliers;  ///< sorted by modulus, largest first
  double spectral_radius = 0.0;
  bool stable = false;                            ///< spectral radius < 1
  MultiplierKind dominant = MultiplierKind::fold; ///< kind of the largest multiplier
};

/// Eigenvalues of the monodromy (step-map Jacobian) matrix J with the classification above.
FloquetAnalysis floquet(const StateMatrix& J);

/// The leading (largest) multiplier's shape, in the output vocabulary: "real_negative",
/// "real_positive" or "complex_pair".
std::string leading_multiplier(const FloquetAnalysis& f);
/// The bifurcation its crossing of the unit circle is (or would be): "period_doubling", "fold" or
/// "torus" (to_string(f.dominant)).
std::string crossing(const FloquetAnalysis& f);
/// For a person: "leading multiplier: complex pair (crossing the unit circle would be a torus
/// (Neimark-Sacker) bifurcation)", or "... (it has crossed -1: period doubling)" for an unstable gait.
std::string describe_leading(const FloquetAnalysis& f);

}  // namespace saunter::analysis
