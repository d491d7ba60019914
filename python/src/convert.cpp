// Conversions between the library's types (Eigen states, JSON) and Python's (NumPy, plain objects).
#include <charconv>
#include <cmath>

#include "common.hpp"
#include "options.hpp"

namespace saunter::python {

py::array_t<double> to_array(const StateVector& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  auto w = a.mutable_unchecked<1>();
  for (Eigen::Index i = 0; i < v.size(); ++i) w(i) = v[i];
  return a;
}

py::array_t<double> to_array(const StateMatrix& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto w = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) w(i, j) = m(i, j);
  return a;
}

py::array_t<double> to_array(const std::vector<double>& v) { return to_array_of(v); }

py::array_t<double> to_array(const std::vector<StateVector>& rows, int dim) {
  py::array_t<double> a({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(dim)});
  auto w = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (int j = 0; j < dim; ++j)
      w(static_cast<py::ssize_t>(i), j) = j < rows[i].size() ? rows[i][j] : NAN;
  return a;
}

py::array_t<std::complex<double>> to_array(const std::vector<std::complex<double>>& v) { return to_array_of(v); }

bool has_complex(py::handle h) {
  if (PyComplex_Check(h.ptr())) return true;
  if (py::hasattr(h, "dtype")) return py::str(h.attr("dtype").attr("kind")).cast<std::string>() == "c";
  if (PyList_Check(h.ptr()) || PyTuple_Check(h.ptr()))
    for (auto e : py::reinterpret_borrow<py::sequence>(h))
      if (has_complex(e)) return true;
  return false;
}

void reject_complex(py::handle h, const std::string& what) {
  // NumPy's cast to double would drop the imaginary parts without a word.
  if (has_complex(h)) throw py::type_error(what + ": must be real numbers, not complex (pass .real if that is meant)");
}

RealArray real_array(py::handle h, const std::string& what) {
  reject_complex(h, what);
  try {
    return RealArray::ensure(h);
  } catch (const py::error_already_set&) {
    return {};
  }
}

StateVector to_state(py::handle h, int dim, const std::string& what) {
  const RealArray a = real_array(h, what);
  // A 1-D section (the rimless wheel's) may be given as its one number.
  if (a && a.ndim() == 0 && dim == 1) return StateVector::Constant(1, *a.data());
  if (!a || a.ndim() != 1)
    throw std::invalid_argument(what + ": expected " +
                                (dim == 1 ? std::string("a number or a sequence of 1 number")
                                          : "a sequence of " + std::to_string(dim) + " numbers") +
                                (!a ? std::string()
                                 : a.ndim() == 0 ? ", got one number"
                                                 : ", got a " + std::to_string(a.ndim()) + "-D array"));
  if (a.shape(0) != dim)
    throw std::invalid_argument(what + ": expected " + std::to_string(dim) + " numbers, got " +
                                std::to_string(a.shape(0)));
  StateVector s(dim);
  auto r = a.unchecked<1>();
  for (int i = 0; i < dim; ++i) s[i] = r(i);
  return s;
}

StateMatrix to_matrix(py::handle h, const std::string& what) {
  const RealArray a = real_array(h, what);
  // StateMatrix has inline storage for at most 8 x 8 (the largest state of any model).
  if (!a || a.ndim() != 2 || a.shape(0) != a.shape(1) || a.shape(0) < 1 || a.shape(0) > 8)
    throw std::invalid_argument(what + ": expected a square matrix of size 1 to 8");
  const auto n = static_cast<Eigen::Index>(a.shape(0));
  StateMatrix m(n, n);
  auto r = a.unchecked<2>();
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) m(i, j) = r(i, j);
  return m;
}

py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<long long>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<unsigned long long>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.get<double>());
    case nlohmann::json::value_t::string:
      return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& e : j) l.append(to_python(e));
      return l;
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = to_python(it.value());
      return d;
    }
    default:  // binary and discarded values do not occur in our documents
      return py::none();
  }
}

