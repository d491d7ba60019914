#pragma once
// The library objects a Python user holds: a model (with how it was named, so that a job can be
// given it), a controller prototype, and the per-step torque law written in Python.
#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include "common.hpp"
#include "saunter/analysis/fixed_point.hpp"
#include "saunter/control/controller.hpp"
#include "saunter/sim/integrator_options.hpp"

namespace saunter::python {

/// saunter.Model: a built-in model, or one with parameters from a TOML file.
struct PyModel {
  ModelPtr ptr;
  std::string name;    ///< as given ("" when only a parameter file was given)
  std::string params;  ///< TOML file ("" for the built-in parameters)
};

/// A model from a name, a Model, or (with `params`) a parameter file.
PyModel make_py_model(const std::string& name, const std::string& params);

/// saunter.Controller: a prototype that every use clones (controllers keep per-step state).
struct PyController {
  std::shared_ptr<const Controller> prototype;
  ModelPtr model;
  std::string spec;  ///< the spec it was made from ("" for a Python function or a Policy object)
};

/// Whether `c` is a per-step law written in Python (its calls take the GIL).
bool is_python_law(const Controller& c);
/// Marks a per-step law written in Python as run by `owner` (a StepMap; nothing for other
/// controllers): while it calls into Python, law_is_running_for(owner) is true on that thread.
void set_law_owner(Controller& c, const void* owner);
/// Whether this thread is inside a Python law run by `owner` (directly or through other maps'
/// laws): a call on `owner` now would wait for itself forever.
bool law_is_running_for(const void* owner);

/// saunter.FixedPoint: a gait with its Floquet analysis and the names of its coordinates.
struct PyFixedPoint {
  analysis::FixedPoint fp;
  std::vector<std::string> names;
};
py::object wrap(const analysis::FixedPoint& fp, const WalkerModel& model);

/// The multipliers as "0.116262+0.297063j, ..." (what reprs and reports show).
std::string multipliers_text(const std::vector<std::complex<double>>& mu, int digits = 6);

/// The controller `h` stands for on `model`: a spec string ("passive", "energy:k=2", "policy:FILE",
/// ...; docs/control.md) made for `slope` (needed by the slope-dependent specs), a
/// saunter.Controller, a saunter.Policy, or a Python callable f(section, slope[, step]) -> torque.
std::unique_ptr<Controller> make_py_controller(py::handle h, const ModelPtr& model, const IntegratorOptions& iopt,
                                               std::optional<double> slope);

}  // namespace saunter::python
