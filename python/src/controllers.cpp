// saunter.Controller (the CLI's controller specs, and a Python function as a per-step torque law)
// and saunter.Policy (policy files: load, evaluate).
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <pybind11/stl.h>

#include "common.hpp"
#include "objects.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/control/policy_controller.hpp"
#include "saunter/control/policy_network.hpp"

namespace saunter::python {
namespace {

// The owners (StepMaps) of the Python laws this thread is calling into, innermost last.
thread_local std::vector<const void*> running_law_owners;

// A Python function held where the GIL may not be: clones of a controller are made and dropped on
// worker threads, and a py::object's reference count may only change under the GIL.
class PyFunction {
 public:
  explicit PyFunction(py::object f) : f_(std::move(f)) {}
  ~PyFunction() {
    py::gil_scoped_acquire gil;
    f_ = py::object();
  }
  const py::object& get() const { return f_; }

 private:
  py::object f_;
};

/// A per-step torque law in Python: at each heel strike u = f(section, slope[, step]), held over
/// the step (like a policy). Every call takes the GIL, so it serialises a parallel job's workers and
/// costs a Python call per step (docs/python.md measures it).
class PyStepLaw final : public Controller {
 public:
  PyStepLaw(std::shared_ptr<PyFunction> f, bool with_step, std::string label)
      : f_(std::move(f)), with_step_(with_step), label_(std::move(label)) {}

  std::string name() const override { return label_; }
  void begin_step(const StepContext& c) override { u_ = call(c.section, c.slope, c.step_index); }
  double torque(double, const StateVector&, double) const override { return u_; }
  void torque_gradient(double, const StateVector& x, double, StateVector& du_dx, double& du_dslope) const override {
    du_dx.setZero(x.size());  // held over the step: no dependence on the state inside it
    du_dslope = 0.0;
  }
  // Central differences of f, so that step-map Jacobians (fixed points, Floquet multipliers) see the
  // law's dependence on the step start; 2 (d + 1) more Python calls per Jacobian.
  bool step_torque_gradient(const StepContext& c, StateVector& du_ds, double& du_dslope) const override {
    const Eigen::Index d = c.section.size();
    du_ds.resize(d);
    StateVector s = c.section;
    for (Eigen::Index i = 0; i < d; ++i) {
      const double h = 1e-6 * std::max(1.0, std::abs(s[i]));
      const double keep = s[i];
      s[i] = keep + h;
      const double up = call(s, c.slope, c.step_index);
      s[i] = keep - h;
      const double down = call(s, c.slope, c.step_index);
      s[i] = keep;
      du_ds[i] = (up - down) / (2 * h);
    }
    const double h = 1e-6 * std::max(1.0, std::abs(c.slope));
    du_dslope = (call(s, c.slope + h, c.step_index) - call(s, c.slope - h, c.step_index)) / (2 * h);
    return true;
  }
  nlohmann::json describe() const override { return {{"type", "python"}, {"label", label_}}; }
  std::unique_ptr<Controller> clone() const override { return std::make_unique<PyStepLaw>(*this); }
  void set_owner(const void* owner) { owner_ = owner; }

 private:
  double call(const StateVector& s, double slope, long step) const {
    py::gil_scoped_acquire gil;
    running_law_owners.push_back(owner_);
    struct Pop {
      ~Pop() { running_law_owners.pop_back(); }
    } pop;
    try {
      py::object r = with_step_ ? f_->get()(to_array(s), slope, step) : f_->get()(to_array(s), slope);
      return r.cast<double>();
    } catch (py::error_already_set& e) {
      throw PythonCallbackError{std::make_shared<py::error_already_set>(std::move(e))};
    } catch (const py::cast_error&) {
      PyErr_SetString(PyExc_TypeError, "the torque law must return a number");
      throw PythonCallbackError{std::make_shared<py::error_already_set>()};
    }
  }

