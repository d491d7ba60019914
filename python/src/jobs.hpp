#pragma once
// A job called from Python: keyword arguments into the job's options (options.hpp), the job run by
// the JobRunner, its result held for Python (HeldResult), and its files written only when `out` is
// given (then exactly the files the CLI writes for the same options).
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common.hpp"
#include "job_runner.hpp"
#include "objects.hpp"
#include "options.hpp"
#include "saunter/app/common_options.hpp"
#include "saunter/app/job_result.hpp"
#include "saunter/app/model_spec.hpp"
#include "saunter/app/option_spec.hpp"
#include "saunter/app/result_table.hpp"

namespace saunter::python {

/// A job's result as Python holds it. The members of the C++ result are converted when asked for.
struct HeldResult {
  virtual ~HeldResult() = default;
  virtual const app::JobResult& job() const = 0;
  std::string command;   ///< the CLI command ("basin")
  bool written = false;  ///< out was given: the files were written (write() writes them again)
  std::string scratch;   ///< the scratch directory the job's paths pointed into (out not given), gone now
};

/// What a stopped run kept, for the user: a checkpoint in the scratch directory is gone with it.
inline std::string interruption_text(const HeldResult& h) {
  const std::string note = h.job().complete() ? std::string() : h.job().interruption();
  if (!h.written && !h.scratch.empty() && note.find(h.scratch) != std::string::npos)
    return "stopped before the end; no checkpoint was kept (pass out= to keep one that resume=True continues)";
  return note;
}

template <class R>
struct Held final : HeldResult {
  R r;
  const app::JobResult& job() const override { return r; }
};

/// Named columns of one table, built from the result's members (with the CSV's column names).
class Columns {
 public:
  template <class T>
  void add(const std::string& name, const std::vector<T>& v) {
    d_[py::str(name)] = to_array_of(v);
  }
  void add(const std::string& name, const std::vector<double>& v) { d_[py::str(name)] = to_array(v); }
  void add(const std::string& name, const std::vector<std::string>& v) {
    py::list l;
    for (const auto& x : v) l.append(x);
    d_[py::str(name)] = py::module_::import("numpy").attr("array")(l, py::arg("dtype") = "str");
  }
  /// Booleans that do not apply to every row: False where they do not.
  void add(const std::string& name, const std::vector<std::optional<bool>>& v) {
    std::vector<bool> b;
    for (const auto& x : v) b.push_back(x.value_or(false));
    add(name, b);
  }
  /// One column per coordinate (NaN where a row has no state).
  void add_states(const std::vector<std::string>& names, const std::vector<StateVector>& rows) {
    for (std::size_t j = 0; j < names.size(); ++j) {
      std::vector<double> c(rows.size());
      for (std::size_t i = 0; i < rows.size(); ++i)
        c[i] = static_cast<Eigen::Index>(j) < rows[i].size() ? rows[i][static_cast<Eigen::Index>(j)] : NAN;
      add(names[j], c);
    }
  }
  py::object table() const { return python::table(d_); }

