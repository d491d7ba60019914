#pragma once
// Keyword arguments into a job's options struct. One table per job names each keyword (the CLI's
// flag with '_' for '-', e.g. --slope-min -> slope_min), the member it sets, the option-struct
// fields that OptionError reports under it when they are named otherwise (the CLI's flag_of
// table: "tolerance" -> tol), and a line of help. The defaults shown are read from a
// default-constructed struct: the table holds no copy of them.
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "common.hpp"

namespace saunter::python {

/// Converts a keyword's value to the member's type; raises saunter.OptionError naming `name`.
template <class T>
struct Convert;

namespace detail {

inline std::string describe(py::handle h) {
  // On one line: an array's repr spans several.
  std::string r;
  for (char c : py::repr(h).cast<std::string>()) {
    const bool space = c == '\n' || c == ' ';
    if (space && (r.empty() || r.back() == ' ')) continue;
    r += space ? ' ' : c;
  }
  return r.size() > 60 ? r.substr(0, 57) + "..." : r;
}

inline bool is_text(py::handle h) {
  return py::isinstance<py::str>(h) || py::hasattr(h, "__fspath__");
}

inline std::string text_of(py::handle h) {
  if (py::isinstance<py::str>(h)) return h.cast<std::string>();
  return py::str(py::module_::import("os").attr("fspath")(h)).cast<std::string>();
}

inline long long integer(py::handle h, const std::string& name) {
  // Integers and NumPy integers (anything with __index__), not floats or bools.
  if (py::isinstance<py::bool_>(h) || !PyIndex_Check(h.ptr()))
    raise_option_error(name, describe(h), "must be an integer");
  PyObject* index = PyNumber_Index(h.ptr());
  if (!index) {
    PyErr_Clear();
    raise_option_error(name, describe(h), "must be an integer");
  }
  const long long v = PyLong_AsLongLong(index);
  Py_DECREF(index);
  if (v == -1 && PyErr_Occurred()) {
    PyErr_Clear();
    raise_option_error(name, describe(h), "integer out of range");
  }
  return v;
}

}  // namespace detail

template <>
struct Convert<double> {
  static double from(py::handle h, const std::string& name) {
    if (py::isinstance<py::bool_>(h) || detail::is_text(h) || !PyNumber_Check(h.ptr()))
      raise_option_error(name, detail::describe(h), "must be a number");
    const double v = PyFloat_AsDouble(h.ptr());
    if (v == -1.0 && PyErr_Occurred()) {
      PyErr_Clear();
      raise_option_error(name, detail::describe(h), "must be a real number");
    }
    return v;
  }
  static py::object to(double v) { return py::float_(v); }
};

template <class I>
  requires(std::is_integral_v<I> && !std::is_same_v<I, bool>)
struct Convert<I> {
  static I from(py::handle h, const std::string& name) {
    const long long v = detail::integer(h, name);
    if constexpr (std::is_unsigned_v<I>) {
      if (v < 0) raise_option_error(name, std::to_string(v), "must be >= 0");
    } else {
      if (v < static_cast<long long>(std::numeric_limits<I>::min()) ||
          v > static_cast<long long>(std::numeric_limits<I>::max()))
        raise_option_error(name, std::to_string(v), "integer out of range");
    }
    return static_cast<I>(v);
  }
  static py::object to(I v) { return py::int_(v); }
};

template <>
struct Convert<bool> {
  static bool from(py::handle h, const std::string& name) {
    if (py::isinstance<py::bool_>(h)) return h.cast<bool>();
    // NumPy bools and 0 / 1.
    if (PyIndex_Check(h.ptr())) {
      const long long v = detail::integer(h, name);
      if (v == 0 || v == 1) return v == 1;
    }
    if (py::hasattr(h, "dtype") && py::str(h.attr("dtype").attr("kind")).cast<std::string>() == "b")
      return PyObject_IsTrue(h.ptr()) == 1;
    raise_option_error(name, detail::describe(h), "must be True or False");
  }
  static py::object to(bool v) { return py::bool_(v); }
};

/// Text options. Besides str and paths, a sequence is written out the way the CLI takes lists:
/// numbers (a state, a direction) as "v1,v2,..." with every digit that the double needs, names
/// (slice axes) as "theta1,dtheta1".
template <>
struct Convert<std::string> {
  static std::string from(py::handle h, const std::string& name) {
    // bytes are a sequence of numbers to the code below ("115,98,..."): refused, as is a NUL, which
    // would cut a path (and any text the C++ side passes on) where it stands.
    const auto is_bytes = [](py::handle x) { return PyBytes_Check(x.ptr()) || PyByteArray_Check(x.ptr()); };
    if (is_bytes(h) || (py::hasattr(h, "__fspath__") && is_bytes(py::module_::import("os").attr("fspath")(h))))
      raise_option_error(name, detail::describe(h), "must be a str or os.PathLike of str, not bytes (decode it: os.fsdecode)");
    if (detail::is_text(h)) {
      std::string t = detail::text_of(h);
      if (t.find('\0') != std::string::npos) raise_option_error(name, detail::describe(h), "must not contain a NUL character");
      return t;
    }
    if (py::isinstance<py::sequence>(h) || py::hasattr(h, "__array__")) {
      py::object seq = py::isinstance<py::sequence>(h) ? py::reinterpret_borrow<py::object>(h)
                                                       : py::module_::import("numpy").attr("ravel")(h);
      std::string out;
      for (auto e : seq) {
        if (!out.empty()) out += ",";
        // A row of a 2-D array, a list in a list: not a number (whose message would say only that).
        if (!py::isinstance<py::str>(e) && py::isinstance<py::sequence>(e))
          raise_option_error(name, detail::describe(h),
                             "must be one flat sequence of numbers (one state), not a sequence of sequences "
                             "(a 2-D array: pass one row)");
        if (py::isinstance<py::str>(e)) out += e.cast<std::string>();
        else out += number_text(Convert<double>::from(e, name));
      }
      if (out.empty()) raise_option_error(name, "[]", "must not be empty");
      return out;
    }
    raise_option_error(name, detail::describe(h), "must be a string");
  }
  static py::object to(const std::string& v) { return py::str(v); }
};

template <class T>
struct Convert<std::optional<T>> {
  static std::optional<T> from(py::handle h, const std::string& name) {
    if (h.is_none()) return std::nullopt;
    return Convert<T>::from(h, name);
  }
  static py::object to(const std::optional<T>& v) { return v ? Convert<T>::to(*v) : py::none(); }
};

/// Lists: one value stands for a list of one (cells=100 as --cells 100).
template <class T>
struct Convert<std::vector<T>> {
  static std::vector<T> from(py::handle h, const std::string& name) {
    std::vector<T> out;
    if (detail::is_text(h) || !(py::isinstance<py::sequence>(h) || py::hasattr(h, "__array__"))) {
      out.push_back(Convert<T>::from(h, name));
      return out;
    }
    py::object seq = py::isinstance<py::sequence>(h) ? py::reinterpret_borrow<py::object>(h)
                                                     : py::module_::import("numpy").attr("ravel")(h);
    for (auto e : seq) out.push_back(Convert<T>::from(e, name));
    return out;
  }
  static py::object to(const std::vector<T>& v) {
    py::list l;
    for (const auto& e : v) l.append(Convert<T>::to(e));
    return l;
  }
};

template <>
struct Convert<std::pair<double, double>> {
  static std::pair<double, double> from(py::handle h, const std::string& name) {
    if (detail::is_text(h) || !py::isinstance<py::sequence>(h) || py::len(h) != 2)
      raise_option_error(name, detail::describe(h), "must be a pair (lo, hi)");
    auto s = py::reinterpret_borrow<py::sequence>(h);
    return {Convert<double>::from(s[0], name), Convert<double>::from(s[1], name)};
  }
  static py::object to(const std::pair<double, double>& v) { return py::make_tuple(v.first, v.second); }
};

/// The keyword arguments of one job: `S` holds the job's options and the settings of its run that
/// the CLI takes as flags outside the options struct (threads, resume, --no-... flags).
template <class S>
class OptionTable {
 public:
  struct Entry {
    std::string name, help;
    std::function<void(S&, py::handle)> set;
    std::function<py::object(const S&)> get;
    bool nullable = false;  ///< None is a value (an optional member, a custom setter); else None keeps the default
    std::string type;       ///< what the conversion takes, as a stub's annotation (annotate(); make_stubs.py)
  };

