#pragma once
/// The mean first-passage time (expected steps to a fall) estimated from simulated walks, for a
/// memoryless (geometric) fall: every step falls with the same probability p, independently.
/// Convention: a walk's `steps` counts every step it took, the step that fell included (a walk
/// that falls on its first step has steps = 1, fell = true); a walk stopped at a step cap without
/// falling is censored (steps = the cap, fell = false). The likelihood is then
/// p^F (1 - p)^(T - F) for F falls in T steps, so the maximum-likelihood p is F / T and the MFPT
/// 1 / p = T / F, which is E[steps] of a geometric walk and the chain's steps_to_fall
/// (metastability_chain.hpp). Walks that start off the quasi-stationary distribution (at the
/// gait) fall less often in their first steps; the estimate assumes that transient is short
/// against the MFPT.
#include <cmath>
#include <vector>

namespace saunter::analysis {

/// One walk: steps taken (>= 1 if it fell, >= 0 if censored) and whether it ended in a fall.
struct WalkOutcome {
  long steps = 0;
  bool fell = false;
};

struct FirstPassageEstimate {
  long walks = 0;
  long falls = 0;           ///< F
  double exposure = 0.0;    ///< T: steps walked by all walks [steps]
  double confidence = 0.95; ///< of the intervals below
  double fall_rate = NAN;   ///< F / T, the maximum-likelihood fall probability per step (NaN if T = 0)
  /// Clopper-Pearson interval of the per-step fall probability: the p at which F or more falls
  /// (F or fewer) in T Bernoulli steps has probability (1 - confidence) / 2; 0 below when F = 0,
  /// 1 above when F = T. Exact for T fixed in advance; here T depends on when walks fell, which
  /// keeps the coverage close to nominal (conservative, as Clopper-Pearson is).
  double rate_lo = NAN, rate_hi = NAN;
  /// T / F [steps]: +infinity with no falls (then only the lower bound says something).
  double mfpt = NAN;
  /// 1 / rate_hi and 1 / rate_lo [steps]; mfpt_hi = +infinity with no falls; mfpt_lo >= 1.
  double mfpt_lo = NAN, mfpt_hi = NAN;
};

/// The estimate from falls F and exposure T (F <= T, both >= 0). Throws std::invalid_argument
/// for negative counts, F > T, or a confidence outside (0, 1).
FirstPassageEstimate estimate_first_passage(long falls, double exposure, double confidence = 0.95);
/// The estimate from walks. Throws std::invalid_argument for a walk with negative steps or a fall
/// at step 0, and as above.
FirstPassageEstimate estimate_first_passage(const std::vector<WalkOutcome>& walks, double confidence = 0.95);

/// The regularised incomplete beta function I_x(a, b) (a, b > 0, x in [0, 1]): P(X <= x) for X
/// ~ Beta(a, b). Exposed for its test.
double regularized_incomplete_beta(double a, double b, double x);
/// The x in [0, 1] with I_x(a, b) = q (bisection to full precision).
double beta_quantile(double a, double b, double q);

}  // namespace saunter::analysis