 private:
  py::dict d_;
};

/// A result's table (app::ResultTable, what its CSV holds) as saunter.tables_as says: a dict of
/// NumPy arrays or a DataFrame, with the CSV's column names.
inline py::object table_of(const app::ResultTable& t) {
  Columns c;
  for (const auto& col : t.columns()) std::visit([&](const auto& v) { c.add(col.name, v); }, col.values);
  return c.table();
}

/// Row `i` of a result's table as a dict of Python numbers, text and booleans (the columns' names).
inline py::dict row_of(const app::ResultTable& t, std::size_t i) {
  py::dict d;
  for (const auto& col : t.columns())
    std::visit(
        [&](const auto& v) {
          using T = typename std::decay_t<decltype(v)>::value_type;
          if constexpr (std::is_same_v<T, std::optional<bool>>) d[py::str(col.name)] = py::bool_(v[i].value_or(false));
          else d[py::str(col.name)] = py::cast(static_cast<T>(v[i]));
        },
        col.values);
  return d;
}

template <class R>
using ResultClass = py::class_<Held<R>, HeldResult, std::shared_ptr<Held<R>>>;

/// Settings of a run that the CLI takes as flags outside the options struct.
struct RunOptions : app::RunRequest {
  py::object progress = py::none();
  std::function<void()> poll;  ///< see RunSettings::poll
};

/// The spec a controller argument of a job stands for (OptionError on `name` otherwise).
std::string controller_spec(py::handle h, const std::string& name);

/// A list of names given as "a,b" or a sequence (the CLI's "a,b").
std::vector<std::string> name_list(py::handle h, const std::string& name);
/// A list of numbers given as "v1,v2,..." or a sequence (the CLI's "v1,v2,...").
std::vector<double> number_list(py::handle h, const std::string& name);

namespace detail {

/// The help of `f` as Python shows it: options named the Python way, and where Python's default
/// differs from the CLI's, both.
template <class O>
std::string python_help(const app::OptionSpec<O>& spec, const app::OptionField<O>& f) {
  std::string help = spec.named(f.described(), [](const app::OptionField<O>& g) { return g.name; });
  if (!f.python_default) return help;
  O py{};
  f.python_default(py);
  const O cli{};
  const auto shown = [&f](const O& o) {
    return std::visit(
        [&o](const auto& a) {
          using T = typename std::remove_cvref_t<decltype(a)>::value_type;
          return static_cast<std::string>(py::repr(Convert<T>::to(a.get(o))));
        },
        f.access);
  };
  return help + "; Python's default is " + shown(py) + ", the CLI's " + shown(cli);
}

/// Python's conversion of one option of a spec (the CLI's is in cli/option_flags.hpp).
template <class S, class O, class T>
void add_spec_entry(OptionTable<S>& t, const app::OptionField<O>& f, const app::OptionAccess<O, T>& a,
                    std::function<O&(S&)> opts, const app::OptionSpec<O>& spec) {
  const std::string name = f.name;
  std::string help = python_help(spec, f);
  if (f.required) help += " (required)";
  const auto get = [a, opts](const S& s) { return a.get(opts(const_cast<S&>(s))); };
  if constexpr (std::is_same_v<T, std::string>) {
    if (f.role == app::OptionRole::model) {
      const app::OptionField<O>* params = spec.find("params");
      std::function<void(O&, std::string)> set_params;
      if (params) set_params = std::get<app::OptionAccess<O, std::string>>(params->access).set;
      t.add_custom(
          name,
          [a, opts, name, set_params](S& s, py::handle h) {
            if (h.is_none()) return;
            if (py::isinstance<PyModel>(h)) {
              const auto& pm = h.cast<const PyModel&>();
              a.set(opts(s), pm.ptr->name());
              if (set_params) set_params(opts(s), pm.params);
            } else {
              a.set(opts(s), Convert<std::string>::from(h, name));
            }
          },
          [get](const S& s) { return py::str(get(s)); }, help, f.fields);
      return;
    }
    if (f.role == app::OptionRole::controller) {
      t.add_custom(
          name,
          [a, opts, name](S& s, py::handle h) {
            if (!h.is_none()) a.set(opts(s), controller_spec(h, name));
          },
          [get](const S& s) { return py::str(get(s)); }, help, f.fields);
      return;
    }
    if (f.role == app::OptionRole::policy) {
      t.add_custom(
          name,
          [a, opts, name](S& s, py::handle h) {
            if (h.is_none()) return;
            if (py::hasattr(h, "_policy_network") && py::hasattr(h, "path") && !h.attr("path").is_none())
              a.set(opts(s), py::str(h.attr("path")).cast<std::string>());
            else a.set(opts(s), Convert<std::string>::from(h, name));
          },
          [](const S&) { return py::none(); }, help, f.fields);
      return;
    }
    if (f.role == app::OptionRole::output) {
      t.add_custom(
          name,
          [a, opts, name](S& s, py::handle h) {
            if (!h.is_none()) a.set(opts(s), Convert<std::string>::from(h, name));
          },
          [](const S&) { return py::none(); }, help + " (None: no file is written)", f.fields);
      return;
    }
  }
  if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    if (f.role == app::OptionRole::controller) {  // one spec or a list of them
      t.add_custom(
          name,
          [a, opts, name](S& s, py::handle h) {
            if (h.is_none()) return;
            std::vector<std::string> specs;
            if (py::isinstance<py::str>(h) || !py::isinstance<py::sequence>(h)) specs.push_back(controller_spec(h, name));
            else
              for (auto e : py::reinterpret_borrow<py::sequence>(h)) specs.push_back(controller_spec(e, name));
            a.set(opts(s), specs);
          },
          [get](const S& s) { return Convert<T>::to(get(s)); }, help, f.fields);
      return;
    }
  }
  if constexpr (std::is_same_v<T, std::vector<std::string>> || std::is_same_v<T, std::vector<double>>) {
    if (!f.repeated) {  // "a,b" or a sequence, as the CLI's comma lists
      t.add_custom(
          name,
          [a, opts, name](S& s, py::handle h) {
            if (h.is_none()) return;
            if constexpr (std::is_same_v<T, std::vector<double>>) a.set(opts(s), number_list(h, name));
            else a.set(opts(s), name_list(h, name));
          },
          [get](const S& s) -> py::object {
            const T v = get(s);
            return v.empty() ? py::object(py::none()) : Convert<T>::to(v);
          },
          help, f.fields);
      return;
    }
  }
  t.add_access(
      name, [a, opts, name](S& s, py::handle h) { a.set(opts(s), Convert<T>::from(h, name)); },
      [get](const S& s) { return Convert<T>::to(get(s)); }, help, f.fields, OptionTable<S>::template is_optional<T>::value);
}

/// The type a keyword of option `f` takes, as add_spec_entry converts it, written as a type stub's
/// annotation for saunter/__init__.pyi (python/make_stubs.py; the aliases _Path, _Text and
/// _ControllerSpec are defined there). Numbers are anything with __float__ / __index__ (NumPy
/// scalars), as Convert<double> and Convert<int> accept them.
template <class T>
std::string number_annotation() {
  if constexpr (std::is_same_v<T, bool>) return "bool";
  else if constexpr (std::is_integral_v<T>) return "SupportsIndex";
  else return "SupportsFloat";
}

template <class O, class T>
std::string annotation(const app::OptionField<O>& f) {
  using app::OptionRole;
  if constexpr (std::is_same_v<T, std::string>) {
    switch (f.role) {
      case OptionRole::model: return "str | Model";
      case OptionRole::controller: return "_ControllerSpec";
      case OptionRole::policy: return "_Path | Policy";
      case OptionRole::output:
      case OptionRole::input: return "_Path";
      case OptionRole::value: break;
    }
    if (!f.bounds.choices.empty()) {  // refused otherwise before the job runs (OptionBounds)
      std::string l = "Literal[";
      for (std::size_t i = 0; i < f.bounds.choices.size(); ++i)
        l.append(i ? ", " : "").append(static_cast<std::string>(py::repr(py::str(f.bounds.choices[i]))));
      return l + "]";
    }
    return "_Text";  // text, a path, or a sequence written out as the CLI's "v1,v2"
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    if (f.role == OptionRole::controller) return "_ControllerSpec | Sequence[_ControllerSpec]";
    if (!f.repeated) return "str | Sequence[str]";  // "a,b" or a sequence
    return "_Text | Sequence[_Text]";
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    if (!f.repeated) return "str | Sequence[SupportsFloat] | NDArray[Any]";  // "v1,v2" or a sequence
    return "SupportsFloat | Sequence[SupportsFloat] | NDArray[Any]";
  } else if constexpr (std::is_same_v<T, std::vector<int>> || std::is_same_v<T, std::vector<long>>) {
    return "SupportsIndex | Sequence[SupportsIndex] | NDArray[Any]";  // one value is a list of one
  } else if constexpr (std::is_same_v<T, std::optional<std::pair<double, double>>>) {
    return "Sequence[SupportsFloat]";  // (lo, hi)
  } else if constexpr (requires { typename T::value_type; }) {  // std::optional of a number
    return number_annotation<typename T::value_type>();
  } else {
    return number_annotation<T>();
  }
}

}  // namespace detail