  std::shared_ptr<PyFunction> f_;
  bool with_step_;
  std::string label_;
  double u_ = 0.0;
  const void* owner_ = nullptr;  // the StepMap running this law (null: none)
};

// Whether f takes a third positional argument (the step index).
bool takes_step(const py::object& f) {
  try {
    py::object sig = py::module_::import("inspect").attr("signature")(f);
    int positional = 0;
    bool varargs = false;
    for (auto p : sig.attr("parameters").attr("values")()) {
      const std::string kind = py::str(p.attr("kind").attr("name")).cast<std::string>();
      if (kind == "VAR_POSITIONAL") varargs = true;
      else if (kind == "POSITIONAL_ONLY" || kind == "POSITIONAL_OR_KEYWORD") ++positional;
    }
    return varargs || positional >= 3;
  } catch (py::error_already_set&) {
    return false;  // builtins without a signature: called with (section, slope)
  }
}

std::string label_of(const py::object& f) {
  std::string n = py::hasattr(f, "__name__") ? py::str(f.attr("__name__")).cast<std::string>() : "callable";
  return "python:" + n;
}

}  // namespace

bool is_python_law(const Controller& c) { return dynamic_cast<const PyStepLaw*>(&c) != nullptr; }

void set_law_owner(Controller& c, const void* owner) {
  if (auto* law = dynamic_cast<PyStepLaw*>(&c)) law->set_owner(owner);
}

bool law_is_running_for(const void* owner) {
  return std::find(running_law_owners.begin(), running_law_owners.end(), owner) != running_law_owners.end();
}

std::unique_ptr<Controller> make_py_controller(py::handle h, const ModelPtr& model, const IntegratorOptions& iopt,
                                               std::optional<double> slope) {
  if (py::isinstance<PyController>(h)) {
    const auto& c = h.cast<const PyController&>();
    if (c.model->name() != model->name())
      throw std::invalid_argument("controller: made for model " + c.model->name() + ", not " + model->name());
    return c.prototype->clone();
  }
  if (py::isinstance<py::str>(h) || py::hasattr(h, "__fspath__")) {
    const std::string spec = py::str(h).cast<std::string>();
    py::gil_scoped_release nogil;  // energy-best tunes a gain: seconds of work
    return analysis::make_closed_loop(spec, model, iopt, slope);
  }
  if (py::hasattr(h, "_policy_network")) {  // saunter.Policy
    std::shared_ptr<const PolicyNetwork> net = h.attr("_policy_network").cast<std::shared_ptr<PolicyNetwork>>();
    if (net->model != model->name())
      throw std::invalid_argument("controller: the policy is for model '" + net->model + "', not '" + model->name() + "'");
    return std::make_unique<PolicyController>(net, model->section_names(), "policy");
  }
  if (PyCallable_Check(h.ptr())) {
    if (!model->has_actuator())
      throw std::invalid_argument("controller: model " + model->name() + " has no hip actuator; only passive is allowed");
    py::object f = py::reinterpret_borrow<py::object>(h);
    return std::make_unique<PyStepLaw>(std::make_shared<PyFunction>(f), takes_step(f), label_of(f));
  }
  throw std::invalid_argument("controller: expected a spec string (" + std::string(analysis::controller_forms()) +
                              "), a saunter.Controller, a saunter.Policy or a function f(section, slope) -> torque");
}

namespace {

// The torque of one observation (section state, slope), as the controller computes it.
double one_torque(const PolicyNetwork& p, const StateVector& s, double slope) {
  // A network maps NaN to NaN: a torque no one can use.
  if (!s.allFinite()) throw py::value_error("section: must be finite (it has NaN or inf)");
  if (!std::isfinite(slope)) throw py::value_error("slope: must be finite, got " + std::to_string(slope));
  Eigen::VectorXd x(s.size() + 1);
  x.head(s.size()) = s;
  x[s.size()] = slope;
  return p.clamp_torque(p.evaluate(x));
}

// Policy(section, slope): one torque for one state; N torques for an N x d array of states (with
// one slope or N), each what the one-state call gives.
py::object policy_torque(const PolicyNetwork& p, py::handle section, py::handle slope) {
  const int d = static_cast<int>(p.inputs.size()) - 1;
  const RealArray a = real_array(section, "section");
  const RealArray k = real_array(slope, "slope");
  if (!k || k.ndim() > 1)
    throw py::type_error("slope: expected a number or a 1-D array of slopes, got " +
                         py::str(py::type::of(slope).attr("__name__")).cast<std::string>());
  if (!a || a.ndim() != 2) {
    if (k.ndim() != 0)
      throw py::value_error("slope: one state takes one slope (pass an N x " + std::to_string(d) +
                            " array of states for N slopes)");
    return py::float_(one_torque(p, to_state(section, d, "section"), *k.data()));
  }
  if (a.shape(1) != d)
    throw py::value_error("section: expected an N x " + std::to_string(d) + " array, got N x " +
                          std::to_string(a.shape(1)));
  const py::ssize_t n = a.shape(0);
  if (k.ndim() == 1 && k.shape(0) != n)
    throw py::value_error("slope: " + std::to_string(k.shape(0)) + " slopes for " + std::to_string(n) + " states");
  py::array_t<double> out(n);
  auto w = out.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < n; ++i) {
    StateVector s(d);
    for (int j = 0; j < d; ++j) s[j] = a.data()[i * d + j];
    w(i) = one_torque(p, s, k.data()[k.ndim() ? i : 0]);
  }
  return out;
}

}  // namespace

