// saunter.Model and saunter.models(): the walker models by name, with parameters from TOML files.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <fstream>

#include "common.hpp"
#include "job_runner.hpp"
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

namespace {

// A model's pickled state: the name and file as given, and the parameter values, so that the copy
// is the same model even where the file is gone or has changed since.
py::tuple model_state(const PyModel& x) {
  return py::make_tuple(x.name, x.params, x.ptr->name(), to_python(x.ptr->parameters_json()));
}

// The model of a pickled state: the built-in one, or one with the pickled values written as a
// parameter file of its own (the only way the library takes parameters), checked against them.
PyModel model_of_state(const py::tuple& t) {
  if (t.size() != 4) throw py::value_error("Model: not a pickled saunter.Model");
  PyModel pm;
  pm.name = t[0].cast<std::string>();
  pm.params = t[1].cast<std::string>();
  const std::string kind = t[2].cast<std::string>();
  const nlohmann::json values = to_json(t[3]);
  try {
    if (pm.params.empty()) {
      pm.ptr = make_model(kind);
    } else {
      ScratchDir dir;
      const std::string file = dir.file("model.toml");
      std::ofstream out(file);
      out << "model = \"" << kind << "\"\n";
      for (const auto& info : model_catalog())
        if (info.name == kind && !info.parameters.empty()) {
          out << "[parameters]\n";  // (the simplest walker has none, and refuses the table)
          for (const auto& p : info.parameters) {
            std::string v = number_text(values.at(p.name).get<double>());
            if (v.find_first_of(".en") == std::string::npos) v += ".0";  // a TOML float, not an integer
            out << p.name << " = " << v << "\n";
          }
        }
      out.close();
      pm.ptr = make_model(kind, std::filesystem::path(file));
    }
  } catch (...) {
    rethrow_as_python({});
  }
  if (pm.ptr->parameters_json() != values)
    throw py::value_error("Model: the pickled parameters do not make model " + kind + " again");
  return pm;
}

bool same_model(const PyModel& a, const PyModel& b) {
  return a.ptr->name() == b.ptr->name() && a.ptr->parameters_json() == b.ptr->parameters_json();
}

}  // namespace

void init_models(py::module_& m) {
  m.def(
      "models", [] { return to_python(app::run_models({}, app::RunContext{}).json()); },
      "The built-in models, what `saunter models --json` prints: a list of {name, description, section, "
      "parameters}, each parameter {name, default, unit, meaning}.");

  py::class_<PyModel>(m, "Model",
                      "A walker model: a built-in one by name (arc-foot, compass-gait, simplest, rimless), "
                      "optionally with parameters from a TOML file (data/models/*.toml; missing keys keep the "
                      "built-in values; without a name, the model the file names; a name given beside a file must be the "
                      "file's model). Immutable; every job and step map accepts it as `model`.")
      .def(py::init([](Shown<std::optional<std::string>> name, Shown<std::optional<std::filesystem::path>> params) {
             const std::optional<std::string> n = optional_text_arg(name, "Model(): name");
             const std::optional<std::string> file = optional_text_arg(params, "Model(): params", true);
             try {
               return make_py_model(n.value_or(""), file.value_or(""));
             } catch (...) {
               rethrow_as_python({{"model", "name"}});
             }
           }),
           py::arg("name") = py::none(), py::arg("params") = py::none())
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
          [](const PyModel& x, Shown<std::string> init, Shown<std::optional<double>> slope) {
            const std::string i = text_arg(init, "Model.start(): init");
            const std::optional<double> k = optional_number_arg(slope, "Model.start(): slope");
            try {
              const app::StartState s = app::resolve_start(i, k, *x.ptr);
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
          [](const PyModel& x, py::handle s, Shown<double> slope) {
            const double k = number_arg(slope, "Model.section_to_state(): slope");
            return to_array(x.ptr->section_to_state(to_state(s, x.ptr->section_dim(), "section"), k));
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
          [](const PyModel& x, py::handle s, Shown<double> slope) -> py::object {
            const double k = number_arg(slope, "Model.invalid_start(): slope");
            const auto why = x.ptr->invalid_start(to_state(s, x.ptr->section_dim(), "section"), k);
            return why ? py::object(py::str(*why)) : py::object(py::none());
          },
          py::arg("section"), py::arg("slope"), "why the section state cannot start a step, or None")
      .def(
          "energy",
          [](const PyModel& x, py::handle s, Shown<double> slope) {
            const double k = number_arg(slope, "Model.energy(): slope");
            return x.ptr->energy(to_state(s, x.ptr->state_dim(), "state"), k);
          },
          py::arg("state"), py::arg("slope"), "total mechanical energy of a full state [J]")
      .def(
          "kinetic_energy",
          [](const PyModel& x, py::handle s) { return x.ptr->kinetic_energy(to_state(s, x.ptr->state_dim(), "state")); },
          py::arg("state"))
      .def(
          "plausible_section_box",
          [](const PyModel& x, Shown<double> slope) {
            const double k = number_arg(slope, "Model.plausible_section_box(): slope");
            const SectionBox b = x.ptr->plausible_section_box(k);
            return py::make_tuple(to_array(b.lo), to_array(b.hi));
          },
          py::arg("slope"), "(lo, hi): where gaits can plausibly be (the fixed-point search's box)")
      .def("__repr__", [](const PyModel& x) {
        return "Model('" + x.ptr->name() + "'" + (x.params.empty() ? "" : ", params='" + x.params + "'") + ")";
      })
      // Equal: the same model with the same parameter values, wherever they were read from.
      .def("__eq__", [](const PyModel& a, py::object b) -> py::object {
        if (!py::isinstance<PyModel>(b)) return py::reinterpret_borrow<py::object>(Py_NotImplemented);
        return py::bool_(same_model(a, b.cast<const PyModel&>()));
      })
      .def("__hash__", [](const PyModel& x) {
        return py::hash(py::make_tuple(x.ptr->name(), x.ptr->parameters_json().dump()));
      })
      .def(py::pickle([](const PyModel& x) { return model_state(x); }, &model_of_state));
}

}  // namespace saunter::python
