#include "saunter/sim/sundials_swing_integrator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "saunter/control/controller.hpp"
#include "detail/event_crossing.hpp"
#include "detail/sundials_handles.hpp"  // private: SUNDIALS stays out of the installed headers

namespace saunter {
namespace {

using sim::detail::kEventCount;
using sim::detail::sundials_check;

// Sensitivity corrector: state and sensitivities in one fixed-point iteration. CV_STAGGERED (state
// first, then the sensitivities at the converged state) is as accurate here but costs ~20% more
// instructions per step, most of them in CVODES's vector operations.
constexpr int kSensMethod = CV_SIMULTANEOUS;

/// With sensitivities, CVODES forward sensitivity analysis integrates, next to the state,
/// Ns = state_dim + 2 vectors s_k = dy/dp_k: p = (x(0), torque offset du, slope), with
/// ds_k/dt = A_cl s_k + b_k, A_cl = df/dx + df/du du_ctl/dx^T, b = 0 for x(0), df/du for du and
/// df/dslope + df/du du_ctl/dslope for the slope. The work and effort components of s_k are held at
/// zero (not sensitivities of those quadratures: SwingSensitivity has no place for them).
class SundialsSwingIntegrator final : public SwingIntegrator {
 public:
  SundialsSwingIntegrator(ModelPtr model, const IntegratorOptions& opt, bool sensitivities = false)
      : model_(std::move(model)),
        opt_(opt),
        n_(model_->state_dim()),
        y_(n_ + 2, ctx_),
        ys_(n_ + 2, ctx_),
        mem_(CV_ADAMS, ctx_),
        nls_(y_, ctx_) {
    opt_.validate();
    t_max_ = opt_.t_max.value_or(model_->default_t_max());
    hip_min_ = opt_.min_hip_height.value_or(model_->default_min_hip_height());
    N_VConst(0.0, y_);
    // With sensitivities CVODES works on arrays of Ns + 1 short vectors; the fused (array)
    // operations save ~15% there. Enabled before CVodeInit, which clones y_; the state-only path
    // is left as it was.
    if (sensitivities) sundials_check(N_VEnableFusedOps_Serial(y_, SUNTRUE), "N_VEnableFusedOps_Serial");
    sundials_check(CVodeInit(mem_, &SundialsSwingIntegrator::rhs, 0.0, y_), "CVodeInit");
    sundials_check(CVodeSetUserData(mem_, this), "CVodeSetUserData");
    sundials_check(CVodeSStolerances(mem_, opt_.rtol, opt_.atol), "CVodeSStolerances");
    sundials_check(CVodeSetNonlinearSolver(mem_, nls_), "CVodeSetNonlinearSolver");
    sundials_check(CVodeSetMaxNumSteps(mem_, opt_.max_steps), "CVodeSetMaxNumSteps");
    sundials_check(CVodeRootInit(mem_, kEventCount, &SundialsSwingIntegrator::roots), "CVodeRootInit");
    std::array<int, kEventCount> dir{};
    for (int i = 0; i < kEventCount; ++i) dir[i] = sim::detail::kEventDirection[i];
    sundials_check(CVodeSetRootDirection(mem_, dir.data()), "CVodeSetRootDirection");
    sundials_check(CVodeSetNoInactiveRootWarn(mem_), "CVodeSetNoInactiveRootWarn");
    x_.resize(n_);
    dx_.resize(n_);
    if (sensitivities) init_sensitivities();
  }

  std::string name() const override { return "sundials"; }