/// The rows of `spec` as dicts: name, flag, cli, python, required, role, help_cli and help_python
/// (the help as each front end names the options), default (the Python value of the default).
template <class O>
py::list spec_rows(const app::OptionSpec<O>& spec) {
  py::list l;
  const O cli_defaults{};
  for (const auto& f : spec.fields()) {
    O defaults{};  // Python's
    if (f.python_default) f.python_default(defaults);
    py::dict e;
    e["name"] = f.name;
    e["flag"] = f.flag();
    e["cli"] = f.cli;
    e["python"] = f.python;
    e["required"] = f.required;
    e["role"] = static_cast<int>(f.role);
    e["help_cli"] = spec.named(f.described(), [](const app::OptionField<O>& g) { return g.cli_label(); });
    e["help_python"] = detail::python_help(spec, f);
    const auto value = [&](const O& o) {
      return std::visit(
          [&](const auto& a) -> py::object {
            using T = typename std::remove_cvref_t<decltype(a)>::value_type;
            return Convert<T>::to(a.get(o));
          },
          f.access);
    };
    e["default"] = value(defaults);
    e["default_cli"] = value(cli_defaults);
    l.append(e);
  }
  return l;
}

/// Every Python option of `spec`, on the options `opts(s)` returns.
template <class S, class O>
void add_spec_options(OptionTable<S>& t, const app::OptionSpec<O>& spec, std::function<O&(S&)> opts) {
  for (const auto& f : spec.fields()) {
    if (!f.python) continue;
    std::visit(
        [&](const auto& a) {
          using T = typename std::remove_cvref_t<decltype(a)>::value_type;
          detail::add_spec_entry<S, O>(t, f, a, opts, spec);
          t.annotate(f.name, detail::annotation<O, T>(f));
        },
        f.access);
    if (f.python_default) t.add_preset([d = f.python_default, opts](S& s) { d(opts(s)); });
    if (f.first) t.apply_first(f.name);
  }
  t.add_spec_rows([&spec] { return spec_rows(spec); });
}

