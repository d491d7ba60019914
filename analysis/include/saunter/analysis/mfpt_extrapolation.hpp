#pragma once
/// Richardson extrapolation of a Markov chain's MFPT over mesh refinement (docs/metastability.md,
/// "Extrapolation over the mesh"). Why in ln(MFPT) and at order 2: the chain moves each image to
/// its cell's centre, an error spread uniformly over the cell, so every step gains a variance of
/// h^2 / 12 per coordinate (h the cell's width): the chain walks on slightly rougher ground. The
/// log of a metastable MFPT varies smoothly with the step's noise variance (large deviations:
/// ln T ~ S / sigma^2), so ln T(h) = ln T(0) + c h^2 + o(h^2), and meshes of spacing h and h / r
/// give ln T(0) ~ ln T_fine + (ln T_fine - ln T_coarse) / (r^2 - 1). The band is Roache's grid
/// convergence index: a safety factor times that correction.
#include <cmath>

namespace saunter::analysis {

struct MfptExtrapolation {
  double mfpt = NAN;       ///< the extrapolated MFPT [steps], >= 1; NaN if an input is not finite
  double log_error = NAN;  ///< half-width of its band in ln(MFPT): safety x |the correction|
};

/// coarse, fine: MFPTs [steps, >= 1] on nested meshes of spacing h and h / ratio; order: the
/// exponent p of h in the error of ln(MFPT); safety: the factor on the correction (1.25 for a
/// theoretical order, as Roache recommends). Throws std::invalid_argument for ratio <= 1,
/// order <= 0 or safety < 1.
MfptExtrapolation extrapolate_mfpt(double coarse, double fine, double ratio, double order = 2.0, double safety = 1.25);

/// The order three nested levels (spacings h, h / ratio, h / ratio^2) show in ln(MFPT):
/// ln(|L2 - L1| / |L3 - L2|) / ln(ratio); NaN where it is undefined (an input not finite, the
/// changes of opposite signs or zero). A check of the assumed order, recorded beside the result.
double observed_mesh_order(double coarse, double middle, double fine, double ratio);

}  // namespace saunter::analysis
