// The extension module saunter._saunter; python/saunter/__init__.py is its public face.
#include <pybind11/stl/filesystem.h>

#include "common.hpp"
#include "saunter/app/shipped_data.hpp"
#include "saunter/io/run_metadata.hpp"

PYBIND11_MODULE(_saunter, m) {
  using namespace saunter::python;
  m.doc() = "saunter's C++ core: models, step maps, controllers and one function per CLI command (docs/python.md).";
  m.attr("__version__") = saunter::saunter_version();
  m.def(
      "data_dir",
      [] {
        try {
          return saunter::app::shipped_data_dir();
        } catch (...) {
          rethrow_as_python({});
        }
      },
      "The folder of saunter's shipped data (models/, policies/, initial_states.csv): $SAUNTER_DATA_DIR, else "
      "share/saunter beside or above the extension (inside the installed package for a wheel, <build>/share/saunter "
      "in the build tree, <prefix>/share/saunter for cmake --install). ValueError naming where it looked if none.");
  init_errors(m);
  init_results(m);
  init_models(m);
  init_controllers(m);
  init_step_map(m);
  init_gait_jobs(m);
  init_design_map_job(m);
  init_basin_jobs(m);
  init_learning_jobs(m);
  init_plot_job(m);
  init_study_job(m);
  init_metastability_job(m);
}