/// threads and/or resume (app::run_options_spec), and progress.
template <class S>
void add_run_options(OptionTable<S>& t, bool threads, bool resume) {
  add_spec_options<S, app::RunRequest>(t, app::run_options_spec(threads, resume),
                                       [](S& s) -> app::RunRequest& { return s.run; });
  t.add_custom(
      "progress",
      [](S& s, py::handle h) {
        if (!h.is_none() && !PyCallable_Check(h.ptr()))
          raise_option_error("progress", detail::describe(h), "must be a function progress(done, total, unit)");
        s.run.progress = py::reinterpret_borrow<py::object>(h);
      },
      [](const S&) { return py::none(); },
      "progress(done, total, unit), called on the calling thread about ten times a second and at the end of each phase");
  t.annotate("progress", "Callable[[int, int, str], object]");
}

/// What a job function needs to know besides its table.
template <class S, class R>
struct JobDef {
  std::string function;  ///< Python name ("basin")
  std::string command;   ///< CLI command ("basin")
  std::vector<std::string> positional;  ///< keywords that may be given positionally, in order
  /// The job's files are its result (plot): written whether or not out is given, no scratch.
  bool always_writes = false;
  /// Sets the job's output paths: all into `scratch` if out was not given (nothing is written
  /// where the user looks), else those the Python call derives from out (scratch is null).
  std::function<void(S&, const ScratchDir*)> paths;
  std::function<R(const S&, const app::RunContext&)> run;
  /// Writes the result's files, stopping when `stop` is set (null: R::write(), which finishes).
  std::function<void(const R&, const std::atomic<bool>* stop)> write;
};

