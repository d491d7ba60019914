#include "saunter/control/controller.hpp"

#include <algorithm>
#include <cmath>

namespace saunter {

void Controller::torque_gradient(double t, const StateVector& x, double slope, StateVector& du_dx,
                                 double& du_dslope) const {
  // Central differences with steps near the cube root of the machine epsilon (error ~1e-10).
  du_dx.resize(x.size());
  StateVector xp = x, xm = x;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double h = 6e-6 * std::max(1.0, std::abs(x[i]));
    xp[i] = x[i] + h, xm[i] = x[i] - h;
    du_dx[i] = (torque(t, xp, slope) - torque(t, xm, slope)) / (2 * h);
    xp[i] = xm[i] = x[i];
  }
  const double hs = 6e-6;
  du_dslope = (torque(t, x, slope + hs) - torque(t, x, slope - hs)) / (2 * hs);
}

}  // namespace saunter