  SwingResult integrate(const StateVector& x0, double slope, const Controller& ctl,
                        const Sampling* sampling) override {
    ctl_ = &ctl;
    slope_ = slope;
    double* y = y_.data();
    for (int i = 0; i < n_; ++i) y[i] = x0[i];
    y[n_] = y[n_ + 1] = 0.0;
    sundials_check(CVodeReInit(mem_, 0.0, y_), "CVodeReInit");
    if (ns_ > 0) {
      set_initial_sensitivities();
      sundials_check(CVodeSensReInit(mem_, kSensMethod, *sens_), "CVodeSensReInit");
      jac_valid_ = false;  // a new controller or slope
    }
    sundials_check(CVodeSetStopTime(mem_, t_max_), "CVodeSetStopTime");

    SwingResult res;
    double next_sample = 0.0;
    if (sampling) emit(*sampling, 0.0, y), next_sample = sampling->dt;
    double t = 0.0;
    // CVodeSetMaxNumSteps bounds the steps of one CVode call, and CV_ONE_STEP makes every call
    // one step, so the bound is enforced here.
    for (long steps = 1;; ++steps) {
      const int flag = CVode(mem_, t_max_, y_, &t, CV_ONE_STEP);
      if (flag < 0 || steps > opt_.max_steps) {
        res.reason = FallReason::integrator_failure;
        return finish(res, t);
      }
      bool all_finite = true;
      for (int i = 0; i < n_ + 2; ++i) all_finite = all_finite && std::isfinite(y[i]);
      if (!all_finite) {
        res.reason = FallReason::non_finite;
        return finish(res, t);
      }
      if (sampling) {
        // Dense output of CVODE's interpolating polynomial over the step just taken.
        for (; next_sample < t; next_sample += sampling->dt) {
          sundials_check(CVodeGetDky(mem_, next_sample, 0, ys_), "CVodeGetDky");
          emit(*sampling, next_sample, ys_.data());
        }
      }
      if (flag == CV_ROOT_RETURN) {
        std::array<int, kEventCount> found{};
        sundials_check(CVodeGetRootInfo(mem_, found.data()), "CVodeGetRootInfo");
        for (int i = 0; i < n_; ++i) x_[i] = y[i];
        for (int i = 0; i < kEventCount; ++i) {
          if (found[i] == 0) continue;
          const bool ok = i == 0 ? model_->heel_strike_admissible(x_)
                        : i == 1 ? model_->backward_admissible(x_, slope_)
                                 : true;
          if (ok) {
            res.reason = sim::detail::kEventReason[i];
            if (sampling) emit(*sampling, t, y);
            return finish(res, t);
          }
        }
        continue;  // an inadmissible crossing (e.g. the guard before mid-swing): integrate on
      }
      if (flag == CV_TSTOP_RETURN || t >= t_max_) {
        res.reason = FallReason::no_heel_strike;
        if (sampling) emit(*sampling, t, y);
        return finish(res, t);
      }
    }
  }

 private:
  void init_sensitivities() {
    ns_ = n_ + 2;
    sens_.emplace(ns_, y_);
    set_initial_sensitivities();
    sundials_check(CVodeSensInit1(mem_, ns_, kSensMethod, &SundialsSwingIntegrator::sens_rhs, *sens_),
                   "CVodeSensInit1");
    // Sensitivities take part in the error test, with the state's tolerances (no parameter scaling).
    sundials_check(CVodeSensEEtolerances(mem_), "CVodeSensEEtolerances");
    sundials_check(CVodeSetSensErrCon(mem_, SUNTRUE), "CVodeSetSensErrCon");
    // The default sensitivity solver is Newton, which needs a linear solver: use fixed-point
    // iteration as for the state.
    if constexpr (kSensMethod == CV_SIMULTANEOUS) {
      nls_sens_.emplace(ns_ + 1, y_, ctx_);
      sundials_check(CVodeSetNonlinearSolverSensSim(mem_, *nls_sens_), "CVodeSetNonlinearSolverSensSim");
    } else {
      nls_sens_.emplace(ns_, y_, ctx_);
      sundials_check(CVodeSetNonlinearSolverSensStg(mem_, *nls_sens_), "CVodeSetNonlinearSolverSensStg");
    }
    A_.resize(n_, n_);
    fu_.resize(n_);
    fslope_.resize(n_);
    dudx_.resize(n_);
    jac_x_.resize(n_);
  }

  // s_k(0): the unit vectors for x(0), zero for the torque offset and the slope.
  void set_initial_sensitivities() {
    for (int k = 0; k < ns_; ++k) {
      double* s = sens_->data(k);
      for (int i = 0; i < n_ + 2; ++i) s[i] = i == k && k < n_ ? 1.0 : 0.0;
    }
  }

  // The closed-loop Jacobian at (t, y). CVODES calls the sensitivity right-hand side once per
  // vector with the same (t, y), so it is cached on the exact arguments (one AD evaluation per
  // state right-hand side evaluation).
  void update_jacobian(double t, const double* y) {
    if (jac_valid_ && t == jac_t_ && std::equal(y, y + n_, jac_x_.data())) return;
    for (int i = 0; i < n_; ++i) x_[i] = jac_x_[i] = y[i];
    const double u = ctl_->torque(t, x_, slope_);
    model_->dynamics_jacobian(x_, u, slope_, A_, fu_, fslope_);
    double duds = 0.0;
    ctl_->torque_gradient(t, x_, slope_, dudx_, duds);
    A_.noalias() += fu_ * dudx_.transpose();
    fslope_ += fu_ * duds;
    jac_t_ = t;
    jac_valid_ = true;
  }

  static int sens_rhs(int, double t, N_Vector yv, N_Vector, int k, N_Vector sv, N_Vector sdot, void* data,
                      N_Vector, N_Vector) {
    auto* self = static_cast<SundialsSwingIntegrator*>(data);
    const int n = self->n_;
    self->update_jacobian(t, N_VGetArrayPointer(yv));
    const double* s = N_VGetArrayPointer(sv);
    double* ds = N_VGetArrayPointer(sdot);
    const StateMatrix& A = self->A_;
    const StateVector* b = k == n ? &self->fu_ : k == n + 1 ? &self->fslope_ : nullptr;
    for (int i = 0; i < n; ++i) {
      double acc = b ? (*b)[i] : 0.0;
      for (int j = 0; j < n; ++j) acc += A(i, j) * s[j];
      ds[i] = acc;
    }
    ds[n] = ds[n + 1] = 0.0;
    return 0;
  }

