// The jobs about gaits: simulate, fixed_point, continuation (`saunter continue`), bifurcation, compare.
#include <pybind11/stl.h>

#include "jobs.hpp"
#include "saunter/app/bifurcation_job.hpp"
#include "saunter/app/compare_job.hpp"
#include "saunter/app/continue_job.hpp"
#include "saunter/app/fixed_point_job.hpp"
#include "saunter/app/simulate_job.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/output_path.hpp"

namespace saunter::python {
namespace {

// ---- simulate ---------------------------------------------------------------------------------

struct SimulateCall {
  app::SimulateOptions o;
  RunOptions run;
  bool trajectory = false;  // trajectory=True: record one (its file beside out)
};

void init_simulate(py::module_& m) {
  using S = SimulateCall;
  auto t = std::make_shared<OptionTable<S>>();
  add_spec_options<S, app::SimulateOptions>(*t, app::simulate_options_spec(), [](S& s) -> app::SimulateOptions& { return s.o; });
  // trajectory=True: a file beside out (the CLI always names it).
  t->replace_custom(
      "trajectory",
      [](S& s, py::handle h) {
        if (h.is_none()) return;
        if (py::isinstance<py::bool_>(h)) s.trajectory = h.cast<bool>();
        else s.o.trajectory = Convert<std::string>::from(h, "trajectory");
      },
      [](const S&) { return py::bool_(false); },
      "record the trajectory sampled every dt: True, or the path of its CSV (True: <out stem>_trajectory.csv)");
  t->annotate("trajectory", "bool | _Path");
  add_run_options(*t, false, false);

  auto def = std::make_shared<JobDef<S, app::SimulateResult>>();
  def->function = "simulate";
  def->command = "simulate";
  def->positional = {"model"};
  def->paths = [](S& s, const ScratchDir* scratch) {
    const bool traj = s.trajectory || !s.o.trajectory.empty();
    if (scratch) {
      s.o.out = scratch->file("steps.csv");
      if (traj) s.o.trajectory = scratch->file("trajectory.csv");
    } else if (s.trajectory && s.o.trajectory.empty()) {
      s.o.trajectory = sibling_path(s.o.out, "_trajectory.csv").string();
    }
  };
  def->run = [](const S& s, const app::RunContext& ctx) { return app::run_simulate(s.o, ctx); };
  def_job(m, def, t,
          "Walk a model for N steps from a start (`saunter simulate`). Returns a SimulateResult: steps (a table "
          "like the per-step CSV, the start first), summary, trajectory (if asked for), final_section.");

  using H = Held<app::SimulateResult>;
  ResultClass<app::SimulateResult>(m, "SimulateResult")
      .def_property_readonly("model", [](const H& h) { return h.r.model->name(); })
      .def_property_readonly("slope", [](const H& h) { return h.r.start.slope; })
      .def_property_readonly("controller", [](const H& h) { return h.r.controller; })
      .def_property_readonly("start", [](const H& h) { return to_array(h.r.start.section); })
      .def_property_readonly("start_source", [](const H& h) { return h.r.start.source; })
      .def_property_readonly("final_section", [](const H& h) { return to_array(h.r.last_section()); })
      .def_property_readonly("steps", [](const H& h) { return table_of(h.r.steps_table()); },
                             "one row per step (the start as step 0), the per-step CSV's columns")
      .def_property_readonly("summary", [](const H& h) {
        py::dict d(to_python(h.r.json()));
        d.attr("pop")("out");
        return d;
      }, "steps_walked, status, fall_reason, fall_step, converged_at, mean_step_period, ...")
      .def_property_readonly("trajectory", [](const H& h) -> py::object {
        if (h.r.trajectory.t.empty()) return py::none();
        return table_of(h.r.trajectory_table());
      }, "the full state sampled every dt (the trajectory CSV's columns), or None")
      .def("__repr__", [](const H& h) {
        const auto& s = h.r.summary;
        return "SimulateResult(" + h.r.model->name() + ", slope " + format_g(h.r.start.slope) + ", " +
               h.r.controller + ": " +
               (s.fell ? "fell at step " + std::to_string(s.fall_step) + " (" + std::string(to_string(s.fall_reason)) + ")"
                       : "walked " + std::to_string(s.steps_walked) + " steps") +
               ")";
      });
}

// ---- fixed-point ------------------------------------------------------------------------------

struct FixedPointCall {
  app::FixedPointOptions o;
  RunOptions run;
};

void init_fixed_point(py::module_& m) {
  using S = FixedPointCall;
  auto t = std::make_shared<OptionTable<S>>();
  add_spec_options<S, app::FixedPointOptions>(*t, app::fixed_point_options_spec(),
                                              [](S& s) -> app::FixedPointOptions& { return s.o; });
  add_run_options(*t, false, false);

  auto def = std::make_shared<JobDef<S, app::FixedPointResult>>();
  def->function = "fixed_point";
  def->command = "fixed-point";
  def->positional = {"model"};
  def->paths = [](S& s, const ScratchDir* scratch) {
    if (scratch) s.o.out = scratch->file("fixed_points.csv");
  };
  def->run = [](const S& s, const app::RunContext& ctx) { return app::run_fixed_point(s.o, ctx); };
  def_job(m, def, t,
          "Period-k gaits at one slope with their Floquet multipliers (`saunter fixed-point`): Newton from `guess`, "
          "or a seeded search without one. Returns a FixedPointResult, a sequence of saunter.FixedPoint (most "
          "stable first); print() it for the CLI's report.");

  using H = Held<app::FixedPointResult>;
  const auto points = [](const H& h) {
    py::list l;
    for (const auto& fp : h.r.fixed_points) l.append(wrap(fp, *h.r.model));
    return l;
  };
  ResultClass<app::FixedPointResult>(m, "FixedPointResult")
      .def_property_readonly("model", [](const H& h) { return h.r.model->name(); })
      .def_property_readonly("slope", [](const H& h) { return h.r.options.slope; })
      .def_property_readonly("controller", [](const H& h) { return h.r.controller; })
      .def_property_readonly("from_guess", [](const H& h) { return h.r.from_guess; })
      .def_property_readonly("fixed_points", points, "the gaits found (saunter.FixedPoint), most stable first")
      .def_property_readonly("gait", [](const H& h) -> py::object {
        for (const auto& fp : h.r.fixed_points)
          if (fp.converged()) return wrap(fp, *h.r.model);
        return py::none();
      }, "the first converged gait (the most stable one a search found), or None")
      .def_property_readonly("starts_done", [](const H& h) { return h.r.starts_done; })
      .def_property_readonly("table", [](const H& h) { return table_of(h.r.table()); },
                             "the CSV's columns: one row per orbit point of each gait")
      .def("__len__", [](const H& h) { return h.r.fixed_points.size(); })
      .def("__getitem__", [points](const H& h, py::object i) { return py::object(points(h)[i]); })
      .def("__iter__", [points](const H& h) { return py::iter(points(h)); })
      .def("__repr__", [](const H& h) {
        std::string s = "FixedPointResult(model " + h.r.model->name() + ", slope " + format_g(h.r.options.slope) +
                        ", period " + std::to_string(h.r.options.period) + ", controller " + h.r.controller + ", " +
                        std::to_string(h.r.fixed_points.size()) + " gait(s)";
        if (h.r.stopped) s += ", stopped after " + std::to_string(h.r.starts_done) + " starts";
        s += ")";
        const auto names = h.r.model->section_names();
        for (std::size_t i = 0; i < h.r.fixed_points.size(); ++i) {
          const auto& fp = h.r.fixed_points[i];
          s += "\n  #" + std::to_string(i + 1) + " " + to_string(fp.status) + ":";
          for (std::size_t k = 0; k < names.size() && static_cast<Eigen::Index>(k) < fp.state.size(); ++k)
            s += " " + names[k] + "=" + format_g(fp.state[static_cast<Eigen::Index>(k)], 12);
          if (fp.converged())
            s += "\n     gait period " + format_g(fp.gait_period) + " s, " + (fp.floquet.stable ? "stable" : "unstable") +
                 ", spectral radius " + format_g(fp.floquet.spectral_radius, 8) + "\n     multipliers " +
                 multipliers_text(fp.floquet.multipliers);
          if (!fp.message.empty()) s += " (" + fp.message + ")";
        }
        return s;
      });
}

// ---- continue ---------------------------------------------------------------------------------

struct ContinueCall {
  app::ContinueOptions o;
  RunOptions run;
};

void init_continue(py::module_& m) {
  using S = ContinueCall;
  auto t = std::make_shared<OptionTable<S>>();
  add_spec_options<S, app::ContinueOptions>(*t, app::continue_options_spec(),
                                            [](S& s) -> app::ContinueOptions& { return s.o; });
  add_run_options(*t, false, false);

  auto def = std::make_shared<JobDef<S, app::ContinueResult>>();
  def->function = "continuation";
  def->command = "continue";
  def->positional = {"model"};
  def->paths = [](S& s, const ScratchDir* scratch) {
    if (!scratch) return;
    s.o.out = scratch->file("branches.csv");
    s.o.special = scratch->file("special_points.csv");
  };
  def->run = [](const S& s, const app::RunContext& ctx) { return app::run_continue(s.o, ctx); };
  def_job(m, def, t,
          "Pseudo-arclength continuation of a gait in slope with its period doublings, folds, tori and the end of "
          "walking, switching branches up the cascade (`saunter continue`). Returns a ContinueResult: points (all "
          "branches, the branches CSV's columns), branches, special_points, cascade, feigenbaum_ratios.");

  using H = Held<app::ContinueResult>;
  ResultClass<app::ContinueResult>(m, "ContinueResult")
      .def_property_readonly("model", [](const H& h) { return h.r.model->name(); })
      .def_property_readonly("controller", [](const H& h) { return h.r.controller; })
      .def_property_readonly("start_slope", [](const H& h) { return h.r.start_slope; })
      .def_property_readonly("start_source", [](const H& h) { return h.r.start_source; })
      .def_property_readonly("cascade", [](const H& h) { return to_array(h.r.result.cascade); },
                             "slopes of the successive period doublings found by switching branches")
      .def_property_readonly("feigenbaum_ratios", [](const H& h) { return to_array(h.r.result.feigenbaum_ratios); })
      .def_property_readonly("points", [](const H& h) { return table_of(h.r.branches_table());
      }, "every branch point, the branches CSV's columns")
      .def_property_readonly("branches", [](const H& h) {
        py::list l;
        const int d = h.r.model->section_dim();
        for (const auto& b : h.r.result.branches) {
          std::vector<double> slope, gp, rho;
          std::vector<bool> stable;
          std::vector<StateVector> st;
          py::array_t<std::complex<double>> mu({static_cast<py::ssize_t>(b.points.size()), static_cast<py::ssize_t>(d)});
          auto w = mu.mutable_unchecked<2>();
          for (std::size_t i = 0; i < b.points.size(); ++i) {
            const auto& p = b.points[i];
            slope.push_back(p.slope);
            gp.push_back(p.gait_period);
            rho.push_back(p.floquet.spectral_radius);
            stable.push_back(p.floquet.stable);
            st.push_back(p.state);
            for (int k = 0; k < d; ++k)
              w(static_cast<py::ssize_t>(i), k) = k < static_cast<int>(p.floquet.multipliers.size())
                                                      ? p.floquet.multipliers[static_cast<std::size_t>(k)]
                                                      : std::complex<double>(NAN, NAN);
          }
          py::dict x;
          x["id"] = b.id;
          x["period"] = b.period;
          x["parent"] = b.parent;
          x["end"] = b.end;
          x["slope"] = to_array(slope);
          x["state"] = to_array(st, d);
          x["gait_period"] = to_array(gp);
          x["spectral_radius"] = to_array(rho);
          x["stable"] = to_array_of(stable);
          x["multipliers"] = mu;
          l.append(py::module_::import("types").attr("SimpleNamespace")(**x));
        }
        return l;
      }, "one namespace per branch: id, period, parent, end, and per point slope, state, gait_period, "
         "spectral_radius, stable, multipliers")
      .def_property_readonly("special_points", [](const H& h) { return table_of(h.r.special_table());
      }, "period doublings, folds, tori, falls and boundaries, the special points CSV's columns")
      .def("__repr__", [](const H& h) {
        std::size_t n = 0;
        for (const auto& b : h.r.result.branches) n += b.points.size();
        return "ContinueResult(" + h.r.model->name() + ", " + std::to_string(h.r.result.branches.size()) +
               " branch(es), " + std::to_string(n) + " points, " + std::to_string(h.r.result.special.size()) +
               " special points)";
      });
}

// ---- bifurcation ------------------------------------------------------------------------------

struct BifurcationCall {
  app::BifurcationOptions o;
  RunOptions run;
};

void init_bifurcation(py::module_& m) {
  using S = BifurcationCall;
  auto t = std::make_shared<OptionTable<S>>();
  add_spec_options<S, app::BifurcationOptions>(*t, app::bifurcation_options_spec(),
                                               [](S& s) -> app::BifurcationOptions& { return s.o; });
  add_run_options(*t, true, true);

  auto def = std::make_shared<JobDef<S, app::BifurcationResult>>();
  def->function = "bifurcation";
  def->command = "bifurcation";
  def->positional = {"model"};
  def->paths = [](S& s, const ScratchDir* scratch) {
    if (!scratch) return;
    s.o.out = scratch->file("orbit.csv");
    s.o.summary.clear();  // the summary table is there anyway
  };
  def->run = [](const S& s, const app::RunContext& ctx) { return app::run_bifurcation(s.o, ctx); };
  def_job(m, def, t,
          "The final-state (orbit) diagram over slope with the largest Lyapunov exponent (`saunter bifurcation`). "
          "Returns a BifurcationResult: points (the orbit CSV's columns), summary (the summary CSV's, one row per "
          "slope, with its regime).");

  using H = Held<app::BifurcationResult>;
  ResultClass<app::BifurcationResult>(m, "BifurcationResult")
      .def_property_readonly("model", [](const H& h) { return h.r.model->name(); })
      .def_property_readonly("controller", [](const H& h) { return h.r.controller; })
      .def_property_readonly("start", [](const H& h) { return to_array(h.r.start.section); })
      .def_property_readonly("points", [](const H& h) {
        return table_of(app::orbit_points_table(*h.r.model, h.r.orbits));
      }, "one row per recorded step (and one per fall), the orbit CSV's columns")
      .def_property_readonly("summary", [](const H& h) {
        app::ResultTable t = app::orbit_summary_table(h.r.orbits);
        // Python's own column beyond the CSV's (the checkpoint keeps it too).
        std::vector<double> benettin;
        for (const auto& o : h.r.orbits.slopes)
          if (o) benettin.push_back(o->lyapunov_benettin);
        t.add("lyapunov_benettin", std::move(benettin));
        return table_of(t);
      }, "one row per slope: the summary CSV's columns (NaN where a value does not apply; settled False where "
         "the walk fell before the record), then lyapunov_benettin")
      .def_property_readonly("gaits", [](const H& h) -> py::object {
        const auto& g = h.r.orbits.gaits;
        std::vector<double> slope, rho;
        std::vector<std::string> status;
        std::vector<StateVector> st;
        for (std::size_t i = 0; i < g.size(); ++i) {
          slope.push_back(h.r.diagram.slope(static_cast<long>(i)));
          status.push_back(analysis::to_string(g[i].status));
          rho.push_back(g[i].spectral_radius);
          st.push_back(g[i].found() ? g[i].state : StateVector());
        }
        Columns c;
        c.add("slope", slope);
        c.add("gait", status);
        c.add_states(h.r.model->section_names(), st);
        c.add("spectral_radius", rho);
        return c.table();
      }, "the period-1 gait at each grid slope as continued over the grid ('' where not looked up)")
      .def_property_readonly("slopes_done", [](const H& h) { return h.r.orbits.finished(); })
      .def("__repr__", [](const H& h) {
        return "BifurcationResult(" + h.r.model->name() + ", " + std::to_string(h.r.orbits.finished()) + " of " +
               std::to_string(h.r.orbits.slopes.size()) + " slopes, controller " + h.r.controller + ")";
      });
}

// ---- compare ----------------------------------------------------------------------------------

struct CompareCall {
  app::CompareOptions o;
  RunOptions run;
};

void init_compare(py::module_& m) {
  using S = CompareCall;
  auto t = std::make_shared<OptionTable<S>>();
  add_spec_options<S, app::CompareOptions>(*t, app::compare_options_spec(), [](S& s) -> app::CompareOptions& { return s.o; });
  add_run_options(*t, true, true);

  auto def = std::make_shared<JobDef<S, app::CompareResult>>();
  def->function = "compare";
  def->command = "compare";
  def->positional = {"model"};
  def->paths = [](S& s, const ScratchDir* scratch) {
    if (scratch) s.o.out = scratch->file("compare.csv");
  };
  def->run = [](const S& s, const app::RunContext& ctx) { return app::run_compare(s.o, ctx); };
  def_job(m, def, t,
          "Closed loops side by side over slopes (`saunter compare`): gait, stability, basin share, convergence "
          "from Table 3 a and b, effort. Returns a CompareResult: rows (the CSV's columns), stable_intervals.");

  using H = Held<app::CompareResult>;
  ResultClass<app::CompareResult>(m, "CompareResult")
      .def_property_readonly("model", [](const H& h) { return h.r.model->name(); })
      .def_property_readonly("rows", [](const H& h) {
        return table_of(h.r.table());
      }, "one row per controller and slope, the CSV's columns")
      .def_property_readonly("stable_intervals", [](const H& h) {
        py::dict d;
        for (const auto& [k, v] : h.r.stable_intervals()) d[py::str(k)] = py::make_tuple(v.first, v.second);
        return d;
      }, "controller -> (lowest, highest) grid slope assessed stable")
      .def("__repr__", [](const H& h) {
        return "CompareResult(" + h.r.model->name() + ", " + std::to_string(h.r.rows.size()) + " rows)";
      });
}

}  // namespace

void init_gait_jobs(py::module_& m) {
  init_simulate(m);
  init_fixed_point(m);
  init_continue(m);
  init_bifurcation(m);
  init_compare(m);
}

}  // namespace saunter::python
