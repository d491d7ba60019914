#pragma once
/// EnsembleSwingIntegrator: W = B x width walkers in lockstep on SIMD lanes, each integrating its
/// own swing phase with the scalar fast path's DOP853 (Dop853 in sim/detail/dop853.hpp: the same
/// tableau, error norm, step-size controller and landing rule, per lane), its events checked per
/// lane and located on that lane's 7th-order dense output, then the impact and the next job.
///
/// Data-parallel parts (the 12 stages, the solution, the error sums, the FSAL stage, the 3 dense
/// stages) run on all lanes at once through SimdPack; per-lane decisions (accept or reject, the
/// step size, events, the end of a swing) are scalar loops over the lanes, the "mask". A lane that
/// is idle or finishing attempts a step of length 0, which changes nothing of it.
///
/// With Q (controlled walkers), each lane carries its walker's hip torque, held over the step as
/// the controller's step_torque() says, and the scalar path's work and effort quadratures as two
/// more rows of the state; without, the walkers are passive and the state is x alone.
#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "saunter/control/controller.hpp"
#include "saunter/model/slope_trig.hpp"
#include "dop853.hpp"
#include "event_crossing.hpp"
#include "fast_swing_integrator.hpp"
#include "ensemble_engines.hpp"
#include "simd_pack.hpp"

namespace saunter {

namespace sim::detail {

template <class Model, int B, class Arch, bool Q>
class EnsembleSwingIntegrator final : public EnsembleStepMap::Engine {
  using P = SimdPack<B, Arch>;
  static constexpr int W = P::kLanes;
  static constexpr int n = Model::kStateDim;
  // The scalar path integrates [x, work, effort]; for a passive walker the last two stay zero, but
  // they count in the dimension of its RMS error norm, so the norm here divides by the same N.
  static constexpr int kNormDim = n + 2;
  static constexpr int kDim = Q ? n + 2 : n;  // rows integrated: x, then work and effort with Q
  static constexpr double kUround = 2.3e-16;  // as Dop853

  struct alignas(64) LaneVec {
    double v[kDim][W];
  };
  using Lanes = std::array<double, W>;
  using VecN = Eigen::Matrix<double, kDim, 1>;  // one lane's integrated state

  // One lane's swing phase: the scalar state of Dop853 and of FastSwingIntegrator::run.
  struct Lane {
    bool busy = false;       // has a walker
    bool attempting = false; // takes part in this round's step attempt
    bool rejected = false;   // an attempt of the current step was rejected (dop853's REJECT)
    bool land = false;       // this attempt is shortened to end on t_max
    double t = 0, t_prev = 0, h_abs = 0, h_last = 0, err = 0, slope = 0;
    double log_facold = Dop853Control::log_facold0();
    long n_steps = 0, n_evals = 0, n_attempts = 0;
    long step_index = 0;             // of the walker's current step (0: its first)
    Controller* ctl = nullptr;       // the walker's controller (null: passive)
    std::array<double, kEventCount> ev_prev{}, rate_prev{};
    StateVector start;  // full state at the step start
  };

 public:
  EnsembleSwingIntegrator(const Model& model, const IntegratorOptions& opt) : model_(model) {
    opt.validate();
    t_max_ = opt.t_max.value_or(model_.default_t_max());
    hip_min_ = opt.min_hip_height.value_or(model_.default_min_hip_height());
    dop_ = fast_path_dop853_options(opt, t_max_);  // the scalar path's
    dop_.validate();
    control_ = Dop853Control(dop_.beta);
    inv_facl_ = 1.0 / dop_.facl;
    inv_facr_ = 1.0 / dop_.facr;
    for (auto& k : k_) zero(k);
    zero(y_), zero(y_prev_), zero(f_), zero(y_new_), zero(y_stage_);
    h_.fill(0.0);
    ss_.fill(0.0);
    cs_.fill(1.0);
    u_.fill(0.0);
  }

