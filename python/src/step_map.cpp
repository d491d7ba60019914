// saunter.StepMap (one step, a batch of starts, a walk, k steps with Jacobians, Newton and the
// fixed-point search), saunter.FixedPoint and saunter.floquet.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <map>
#include <mutex>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "common.hpp"
#include "job_runner.hpp"
#include "objects.hpp"
#include "options.hpp"
#include "saunter/analysis/fixed_point_search.hpp"
#include "saunter/analysis/floquet.hpp"
#include "saunter/analysis/periodic_map.hpp"
#include "saunter/analysis/walk_summary.hpp"
#include "saunter/app/model_spec.hpp"
#include "saunter/sim/step_map.hpp"
#include "saunter/sim/walk.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/parallel.hpp"

namespace saunter::python {
namespace {

py::object ns(py::dict d) { return py::module_::import("types").attr("SimpleNamespace")(**d); }

py::object reason_of(FallReason r) {
  return r == FallReason::none ? py::object(py::none()) : py::object(py::str(std::string(to_string(r))));
}

py::dict floquet_dict(const analysis::FloquetAnalysis& f) {
  py::dict d;
  d["multipliers"] = to_array(f.multipliers);
  d["spectral_radius"] = f.spectral_radius;
  d["stable"] = f.stable;
  d["leading_multiplier"] = analysis::leading_multiplier(f);
  d["crossing"] = analysis::crossing(f);
  return d;
}

struct PyStepMap {
  PyModel model;
  IntegratorOptions iopt;
  std::unique_ptr<StepMap> map;
  std::mutex mu;  // the map owns one integrator: one call at a time (Python threads may overlap)
  std::map<std::string, std::shared_ptr<const Controller>> specs;  // made once per (spec, slope)

