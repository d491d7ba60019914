// saunter.Model and saunter.models(): the walker models by name, with parameters from TOML files.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "common.hpp"
#include "objects.hpp"
#include "saunter/app/model_spec.hpp"
#include "saunter/app/models_job.hpp"
#include "saunter/app/start_state.hpp"
#include "saunter/io/model_file.hpp"

namespace saunter::python {

PyModel make_py_model(const std::string& name, const std::string& params) {
  app::ModelSpec spec;
  spec.model = name;
  spec.params = params;
  return {spec.make(), name, params};
}

void init_models(py::module_& m) {
  m.def(
      "models", [] { return to_python(app::run_models({}, app::RunContext{}).json()); },
      "The built-in models, what `saunter models --json` prints: a list of {name, description, section, "
      "parameters}, each parameter {name, default, unit, meaning}.");

  py::class_<PyModel>(m, "Model",
                      "A walker model: a built-in one by name (arc-foot, compass-gait, simplest, rimless), "
                      "optionally with parameters from a TOML file (data/models/*.toml; missing keys keep the "
                      "built-in values). Immutable; every job and step map accepts it as `model`.")
      .def(py::init([](const std::string& name, std::optional<std::filesystem::path> params) {
             try {
               return make_py_model(name, params ? params->string() : "");
             } catch (...) {
               rethrow_as_python({{"model", "name"}});
             }
           }),
           py::arg("name") = "arc-foot", py::arg("params") = py::none())
      .def_property_readonly("name", [](const PyModel& x) { return x.ptr->name(); })
      .def_property_readonly("params", [](const PyModel& x) -> py::object {
        return x.params.empty() ? py::object(py::none()) : py::object(py::str(x.params));
      }, "the TOML parameter file, or None")
      .def_property_readonly("state_dim", [](const PyModel& x) { return x.ptr->state_dim(); })
      .def_property_readonly("section_dim", [](const PyModel& x) { return x.ptr->section_dim(); })
      .def_property_readonly("state_names", [](const PyModel& x) { return x.ptr->state_names(); })
      .def_property_readonly("section_names", [](const PyModel& x) { return x.ptr->section_names(); },
                             "names of the section state's coordinates (theta1, dtheta1, dtheta2 for the bipeds)")
      .def_property_readonly("has_actuator", [](const PyModel& x) { return x.ptr->has_actuator(); })
      .def_property_readonly("parameters", [](const PyModel& x) { return to_python(x.ptr->parameters_json()); })
      .def_property_readonly("default_t_max", [](const PyModel& x) { return x.ptr->default_t_max(); })
      .def(
          "start",
          [](const PyModel& x, const std::string& init, std::optional<double> slope) {
            try {
              const app::StartState s = app::resolve_start(init, slope, *x.ptr);
              return py::make_tuple(to_array(s.section), s.slope, s.source);
            } catch (...) {
              rethrow_as_python({});
            }
          },
          py::arg("init") = "default", py::arg("slope") = py::none(),
          "(section state, slope, source) of a start as jobs name it: 'default', 'a' or 'b' (seed Table 3, "
          "with its slope) or 'v1,v2,...' (then slope is required).")
      .def(
          "section_to_state",
          [](const PyModel& x, py::handle s, double slope) {
            return to_array(x.ptr->section_to_state(to_state(s, x.ptr->section_dim(), "section"), slope));
          },
          py::arg("section"), py::arg("slope"), "the full state at the start of a step")
      .def(
          "state_to_section",
          [](const PyModel& x, py::handle s) {
            return to_array(x.ptr->state_to_section(to_state(s, x.ptr->state_dim(), "state")));
          },
          py::arg("state"))
      .def(
          "invalid_start",
          [](const PyModel& x, py::handle s, double slope) -> py::object {
            const auto why = x.ptr->invalid_start(to_state(s, x.ptr->section_dim(), "section"), slope);
            return why ? py::object(py::str(*why)) : py::object(py::none());
          },
          py::arg("section"), py::arg("slope"), "why the section state cannot start a step, or None")
      .def(
          "energy",
          [](const PyModel& x, py::handle s, double slope) {
            return x.ptr->energy(to_state(s, x.ptr->state_dim(), "state"), slope);
          },
          py::arg("state"), py::arg("slope"), "total mechanical energy of a full state [J]")
      .def(
          "kinetic_energy",
          [](const PyModel& x, py::handle s) { return x.ptr->kinetic_energy(to_state(s, x.ptr->state_dim(), "state")); },
          py::arg("state"))
      .def(
          "plausible_section_box",
          [](const PyModel& x, double slope) {
            const SectionBox b = x.ptr->plausible_section_box(slope);
            return py::make_tuple(to_array(b.lo), to_array(b.hi));
          },
          py::arg("slope"), "(lo, hi): where gaits can plausibly be (the fixed-point search's box)")
      .def("__repr__", [](const PyModel& x) {
        return "Model('" + x.ptr->name() + "'" + (x.params.empty() ? "" : ", params='" + x.params + "'") + ")";
      });
}

}  // namespace saunter::python