  int lanes() const override { return W; }
  void set_next_slope(int lane, double slope) override {
    if (lane < 0 || lane >= W) throw std::invalid_argument("EnsembleStepMap::set_next_slope: no lane " + std::to_string(lane));
    next_slope_[lane] = slope, has_next_slope_[lane] = true;
  }

  void run(const EnsembleStepMap::NextJob& next, const EnsembleStepMap::OnStep& on_step,
           bool from_post_impact) override {
    next_ = &next;
    on_step_ = &on_step;
    from_post_impact_ = from_post_impact;
    bool queue_open = true;
    for (int l = 0; l < W; ++l) {
      lane_[l] = Lane{};
      if (queue_open) queue_open = take_job(l);
    }
    queue_open_ = queue_open;
    while (std::any_of(lane_.begin(), lane_.end(), [](const Lane& x) { return x.busy; })) round();
    next_ = nullptr;
    on_step_ = nullptr;
  }

 private:
  struct Done {
    int lane;
    FallReason reason;
    double t;
    VecN x;
  };

  static void zero(LaneVec& a) {
    for (auto& row : a.v)
      for (double& x : row) x = 0.0;
  }
  VecN lane_vec(const LaneVec& a, int l) const {
    VecN x;
    for (int i = 0; i < kDim; ++i) x[i] = a.v[i][l];
    return x;
  }
  void set_lane(LaneVec& a, int l, const VecN& x) const {
    for (int i = 0; i < kDim; ++i) a.v[i][l] = x[i];
  }
  static bool lane_finite(const LaneVec& a, int l) {
    for (int i = 0; i < kDim; ++i)
      if (!std::isfinite(a.v[i][l])) return false;
    return true;
  }

  // x on all lanes, as the model's kernels take a state.
  struct PackState {
    using Scalar = P;
    std::array<P, n> a;
    const P& operator[](int i) const { return a[static_cast<std::size_t>(i)]; }
  };

  // ---- the vector field: the model's own kernel, on all lanes, or on one lane in double -----
  // flatten: xsimd's range reduction is otherwise an out-of-line call, and inlined the sin and cos
  // of one angle share it.
  // With Q, the quadratures' rates as FastSwingIntegrator's: u times the hip rate, and u^2.
  [[gnu::flatten]] void rhs_all(const LaneVec& y, LaneVec& dy) const {
    PackState x;
    std::array<P, n> d;
    for (int i = 0; i < n; ++i) x.a[i] = P::load(y.v[i]);
    const P ss = P::load(ss_.data()), cs = P::load(cs_.data());
    if constexpr (Q) {
      const P u = P::load(u_.data());
      model_.rhs(x.a, u, ss, cs, d);
      (u * model_.hip_rate_t(x)).store(dy.v[n]);
      (u * u).store(dy.v[n + 1]);
    } else {
      model_.rhs(x.a, P(0.0), ss, cs, d);
    }
    for (int i = 0; i < n; ++i) d[i].store(dy.v[i]);
  }
  VecN rhs_lane(int l, const VecN& y) const {
    VecN dy;
    const double u = u_[l];
    model_.rhs(y, u, ss_[l], cs_[l], dy);
    if constexpr (Q) {
      dy[n] = u * model_.hip_rate_t(y);
      dy[n + 1] = u * u;
    }
    return dy;
  }