/// Runs the job of `def` for a Python call; returns the Held result (as a Python object).
template <class S, class R>
py::object call_job(const JobDef<S, R>& def, const OptionTable<S>& table, const py::args& args, const py::kwargs& kw) {
  S s = table.fresh();
  py::kwargs all;
  if (args.size() > def.positional.size())
    throw py::type_error(def.function + "() takes at most " + std::to_string(def.positional.size()) +
                         " positional argument(s)");
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (kw.contains(def.positional[i]))
      throw py::type_error(def.function + "() got multiple values for argument '" + def.positional[i] + "'");
    all[py::str(def.positional[i])] = args[i];
  }
  for (auto item : kw) all[item.first] = item.second;
  table.apply(s, all);

  auto held = std::make_shared<Held<R>>();
  held->command = def.command;
  held->written = def.always_writes || (all.contains("out") && !all["out"].is_none());
  std::unique_ptr<ScratchDir> scratch;
  if (!held->written) {
    if (s.run.resume) raise_option_error("resume", "", "needs out= (the checkpoint is kept beside it)");
    try {
      scratch = std::make_unique<ScratchDir>();
    } catch (...) {
      rethrow_as_python({});
    }
  }
  if (scratch) held->scratch = scratch->path().string();
  if (def.paths) def.paths(s, scratch.get());

  RunSettings rs;
  rs.progress = s.run.progress;
  rs.threads = s.run.threads;
  rs.resume = s.run.resume;
  rs.command_line = call_text(def.function, args, kw);
  rs.resume_hint = rs.command_line.substr(0, rs.command_line.size() - 1) +
                   (all.size() ? ", " : "") + "resume=True)";
  rs.names = &table.names();
  rs.poll = s.run.poll;
  JobRunner runner(rs);
  runner.run([&](const app::RunContext& ctx) { held->r = def.run(s, ctx); });

  const app::JobResult& r = held->r;
  if (const std::string why = r.failure(); !why.empty()) {
    py::object failure = py::module_::import("saunter").attr("NumericalFailure");
    PyErr_SetObject(failure.ptr(), py::str("no result: " + why).ptr());
    throw py::error_already_set();
  }
  // As the CLI: the files (an incomplete run writes what it can stand behind, or nothing).
  // On the runner's worker, so that Ctrl-C is seen while they are written (plot: while gnuplot runs).
  if (held->written)
    runner.run([&](const app::RunContext& ctx) {
      if (def.write) def.write(held->r, ctx.stop);
      else r.write();
    });
  py::object result = py::cast(std::static_pointer_cast<HeldResult>(held));
  if (runner.interrupted()) runner.raise_interruption(interruption_text(*held), result);
  return result;
}

/// Registers `def` as a module function with the table's docstring.
template <class S, class R>
void def_job(py::module_& m, std::shared_ptr<JobDef<S, R>> def, std::shared_ptr<OptionTable<S>> table,
             const std::string& intro) {
  m.def(
      def->function.c_str(),
      [def, table](py::args args, py::kwargs kw) { return call_job(*def, *table, args, kw); },
      table->doc(intro).c_str());
  // The keywords and their defaults, for saunter/__init__.py to give the function a signature.
  py::list params;
  const S defaults = table->fresh();
  for (const auto& e : table->entries()) params.append(py::make_tuple(e.name, e.get(defaults), e.help));
  m.attr("_options").attr("__setitem__")(def->function, py::make_tuple(py::cast(def->positional), params));
  m.attr("_spec").attr("__setitem__")(def->function, py::make_tuple(def->command, table->spec_rows()));
  // For the type stubs (python/make_stubs.py): each keyword's type, and the class of the result
  // (asked for later: the class is registered after its job).
  py::dict types;
  for (const auto& e : table->entries()) types[py::str(e.name)] = e.type;
  if (!py::hasattr(m, "_option_types")) m.attr("_option_types") = py::dict();
  if (!py::hasattr(m, "_job_results")) m.attr("_job_results") = py::dict();
  m.attr("_option_types").attr("__setitem__")(def->function, types);
  m.attr("_job_results").attr("__setitem__")(def->function,
                                              py::cpp_function([] { return py::type::of<Held<R>>(); }));
}

}  // namespace saunter::python
