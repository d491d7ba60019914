#pragma once
// What the files of the extension share: conversions between the library's types and Python's,
// the error mapping, and the declarations of each file's part of the module.
#include <complex>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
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
/// A C-ordered array of doubles, as NumPy converts to it.
using RealArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
/// h as a RealArray, or an empty one (false) where NumPy cannot convert it, so that the caller
/// says what it expected; TypeError naming `what` for complex numbers, which the cast would drop.
RealArray real_array(py::handle h, const std::string& what);

/// A method's argument of a plain type, refused with a TypeError that names the method and the
/// argument (`where`: "StepMap.step(): slope") and what was given, where pybind11 would list every
/// parameter's type. As job keywords: NumPy scalars are numbers, bools are not numbers, an integer
/// is anything with __index__; a text is a str (ValueError for a NUL), a path also an os.PathLike.
double number_arg(py::handle h, const std::string& where);
std::optional<double> optional_number_arg(py::handle h, const std::string& where);
long long integer_arg(py::handle h, const std::string& where, long long lo, long long hi);
template <class I>
I integer_arg(py::handle h, const std::string& where) {
  return static_cast<I>(integer_arg(h, where, static_cast<long long>(std::numeric_limits<I>::min()),
                                    std::numeric_limits<I>::max() > std::numeric_limits<long long>::max()
                                        ? std::numeric_limits<long long>::max()
                                        : static_cast<long long>(std::numeric_limits<I>::max())));
}
/// `path`: a file name, which may also be an os.PathLike; else a str only (a name, a spec).
std::string text_arg(py::handle h, const std::string& where, bool path = false);
std::optional<std::string> optional_text_arg(py::handle h, const std::string& where, bool path = false);

/// A method's argument taken as it is, for the conversions above (which name it in their
/// TypeError), and shown in signatures and stubs as pybind11 shows a `T` ("float", "int", "str").
/// The file using it includes the caster of `T` (pybind11/stl.h for an optional).
template <class T>
struct Shown {
  py::object value;
  operator py::handle() const { return value; }
};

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

namespace pybind11::detail {

template <class T>
struct type_caster<saunter::python::Shown<T>> {
  PYBIND11_TYPE_CASTER(saunter::python::Shown<T>, make_caster<T>::name);
  bool load(handle src, bool) {
    value.value = reinterpret_borrow<object>(src);
    return true;
  }
  static handle cast(const saunter::python::Shown<T>& s, return_value_policy, handle) { return s.value.inc_ref(); }
};

}  // namespace pybind11::detail