  // ---- linear combinations of the stages, as Dop853's (same weights, same order) ------------
  template <int R, std::size_t... J>
  void axpy(const LaneVec& y, const Lanes& h, LaneVec& out, std::index_sequence<J...>) const {
    namespace tb = dop853_tableau;
    const P hp = P::load(h.data());
    for (int i = 0; i < kDim; ++i) {
      const P r = (P::load(y.v[i]) + ... + ((hp * tb::kW<R, tb::kNzIdx<R>[J]>) * P::load(k_[tb::kNzIdx<R>[J]].v[i])));
      r.store(out.v[i]);
    }
  }
  template <int R>
  void axpy(const LaneVec& y, const Lanes& h, LaneVec& out) const {
    axpy<R>(y, h, out, std::make_index_sequence<static_cast<std::size_t>(dop853_tableau::kNnz<R>)>{});
  }
  template <int R, std::size_t... J>
  P combo(int i, std::index_sequence<J...>) const {
    namespace tb = dop853_tableau;
    return ((tb::kW<R, tb::kNzIdx<R>[J]> * P::load(k_[tb::kNzIdx<R>[J]].v[i])) + ...);
  }
  template <int R>
  P combo(int i) const {
    return combo<R>(i, std::make_index_sequence<static_cast<std::size_t>(dop853_tableau::kNnz<R>)>{});
  }
  template <int... S>
  void stages(std::integer_sequence<int, S...>) {
    ((axpy<S + 1>(y_, h_, y_stage_), rhs_all(y_stage_, k_[S + 1])), ...);
  }

  // ---- events, as FastSwingIntegrator's --------------------------------------------------------
  double event(int i, const VecN& y) const {
    return i == 0 ? model_.guard_t(y) : i == 1 ? model_.backward_t(y) : model_.hip_height_t(y) - hip_min_;
  }
  // The events and their exact rates along the flow, for one lane (a start) ...
  void events_and_rates(const VecN& y, const VecN& dydt, std::array<double, kEventCount>& ev,
                        std::array<double, kEventCount>& rate) const {
    const auto g = flow_events(model_, y.data(), dydt.data(), hip_min_);
    for (int i = 0; i < kEventCount; ++i) ev[i] = g[i].v, rate[i] = g[i].d;
  }
  // ... and on all lanes at once, at the lanes' new points (xsimd's sin and cos).
  void events_and_rates_all(std::array<Lanes, kEventCount>& ev, std::array<Lanes, kEventCount>& rate) const {
    std::array<P, n> y, f;
    for (int i = 0; i < n; ++i) y[i] = P::load(y_.v[i]), f[i] = P::load(f_.v[i]);
    const auto g = flow_events(model_, y.data(), f.data(), P(hip_min_));
    for (int i = 0; i < kEventCount; ++i) g[i].v.store(ev[i].data()), g[i].d.store(rate[i].data());
  }

  bool admissible(int i, const VecN& y, double slope) const {
    const StateVector x = y.template head<n>();
    if (i == 0) return model_.heel_strike_admissible(x);
    if (i == 1) return model_.backward_admissible(x, slope);
    return true;
  }

  // ---- one lane's start, as Dop853::init + the lazy initial step + FastSwingIntegrator ---------
  // Returns false when the queue had no job for the lane.
  bool take_job(int l) {
    Lane& ln = lane_[l];
    has_next_slope_[l] = false;  // a slope set for a walker that ended is not the next one's
    for (;;) {
      std::optional<LaneStart> job = (*next_)(l);
      if (!job) {
        ln.busy = ln.attempting = false;
        return false;
      }
      if (job->state.size() > 0) {  // a walk under way, as StepMap::step_from_state: no check
        if (job->state.size() != n)
          throw std::invalid_argument("EnsembleStepMap: a full start state has " + std::to_string(job->state.size()) +
                                      " values, the model " + std::to_string(n));
        if (start_lane(l, job->state, job->slope, job->controller, job->step_index)) return true;
        continue;
      }
      if (auto why = model_.invalid_start(job->section, job->slope))
        throw std::invalid_argument("invalid start state: " + *why);
      if (start_lane(l, model_.section_to_state(job->section, job->slope), job->slope, job->controller, job->step_index))
        return true;
      // The walker ended before its first step (a non-finite start): its result went to on_step.
    }
  }