  /// `member(s)` returns a reference to the member the keyword `name` sets. `fields`: the
  /// option-struct fields OptionError reports for this keyword when they are not named `name`.
  template <class Member>
  OptionTable& add(const std::string& name, Member member, const std::string& help,
                   const std::vector<std::string>& fields = {}) {
    using T = std::remove_cvref_t<decltype(member(std::declval<S&>()))>;
    entries_.push_back({name, help, [member, name](S& s, py::handle h) { member(s) = Convert<T>::from(h, name); },
                        [member](const S& s) { return Convert<T>::to(member(const_cast<S&>(s))); },
                        is_optional<T>::value, {}});
    for (const auto& f : fields) names_[f] = name;
    return *this;
  }
  /// A keyword with its own conversion; `nullable`: None is a value (else None keeps the default).
  OptionTable& add_access(const std::string& name, std::function<void(S&, py::handle)> set,
                          std::function<py::object(const S&)> get, const std::string& help,
                          const std::vector<std::string>& fields, bool nullable) {
    entries_.push_back({name, help, std::move(set), std::move(get), nullable, {}});
    for (const auto& f : fields) names_[f] = name;
    return *this;
  }
  /// A keyword with its own setter and shown default.
  OptionTable& add_custom(const std::string& name, std::function<void(S&, py::handle)> set,
                          std::function<py::object(const S&)> get, const std::string& help,
                          const std::vector<std::string>& fields = {}) {
    entries_.push_back({name, help, std::move(set), std::move(get), true, {}});
    for (const auto& f : fields) names_[f] = name;
    return *this;
  }
  /// Replaces the conversion, shown default and help of keyword `name` (an exception of one front
  /// end to the job's description); keeps its place in the table.
  OptionTable& replace_custom(const std::string& name, std::function<void(S&, py::handle)> set,
                              std::function<py::object(const S&)> get, const std::string& help) {
    for (auto& e : entries_)
      if (e.name == name) {
        e = Entry{name, help, std::move(set), std::move(get), true, {}};
        return *this;
      }
    throw std::logic_error("replace_custom: no keyword " + name);
  }
  /// Sets Python's own default of an option on a fresh S (app::OptionField::python_default).
  OptionTable& add_preset(std::function<void(S&)> preset) {
    presets_.push_back(std::move(preset));
    return *this;
  }
  /// The options a call starts from: the struct's defaults, then Python's own.
  S fresh() const {
    S s{};
    for (const auto& p : presets_) p(s);
    return s;
  }
  /// The Python type keyword `name` takes, written as a type stub's annotation ("SupportsFloat",
  /// "str | Model"): saunter._saunter._option_types, from which python/make_stubs.py types the job
  /// functions. Set after add_* / replace_custom, which leave it empty.
  OptionTable& annotate(const std::string& name, std::string type) {
    for (auto& e : entries_)
      if (e.name == name) {
        e.type = std::move(type);
        return *this;
      }
    throw std::logic_error("annotate: no keyword " + name);
  }
  /// A field OptionError reports under a keyword of another table entry (or of the run).
  OptionTable& rename(const std::string& field, const std::string& name) {
    names_[field] = name;
    return *this;
  }

