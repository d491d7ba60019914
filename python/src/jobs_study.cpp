// The study job: the seed paper's study as a pipeline of the other jobs, written as out/report.md
// and out/report.html. Its stages write their files as they finish (so that a stopped study keeps
// them), so it writes into out (default "study") whether or not out= is given, as plot does.
#include <pybind11/stl.h>

#include "jobs.hpp"
#include "saunter/app/study_job.hpp"

namespace saunter::python {
namespace {

struct StudyCall {
  app::StudyOptions o;
  RunOptions run;
};

}  // namespace

void init_study_job(py::module_& m) {
  using S = StudyCall;
  auto t = std::make_shared<OptionTable<S>>();
  add_spec_options<S, app::StudyOptions>(*t, app::study_options_spec(), [](S& s) -> app::StudyOptions& { return s.o; });
  add_run_options(*t, true, false);

  auto def = std::make_shared<JobDef<S, app::StudyResult>>();
  def->function = "study";
  def->command = "study";
  def->positional = {};
  def->always_writes = true;
  def->run = [](const S& s, const app::RunContext& ctx) { return app::run_study(s.o, ctx); };
  def_job(m, def, t,
          "The seed paper's study in one run (`saunter study`): out/report.md and a self-contained "
          "out/report.html with figures; finished stages are reused on a rerun (docs/study.md). Returns a "
          "StudyResult: report (the text of report.md), stages.");

  using H = Held<app::StudyResult>;
  ResultClass<app::StudyResult>(m, "StudyResult")
      .def_property_readonly("out", [](const H& h) { return h.r.options.out; })
      .def_property_readonly("report", [](const H& h) { return h.r.report_md; }, "the text of report.md")
      .def_property_readonly("stages", [](const H& h) {
        py::list l;
        for (const auto& st : h.r.stages) {
          py::dict d;
          d["name"] = st.name;
          d["reused"] = st.reused;
          d["seconds"] = st.seconds;
          d["figures"] = st.figures;
          l.append(d);
        }
        return l;
      }, "one dict per stage: name (its folder under out), reused, seconds, figures")
      .def("__repr__", [](const H& h) {
        return "StudyResult(" + h.r.options.out + ", " + std::to_string(h.r.stages.size()) + " stages)";
      });
}

}  // namespace saunter::python