  // Starts lane l on a swing phase from full state x0 (step `step_index` of its walker, whose
  // controller is `ctl`); false if it ended at once (then reported). The controller's step start
  // is StepMap::run_step's.
  bool start_lane(int l, const StateVector& x0, double slope, Controller* ctl, long step_index) {
    Lane& ln = lane_[l];
    ln = Lane{};
    ln.busy = true;
    ln.slope = slope;
    ln.start = x0;
    ln.ctl = ctl;
    ln.step_index = step_index;
    double u = 0.0;
    if (ctl) {
      ctl->begin_step(StepContext{model_.state_to_section(x0), x0, slope, step_index});
      const std::optional<double> held = ctl->step_torque();
      if (!held) throw std::invalid_argument("EnsembleStepMap: controller " + ctl->name() + " does not hold its torque over a step");
      u = *held;
      if (!Q && u != 0.0)
        throw std::invalid_argument("EnsembleStepMap: controller " + ctl->name() + " gives a torque; the map was made for passive walkers");
    }
    u_[l] = u;
    const SlopeTrig sl(slope);
    ss_[l] = sl.s, cs_[l] = sl.c;
    VecN y0 = VecN::Zero();  // with Q: work and effort start at 0
    y0.template head<n>() = x0.head(n);
    set_lane(y_, l, y0);
    set_lane(y_prev_, l, y0);
    const VecN f0 = rhs_lane(l, y0);
    set_lane(f_, l, f0);
    ln.n_evals = 1;
    if (!(y0.allFinite() && f0.allFinite())) return finish_now(l, FallReason::non_finite, 0.0, y0);
    ln.h_abs = initial_step(l, y0, f0);
    events_and_rates(y0, f0, ln.ev_prev, ln.rate_prev);
    return true;
  }

  // Dop853::initial_step (Hairer's HINIT), direction +1, for one lane; one evaluation.
  double initial_step(int l, const VecN& y, const VecN& f0) {
    const double h_max = dop_.h_max;
    const Eigen::Array<double, kDim, 1> inv_sk = (dop_.atol + dop_.rtol * y.cwiseAbs().array()).max(DBL_MIN).inverse();
    const double dnf = (f0.array() * inv_sk).square().sum();
    const double dny = (y.array() * inv_sk).square().sum();
    double h = (dnf <= 1e-10 || dny <= 1e-10) ? 1e-6 : std::sqrt(dny / dnf) * 0.01;
    h = std::min(h, h_max);
    const VecN y1 = y + h * f0;
    const VecN f1 = rhs_lane(l, y1);
    ++lane_[l].n_evals;
    const double der2 = std::sqrt(((f1 - f0).array() * inv_sk).square().sum()) / h;
    const double der12 = std::max(der2, std::sqrt(dnf));
    const double h1 = der12 <= 1e-15 ? std::max(1e-6, h * 1e-3) : std::pow(0.01 / der12, 1.0 / 8.0);
    h = std::min({100.0 * h, h1, h_max});
    if (!(h > 0.0 && std::isfinite(h))) h = std::min(1e-6, h_max);
    return h;
  }


  // ---- one round: one step attempt on every busy lane ---------------------------------------
  void round() {
    done_.clear();
    bool any = false;
    for (int l = 0; l < W; ++l) {
      Lane& ln = lane_[l];
      h_[l] = 0.0;
      ln.attempting = false;
      if (!ln.busy) continue;
      if (ln.n_attempts >= dop_.max_steps || 0.1 * ln.h_abs <= std::abs(ln.t) * kUround) {
        end(l, FallReason::integrator_failure, ln.t, lane_vec(y_, l));
        continue;
      }
      double h = ln.h_abs;
      ln.land = false;
      if (ln.t + 1.01 * h - t_max_ > 0.0) h = t_max_ - ln.t, ln.land = true;
      ++ln.n_attempts;
      ln.n_evals += 11;
      h_[l] = h;
      ln.attempting = any = true;
    }
    if (any) attempt();
    for (const Done& d : done_) report(d);
  }

