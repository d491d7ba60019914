// saunter.design_map (`saunter design-map`): PD, fold and torus curves over slope and a parameter.
#include <pybind11/stl.h>

#include "jobs.hpp"
#include "saunter/app/design_map_job.hpp"

namespace saunter::python {
namespace {

struct DesignMapCall {
  app::DesignMapOptions o;
  RunOptions run;
};

}  // namespace

void init_design_map_job(py::module_& m) {
  using S = DesignMapCall;
  auto t = std::make_shared<OptionTable<S>>();
  add_spec_options<S, app::DesignMapOptions>(*t, app::design_map_options_spec(),
                                             [](S& s) -> app::DesignMapOptions& { return s.o; });
  add_run_options(*t, true, false);

  auto def = std::make_shared<JobDef<S, app::DesignMapResult>>();
  def->function = "design_map";
  def->command = "design-map";
  def->positional = {"model"};
  def->paths = [](S& s, const ScratchDir* scratch) {
    if (!scratch) return;
    s.o.out = scratch->file("curves.csv");
    s.o.codim2 = scratch->file("codim2.csv");
    s.o.chart = scratch->file("stability_chart.csv");
  };
  def->run = [](const S& s, const app::RunContext& ctx) { return app::run_design_map(s.o, ctx); };
  def_job(m, def, t,
          "Period-doubling, fold and torus curves of a passive gait over the slope and a model parameter (or a "
          "relation such as 'r,l2:-1,l1:-1'), with their codimension-two points (`saunter design-map`). Returns a "
          "DesignMapResult: points (the curves CSV's columns), codim2 (the codim-2 CSV's columns), curves.");

  using H = Held<app::DesignMapResult>;
  ResultClass<app::DesignMapResult>(m, "DesignMapResult")
      .def_property_readonly("model", [](const H& h) { return h.r.model->name(); })
      .def_property_readonly("parameter", [](const H& h) { return h.r.analysis.curve.direction.str(); })
      .def_property_readonly("points", [](const H& h) { return table_of(h.r.curves_table()); },
                             "every curve point, the curves CSV's columns")
      .def_property_readonly("codim2", [](const H& h) { return table_of(h.r.codim2_table()); },
                             "the codimension-two points, the codim-2 CSV's columns")
      .def_property_readonly("chart", [](const H& h) { return table_of(h.r.chart_table()); },
                             "the stability chart, the chart CSV's columns")
      .def_property_readonly("curves", [](const H& h) { return to_python(h.r.json()["curves"]); },
                             "per curve: id, type, period, points, end_first, end_last, first, last")
      .def("__repr__", [](const H& h) {
        return "DesignMapResult(" + h.r.model->name() + ", " + std::to_string(h.r.map.curves.size()) + " curve(s), " +
               std::to_string(h.r.map.codim2.size()) + " codim-2 point(s))";
      });
}

}  // namespace saunter::python
