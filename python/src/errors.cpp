// The library's four kinds of failure as Python exceptions: bad input is a ValueError naming the
// keyword the user wrote, a file that cannot be written an OSError naming it, numerics that cannot
// go on a saunter.NumericalFailure; physics outcomes (falls) are statuses in results, as in C++.
#include <cerrno>
#include <new>
#include <stdexcept>

#include "common.hpp"
#include "saunter/util/io_error.hpp"
#include "saunter/util/numerical_failure.hpp"
#include "saunter/util/option_error.hpp"

namespace saunter::python {
namespace {

// Kept alive by the module (pybind11 stores them as module attributes).
PyObject* g_option_error = nullptr;
PyObject* g_numerical_failure = nullptr;

std::string named(const NameMap& names, const std::string& field) {
  const auto it = names.find(field);
  return it == names.end() ? field : it->second;
}

[[noreturn]] void raise_instance(PyObject* type, const std::string& message,
                                 const std::function<void(py::object&)>& decorate = {}) {
  py::object e = py::reinterpret_borrow<py::object>(type)(message);
  if (decorate) decorate(e);
  PyErr_SetObject(type, e.ptr());
  throw py::error_already_set();
}

[[noreturn]] void raise_option(const OptionError& e, const NameMap& names) {
  const auto name_of = [&](const std::string& f) { return named(names, f); };
  const std::string option = name_of(e.field());
  // OptionError::message with every field named the Python way; the reason alone too.
  const std::string reason = OptionError("", "", e.reason()).message(name_of).substr(2);
  raise_instance(g_option_error, e.message(name_of), [&](py::object& x) {
    x.attr("option") = option;
    x.attr("value") = e.value();
    x.attr("reason") = reason;
  });
}

}  // namespace

void raise_option_error(const std::string& option, const std::string& value, const std::string& reason) {
  raise_instance(g_option_error, option + (value.empty() ? "" : " " + value) + ": " + reason, [&](py::object& x) {
    x.attr("option") = option;
    x.attr("value") = value;
    x.attr("reason") = reason;
  });
}

void rethrow_as_python(const NameMap& names) {
  try {
    throw;
  } catch (const py::error_already_set&) {
    throw;
  } catch (const py::builtin_exception& e) {  // py::type_error, py::value_error, ... of our own code
    e.set_error();
    throw py::error_already_set();
  } catch (const PythonCallbackError& e) {
    e.error->restore();
    throw py::error_already_set();
  } catch (const OptionError& e) {
    raise_option(e, names);
  } catch (const IoError& e) {
    // OSError(errno, strerror, filename): with a filename, str() shows errno and strerror, so both
    // are given (EIO: a failed write whose cause is in the message).
    const std::string message = std::string("cannot write ") + e.what();
    py::object x = py::reinterpret_borrow<py::object>(PyExc_OSError)(EIO, message, e.path().string());
    PyErr_SetObject(PyExc_OSError, x.ptr());
    throw py::error_already_set();
  } catch (const NumericalFailure& e) {
    raise_instance(g_numerical_failure, e.what());
  } catch (const std::invalid_argument& e) {
    raise_instance(PyExc_ValueError, e.what());
  } catch (const std::bad_alloc&) {
    raise_instance(PyExc_MemoryError, "out of memory (the request needs more memory than this machine has)");
  } catch (const std::exception& e) {
    raise_instance(PyExc_RuntimeError, std::string("saunter internal error: ") + e.what());
  } catch (...) {
    raise_instance(PyExc_RuntimeError, "saunter internal error: an unknown exception");
  }
}

void init_errors(py::module_& m) {
  // Never freed: a static py::object would be released after the interpreter is gone, at exit.
  auto* option_error = new py::exception<OptionError>(m, "OptionError", PyExc_ValueError);
  auto* numerical_failure = new py::exception<NumericalFailure>(m, "NumericalFailure", PyExc_RuntimeError);
  g_option_error = option_error->ptr();
  g_numerical_failure = numerical_failure->ptr();
  option_error->attr("__doc__") =
      "A bad option value (a ValueError). `option` is the keyword as you wrote it, `value` the value as "
      "text (\"\" when not one value), `reason` what is allowed.";
  numerical_failure->attr("__doc__") =
      "The numerics could not produce a result (e.g. a singular factorisation in a cell mapping).";
  // Calls outside the jobs (models, step maps, controllers) name options as the library does.
  py::register_exception_translator([](std::exception_ptr p) {
    if (!p) return;
    try {
      std::rethrow_exception(p);
    } catch (const py::error_already_set&) {
      throw;  // pybind11's own translator restores it
    } catch (...) {
      try {
        rethrow_as_python({});
      } catch (py::error_already_set& e) {
        // A translator reports by leaving the Python error set.
        e.restore();
      }
    }
  });
}

}  // namespace saunter::python