  void attempt() {
    namespace tb = dop853_tableau;
    k_[0] = f_;
    stages(std::make_integer_sequence<int, 11>{});
    axpy<tb::kRowB>(y_, h_, y_new_);

    // Hairer's combined 5th/3rd-order error estimate, as Dop853::step, per lane.
    alignas(64) double err5[W], err3[W];
    {
      P e5(0.0), e3(0.0);
      for (int i = 0; i < kDim; ++i) {
        const P y0 = P::load(y_.v[i]), y1 = P::load(y_new_.v[i]);
        const P sk = max(P(dop_.atol) + P(dop_.rtol) * max(abs(y0), abs(y1)), P(DBL_MIN));
        const P inv = P(1.0) / sk;
        const P a = combo<tb::kRowEr>(i) * inv, b = combo<tb::kRowE3>(i) * inv;
        e5 = e5 + a * a;
        e3 = e3 + b * b;
      }
      e5.store(err5);
      e3.store(err3);
    }
    bool any_accepted = false;
    for (int l = 0; l < W; ++l) {
      Lane& ln = lane_[l];
      if (!ln.attempting) continue;
      if (!lane_finite(y_new_, l)) {
        ln.attempting = false;
        end(l, FallReason::non_finite, ln.t, lane_vec(y_, l));
        continue;
      }
      double deno = err5[l] + 0.01 * err3[l];
      if (deno <= 0.0) deno = 1.0;
      double err = std::abs(h_[l]) * err5[l] * std::sqrt(1.0 / (kNormDim * deno));
      if (std::isnan(err)) err = std::numeric_limits<double>::infinity();
      ln.err = err;
      if (err <= 1.0) {
        any_accepted = true;
        continue;
      }
      ln.h_abs = std::abs(h_[l]) / std::min(inv_facl_, control_.err_pow(err) / dop_.safety);
      ln.rejected = true;
      ln.attempting = false;  // retries next round
    }
    if (!any_accepted) return;
    // The accepted lanes' step-size factors, Dop853Control::accepted on all lanes at once (xsimd's
    // log and exp instead of a scalar pair per lane).
    alignas(64) Lanes fac11{}, log_err{};
    if (control_.beta > 0.0) {
      Lanes e, lf;
      for (int l = 0; l < W; ++l) {
        const bool a = lane_[l].attempting;
        e[l] = a ? lane_[l].err : 1.0;
        lf[l] = a ? lane_[l].log_facold : 0.0;
      }
      const P le = log(P::load(e.data()));
      le.store(log_err.data());
      control_.accepted_from_log(le, P::load(lf.data())).store(fac11.data());
    }

    rhs_all(y_new_, k_[12]);  // FSAL stage
    bool any_dense = false;
    std::array<bool, W> need_dense{};
    std::array<std::array<double, kEventCount>, W> ev{}, rate{};
    std::array<Lanes, kEventCount> ev_all, rate_all;
    for (int l = 0; l < W; ++l) {
      Lane& ln = lane_[l];
      if (!ln.attempting) continue;
      ++ln.n_evals;
      if (!lane_finite(k_[12], l)) {
        ln.attempting = false;
        end(l, FallReason::non_finite, ln.t, lane_vec(y_, l));
        continue;
      }
      const double h = h_[l], err = ln.err;
      double fac_err = 0.0;
      if (control_.beta > 0.0) {
        fac_err = fac11[l];
        ln.log_facold = Dop853Control::next_log_facold(err, log_err[l]);
      } else {
        fac_err = control_.err_pow(err);
      }
      double fac = std::max(inv_facr_, std::min(inv_facl_, fac_err / dop_.safety));
      double h_new = std::min(std::abs(h) / fac, dop_.h_max);
      if (ln.rejected) h_new = std::min(h_new, std::abs(h));
      if (ln.land && !ln.rejected && fac == inv_facr_) h_new = std::max(h_new, ln.h_abs);
      ln.h_abs = h_new;
      ln.t_prev = ln.t;
      ln.t = ln.land ? t_max_ : ln.t + h;
      ln.h_last = h;
      ln.rejected = false;
      ++ln.n_steps;
      for (int i = 0; i < kDim; ++i) {
        y_prev_.v[i][l] = y_.v[i][l];
        y_.v[i][l] = y_new_.v[i][l];
        f_.v[i][l] = k_[12].v[i][l];
      }
    }
    events_and_rates_all(ev_all, rate_all);
    for (int l = 0; l < W; ++l) {
      Lane& ln = lane_[l];
      if (!ln.attempting) continue;
      for (int i = 0; i < kEventCount; ++i) ev[l][i] = ev_all[i][l], rate[l][i] = rate_all[i][l];
      for (int i = 0; i < kEventCount; ++i) {
        const double ga = ln.ev_prev[i], gb = ev[l][i];
        if (crossed(i, ga, gb) || (ga * ln.rate_prev[i] < 0.0 && gb * rate[l][i] > 0.0)) need_dense[l] = true;
      }
      if (need_dense[l]) any_dense = true, ln.n_evals += 3;
    }
    if (any_dense) prepare_dense();

    for (int l = 0; l < W; ++l) {
      Lane& ln = lane_[l];
      if (!ln.attempting) continue;
      const VecN y = lane_vec(y_, l);
      if (!y.allFinite()) {
        end(l, FallReason::non_finite, ln.t, y);
        continue;
      }
      double t_hit = INFINITY;
      int i_hit = -1;
      VecN y_hit = y;
      if (need_dense[l]) {
        auto g_of = [&](int i) { return [this, l, i](double t) { return event(i, dense(l, t)); }; };
        for (int i = 0; i < kEventCount; ++i) {
          double a = ln.t_prev, b = ln.t, ga = ln.ev_prev[i], gb = ev[l][i];
          if (!crossed(i, ga, gb)) {
            if (!(ga * ln.rate_prev[i] < 0.0 && gb * rate[l][i] > 0.0)) continue;
            if (!bracket_inside(i, a, b, ga, gb, g_of(i))) continue;
          }
          const double ti = locate_event(a, b, ga, gb, g_of(i));
          const VecN yi = dense(l, ti);
          if (ti < t_hit && admissible(i, yi, ln.slope)) t_hit = ti, i_hit = i, y_hit = yi;
        }
      }
      if (i_hit >= 0) {
        end(l, kEventReason[static_cast<std::size_t>(i_hit)], t_hit, y_hit);
        continue;
      }
      if (ln.t >= t_max_) {
        end(l, FallReason::no_heel_strike, ln.t, y);
        continue;
      }
      ln.ev_prev = ev[l];
      ln.rate_prev = rate[l];
    }
  }