nlohmann::json to_json(py::handle h) {
  if (h.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(h)) return h.cast<bool>();
  if (py::isinstance<py::int_>(h)) return h.cast<long long>();
  if (py::isinstance<py::float_>(h)) return h.cast<double>();
  if (py::isinstance<py::str>(h)) return h.cast<std::string>();
  if (py::isinstance<py::dict>(h)) {
    nlohmann::json j = nlohmann::json::object();
    for (auto item : py::reinterpret_borrow<py::dict>(h)) j[py::str(item.first).cast<std::string>()] = to_json(item.second);
    return j;
  }
  if (py::isinstance<py::sequence>(h)) {
    nlohmann::json j = nlohmann::json::array();
    for (auto e : py::reinterpret_borrow<py::sequence>(h)) j.push_back(to_json(e));
    return j;
  }
  // NumPy scalars and anything else with __float__.
  return py::float_(py::reinterpret_borrow<py::object>(h)).cast<double>();
}

namespace {

[[noreturn]] void wrong_type(py::handle h, const std::string& where, const std::string& expected) {
  const std::string type = py::str(py::type::of(h).attr("__name__")).cast<std::string>();
  throw py::type_error(where + " must be " + expected + ", got " + type + " " + detail::describe(h));
}

}  // namespace

double number_arg(py::handle h, const std::string& where) {
  reject_complex(h, where);
  if (py::isinstance<py::bool_>(h) || py::isinstance<py::str>(h) || !PyNumber_Check(h.ptr()))
    wrong_type(h, where, "a number");
  const double v = PyFloat_AsDouble(h.ptr());
  if (v == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    wrong_type(h, where, "a number");  // an array of several numbers, a number-like that will not convert
  }
  return v;
}

std::optional<double> optional_number_arg(py::handle h, const std::string& where) {
  if (h.is_none()) return std::nullopt;
  return number_arg(h, where);
}

long long integer_arg(py::handle h, const std::string& where, long long lo, long long hi) {
  // Integers and NumPy integers (anything with __index__), not floats or bools.
  if (py::isinstance<py::bool_>(h) || !PyIndex_Check(h.ptr())) wrong_type(h, where, "an integer");
  PyObject* index = PyNumber_Index(h.ptr());
  bool ok = index != nullptr;
  long long v = 0;
  if (ok) {
    v = PyLong_AsLongLong(index);
    Py_DECREF(index);
    ok = !(v == -1 && PyErr_Occurred());
  }
  PyErr_Clear();
  if (!ok || v < lo || v > hi)
    throw py::value_error(where + ": " + detail::describe(h) + " is out of range [" + std::to_string(lo) + ", " +
                          std::to_string(hi) + "]");
  return v;
}

std::string text_arg(py::handle h, const std::string& where, bool path) {
  const auto is_bytes = [](py::handle x) { return PyBytes_Check(x.ptr()) || PyByteArray_Check(x.ptr()); };
  if (is_bytes(h)) wrong_type(h, where, "a str, not bytes (decode it: os.fsdecode)");
  if (!path && !py::isinstance<py::str>(h)) wrong_type(h, where, "a str");
  if (!detail::is_text(h)) wrong_type(h, where, "a str or os.PathLike");
  const py::object t = py::module_::import("os").attr("fspath")(h);
  if (!py::isinstance<py::str>(t)) wrong_type(h, where, "a str or os.PathLike of str, not of bytes");
  const std::string s = t.cast<std::string>();
  if (s.find('\0') != std::string::npos) throw py::value_error(where + ": must not contain a NUL character");
  return s;
}

std::optional<std::string> optional_text_arg(py::handle h, const std::string& where, bool path) {
  if (h.is_none()) return std::nullopt;
  return text_arg(h, where, path);
}

py::object table(const py::dict& columns) { return py::module_::import("saunter").attr("_table")(columns); }

std::string number_text(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace saunter::python
