#pragma once
/// Pseudo-arclength continuation of period-k gaits in the slope, with detection and location of
/// period doublings, folds, tori and the end of existence (falls), and branch switching up the
/// period-doubling cascade.
#include <string>
#include <vector>

#include "saunter/analysis/fixed_point.hpp"

namespace saunter::analysis {

struct ContinuationOptions {
  double slope_min = 0.0, slope_max = 0.0;  ///< the interval followed, slope_min < slope_max
  double initial_step = 2e-3;  ///< arclength step in (section state, slope) space
  double min_step = 1e-9;      ///< below it a branch ends (sets how closely an end is located)
  double max_step = 5e-3;
  /// Largest change of slope in one step (0: (slope_max - slope_min) / 200), so that no feature
  /// of the branch hides inside one step when the state dominates the arclength.
  double max_slope_step = 0.0;
  int max_points = 4000;       ///< per branch
  int max_period = 8;          ///< switch at period doublings while the new period is <= this
  double locate_tolerance = 1e-8;  ///< special points located to this in slope
  bool both_directions = true;     ///< from the start, follow increasing and decreasing slope
  NewtonOptions newton;            ///< corrector (its period is set per branch)
  void validate() const;
};

enum class SpecialKind { period_doubling, fold, torus, fall, boundary };
std::string to_string(SpecialKind k);

struct BranchPoint {
  double slope = 0.0;
  StateVector state;  ///< first point of the orbit
  double gait_period = 0.0;
  FloquetAnalysis floquet;
};

struct Branch {
  int id = 0;
  int period = 1;
  int parent = -1;           ///< branch it was switched from (-1 for the start branch)
  std::vector<BranchPoint> points;  ///< ordered along the branch (increasing arclength)
  std::string end;           ///< why each end stopped, e.g. "boundary | fall"
};

struct SpecialPoint {
  SpecialKind kind = SpecialKind::boundary;
  int branch = 0;
  int period = 1;
  double slope = 0.0;
  StateVector state;
  FloquetAnalysis floquet;
  std::string note;
};

struct ContinuationResult {
  std::vector<Branch> branches;
  std::vector<SpecialPoint> special;
  /// Slopes of the successive period doublings of the cascade (1->2, 2->4, ...) found by switching.
  std::vector<double> cascade;
  /// (c_{n} - c_{n-1}) / (c_{n+1} - c_{n}) for the cascade slopes c (tends to 4.669... in theory).
  std::vector<double> feigenbaum_ratios;
};

/// Continues the period-`opt.newton.period` gait through `start` (a section state near a fixed point)
/// at slope `slope0`. Newton first polishes the start; if that fails, the result has no branch and
/// one special point of kind fall carrying the reason in its note.
ContinuationResult continue_in_slope(StepMap& map, Controller& ctl, const StateVector& start, double slope0,
                                     const ContinuationOptions& opt);

}  // namespace saunter::analysis
