// The arc-foot walker's passive period-1 gait at slope 0.078 (the fixed-point job of saunter::app:
// Newton from a rough guess), its Floquet multipliers, and a 20 x 20 direct basin of attraction
// around it (saunter::analysis), through the installed libraries.
#include <complex>
#include <iostream>

#include "saunter/analysis/basin_map.hpp"
#include "saunter/app/fixed_point_job.hpp"
#include "saunter/control/passive_controller.hpp"

int main() {
  using namespace saunter;
  app::FixedPointOptions fpo;  // model "arc-foot" (seed Table 1), passive, period 1
  fpo.slope = 0.078;           // [rad]
  fpo.guess = "0.39,-1.7,-0.9";  // theta1, dtheta1, dtheta2 just after heel strike
  const app::FixedPointResult r = app::run_fixed_point(fpo, app::RunContext{});
  if (r.fixed_points.empty() || !r.fixed_points.front().converged()) {
    std::cerr << "no fixed point from the guess\n";
    return 1;
  }
  const analysis::FixedPoint& fp = r.fixed_points.front();
  std::cout.precision(6);
  std::cout << "fixed point: theta1 " << fp.state[0] << ", dtheta1 " << fp.state[1] << ", dtheta2 " << fp.state[2]
            << " (" << fp.iterations << " Newton iterations, step period " << fp.gait_period << " s)\n";
  for (const std::complex<double>& mu : fp.floquet.multipliers)
    std::cout << "multiplier: " << mu.real() << (mu.imag() < 0 ? " - " : " + ") << std::abs(mu.imag())
              << "i (modulus " << std::abs(mu) << ")\n";
  std::cout << (fp.floquet.stable ? "stable" : "unstable") << ", spectral radius " << fp.floquet.spectral_radius << "\n";

  // Starts over theta1 x dtheta1 with dtheta2 at the gait's value, each walked for up to 50 steps.
  analysis::DirectBasinOptions opt;
  opt.slope = fpo.slope;
  opt.grid.base = fp.state;
  opt.grid.axes.resize(2);
  opt.grid.axes[0].coordinate = 0;
  opt.grid.axes[0].lo = 0.05;
  opt.grid.axes[0].hi = 0.75;
  opt.grid.axes[0].cells = 20;
  opt.grid.axes[1].coordinate = 1;
  opt.grid.axes[1].lo = -3.5;
  opt.grid.axes[1].hi = -0.5;
  opt.grid.axes[1].cells = 20;
  PassiveController passive;
  const analysis::BasinMap basin =
      analysis::direct_basin_map(r.model, fpo.model.integrator_options(), passive, opt);
  const analysis::BasinCounts n = analysis::count_outcomes(basin);
  std::cout << "basin " << n.total << " cells: converged " << n.converged << ", fell " << n.fell << ", walking "
            << n.walking << ", invalid " << n.invalid << "; attractors " << basin.attractors.size() << "\n";
  return 0;
}