  /// Sets the given keywords (None leaves an option at its default, unless the member is an
  /// optional); returns their names. Unknown keywords raise TypeError naming the closest ones.
  /// Keywords marked first (apply_first) are set before the others, whatever their order.
  std::set<std::string> apply(S& s, const py::kwargs& kw, const std::set<std::string>& also_allowed = {}) const {
    std::set<std::string> given;
    for (bool first : {true, false})
      for (auto item : kw) {
        const std::string key = item.first.cast<std::string>();
        if (also_allowed.count(key) || first_.count(key) != static_cast<std::size_t>(first)) continue;
        const Entry* e = find(key);
        if (!e) unknown(key, also_allowed);
        if (item.second.is_none() && !e->nullable) continue;
        e->set(s, item.second);
        given.insert(key);
      }
    return given;
  }
  /// Keyword `name` is set before the others (app::OptionField::first: a task).
  OptionTable& apply_first(const std::string& name) {
    first_.insert(name);
    return *this;
  }

  const NameMap& names() const { return names_; }
  /// The descriptions the table was made from (app::OptionSpec rows, for saunter._spec and the test
  /// that the CLI and Python agree with them).
  void add_spec_rows(std::function<py::list()> rows) { spec_rows_.push_back(std::move(rows)); }
  py::list spec_rows() const {
    py::list l;
    for (const auto& r : spec_rows_)
      for (auto e : r()) l.append(e);
    return l;
  }
  const std::vector<Entry>& entries() const { return entries_; }

  /// "name=default  help" per keyword, after `intro`.
  std::string doc(const std::string& intro, const std::vector<std::pair<std::string, std::string>>& extra = {}) const {
    const S defaults = fresh();
    std::string d = intro + "\n\nKeyword arguments (the CLI's flags, '-' written '_'; docs/cli.md):\n";
    for (const auto& e : entries_) {
      const std::string shown = static_cast<std::string>(py::repr(e.get(defaults)));
      d += "  " + e.name + "=" + shown + "\n      " + e.help + "\n";
    }
    for (const auto& [n, h] : extra) d += "  " + n + "\n      " + h + "\n";
    return d;
  }

 private:
 public:
  template <class T>
  struct is_optional : std::false_type {};
  template <class T>
  struct is_optional<std::optional<T>> : std::true_type {};

 private:
  const Entry* find(const std::string& key) const {
    for (const auto& e : entries_)
      if (e.name == key) return &e;
    return nullptr;
  }
  [[noreturn]] void unknown(const std::string& key, const std::set<std::string>& also) const {
    std::vector<std::string> all(also.begin(), also.end());
    for (const auto& e : entries_) all.push_back(e.name);
    py::list names;
    for (const auto& n : all) names.append(n);
    py::list close = py::module_::import("difflib").attr("get_close_matches")(key, names, 3, 0.6);
    std::string hint;
    for (auto c : close) hint += (hint.empty() ? "" : ", ") + c.cast<std::string>();
    throw py::type_error("unexpected keyword argument '" + key + "'" +
                         (hint.empty() ? std::string() : " (did you mean " + hint + "?)"));
  }

  std::vector<Entry> entries_;
  std::vector<std::function<void(S&)>> presets_;
  std::set<std::string> first_;
  NameMap names_;
  std::vector<std::function<py::list()>> spec_rows_;
};

}  // namespace saunter::python
