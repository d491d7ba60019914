# The application layer: one job per command (options + run context -> result that writes its
# files, gives its JSON document and its report). Every front end (the CLI, Python) calls these.
add_library(saunter_app
  src/model_spec.cpp
  src/start_state.cpp
  src/resumable_run.cpp
  src/simulate_job.cpp
  src/fixed_point_job.cpp
  src/continue_job.cpp
  src/bifurcation_job.cpp
  src/basin_settings.cpp
  src/basin_job.cpp
  src/basin_sweep_job.cpp
  src/compare_job.cpp
  src/evaluate_job.cpp
  src/training_spec.cpp
  src/learning_setup.cpp
  src/train_job.cpp
  src/learning_study_job.cpp
  src/plot_job.cpp
  src/study_job.cpp
  src/study_options.cpp
  src/study_pipeline.cpp
  src/study_stages.cpp
  src/study_html.cpp
  src/study_report.cpp
  src/study_report_gait.cpp
  src/study_report_basins.cpp
  src/study_report_compare.cpp
  src/study_report_learning.cpp
  src/study_report_claims.cpp
  src/detail/csv_table.cpp
  src/detail/gnuplot_script.cpp
  src/detail/child_process.cpp
  src/detail/gnuplot_process.cpp
  src/detail/plot_style.cpp
  src/detail/figures.cpp
  src/detail/figures_walk.cpp
  src/detail/figures_orbit.cpp
  src/detail/figures_basin.cpp
  src/detail/figures_learning.cpp
)
add_library(saunter::app ALIAS saunter_app)
target_include_directories(saunter_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(saunter_app PUBLIC saunter::analysis saunter::learn saunter::core PRIVATE saunter_warnings)
# The study finds the shipped policy in the source tree it was built from, as the tests do.
set_source_files_properties(src/study_job.cpp PROPERTIES COMPILE_DEFINITIONS SAUNTER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
