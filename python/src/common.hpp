#pragma once
// What the files of the extension share: conversions between the library's types and Python's,
// the error mapping, and the declarations of each file's part of the module.
#include <complex>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "saunter/model/walker_model.hpp"

namespace saunter::python {

namespace py = pybind11;

// ---- conversions (convert.cpp) -------------------------------------------------------------------

py::array_t<double> to_array(const StateVector& v);
py::array_t<double> to_array(const StateMatrix& m);
py::array_t<double> to_array(const std::vector<double>& v);
/// `rows` states of `dim` entries as a rows x dim array (dim given, so that no rows is 0 x dim).
py::array_t<double> to_array(const std::vector<StateVector>& rows, int dim);
py::array_t<std::complex<double>> to_array(const std::vector<std::complex<double>>& v);
template <class T>
py::array_t<T> to_array_of(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  auto w = a.template mutable_unchecked<1>();
  for (std::size_t i = 0; i < v.size(); ++i) w(static_cast<py::ssize_t>(i)) = v[i];
  return a;
}

/// A 1-D sequence of `dim` finite or non-finite numbers as a state; ValueError naming `what` if it
/// is not one (wrong length, not numbers).
StateVector to_state(py::handle h, int dim, const std::string& what);
/// A dim x dim matrix (nested sequences or a 2-D array).
StateMatrix to_matrix(py::handle h, const std::string& what);
/// TypeError naming `what` if h holds complex numbers (a complex scalar, array or list).
void reject_complex(py::handle h, const std::string& what);

/// JSON to plain Python objects (dict, list, str, float, int, bool, None) and back.
py::object to_python(const nlohmann::json& j);
nlohmann::json to_json(py::handle h);

/// Named columns as a table: a pandas DataFrame when pandas is importable (and saunter.tables_as
/// allows it), else the dict itself. Done by saunter._table (python/saunter/__init__.py).
py::object table(const py::dict& columns);

/// The shortest text that reads back as the same double ("0.1", not "0.10000000000000001").
std::string number_text(double v);

// ---- errors (errors.cpp) -------------------------------------------------------------------------

/// Option-struct field -> the keyword a Python user wrote (fields not in the map keep their name).
using NameMap = std::map<std::string, std::string>;

/// A Python exception raised by a callback while C++ code was running (a Python controller, a
/// progress callback): carried through the C++ frames and restored when control is back in Python.
/// Not a std::exception, so that no `catch (const std::exception&)` of the library mistakes it for
/// an outcome of its own.
struct PythonCallbackError {
  std::shared_ptr<py::error_already_set> error;
};

/// Registers the exception classes (saunter.OptionError, saunter.NumericalFailure) and the
/// translator of the library's exceptions for calls that have no NameMap.
void init_errors(py::module_& m);

/// Called inside a catch block: sets the Python exception for the C++ exception being handled
/// (OptionError -> saunter.OptionError, a ValueError, naming the option through `names`;
/// std::invalid_argument -> ValueError; IoError -> OSError; NumericalFailure -> saunter.NumericalFailure;
/// std::bad_alloc -> MemoryError; others -> RuntimeError) and throws py::error_already_set.
[[noreturn]] void rethrow_as_python(const NameMap& names);

/// Raises saunter.OptionError for keyword `option` (the Python name) with the given value text and reason.
[[noreturn]] void raise_option_error(const std::string& option, const std::string& value, const std::string& reason);

// ---- the parts of the module ---------------------------------------------------------------------

void init_models(py::module_& m);
void init_controllers(py::module_& m);
void init_step_map(py::module_& m);
void init_results(py::module_& m);
void init_gait_jobs(py::module_& m);
void init_design_map_job(py::module_& m);
void init_basin_jobs(py::module_& m);
void init_learning_jobs(py::module_& m);
void init_plot_job(py::module_& m);
void init_study_job(py::module_& m);
void init_metastability_job(py::module_& m);

}  // namespace saunter::python
