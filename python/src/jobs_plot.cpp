// The plot job: the standard figure of a CSV saunter wrote, drawn by gnuplot from a script written
// beside it. Its files are its result, so it writes them whether or not out= is given.
#include <pybind11/stl.h>

#include "jobs.hpp"
#include "saunter/app/plot_job.hpp"

namespace saunter::python {
namespace {

struct PlotCall {
  app::PlotOptions o;
  RunOptions run;
};

}  // namespace

void init_plot_job(py::module_& m) {
  using S = PlotCall;
  auto t = std::make_shared<OptionTable<S>>();
  add_spec_options<S, app::PlotOptions>(*t, app::plot_options_spec(), [](S& s) -> app::PlotOptions& { return s.o; });
  add_run_options(*t, false, false);

  auto def = std::make_shared<JobDef<S, app::PlotResult>>();
  def->function = "plot";
  def->command = "plot";
  def->positional = {"input"};
  def->always_writes = true;
  def->run = [](const S& s, const app::RunContext& ctx) { return app::run_plot(s.o, ctx); };
  def->write = [](const app::PlotResult& r, const std::atomic<bool>* stop) { r.write(stop); };
  def_job(m, def, t,
          "The standard figure of a CSV that saunter wrote (`saunter plot`), drawn with gnuplot, with the gnuplot "
          "script beside it to edit and rerun (docs/plotting.md). Needs gnuplot. Returns a PlotResult: figure, "
          "script, kind.");

  using H = Held<app::PlotResult>;
  ResultClass<app::PlotResult>(m, "PlotResult")
      .def_property_readonly("figure", [](const H& h) { return h.r.figure.string(); })
      .def_property_readonly("script", [](const H& h) { return h.r.script.string(); })
      .def_property_readonly("kind", [](const H& h) { return h.r.kind; })
      .def_property_readonly("format", [](const H& h) { return h.r.format; })
      .def_property_readonly("uses", [](const H& h) { return h.r.uses; }, "other files beside the input it reads")
      .def_property_readonly("note", [](const H& h) { return h.r.note; })
      .def("__repr__", [](const H& h) { return "PlotResult(" + h.r.kind + " -> " + h.r.figure.string() + ")"; });
}

}  // namespace saunter::python
