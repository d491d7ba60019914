// The basin jobs: basin (direct, simple and generalized cell mapping) and basin_sweep.
#include <pybind11/stl.h>

#include "jobs.hpp"
#include "saunter/analysis/basin_output.hpp"
#include "saunter/app/basin_job.hpp"
#include "saunter/app/basin_sweep_job.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/parse_number.hpp"

namespace saunter::python {
namespace {

// A per-cell quantity as an array shaped like the grid, the last axis first (numpy's order for
// cells numbered first axis fastest): shape (n2, n1) for a slice, so that imshow(origin="lower",
// extent=result.extent) puts axis 1 to the right and axis 2 upwards.
template <class T, class F>
py::array_t<T> cell_array(const analysis::BasinMap& m, F value) {
  std::vector<py::ssize_t> shape;
  for (int k = m.grid.dim() - 1; k >= 0; --k) shape.push_back(static_cast<py::ssize_t>(m.grid.axes[static_cast<std::size_t>(k)].cells));
  py::array_t<T> a(shape);
  T* p = a.mutable_data();
  for (std::size_t c = 0; c < m.cells.size(); ++c) p[c] = value(m.cells[c]);
  return a;
}

py::list axes_list(const WalkerModel& model, const analysis::BasinGrid& g) {
  py::list l;
  const auto names = g.axis_names(model);
  for (int k = 0; k < g.dim(); ++k) {
    const auto& a = g.axes[static_cast<std::size_t>(k)];
    std::vector<double> centres;
    for (long i = 0; i < a.cells; ++i) centres.push_back(g.centre(k, i));
    py::dict d;
    d["name"] = names[static_cast<std::size_t>(k)];
    d["lo"] = a.lo;
    d["hi"] = a.hi;
    d["cells"] = a.cells;
    d["centres"] = to_array(centres);
    if (a.coordinate < 0) d["direction"] = to_array(a.direction);
    l.append(py::module_::import("types").attr("SimpleNamespace")(**d));
  }
  return l;
}

py::list attractor_list(const WalkerModel& model, const std::vector<analysis::Attractor>& atts,
                        const std::vector<long>& cells, long total) {
  py::list l;
  for (std::size_t i = 0; i < atts.size(); ++i) {
    const auto& a = atts[i];
    py::dict d;
    d["id"] = a.id;
    d["period"] = a.period;
    d["orbit"] = to_array(a.orbit, model.section_dim());
    d["step_periods"] = to_array(a.step_periods);
    d["gait_period"] = a.gait_period;
    d["spectral_radius"] = a.spectral_radius;
    d["multipliers"] = to_array(a.multipliers);
    const long n = i < cells.size() ? cells[i] : 0;
    d["cells"] = n;
    d["fraction"] = static_cast<double>(n) / static_cast<double>(std::max(1L, total));
    l.append(py::module_::import("types").attr("SimpleNamespace")(**d));
  }
  return l;
}

// ---- basin ------------------------------------------------------------------------------------

struct BasinCall {
  app::BasinOptions o;
  RunOptions run;
};

void init_basin(py::module_& m) {
  using S = BasinCall;
  auto t = std::make_shared<OptionTable<S>>();
  add_spec_options<S, app::BasinOptions>(*t, app::basin_options_spec(), [](S& s) -> app::BasinOptions& { return s.o; });
  add_run_options(*t, true, true);

  auto def = std::make_shared<JobDef<S, app::BasinResult>>();
  def->function = "basin";
  def->command = "basin";
  def->positional = {"model"};
  def->paths = [](S& s, const ScratchDir* scratch) {
    if (!scratch) return;
    s.o.out = scratch->file("basin.csv");
    s.o.attractors.clear();
    s.o.png.clear();
  };
  def->run = [](const S& s, const app::RunContext& ctx) { return app::run_basin(s.o, ctx); };
  def_job(m, def, t,
          "A basin-of-attraction map over a slice (or box) of the section state (`saunter basin`), by direct "
          "simulation of every cell or by simple / generalized cell mapping. Returns a BasinResult: attractor "
          "(id per cell, 0 if it did not converge) and label arrays shaped like the grid (last axis first), "
          "extent, axes, attractors, counts, cells (the cell CSV's columns), image().");

  using H = Held<app::BasinResult>;
  ResultClass<app::BasinResult>(m, "BasinResult")
      .def_property_readonly("model", [](const H& h) { return h.r.model->name(); })
      .def_property_readonly("controller", [](const H& h) { return h.r.controller; })
      .def_property_readonly("method", [](const H& h) { return analysis::to_string(h.r.method); })
      .def_property_readonly("slope", [](const H& h) { return h.r.base.slope; })
      .def_property_readonly("base", [](const H& h) { return to_array(h.r.base.section); }, "the base section state")
      .def_property_readonly("elapsed_seconds", [](const H& h) { return h.r.elapsed_seconds; },
                             "wall time of the map itself (what the CLI reports)")
      .def_property_readonly("shape", [](const H& h) {
        py::tuple t(h.r.map.grid.dim());
        for (int k = 0; k < h.r.map.grid.dim(); ++k)
          t[static_cast<std::size_t>(k)] = h.r.map.grid.axes[static_cast<std::size_t>(h.r.map.grid.dim() - 1 - k)].cells;
        return t;
      }, "the shape of the cell arrays: (n2, n1) for a slice")
      .def_property_readonly("axes", [](const H& h) { return axes_list(*h.r.model, h.r.map.grid); },
                             "per axis: name, lo, hi, cells, centres (and direction in direction mode)")
      .def_property_readonly("extent", [](const H& h) {
        py::list e;
        for (const auto& a : h.r.map.grid.axes) {
          e.append(a.lo);
          e.append(a.hi);
        }
        return py::tuple(e);
      }, "(lo1, hi1, lo2, hi2[, lo3, hi3]) for matplotlib's imshow")
      .def_property_readonly("attractor", [](const H& h) {
        return cell_array<std::int32_t>(h.r.map, [](const analysis::CellOutcome& o) { return o.attractor; });
      }, "attractor id (>= 1) each cell converged to, 0 if it did not")
      .def_property_readonly("label", [](const H& h) {
        return cell_array<std::int8_t>(h.r.map, [](const analysis::CellOutcome& o) { return static_cast<std::int8_t>(o.label); });
      }, "outcome code per cell: an index into saunter.CELL_LABELS")
      .def_property_readonly("steps_to_converge", [](const H& h) {
        return cell_array<std::int32_t>(h.r.map, [](const analysis::CellOutcome& o) { return o.steps_to_converge; });
      }, "first step within the tolerance of the attractor (-1 if it did not converge)")
      .def_property_readonly("steps_to_fall", [](const H& h) {
        return cell_array<std::int32_t>(h.r.map, [](const analysis::CellOutcome& o) { return o.steps_to_fall; });
      }, "1-based step that fell (-1 if it did not fall)")
      .def_property_readonly("probability", [](const H& h) {
        return cell_array<double>(h.r.map, [](const analysis::CellOutcome& o) { return o.probability; });
      }, "gcm: probability of the labelled outcome (NaN for the other methods)")
      .def_property_readonly("unheld", [](const H& h) { return to_array(h.r.unheld, h.r.model->section_dim()); },
                             "cell mappings: orbit points reached from the slice that lie outside the mapped grid")
      .def_property_readonly("counts", [](const H& h) {
        const auto& c = h.r.counts;
        py::dict d;
        d["total"] = c.total;
        d["converged"] = c.converged;
        d["walking"] = c.walking;
        d["fell"] = c.fell;
        d["invalid"] = c.invalid;
        d["outside"] = c.outside;
        d["unfinished"] = c.unfinished;
        d["per_attractor"] = c.per_attractor;
        return d;
      })
      .def_property_readonly("attractors", [](const H& h) {
        return attractor_list(*h.r.model, h.r.map.attractors, h.r.counts.per_attractor, h.r.counts.total);
      }, "the stable gaits found: id, period, orbit, step_periods, gait_period, spectral_radius, multipliers, "
         "cells, fraction")
      .def_property_readonly("cells", [](const H& h) {
        return table_of(app::basin_cells_table(*h.r.model, h.r.map));
      }, "one row per cell (first axis fastest), the cell CSV's columns; NaN where a value does not apply")
      .def(
          "image",
          [](const H& h, int pixel) {
            const RgbImage img = [&] {
              try {
                return analysis::basin_image(h.r.map, pixel);
              } catch (...) {
                rethrow_as_python({});
              }
            }();
            py::array_t<std::uint8_t> a({img.height(), img.width(), 3});
            std::copy(img.bytes().begin(), img.bytes().end(), a.mutable_data());
            return a;
          },
          py::arg("pixel") = 1,
          "the map in the colours of the CLI's PNG as a height x width x 3 uint8 array (top row = highest value "
          "of axis 2; imshow(img, extent=result.extent) without origin='lower')")
      .def("__repr__", [](const H& h) {
        const auto& c = h.r.counts;
        std::string s = "BasinResult(" + h.r.model->name() + ", " + analysis::to_string(h.r.method) + ", slope " +
                        format_g(h.r.base.slope) + ", " + std::to_string(c.total) + " cells: " +
                        std::to_string(c.converged) + " converged to " + std::to_string(h.r.map.attractors.size()) +
                        " attractor(s), " + std::to_string(c.fell) + " fell, " + std::to_string(c.walking) + " walking";
        if (c.unfinished > 0) s += ", " + std::to_string(c.unfinished) + " unfinished";
        if (!h.r.map.complete()) s += "; stopped after " + std::to_string(h.r.map.finished_rows()) + " rows";
        return s + ")";
      });
}

// ---- basin-sweep ------------------------------------------------------------------------------

struct BasinSweepCall {
  app::BasinSweepJobOptions o;
  RunOptions run;
};

void init_basin_sweep(py::module_& m) {
  using S = BasinSweepCall;
  auto t = std::make_shared<OptionTable<S>>();
  add_spec_options<S, app::BasinSweepJobOptions>(*t, app::basin_sweep_options_spec(),
                                                 [](S& s) -> app::BasinSweepJobOptions& { return s.o; });
  add_run_options(*t, true, true);

  auto def = std::make_shared<JobDef<S, app::BasinSweepResult>>();
  def->function = "basin_sweep";
  def->command = "basin-sweep";
  def->positional = {"model"};
  def->paths = [](S& s, const ScratchDir* scratch) {
    if (scratch) s.o.out = scratch->file("basin_sweep.csv");
  };
  def->run = [](const S& s, const app::RunContext& ctx) { return app::run_basin_sweep(s.o, ctx); };
  def_job(m, def, t,
          "Basin size over slope (`saunter basin-sweep`): at each slope a basin map over the same cells. Returns a "
          "BasinSweepResult: rows (the CSV's columns: per slope one row per attractor, then walking, fell, "
          "invalid, outside) and slopes (per slope its counts and attractors).");

  using H = Held<app::BasinSweepResult>;
  ResultClass<app::BasinSweepResult>(m, "BasinSweepResult")
      .def_property_readonly("model", [](const H& h) { return h.r.model->name(); })
      .def_property_readonly("controller", [](const H& h) { return h.r.controller; })
      .def_property_readonly("rows", [](const H& h) {
        return table_of(h.r.table());
      }, "the CSV's rows and columns (NaN where a value does not apply)")
      .def_property_readonly("slopes", [](const H& h) {
        py::list l;
        for (const auto& s : h.r.slopes) {
          std::vector<analysis::Attractor> atts;
          std::vector<long> cells;
          for (const auto& a : s.attractors) {
            atts.push_back(a.attractor);
            cells.push_back(a.cells);
          }
          py::list al = attractor_list(*h.r.model, atts, cells, s.total);
          for (std::size_t i = 0; i < s.attractors.size(); ++i) al[i].attr("branch") = s.attractors[i].branch;
          py::dict d;
          d["slope"] = s.slope;
          d["total"] = s.total;
          d["walking"] = s.walking;
          d["fell"] = s.fell;
          d["invalid"] = s.invalid;
          d["outside"] = s.outside;
          d["attractors"] = al;
          l.append(py::module_::import("types").attr("SimpleNamespace")(**d));
        }
        return l;
      }, "per slope: slope, total, walking, fell, invalid, outside and its attractors (with their branch)")
      .def("__repr__", [](const H& h) {
        return "BasinSweepResult(" + h.r.model->name() + ", " + std::to_string(h.r.slopes.size()) + " of " +
               std::to_string(h.r.sweep.slope_count) + " slopes)";
      });
}

}  // namespace

void init_basin_jobs(py::module_& m) {
  // The codes of BasinResult.label: the enumerators of CellLabel in order.
  constexpr std::size_t n = static_cast<std::size_t>(analysis::CellLabel::unfinished) + 1;
  py::tuple labels(n);
  for (std::size_t i = 0; i < n; ++i) labels[i] = analysis::to_string(static_cast<analysis::CellLabel>(i));
  m.attr("CELL_LABELS") = labels;
  init_basin(m);
  init_basin_sweep(m);
}

}  // namespace saunter::python