  std::unique_ptr<Controller> controller(py::handle h, double slope) {
    if (!py::isinstance<py::str>(h)) {
      std::unique_ptr<Controller> c = make_py_controller(h, model.ptr, iopt, slope);
      set_law_owner(*c, this);  // clones (map's workers) keep the owner
      return c;
    }
    const std::string key = h.cast<std::string>() + "@" + format_exact(slope);
    auto it = specs.find(key);
    if (it == specs.end())
      it = specs.emplace(key, std::shared_ptr<const Controller>(make_py_controller(h, model.ptr, iopt, slope))).first;
    return it->second->clone();
  }
  StateVector section(py::handle s) const { return to_state(s, model.ptr->section_dim(), "section"); }
};

// Waits for the map without holding the GIL: the thread that has the map may need the GIL to finish
// (a Python controller, a progress callback), and would wait for us forever. A Python torque law
// that this map is running, calling this map, would wait for itself: a RuntimeError instead.
std::unique_lock<std::mutex> lock_map(PyStepMap& sm, const char* method) {
  if (law_is_running_for(&sm))
    throw std::runtime_error(std::string("StepMap.") + method +
                             ": called from a torque law that this StepMap is running; a StepMap serves one call at "
                             "a time: give the law a StepMap of its own");
  py::gil_scoped_release nogil;
  return std::unique_lock<std::mutex>(sm.mu);
}

// Runs f with the GIL released (a Python controller takes it back per step); C++ exceptions and a
// Python controller's exception come back as Python exceptions.
template <class F>
auto released(F&& f) {
  try {
    py::gil_scoped_release nogil;
    return f();
  } catch (...) {
    rethrow_as_python({});
  }
}

// Steps up to which a walk or P^k runs on the calling thread: a fraction of a second (about 20 us a
// step; a Python law's own code sees Ctrl-C there), less than the cost of a thread. Newton runs
// up to `max_iterations` line searches of P^k: short up to this period.
constexpr long kShortSteps = 256;
constexpr long kShortNewtonPeriod = 4;

// Runs body(stop) where Ctrl-C stops it: a short call on the calling thread with the GIL released
// (stop null), a long one on a JobRunner's worker, which sets `stop` on Ctrl-C (returned, to raise
// its interruption; null for a short call).
template <class F>
std::unique_ptr<JobRunner> run_interruptible(bool short_call, F&& body) {
  if (short_call) {
    released([&] {
      body(static_cast<const std::atomic<bool>*>(nullptr));
      return 0;
    });
    return nullptr;
  }
  auto runner = std::make_unique<JobRunner>(RunSettings{});
  runner->run([&](const app::RunContext& ctx) { body(ctx.stop); });
  return runner;
}

// The slopes the jobs take (a step map would return statuses for any other).
void check_slope(double slope) {
  if (!(std::isfinite(slope) && std::abs(slope) < std::numbers::pi / 2))
    raise_option_error("slope", format_g(slope), "must be finite with |slope| < pi/2 rad");
}

py::dict step_dict(const StepResult& r) {
  py::dict d;
  d["walked"] = r.walked();
  d["fall_reason"] = reason_of(r.reason);
  d["section"] = to_array(r.section);
  d["start"] = to_array(r.start);
  d["pre_impact"] = to_array(r.pre_impact);
  d["post_impact"] = to_array(r.post_impact);
  d["step_period"] = r.duration;
  d["step_length"] = r.step_length;
  d["energy_loss"] = r.energy_loss;
  d["work"] = r.work;
  d["effort"] = r.effort;
  d["integrator_steps"] = r.n_steps;
  d["rhs_evaluations"] = r.n_evals;
  return d;
}

// The starts and slopes of StepMap.map, broadcast against each other: N x d starts (a 1-D section
// may be N numbers) or one start, and one slope or N of them.
struct MapRequest {
  std::vector<StateVector> starts;
  std::vector<double> slopes;  // one per start
};

MapRequest map_request(const PyStepMap& sm, py::handle starts, py::handle slope) {
  const int d = sm.model.ptr->section_dim();
  const RealArray a = real_array(starts, "starts");
  const RealArray k = real_array(slope, "slope");
  if (!k || py::isinstance<py::bool_>(slope))
    throw py::type_error("StepMap.map(): slope must be a number or a 1-D array of slopes, got " +
                         py::str(py::type::of(slope).attr("__name__")).cast<std::string>() + " " +
                         detail::describe(slope));
  if (k.ndim() > 1)
    raise_option_error("slope", "", "must be a number or a 1-D array of slopes, not a " + std::to_string(k.ndim()) +
                                        "-D array");
  const bool one_start = a && (a.ndim() == 0 || (a.ndim() == 1 && d > 1));
  if (!a || (a.ndim() == 2 && a.shape(1) != d) || a.ndim() > 2 || (a.ndim() == 0 && d != 1) ||
      (a.ndim() == 1 && d > 1 && a.shape(0) != d))
    throw py::value_error("starts: expected an N x " + std::to_string(d) + " array of section states" +
                          (d == 1 ? " (or N numbers)" : "") + ", or one state of " + std::to_string(d));
  const long n_starts = one_start ? 1 : static_cast<long>(a.shape(0));
  const long n_slopes = k.ndim() == 0 ? 1 : static_cast<long>(k.shape(0));
  if (n_starts != n_slopes && n_starts != 1 && n_slopes != 1)
    throw py::value_error("slope: " + std::to_string(n_slopes) + " slopes for " + std::to_string(n_starts) +
                          " starts (give one slope, one per start, or one start)");
  const long n = n_starts == 0 || n_slopes == 0 ? 0 : std::max(n_starts, n_slopes);
  MapRequest r;
  const double* x = a.data();
  for (long i = 0; i < n; ++i) {
    const long row = n_starts == 1 ? 0 : i;
    StateVector s0(d);
    for (int j = 0; j < d; ++j) s0[j] = x[row * d + j];
    r.starts.push_back(s0);
    const double v = k.data()[n_slopes == 1 ? 0 : i];
    check_slope(v);
    r.slopes.push_back(v);
  }
  return r;
}

// The steps of StepMap.map as its namespace of arrays.
py::object map_namespace(const std::vector<StepResult>& out, const std::vector<char>& invalid, int d) {
  const auto n = static_cast<py::ssize_t>(out.size());
  py::array_t<double> next({n, static_cast<py::ssize_t>(d)});
  py::array_t<bool> walked(n);
  py::array_t<double> period(n), length(n), loss(n), work(n);
  py::list reasons;
  auto wn = next.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const StepResult& x = out[static_cast<std::size_t>(i)];
    const bool bad = invalid[static_cast<std::size_t>(i)] != 0;
    const bool ok = !bad && x.walked();
    walked.mutable_at(i) = ok;
    for (int j = 0; j < d; ++j) wn(i, j) = ok ? x.section[j] : NAN;
    period.mutable_at(i) = bad ? NAN : x.duration;
    length.mutable_at(i) = ok ? x.step_length : NAN;
    loss.mutable_at(i) = ok ? x.energy_loss : NAN;
    work.mutable_at(i) = bad ? NAN : x.work;
    reasons.append(bad ? py::object(py::str("invalid")) : reason_of(x.reason));
  }
  py::dict res;
  res["section"] = next;
  res["walked"] = walked;
  res["fall_reason"] = reasons;
  res["step_period"] = period;
  res["step_length"] = length;
  res["energy_loss"] = loss;
  res["work"] = work;
  return ns(res);
}

py::object map_starts(PyStepMap& sm, py::handle starts, py::handle slope, py::handle controller,
                      Shown<int> threads_arg) {
  const int threads = integer_arg<int>(threads_arg, "StepMap.map(): threads");
  auto lock = lock_map(sm, "map");
  const MapRequest q = map_request(sm, starts, slope);
  const auto n = static_cast<long>(q.starts.size());
  // One controller per slope (energy-best is tuned for its slope), cloned fresh for each start.
  std::map<double, std::shared_ptr<const Controller>> protos;
  for (double k : q.slopes)
    if (!protos.count(k)) protos[k] = sm.controller(controller, k);
  std::vector<StepResult> out(static_cast<std::size_t>(n));
  std::vector<char> invalid(static_cast<std::size_t>(n), 0);
  if (n == 0) return map_namespace(out, invalid, sm.model.ptr->section_dim());
  RunSettings rs;
  // A Python law's calls queue for the GIL: more threads only add contention (measured: two
  // threads at a third of one thread's speed), so "all cores" means one for it.
  rs.threads = threads == 0 && is_python_law(*protos.begin()->second) ? 1 : threads;
  JobRunner runner(rs);
  runner.run([&](const app::RunContext& ctx) {
    ParallelOptions po;
    po.threads = ctx.threads;
    po.stop = ctx.stop;
    struct Worker {
      Worker(const ModelPtr& model, const IntegratorOptions& o) : map(model, o) {}
      StepMap map;
      std::unique_ptr<Controller> ctl;
    };
    WorkerLocal<Worker> local(po, n, [&] { return std::make_unique<Worker>(sm.model.ptr, sm.iopt); });
    parallel_for(n, po, [&](long i, int w) {
      Worker& k = local.get(w);
      const auto u = static_cast<std::size_t>(i);
      if (sm.model.ptr->invalid_start(q.starts[u], q.slopes[u])) {
        invalid[u] = 1;
        return;
      }
      k.ctl = protos.at(q.slopes[u])->clone();  // each start from a fresh controller, as a walk would
      out[u] = k.map.step(q.starts[u], q.slopes[u], *k.ctl, 0);
    });
  });
  if (runner.interrupted()) runner.raise_interruption("stopped", py::none());
  return map_namespace(out, invalid, sm.model.ptr->section_dim());
}

std::unique_ptr<PyStepMap> new_step_map(PyModel model, double rtol, const std::string& integrator,
                                        std::optional<double> t_max) {
  auto sm = std::make_unique<PyStepMap>();
  sm->model = std::move(model);
  try {
    app::ModelSpec spec;
    spec.rtol = rtol;
    spec.integrator = integrator;
    spec.t_max = t_max;
    sm->iopt = spec.integrator_options();
  } catch (...) {
    rethrow_as_python({});
  }
  sm->map = std::make_unique<StepMap>(sm->model.ptr, sm->iopt);
  return sm;
}

std::unique_ptr<PyStepMap> make_step_map(py::object model, Shown<std::optional<std::filesystem::path>> params,
                                         Shown<double> rtol, Shown<std::string> integrator,
                                         Shown<std::optional<double>> t_max) {
  const std::string w = "StepMap(): ";
  const double r = number_arg(rtol, w + "rtol");
  const std::string kind = text_arg(integrator, w + "integrator");
  const std::optional<double> t = optional_number_arg(t_max, w + "t_max");
  const std::optional<std::string> file = optional_text_arg(params, w + "params", true);
  if (py::isinstance<PyModel>(model)) return new_step_map(model.cast<PyModel>(), r, kind, t);
  if (!model.is_none() && !py::isinstance<py::str>(model))
    throw py::type_error(w + "model must be a model name or a saunter.Model, got " +
                         py::str(py::type::of(model).attr("__name__")).cast<std::string>() + " " +
                         detail::describe(model));
  PyModel pm;
  try {
    // None: the params file's model, else arc-foot.
    pm = make_py_model(model.is_none() ? "" : model.cast<std::string>(), file.value_or(""));
  } catch (...) {
    rethrow_as_python({});
  }
  return new_step_map(std::move(pm), r, kind, t);
}

// A walk as StepMap.walk returns it (also the partial walk of a stopped one).
py::object walk_namespace(const WalkResult& w, const analysis::WalkSummary& sum, const StateVector& s0, int d) {
  std::vector<StateVector> sections{s0};
  std::vector<double> t, period, length, loss, work;
  for (const auto& st : w.steps) {
    if (!st.result.walked()) break;
    sections.push_back(st.result.section);
    t.push_back(st.t_start);
    period.push_back(st.result.duration);
    length.push_back(st.result.step_length);
    loss.push_back(st.result.energy_loss);
    work.push_back(st.result.work);
  }
  py::dict out;
  out["sections"] = to_array(sections, d);
  out["t_start"] = to_array(t);
  out["step_period"] = to_array(period);
  out["step_length"] = to_array(length);
  out["energy_loss"] = to_array(loss);
  out["work"] = to_array(work);
  out["steps_walked"] = sum.steps_walked;
  out["fell"] = sum.fell;
  out["fall_reason"] = reason_of(sum.fall_reason);
  out["fall_step"] = sum.fell ? py::object(py::int_(sum.fall_step)) : py::object(py::none());
  out["converged_at"] = sum.converged_at ? py::object(py::int_(*sum.converged_at)) : py::object(py::none());
  out["final_step_change"] = sum.final_step_change;
  out["distance"] = sum.distance;
  out["duration"] = sum.duration;
  return ns(out);
}

// ---- pickling: plain Python values that rebuild the object bit for bit --------------------------

py::list vector_list(const StateVector& v) {
  py::list l;
  for (Eigen::Index i = 0; i < v.size(); ++i) l.append(v[i]);
  return l;
}

StateVector list_vector(py::handle h) {
  auto l = h.cast<std::vector<double>>();
  StateVector v(static_cast<Eigen::Index>(l.size()));
  for (std::size_t i = 0; i < l.size(); ++i) v[static_cast<Eigen::Index>(i)] = l[i];
  return v;
}

py::tuple fixed_point_state(const PyFixedPoint& x) {
  const analysis::FixedPoint& f = x.fp;
  py::list orbit, jac, mu;
  for (const auto& p : f.orbit) orbit.append(vector_list(p));
  for (Eigen::Index i = 0; i < f.jacobian.rows(); ++i) jac.append(vector_list(f.jacobian.row(i).transpose()));
  for (const auto& z : f.floquet.multipliers) mu.append(py::make_tuple(z.real(), z.imag()));
  return py::make_tuple(static_cast<int>(f.status), f.period, vector_list(f.state), orbit, f.step_periods,
                        f.gait_period, f.residual, f.iterations, jac, vector_list(f.dslope),
                        py::make_tuple(mu, f.floquet.spectral_radius, f.floquet.stable,
                                       static_cast<int>(f.floquet.dominant)),
                        f.message, x.names);
}

PyFixedPoint fixed_point_of_state(const py::tuple& t) {
  if (t.size() != 13) throw py::value_error("FixedPoint: not a pickled saunter.FixedPoint");
  PyFixedPoint x;
  analysis::FixedPoint& f = x.fp;
  f.status = static_cast<analysis::FixedPointStatus>(t[0].cast<int>());
  f.period = t[1].cast<int>();
  f.state = list_vector(t[2]);
  for (auto p : t[3]) f.orbit.push_back(list_vector(p));
  f.step_periods = t[4].cast<std::vector<double>>();
  f.gait_period = t[5].cast<double>();
  f.residual = t[6].cast<double>();
  f.iterations = t[7].cast<int>();
  const auto rows = t[8].cast<py::list>();
  f.jacobian.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    f.jacobian.row(static_cast<Eigen::Index>(i)) = list_vector(rows[i]).transpose();
  f.dslope = list_vector(t[9]);
  const auto fl = t[10].cast<py::tuple>();
  for (auto z : fl[0]) {
    const auto c = z.cast<py::tuple>();
    f.floquet.multipliers.emplace_back(c[0].cast<double>(), c[1].cast<double>());
  }
  f.floquet.spectral_radius = fl[1].cast<double>();
  f.floquet.stable = fl[2].cast<bool>();
  f.floquet.dominant = static_cast<analysis::MultiplierKind>(fl[3].cast<int>());
  f.message = t[11].cast<std::string>();
  x.names = t[12].cast<std::vector<std::string>>();
  return x;
}

}  // namespace

