#pragma once
// The multiplier conditions of a bifurcation curve's points: which multipliers are critical, how
// far they are from the curve's condition, and the sign changes of the codimension-two test
// functions between two consecutive points. Pure functions of the multipliers, so that each
// detection is tested on multipliers whose crossings are known (tests/analysis/detail).
#include <complex>
#include <cstddef>
#include <optional>
#include <vector>

#include "saunter/analysis/bifurcation_curve.hpp"

namespace saunter::analysis::detail {

/// Off the real axis by more than 1e-9 (Floquet multipliers of real maps come as conjugate pairs).
bool is_complex(const std::complex<double>& m);

/// The critical multipliers' indices: the one nearest -1 (PD) or +1 (fold); for a torus, the
/// complex pair whose product is nearest 1 (empty if there is no complex pair).
std::vector<std::size_t> critical_multipliers(CurveKind kind, const std::vector<std::complex<double>>& mu);

/// |mu + 1|, |mu - 1| or ||mu| - 1| of the critical multiplier(s); inf for a torus without a pair.
double critical_distance(CurveKind kind, const std::vector<std::complex<double>>& mu);

/// A codim-2 point between two curve points: its kind, and where between them it lies (alpha in
/// [0, 1] from the first), by linear interpolation of its test function.
struct Codim2Crossing {
  Codim2Kind kind;
  double alpha;
};

/// The test functions that change sign from multipliers `a` to `b` on a curve of `kind`: the other
/// (non-critical) multipliers crossing -1 (resonance 1:2 on a PD curve, fold-flip on a fold
/// curve, PD-torus on a torus curve), +1 (fold-flip, resonance 1:1, fold-torus) or, a complex
/// pair, the unit circle (PD-torus, fold-torus). In the order of their slots, each at most once.
std::vector<Codim2Crossing> codim2_crossings(CurveKind kind, const std::vector<std::complex<double>>& a,
                                             const std::vector<std::complex<double>>& b);

/// A generalised period doubling between two points of a PD curve: the normal-form coefficients
/// `ca`, `cb` (pd_normal_form) of opposite signs, located where the linear interpolation of c is
/// zero. The coefficient has a pole, and changes sign through it, where a second multiplier crosses
/// -1 (1:2 resonance) or +1 (fold-flip): such a step reports that point instead, never a GPD. NaN
/// (the coefficient undefined) at either end reports nothing.
std::optional<Codim2Crossing> generalized_pd_crossing(const std::vector<std::complex<double>>& a,
                                                      const std::vector<std::complex<double>>& b, double ca, double cb);

/// Where a torus curve's critical pair turns real after the point with multipliers `before`: on
/// the unit circle a pair can only become real at +1 (resonance 1:1) or -1 (resonance 1:2), so
/// the pair's angle says which (within 8 degrees); a pair further from both turned real within
/// one arclength step, which leaves a neutral saddle (mu, 1/mu real) past it.
Codim2Kind torus_pair_end(const std::vector<std::complex<double>>& before);

}  // namespace saunter::analysis::detail
