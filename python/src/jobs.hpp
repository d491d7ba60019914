#pragma once
// A job called from Python: keyword arguments into the job's options (options.hpp), the job run by
// the JobRunner, its result held for Python (HeldResult), and its files written only when `out` is
// given (then exactly the files the CLI writes for the same options).
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "common.hpp"
#include "job_runner.hpp"
#include "objects.hpp"
#include "options.hpp"
#include "saunter/app/job_result.hpp"
#include "saunter/app/model_spec.hpp"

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
  /// One column per coordinate (NaN where a row has no state).
  void add_states(const std::vector<std::string>& names, const std::vector<StateVector>& rows) {
    for (std::size_t j = 0; j < names.size(); ++j) {
      std::vector<double> c(rows.size());
      for (std::size_t i = 0; i < rows.size(); ++i)
        c[i] = static_cast<Eigen::Index>(j) < rows[i].size() ? rows[i][static_cast<Eigen::Index>(j)] : NAN;
      add(names[j], c);
    }
  }
  /// mult_re_k, mult_im_k for k = 1..d (NaN where a row has fewer multipliers), as in the CSVs.
  void add_multipliers(const std::vector<std::vector<std::complex<double>>>& rows, int d) {
    for (int k = 0; k < d; ++k) {
      std::vector<double> re(rows.size()), im(rows.size());
      for (std::size_t i = 0; i < rows.size(); ++i) {
        const bool has = k < static_cast<int>(rows[i].size());
        re[i] = has ? rows[i][static_cast<std::size_t>(k)].real() : NAN;
        im[i] = has ? rows[i][static_cast<std::size_t>(k)].imag() : NAN;
      }
      add("mult_re_" + std::to_string(k + 1), re);
      add("mult_im_" + std::to_string(k + 1), im);
    }
  }
  py::object table() const { return python::table(d_); }

 private:
  py::dict d_;
};

template <class R>
using ResultClass = py::class_<Held<R>, HeldResult, std::shared_ptr<Held<R>>>;

/// Settings of a run that the CLI takes as flags outside the options struct.
struct RunOptions {
  int threads = 0;
  bool resume = false;
  py::object progress = py::none();
  std::function<void()> poll;  ///< see RunSettings::poll
};

/// Adds model, params, rtol, integrator, t_max for the ModelSpec that `spec(s)` returns.
template <class S, class Get>
void add_model_options(OptionTable<S>& t, Get spec) {
  t.add_custom(
      "model",
      [spec](S& s, py::handle h) {
        if (h.is_none()) return;
        if (py::isinstance<PyModel>(h)) {
          const auto& pm = h.cast<const PyModel&>();
          spec(s).model = pm.ptr->name();
          spec(s).params = pm.params;
        } else {
          spec(s).model = Convert<std::string>::from(h, "model");
        }
      },
      [spec](const S& s) { return py::str(spec(const_cast<S&>(s)).model); },
      "walker model: arc-foot, compass-gait, simplest, rimless, or a saunter.Model");
  t.add("params", [spec](S& s) -> std::string& { return spec(s).params; },
        "TOML parameter file overriding the built-in parameters");
  t.add("rtol", [spec](S& s) -> double& { return spec(s).rtol; }, "relative tolerance of the swing-phase integration");
  t.add("integrator", [spec](S& s) -> std::string& { return spec(s).integrator; }, "fast (DOP853) or sundials (CVODES)");
  t.add("t_max", [spec](S& s) -> std::optional<double>& { return spec(s).t_max; },
        "longest step duration before 'no heel strike' (None: the model's)");
}

/// The spec a controller argument of a job stands for (OptionError on `name` otherwise).
std::string controller_spec(py::handle h, const std::string& name);

/// A controller option: a spec string as --controller takes it, a saunter.Controller made from a
/// spec, or a saunter.Policy (its file). Jobs run specs, so a Python function is refused here
/// (saunter.StepMap takes one).
template <class S>
void add_controller_option(OptionTable<S>& t, std::function<std::string&(S&)> member, const std::string& name = "controller",
                           const std::string& field = "controller") {
  t.add_custom(
      name,
      [member, name](S& s, py::handle h) {
        if (h.is_none()) return;
        member(s) = controller_spec(h, name);
      },
      [member](const S& s) { return py::str(member(const_cast<S&>(s))); },
      "controller spec (docs/control.md): passive, torque:U, energy:k=K,eref=E, energy:k=K,ref=SLOPE, "
      "energy-best, linear:FILE, policy:FILE; or a saunter.Policy",
      {field});
}

/// `out`: where the CLI's files go. Not given (None): nothing is written; the job's own files
/// (checkpoints) go to a scratch directory that is removed after the call.
template <class S>
void add_out_option(OptionTable<S>& t, std::function<std::string&(S&)> member, const std::string& help) {
  t.add_custom(
      "out",
      [member](S& s, py::handle h) {
        if (!h.is_none()) member(s) = Convert<std::string>::from(h, "out");
      },
      [](const S&) { return py::none(); }, help + " (None: no file is written)");
}

template <class S>
void add_run_options(OptionTable<S>& t, bool threads, bool resume) {
  if (threads)
    t.add("threads", [](S& s) -> int& { return s.run.threads; }, "worker threads (0: all cores); results never depend on it");
  if (resume)
    t.add("resume", [](S& s) -> bool& { return s.run.resume; },
          "continue an interrupted run from the checkpoint beside `out` (same options; needs out)");
  t.add_custom(
      "progress",
      [](S& s, py::handle h) {
        if (!h.is_none() && !PyCallable_Check(h.ptr()))
          raise_option_error("progress", detail::describe(h), "must be a function progress(done, total, unit)");
        s.run.progress = py::reinterpret_borrow<py::object>(h);
      },
      [](const S&) { return py::none(); },
      "progress(done, total, unit), called on the calling thread about ten times a second and at the end of each phase");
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
};

/// Runs the job of `def` for a Python call; returns the Held result (as a Python object).
template <class S, class R>
py::object call_job(const JobDef<S, R>& def, const OptionTable<S>& table, const py::args& args, const py::kwargs& kw) {
  S s;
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
  if (held->written) {
    try {
      py::gil_scoped_release nogil;
      r.write();
    } catch (...) {
      rethrow_as_python(table.names());
    }
  }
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
  S defaults{};
  for (const auto& e : table->entries()) params.append(py::make_tuple(e.name, e.get(defaults), e.help));
  m.attr("_options").attr("__setitem__")(def->function, py::make_tuple(py::cast(def->positional), params));
}

}  // namespace saunter::python
