// The metastability job: the mean first-passage time on rough terrain (`saunter metastability`),
// by Monte Carlo walks and by the Markov chain, over roughness values and controllers.
#include <pybind11/stl.h>

#include "jobs.hpp"
#include "saunter/app/metastability_job.hpp"

namespace saunter::python {

void init_metastability_job(py::module_& m) {
  struct MetastabilityCall {
    app::MetastabilityOptions o;
    RunOptions run;
  };
  using S = MetastabilityCall;
  auto t = std::make_shared<OptionTable<S>>();
  add_spec_options<S, app::MetastabilityOptions>(*t, app::metastability_options_spec(),
                                                 [](S& s) -> app::MetastabilityOptions& { return s.o; });
  add_run_options(*t, true, true);

  auto def = std::make_shared<JobDef<S, app::MetastabilityResult>>();
  def->function = "metastability";
  def->command = "metastability";
  def->positional = {"model"};
  def->paths = [](S& s, const ScratchDir* scratch) {
    if (scratch) s.o.out = scratch->file("mfpt.csv"), s.o.qsd = scratch->file("mfpt_qsd.csv");
  };
  def->run = [](const S& s, const app::RunContext& ctx) { return app::run_metastability(s.o, ctx); };
  def_job(m, def, t,
          "The mean first-passage time on rough terrain (`saunter metastability`): for each controller and "
          "roughness, Monte Carlo walks from the gait and/or the Markov chain on a meshed section. Returns a "
          "MetastabilityResult: rows (the CSV's columns), qsd (the quasi-stationary distributions).");

  using H = Held<app::MetastabilityResult>;
  ResultClass<app::MetastabilityResult>(m, "MetastabilityResult")
      .def_property_readonly("model", [](const H& h) { return h.r.model->name(); })
      .def_property_readonly("slope", [](const H& h) { return h.r.slope; })
      .def_property_readonly("rows", [](const H& h) { return table_of(h.r.table()); },
                             "one row per controller, roughness and method, the CSV's columns")
      .def_property_readonly("qsd", [](const H& h) { return table_of(h.r.qsd_table()); },
                             "the quasi-stationary distribution of each chain over its cells (the qsd CSV)")
      .def("__repr__", [](const H& h) {
        return "MetastabilityResult(" + h.r.model->name() + ", " + std::to_string(h.r.rows.size()) + " rows)";
      });
}

}  // namespace saunter::python