void init_controllers(py::module_& m) {
  py::class_<PyController>(m, "Controller",
                           "A closed loop for a model: a spec as the CLI's --controller takes it (passive, torque:U, "
                           "energy:k=K,eref=E, energy:k=K,ref=SLOPE, energy-best, linear:FILE, policy:FILE; "
                           "docs/control.md), a saunter.Policy, or a Python function f(section, slope) or "
                           "f(section, slope, step) returning the hip torque [N m] held over the coming step. "
                           "Slope-dependent specs (energy-best, energy:k=K without ref) are made for `slope`. "
                           "A Python function costs a call per step under the GIL: see docs/python.md for how much.")
      .def(py::init([](py::object spec, py::object model, Shown<std::optional<double>> slope_arg,
                       Shown<double> rtol_arg, Shown<std::string> integrator_arg) {
             const std::string w = "Controller(): ";
             const std::optional<double> slope = optional_number_arg(slope_arg, w + "slope");
             const double rtol = number_arg(rtol_arg, w + "rtol");
             const std::string integrator = text_arg(integrator_arg, w + "integrator");
             if (!py::isinstance<PyModel>(model) && !py::isinstance<py::str>(model))
               throw py::type_error(w + "model must be a model name or a saunter.Model, got " +
                                    py::str(py::type::of(model).attr("__name__")).cast<std::string>());
             const PyModel pm = py::isinstance<PyModel>(model) ? model.cast<PyModel>()
                                                               : make_py_model(model.cast<std::string>(), "");
             IntegratorOptions iopt;
             iopt.kind = parse_integrator_kind(integrator);
             iopt.rtol = rtol;
             iopt.validate();
             PyController c;
             c.model = pm.ptr;
             c.prototype = make_py_controller(spec, pm.ptr, iopt, slope);
             if (py::isinstance<py::str>(spec)) c.spec = spec.cast<std::string>();
             else if (py::isinstance<PyController>(spec)) c.spec = spec.cast<const PyController&>().spec;
             else if (py::hasattr(spec, "_policy_network") && py::hasattr(spec, "path") && !spec.attr("path").is_none())
               c.spec = "policy:" + py::str(spec.attr("path")).cast<std::string>();
             return c;
           }),
           py::arg("spec"), py::arg("model") = "arc-foot", py::arg("slope") = py::none(), py::arg("rtol") = 1e-10,
           py::arg("integrator") = "fast")
      .def_property_readonly("name", [](const PyController& c) { return c.prototype->name(); })
      .def_property_readonly("passive", [](const PyController& c) { return c.prototype->is_passive(); })
      .def("describe", [](const PyController& c) { return to_python(c.prototype->describe()); },
           "the controller's parameters (as in meta.json)")
      .def(
          "step_torque",
          [](const PyController& c, py::handle section, Shown<double> slope_arg, Shown<long> step_arg) {
            const double slope = number_arg(slope_arg, "Controller.step_torque(): slope");
            const long step = integer_arg<long>(step_arg, "Controller.step_torque(): step");
            const StateVector s = to_state(section, c.model->section_dim(), "section");
            const StateVector x = c.model->section_to_state(s, slope);
            auto ctl = c.prototype->clone();
            ctl->begin_step({s, x, slope, step});
            return ctl->torque(0.0, x, slope);
          },
          py::arg("section"), py::arg("slope"), py::arg("step") = 0,
          "the hip torque at the start of a step from this section state [N m]")
      .def("__repr__", [](const PyController& c) { return "Controller('" + c.prototype->name() + "')"; });

  py::class_<PolicyNetwork, std::shared_ptr<PolicyNetwork>>(m, "_PolicyNetwork");

  m.def(
      "_load_policy",
      [](const std::string& path) {
        auto p = std::make_shared<PolicyNetwork>(PolicyNetwork::load(path));
        return p;
      },
      py::arg("path"));
  m.def("_policy_info", [](const PolicyNetwork& p) {
    py::dict d;
    d["model"] = p.model;
    d["inputs"] = p.inputs;
    d["u_max"] = p.u_max;
    d["layers"] = p.layers.size();
    d["training"] = to_python(p.training);
    return d;
  });
  m.def("_policy_json", [](const PolicyNetwork& p) { return to_python(p.to_json()); });
  m.def("_policy_save", [](const PolicyNetwork& p, const std::string& path) { p.save(path); });
  m.def("_policy_from_json", [](py::handle j) {
    try {
      return std::make_shared<PolicyNetwork>(PolicyNetwork::from_json(to_json(j), "policy"));
    } catch (...) {
      rethrow_as_python({});
    }
  });
  m.def("_policy_torque", &policy_torque, py::arg("policy"), py::arg("section"), py::arg("slope"));
}

}  // namespace saunter::python
