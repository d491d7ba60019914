// saunter.JobResult: what every job's result has (complete, failure, json(), report(), write()).
#include <sstream>

#include "jobs.hpp"
#include "saunter/util/parse_number.hpp"

namespace saunter::python {

std::string controller_spec(py::handle h, const std::string& name) {
  if (py::isinstance<py::str>(h) || py::hasattr(h, "__fspath__")) return Convert<std::string>::from(h, name);
  if (py::isinstance<PyController>(h)) {
    const auto& c = h.cast<const PyController&>();
    if (!c.spec.empty()) return c.spec;
  } else if (py::hasattr(h, "_policy_network") && py::hasattr(h, "path")) {
    return "policy:" + py::str(h.attr("path")).cast<std::string>();
  }
  if (PyCallable_Check(h.ptr()) || py::isinstance<PyController>(h))
    raise_option_error(name, detail::describe(h),
                       "jobs run controller specs; a Python function drives saunter.StepMap (step, walk, newton, "
                       "search), or write it as a policy file");
  raise_option_error(name, detail::describe(h), "must be a controller spec (docs/control.md) or a saunter.Policy");
}

std::vector<std::string> name_list(py::handle h, const std::string& name) {
  if (detail::is_text(h)) return split_commas(detail::text_of(h));
  return Convert<std::vector<std::string>>::from(h, name);
}

std::vector<double> number_list(py::handle h, const std::string& name) {
  if (detail::is_text(h)) {
    try {
      return parse_double_list(detail::text_of(h), name);
    } catch (...) {
      rethrow_as_python({});
    }
  }
  return Convert<std::vector<double>>::from(h, name);
}

namespace {

// The report as the CLI prints it; without its "wrote <file>" lines when nothing was written.
std::string report_text(const HeldResult& h) {
  std::ostringstream os;
  const app::JobResult& r = h.job();
  if (!r.failure().empty()) return "no result: " + r.failure() + "\n";
  if (!r.complete() && !r.reports_when_incomplete()) return interruption_text(h) + "\n";
  r.report(os);
  if (h.written) return os.str();
  std::istringstream in(os.str());
  std::string out, line;
  while (std::getline(in, line)) {
    if (line.rfind("wrote ", 0) == 0) continue;
    // A path into the scratch directory names no file the user has ("-> <scratch>/policy.json").
    for (std::size_t p; !h.scratch.empty() && (p = line.find(h.scratch)) != std::string::npos;) {
      const std::size_t e = line.find(' ', p);
      line.replace(p, e == std::string::npos ? std::string::npos : e - p, "(no file: out= not given)");
    }
    out += line + "\n";
  }
  return out;
}

}  // namespace

void init_results(py::module_& m) {
  m.attr("_options") = py::dict();
  m.attr("_spec") = py::dict();  // job -> (CLI command, rows of its option description)
  py::class_<HeldResult, std::shared_ptr<HeldResult>>(
      m, "JobResult",
      "The result of a job: the numbers as NumPy arrays and Python objects (see each result's attributes), "
      "and, as the CLI gives them, report() (the text), json() (the --json document) and write() (the files).")
      .def_property_readonly("command", [](const HeldResult& h) { return h.command; }, "the CLI command of the job")
      .def_property_readonly("complete", [](const HeldResult& h) { return h.job().complete(); },
                             "False if the run was stopped before its end")
      .def_property_readonly("interruption", [](const HeldResult& h) -> py::object {
        if (h.job().complete()) return py::none();
        return py::str(interruption_text(h));
      }, "for a stopped run: what was kept and how to resume (None for a complete run)")
      .def_property_readonly("written", [](const HeldResult& h) { return h.written; },
                             "whether the job's files were written (out= was given)")
      .def("json", [](const HeldResult& h) { return to_python(h.job().json()); },
           "the JSON document of `saunter <command> --json` as Python objects")
      .def("report", &report_text, "the text `saunter <command>` prints")
      .def(
          "write",
          [](const HeldResult& h) {
            if (!h.written)
              raise_option_error("out", "", "was not given: call the job with out=... to write its files");
            try {
              py::gil_scoped_release nogil;
              h.job().write();
            } catch (...) {
              rethrow_as_python({});
            }
          },
          "write the job's files again (CSV, meta.json, images) where out= said")
      // Read-only (each attribute is converted afresh when read): a copy is the result itself, as
      // for a tuple. Pickled, it is a saunter.StoredResult (__reduce__, python/saunter/__init__.py).
      .def("__copy__", [](py::object self) { return self; })
      .def("__deepcopy__", [](py::object self, py::handle) { return self; }, py::arg("memo"))
      .def("__str__", [](const HeldResult& h) {
        std::string s = report_text(h);
        if (!s.empty() && s.back() == '\n') s.pop_back();  // print() adds its own
        return s;
      });
}

}  // namespace saunter::python