  static int rhs(double t, N_Vector yv, N_Vector ydot, void* data) {
    auto* self = static_cast<SundialsSwingIntegrator*>(data);
    const double* y = N_VGetArrayPointer(yv);
    double* dy = N_VGetArrayPointer(ydot);
    const int n = self->n_;
    for (int i = 0; i < n; ++i) self->x_[i] = y[i];
    const double u = self->ctl_->torque(t, self->x_, self->slope_);
    self->model_->dynamics(self->x_, u, self->slope_, self->dx_);
    for (int i = 0; i < n; ++i) dy[i] = self->dx_[i];
    dy[n] = u * self->model_->hip_rate(self->x_);
    dy[n + 1] = u * u;
    ++self->evals_;
    return 0;
  }

  static int roots(double, N_Vector yv, double* g, void* data) {
    auto* self = static_cast<SundialsSwingIntegrator*>(data);
    const double* y = N_VGetArrayPointer(yv);
    StateVector x(self->n_);
    for (int i = 0; i < self->n_; ++i) x[i] = y[i];
    g[0] = self->model_->heel_strike_guard(x);
    g[1] = self->model_->backward_guard(x);
    g[2] = self->model_->hip_height(x) - self->hip_min_;
    return 0;
  }

  void emit(const Sampling& s, double t, const double* y) const {
    StateVector x(n_);
    for (int i = 0; i < n_; ++i) x[i] = y[i];
    s.sink->sample(t, x, ctl_->torque(t, x, slope_));
  }

  SwingResult& finish(SwingResult& res, double t) {
    const double* y = y_.data();
    res.t = t;
    res.x.resize(n_);
    for (int i = 0; i < n_; ++i) res.x[i] = y[i];
    res.work = y[n_];
    res.effort = y[n_ + 1];
    if (ns_ > 0) {
      // At a root CVode returned the state interpolated to the root time; CVodeGetSens
      // interpolates the sensitivities to the same time.
      double t_sens = 0.0;
      sundials_check(CVodeGetSens(mem_, &t_sens, *sens_), "CVodeGetSens");
      SwingSensitivity sens;
      sens.phi.resize(n_, n_);
      sens.phi_u.resize(n_);
      sens.phi_slope.resize(n_);
      for (int k = 0; k < n_; ++k) {
        const double* s = sens_->data(k);
        for (int i = 0; i < n_; ++i) sens.phi(i, k) = s[i];
      }
      const double* su = sens_->data(n_);
      const double* ss = sens_->data(n_ + 1);
      for (int i = 0; i < n_; ++i) sens.phi_u[i] = su[i], sens.phi_slope[i] = ss[i];
      model_->dynamics(res.x, ctl_->torque(t, res.x, slope_), slope_, sens.f_end);
      res.sensitivity = sens;
    }
    long steps = 0;
    sundials_check(CVodeGetNumSteps(mem_, &steps), "CVodeGetNumSteps");
    res.n_steps = steps;
    res.n_evals = evals_;
    evals_ = 0;
    return res;
  }

  ModelPtr model_;
  IntegratorOptions opt_;
  int n_;
  sim::detail::SunContext ctx_;
  sim::detail::SunVector y_;
  sim::detail::SunVector ys_;  // dense-output samples
  sim::detail::CvodeMem mem_;
  sim::detail::FixedPointSolver nls_;
  double t_max_ = 0, hip_min_ = 0;
  const Controller* ctl_ = nullptr;
  double slope_ = 0;
  StateVector x_, dx_;
  long evals_ = 0;
  // Forward sensitivities (ns_ = 0 without).
  int ns_ = 0;
  std::optional<sim::detail::SunVectorArray> sens_;  // s_k(0) in, s_k(T) out
  std::optional<sim::detail::FixedPointSolver> nls_sens_;
  StateMatrix A_;               // closed-loop df/dx at (jac_t_, jac_x_)
  StateVector fu_, fslope_;     // df/du and the closed-loop slope forcing there
  StateVector dudx_, jac_x_;
  double jac_t_ = 0.0;
  bool jac_valid_ = false;
};

}  // namespace

std::unique_ptr<SwingIntegrator> make_sundials_swing_integrator(ModelPtr model, const IntegratorOptions& opt,
                                                                bool sensitivities) {
  return std::make_unique<SundialsSwingIntegrator>(std::move(model), opt, sensitivities);
}

}  // namespace saunter