  // Dop853::prepare_dense on all lanes (each with its own last step); only the lanes whose events
  // need it read the result.
  void prepare_dense() {
    namespace tb = dop853_tableau;
    axpy<13>(y_prev_, h_, y_stage_);
    rhs_all(y_stage_, k_[13]);
    axpy<14>(y_prev_, h_, y_stage_);
    rhs_all(y_stage_, k_[14]);
    axpy<15>(y_prev_, h_, y_stage_);
    rhs_all(y_stage_, k_[15]);
    const P h = P::load(h_.data());
    for (int i = 0; i < kDim; ++i) {
      const P yp = P::load(y_prev_.v[i]), y1 = P::load(y_.v[i]);
      const P r1 = y1 - yp;
      const P r2 = h * P::load(k_[0].v[i]) - r1;
      const P r3 = r1 - h * P::load(k_[12].v[i]) - r2;
      yp.store(r_[0].v[i]);
      r1.store(r_[1].v[i]);
      r2.store(r_[2].v[i]);
      r3.store(r_[3].v[i]);
      (h * combo<tb::kRowD + 0>(i)).store(r_[4].v[i]);
      (h * combo<tb::kRowD + 1>(i)).store(r_[5].v[i]);
      (h * combo<tb::kRowD + 2>(i)).store(r_[6].v[i]);
      (h * combo<tb::kRowD + 3>(i)).store(r_[7].v[i]);
    }
  }

  // Dop853::dense (CONTD8) for lane l.
  VecN dense(int l, double t) const {
    const Lane& ln = lane_[l];
    const double s = (t - ln.t_prev) / ln.h_last, s1 = 1.0 - s;
    VecN out;
    for (int i = 0; i < kDim; ++i) {
      auto r = [&](int m) { return r_[m].v[i][l]; };
      out[i] = r(0) + s * (r(1) + s1 * (r(2) + s * (r(3) + s1 * (r(4) + s * (r(5) + s1 * (r(6) + s * r(7)))))));
    }
    return out;
  }

