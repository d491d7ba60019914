#pragma once
#include <optional>

namespace saunter::analysis::detail {

// The smallest p <= n/2 with |s[k+p] - s[k]| <= tol for every k, over n states given by `at`.
template <class At>
std::optional<int> repeating_period(int n, const At& at, double tol) {
  // Counting clusters instead would call a period-2 orbit still drifting towards its cycle (near a
  // bifurcation) "period 6". The oldest pairs are compared first: a converging orbit fails there.
  for (int p = 1; p <= n / 2; ++p) {
    bool repeats = true;
    for (int k = 0; k + p < n && repeats; ++k) repeats = (at(k + p) - at(k)).cwiseAbs().maxCoeff() <= tol;
    if (repeats) return p;
  }
  return std::nullopt;
}

}  // namespace saunter::analysis::detail
