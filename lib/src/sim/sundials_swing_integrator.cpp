#include "saunter/sim/sundials_swing_integrator.hpp"

#include <array>
#include <cmath>

#include "saunter/control/controller.hpp"
#include "saunter/sim/detail/event_crossing.hpp"
#include "saunter/sim/detail/sundials_handles.hpp"

namespace saunter {
namespace {

using sim::detail::kEventCount;
using sim::detail::sundials_check;

class SundialsSwingIntegrator final : public SwingIntegrator {
 public:
  SundialsSwingIntegrator(ModelPtr model, const IntegratorOptions& opt)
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
    sundials_check(CVodeSetStopTime(mem_, t_max_), "CVodeSetStopTime");

    SwingResult res;
    double next_sample = 0.0;
    if (sampling) emit(*sampling, 0.0, y), next_sample = sampling->dt;
    double t = 0.0;
    while (true) {
      const int flag = CVode(mem_, t_max_, y_, &t, CV_ONE_STEP);
      if (flag < 0) {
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
};

}  // namespace

std::unique_ptr<SwingIntegrator> make_sundials_swing_integrator(ModelPtr model,
                                                                const IntegratorOptions& opt) {
  return std::make_unique<SundialsSwingIntegrator>(std::move(model), opt);
}

std::unique_ptr<SwingIntegrator> make_swing_integrator(const ModelPtr& model, const IntegratorOptions& opt,
                                                       bool sensitivities) {
  // TODO(sensitivities on CVODES): until then the sensitivities always come from the fast path.
  if (opt.kind == IntegratorKind::sundials && !sensitivities) return make_sundials_swing_integrator(model, opt);
  return model->make_fast_integrator(opt, sensitivities);
}

}  // namespace saunter