  // ---- the end of a swing phase ---------------------------------------------------------------
  void end(int l, FallReason reason, double t, const VecN& x) {
    lane_[l].attempting = false;
    done_.push_back(Done{l, reason, t, x});
  }

  // The step's result (StepMap::run_step), then the walker's next step or the lane's next job.
  void report(const Done& d) {
    const int l = d.lane;
    if (step_result(l, d)) {
      const Lane& ln = lane_[l];
      const double slope = next_slope(l);
      if (from_post_impact_) {  // as a chain of StepMap::step_from_state: no check, no projection
        const StateVector x0 = result_.post_impact;
        if (start_lane(l, x0, slope, ln.ctl, ln.step_index + 1)) return;
      } else {
        const StateVector x0 = model_.section_to_state(result_.section, slope);
        if (auto why = model_.invalid_start(result_.section, slope))
          throw std::invalid_argument("invalid start state: " + *why);
        if (start_lane(l, x0, slope, ln.ctl, ln.step_index + 1)) return;
      }
    }
    if (queue_open_) queue_open_ = take_job(l);
    else lane_[l].busy = false;
  }

  // A walker that cannot take its first step (non-finite start): reported at once.
  bool finish_now(int l, FallReason reason, double t, const VecN& x) {
    if (step_result(l, Done{l, reason, t, x})) {
      const Lane& ln = lane_[l];
      const double slope = next_slope(l);
      const StateVector x0 = from_post_impact_ ? StateVector(result_.post_impact) : model_.section_to_state(result_.section, slope);
      return start_lane(l, x0, slope, ln.ctl, ln.step_index + 1);
    }
    return false;
  }

  // The slope of lane l's next step: the one on_step set (set_next_slope), else the step's own.
  double next_slope(int l) {
    if (!has_next_slope_[l]) return lane_[l].slope;
    has_next_slope_[l] = false;
    return next_slope_[l];
  }

  // Fills result_ and asks on_step; true = step the walker again.
  bool step_result(int l, const Done& d) {
    const Lane& ln = lane_[l];
    StepResult& r = result_;
    r = StepResult{};
    r.reason = d.reason;
    r.start = ln.start;
    r.pre_impact = d.x.template head<n>();
    r.duration = d.t;
    if constexpr (Q) r.work = d.x[n], r.effort = d.x[n + 1];
    r.n_steps = ln.n_steps;
    r.n_evals = ln.n_evals;
    if (r.walked()) {
      const ImpactResult imp = model_.impact(r.pre_impact, ln.start, ln.slope);
      r.post_impact = imp.post;
      r.step_length = imp.step_length;
      r.energy_loss = imp.energy_loss;
      r.section = model_.state_to_section(imp.post);
    }
    lane_[l].busy = false;
    return (*on_step_)(l, r) && r.walked();
  }

  const Model& model_;
  Dop853Options dop_;
  Dop853Control control_{};
  double t_max_ = 0, hip_min_ = 0, inv_facl_ = 0, inv_facr_ = 0;
  std::array<Lane, W> lane_{};
  Lanes h_{}, ss_{}, cs_{}, u_{};
  LaneVec y_, y_prev_, f_, y_new_, y_stage_;
  std::array<LaneVec, dop853_tableau::kStages> k_;
  std::array<LaneVec, 8> r_;
  std::vector<Done> done_;
  StepResult result_;
  const EnsembleStepMap::NextJob* next_ = nullptr;
  const EnsembleStepMap::OnStep* on_step_ = nullptr;
  bool from_post_impact_ = false;
  std::array<double, W> next_slope_{};
  std::array<bool, W> has_next_slope_{};
  bool queue_open_ = true;
};

}  // namespace sim::detail
}  // namespace saunter