std::string multipliers_text(const std::vector<std::complex<double>>& mu, int digits) {
  std::string s;
  for (const auto& z : mu) {
    if (!s.empty()) s += ", ";
    s += format_g(z.real(), digits);
    if (z.imag() != 0) {
      // Appended piece by piece: "+" + std::string trips GCC 12's false -Wrestrict (PR 105651).
      s += z.imag() > 0 ? '+' : '-';
      s += format_g(std::abs(z.imag()), digits);
      s += 'j';
    }
  }
  return s;
}

py::object wrap(const analysis::FixedPoint& fp, const WalkerModel& model) {
  return py::cast(PyFixedPoint{fp, model.section_names()});
}

void init_step_map(py::module_& m) {
  m.def(
      "floquet",
      [](py::handle J) {
        const StateMatrix m = to_matrix(J, "J");
        if (!m.allFinite()) throw py::value_error("J: must be finite (it has NaN or inf entries)");
        return ns(floquet_dict(analysis::floquet(m)));
      },
      py::arg("J"),
      "Floquet multipliers of a monodromy matrix (a step-map Jacobian D P^k): multipliers (largest modulus "
      "first), spectral_radius, stable, leading_multiplier (real_negative | real_positive | complex_pair) "
      "and crossing (the bifurcation its crossing of the unit circle would be).");

  py::class_<PyFixedPoint>(m, "FixedPoint", "A period-k gait: a fixed point of P^k with its Floquet analysis.")
      .def_property_readonly("status", [](const PyFixedPoint& x) { return to_string(x.fp.status); },
                             "converged | not_converged | fell | singular")
      .def_property_readonly("converged", [](const PyFixedPoint& x) { return x.fp.converged(); })
      .def_property_readonly("period", [](const PyFixedPoint& x) { return x.fp.period; })
      .def_property_readonly("names", [](const PyFixedPoint& x) { return x.names; })
      .def_property_readonly("state", [](const PyFixedPoint& x) { return to_array(x.fp.state); },
                             "the section state (first point of the orbit)")
      .def_property_readonly("orbit", [](const PyFixedPoint& x) {
        return to_array(x.fp.orbit, static_cast<int>(x.names.size()));
      }, "the k section states, k x section_dim")
      .def_property_readonly("step_periods", [](const PyFixedPoint& x) { return to_array(x.fp.step_periods); })
      .def_property_readonly("gait_period", [](const PyFixedPoint& x) { return x.fp.gait_period; })
      .def_property_readonly("residual", [](const PyFixedPoint& x) { return x.fp.residual; })
      .def_property_readonly("iterations", [](const PyFixedPoint& x) { return x.fp.iterations; })
      .def_property_readonly("jacobian", [](const PyFixedPoint& x) { return to_array(x.fp.jacobian); },
                             "D P^k at the fixed point (the monodromy matrix)")
      .def_property_readonly("dslope", [](const PyFixedPoint& x) { return to_array(x.fp.dslope); })
      .def_property_readonly("multipliers", [](const PyFixedPoint& x) { return to_array(x.fp.floquet.multipliers); },
                             "Floquet multipliers, largest modulus first")
      .def_property_readonly("spectral_radius", [](const PyFixedPoint& x) { return x.fp.floquet.spectral_radius; })
      .def_property_readonly("stable", [](const PyFixedPoint& x) { return x.fp.floquet.stable; })
      .def_property_readonly("leading_multiplier",
                             [](const PyFixedPoint& x) { return analysis::leading_multiplier(x.fp.floquet); })
      .def_property_readonly("crossing", [](const PyFixedPoint& x) { return analysis::crossing(x.fp.floquet); })
      .def_property_readonly("message", [](const PyFixedPoint& x) { return x.fp.message; })
      .def("as_dict", [](const PyFixedPoint& x) {
        py::dict d;
        for (const char* k : {"status", "period", "state", "orbit", "step_periods", "gait_period", "residual",
                              "iterations", "jacobian", "multipliers", "spectral_radius", "stable",
                              "leading_multiplier", "crossing", "message"})
          d[k] = py::cast(x).attr(k);
        return d;
      })
      .def(py::pickle(&fixed_point_state, &fixed_point_of_state))
      .def("__repr__", [](const PyFixedPoint& x) {
        std::string s = "FixedPoint(" + to_string(x.fp.status) + ", period " + std::to_string(x.fp.period) + ":";
        for (std::size_t i = 0; i < x.names.size() && static_cast<Eigen::Index>(i) < x.fp.state.size(); ++i)
          s += " " + x.names[i] + "=" + format_g(x.fp.state[static_cast<Eigen::Index>(i)], 12);
        if (x.fp.converged()) {
          s += "; gait period " + format_g(x.fp.gait_period, 10) + " s; " + (x.fp.floquet.stable ? "stable" : "unstable") +
               ", spectral radius " + format_g(x.fp.floquet.spectral_radius, 6) + "; multipliers " +
               multipliers_text(x.fp.floquet.multipliers);
        }
        if (!x.fp.message.empty()) s += "; " + x.fp.message;
        return s + ")";
      });

  py::class_<PyStepMap>(m, "StepMap",
                        "The step-to-step (Poincare) map P of a model: section state just after heel strike -> the "
                        "next one. Holds its own integrator (one call at a time; make one per thread). `model`: "
                        "a name or a saunter.Model; rtol, integrator (fast | sundials) and t_max as the CLI's flags.")
      .def(py::init(&make_step_map), py::arg("model") = py::none(), py::arg("params") = py::none(),
           py::arg("rtol") = 1e-10, py::arg("integrator") = "fast", py::arg("t_max") = py::none())
      .def_property_readonly("model", [](const PyStepMap& s) { return s.model; })
      .def(
          "step",
          [](PyStepMap& sm, py::handle s, Shown<double> slope_arg, py::handle controller, Shown<long> index) {
            const double slope = number_arg(slope_arg, "StepMap.step(): slope");
            const long step_index = integer_arg<long>(index, "StepMap.step(): step_index");
            auto lock = lock_map(sm, "step");
            check_slope(slope);
            const StateVector s0 = sm.section(s);
            auto ctl = sm.controller(controller, slope);
            const StepResult r = released([&] { return sm.map->step(s0, slope, *ctl, step_index); });
            return ns(step_dict(r));
          },
          py::arg("section"), py::arg("slope"), py::arg("controller") = "passive", py::arg("step_index") = 0,
          "One step from a section state at a slope [rad]: walked, fall_reason (None if it walked), section (the "
          "next section state), start / pre_impact / post_impact (full states), step_period [s], step_length [m], "
          "energy_loss [J], work [J], effort (integral of u^2 dt). ValueError if the state cannot start a step.")
      .def("map", &map_starts, py::arg("starts"), py::arg("slope"), py::arg("controller") = "passive",
           py::arg("threads") = 0,
           "One step from each of N starts, in parallel (threads: 0 = all cores, one for a Python torque law, "
           "whose calls queue for the GIL). starts: an N x section_dim array (a 1-D section: N numbers), or "
           "one state for every slope; slope: a number, or N slopes (one per start). Returns section (N x d, "
           "NaN where it fell), walked, fall_reason ('invalid' for states that cannot start a step), "
           "step_period, step_length, energy_loss, work, each row what step() gives for that start and slope.")
      .def(
          "jacobian",
          [](PyStepMap& sm, py::handle s, Shown<double> slope_arg, py::handle controller, Shown<long> index) {
            const double slope = number_arg(slope_arg, "StepMap.jacobian(): slope");
            const long step_index = integer_arg<long>(index, "StepMap.jacobian(): step_index");
            auto lock = lock_map(sm, "jacobian");
            check_slope(slope);
            const StateVector s0 = sm.section(s);
            auto ctl = sm.controller(controller, slope);
            const StepJacobian j = released([&] { return sm.map->step_with_jacobian(s0, slope, *ctl, step_index); });
            py::dict d = step_dict(j.result);
            const bool ok = j.result.walked();
            d["dP_ds"] = ok ? py::object(to_array(j.dP_ds)) : py::object(py::none());
            d["dP_du"] = ok ? py::object(to_array(j.dP_du)) : py::object(py::none());
            d["dP_dslope"] = ok ? py::object(to_array(j.dP_dslope)) : py::object(py::none());
            d["dT_ds"] = ok ? py::object(to_array(j.dT_ds)) : py::object(py::none());
            d["dT_du"] = j.dT_du;
            d["dT_dslope"] = j.dT_dslope;
            return ns(d);
          },
          py::arg("section"), py::arg("slope"), py::arg("controller") = "passive", py::arg("step_index") = 0,
          "One step with the exact Jacobians of P (variational equations with the saltation term): what step() "
          "returns, and dP_ds (d x d), dP_du (a constant torque offset), dP_dslope, dT_ds, dT_du, dT_dslope "
          "(the step period's gradients); None where the walker fell.")
      .def(
          "periodic",
          [](PyStepMap& sm, py::handle s, Shown<double> slope_arg, Shown<int> period_arg, py::handle controller) {
            const double slope = number_arg(slope_arg, "StepMap.periodic(): slope");
            const int period = integer_arg<int>(period_arg, "StepMap.periodic(): period");
            auto lock = lock_map(sm, "periodic");
            check_slope(slope);
            if (period < 1) raise_option_error("period", std::to_string(period), "must be >= 1");
            const StateVector s0 = sm.section(s);
            auto ctl = sm.controller(controller, slope);
            analysis::PeriodicMapResult r;
            auto runner = run_interruptible(period <= kShortSteps, [&](const std::atomic<bool>* stop) {
              r = analysis::periodic_map(*sm.map, s0, slope, *ctl, period, stop);
            });
            if (runner && runner->interrupted())
              runner->raise_interruption("StepMap.periodic was stopped after " + std::to_string(r.points.size()) + " of " +
                                            std::to_string(period) + " steps",
                                        py::none());
            const int d = sm.model.ptr->section_dim();
            py::dict out;
            out["walked"] = r.walked();
            out["fall_reason"] = reason_of(r.reason);
            out["fell_at"] = r.fell_at;
            out["end"] = r.walked() ? py::object(to_array(r.end)) : py::object(py::none());
            out["points"] = to_array(r.points, d);
            out["step_periods"] = to_array(r.step_periods);
            out["gait_period"] = r.gait_period;
            out["dF_ds"] = r.walked() ? py::object(to_array(r.dF_ds)) : py::object(py::none());
            out["dF_dslope"] = r.walked() ? py::object(to_array(r.dF_dslope)) : py::object(py::none());
            return ns(out);
          },
          py::arg("section"), py::arg("slope"), py::arg("period") = 1, py::arg("controller") = "passive",
          "P^k from a section state with its Jacobians: end (P^k(s)), points (s_0 .. s_{k-1}), step_periods, "
          "gait_period, dF_ds, dF_dslope; walked / fall_reason / fell_at (1-based).")
      .def(
          "walk",
          [](PyStepMap& sm, py::handle s, Shown<double> slope_arg, Shown<long> steps_arg, py::handle controller,
             Shown<double> tol_arg) {
            const double slope = number_arg(slope_arg, "StepMap.walk(): slope");
            const long steps = integer_arg<long>(steps_arg, "StepMap.walk(): steps");
            const double convergence_tol = number_arg(tol_arg, "StepMap.walk(): convergence_tol");
            auto lock = lock_map(sm, "walk");
            check_slope(slope);
            const StateVector s0 = sm.section(s);
            auto ctl = sm.controller(controller, slope);
            WalkOptions wo;
            wo.steps = steps;
            analysis::WalkSummaryOptions so;
            so.convergence_tol = convergence_tol;
            WalkResult w;
            analysis::WalkSummary sum;
            auto runner = run_interruptible(steps <= kShortSteps, [&](const std::atomic<bool>* stop) {
              wo.validate(false);
              so.validate();
              wo.stop = stop;
              w = walk(*sm.map, s0, slope, *ctl, wo);
              sum = analysis::summarize_walk(w, s0, so);
            });
            py::object out = walk_namespace(w, sum, s0, sm.model.ptr->section_dim());
            if (runner && runner->interrupted())
              runner->raise_interruption("StepMap.walk was stopped after " + std::to_string(w.steps.size()) + " of " +
                                            std::to_string(steps) + " steps (the steps walked are e.result)",
                                        out);
            return out;
          },
          py::arg("section"), py::arg("slope"), py::arg("steps") = 10, py::arg("controller") = "passive",
          py::arg("convergence_tol") = 1e-8,
          "A walk of up to `steps` steps: sections ((walked + 1) x d, the start first), t_start, step_period, "
          "step_length, energy_loss, work per walked step; steps_walked, fell, fall_reason, fall_step, "
          "converged_at (first step after which every change stays below convergence_tol), distance [m], "
          "duration [s].")
      .def(
          "newton",
          [](PyStepMap& sm, py::handle guess, Shown<double> slope_arg, py::handle controller, Shown<int> period_arg,
             Shown<double> tol_arg, Shown<int> iterations_arg) {
            const std::string w = "StepMap.newton(): ";
            const double slope = number_arg(slope_arg, w + "slope");
            const int period = integer_arg<int>(period_arg, w + "period");
            const double tol = number_arg(tol_arg, w + "tol");
            const int max_iterations = integer_arg<int>(iterations_arg, w + "max_iterations");
            auto lock = lock_map(sm, "newton");
            check_slope(slope);
            const StateVector g = sm.section(guess);
            auto ctl = sm.controller(controller, slope);
            analysis::NewtonOptions no;
            no.period = period;
            no.tolerance = tol;
            no.max_iterations = max_iterations;
            analysis::FixedPoint fp;
            auto runner = run_interruptible(period <= kShortNewtonPeriod, [&](const std::atomic<bool>* stop) {
              no.validate();
              no.stop = stop;
              fp = analysis::find_fixed_point(*sm.map, g, slope, *ctl, no);
            });
            if (runner && runner->interrupted()) runner->raise_interruption("StepMap.newton was stopped", py::none());
            return wrap(fp, *sm.model.ptr);
          },
          py::arg("guess"), py::arg("slope"), py::arg("controller") = "passive", py::arg("period") = 1,
          py::arg("tol") = 1e-11, py::arg("max_iterations") = 40,
          "Newton on P^k(s) - s from a guess: a saunter.FixedPoint (its status says whether it converged).")
      .def(
          "search",
          [](PyStepMap& sm, Shown<double> slope_arg, py::handle controller, Shown<int> period_arg,
             Shown<int> starts_arg, Shown<unsigned long long> seed_arg, py::object progress) {
            const std::string w = "StepMap.search(): ";
            const double slope = number_arg(slope_arg, w + "slope");
            const int period = integer_arg<int>(period_arg, w + "period");
            const int starts = integer_arg<int>(starts_arg, w + "starts");
            const auto seed = integer_arg<unsigned long long>(seed_arg, w + "seed");
            auto lock = lock_map(sm, "search");
            check_slope(slope);
            auto ctl = sm.controller(controller, slope);
            analysis::SearchOptions so;
            so.period = period;
            so.starts = starts;
            so.seed = seed;
            std::vector<analysis::FixedPoint> found;
            RunSettings rs;
            rs.progress = progress;
            JobRunner runner(rs);
            runner.run([&](const app::RunContext& ctx) {
              so.stop = ctx.stop;
              so.validate(sm.model.ptr->section_dim());
              app::ScopedProgress p(ctx.progress, starts, "starts");
              so.on_start_done = [&] { p.advance(); };
              found = analysis::search_fixed_points(*sm.map, slope, *ctl, so);
            });
            py::list out;
            for (const auto& fp : found) out.append(wrap(fp, *sm.model.ptr));
            if (runner.interrupted()) runner.raise_interruption("the search was stopped", out);
            return out;
          },
          py::arg("slope"), py::arg("controller") = "passive", py::arg("period") = 1, py::arg("starts") = 200,
          py::arg("seed") = 1, py::arg("progress") = py::none(),
          "The fixed-point search without a guess (seeded multi-start minimisation, each polished by Newton): "
          "the distinct period-k gaits found, most stable first.")
      // The model and the integrator settings: a copy is a map of its own (one per process or thread).
      .def(py::pickle(
          [](const PyStepMap& s) {
            return py::make_tuple(py::cast(s.model), s.iopt.rtol, to_string(s.iopt.kind),
                                  s.iopt.t_max ? py::object(py::float_(*s.iopt.t_max)) : py::object(py::none()));
          },
          [](const py::tuple& t) {
            if (t.size() != 4) throw py::value_error("StepMap: not a pickled saunter.StepMap");
            return new_step_map(t[0].cast<PyModel>(), t[1].cast<double>(), t[2].cast<std::string>(),
                                t[3].cast<std::optional<double>>());
          }))
      .def("__repr__", [](const PyStepMap& s) {
        return "StepMap(" + s.model.ptr->name() + ", integrator=" + to_string(s.iopt.kind) +
               ", rtol=" + format_g(s.iopt.rtol) + ")";
      });
}

}  // namespace saunter::python
