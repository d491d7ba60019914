# The application layer: one job per command (options + run context -> result that writes its
# files, gives its JSON document and its report). Every front end (the CLI, Python) calls these.
add_library(saunter_app
  src/model_spec.cpp
  src/run_inputs.cpp
  src/common_options.cpp
  src/models_job.cpp
  src/result_table.cpp
  src/start_state.cpp
  src/terrain_settings.cpp
  src/metastability_job.cpp
  src/resumable_run.cpp
  src/simulate_job.cpp
  src/fixed_point_job.cpp
  src/continue_job.cpp
  src/design_map_job.cpp
  src/bifurcation_job.cpp
  src/orbit_tables.cpp
  src/basin_settings.cpp
  src/basin_job.cpp
  src/basin_tables.cpp
  src/basin_sweep_job.cpp
  src/compare_job.cpp
  src/evaluate_job.cpp
  src/training_spec.cpp
  src/training_task.cpp
  src/learning_setup.cpp
  src/train_job.cpp
  src/learning_study_job.cpp
  src/learning_tables.cpp
  src/learning_statistics.cpp
  src/plot_job.cpp
  src/study_job.cpp
  src/study_options.cpp
  src/shipped_data.cpp
  src/study_pipeline.cpp
  src/study_stages.cpp
  src/study_html.cpp
  src/study_report.cpp
  src/study_report_gait.cpp
  src/study_report_basins.cpp
  src/study_report_compare.cpp
  src/study_report_learning.cpp
  src/study_report_terrain.cpp
  src/study_report_design.cpp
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
  src/detail/figures_metastability.cpp
  src/detail/figures_design.cpp
)
add_library(saunter::app ALIAS saunter_app)
target_include_directories(saunter_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(saunter_app PUBLIC saunter::analysis saunter::learn saunter::core PRIVATE saunter_warnings)
target_link_libraries(saunter_app PRIVATE ${CMAKE_DL_LIBS})  # dl_iterate_phdr (shipped_data.cpp)
target_link_libraries(saunter_app PRIVATE CmarkGfm::CmarkGfm)  # report.html (study_html.cpp)
saunter_precompile(saunter_app)
# The shipped data (data/) is found at run time relative to the binary (app/shipped_data.hpp): installed
# under <prefix>/${CMAKE_INSTALL_DATADIR}/saunter, and in the build tree as the same path under the build
# folder, a link to the source data/ (so the build tree needs no copy and no compile-time source path).
include(GNUInstallDirs)
set(SAUNTER_DATA_SUBDIR "${CMAKE_INSTALL_DATADIR}/saunter")
if(IS_ABSOLUTE "${SAUNTER_DATA_SUBDIR}")
  message(FATAL_ERROR "saunter: CMAKE_INSTALL_DATADIR must be relative to the prefix (the data is found relative to the binary)")
endif()
set_source_files_properties(src/shipped_data.cpp PROPERTIES COMPILE_DEFINITIONS SAUNTER_DATA_SUBDIR="${SAUNTER_DATA_SUBDIR}")
get_filename_component(saunter_data_parent "${PROJECT_BINARY_DIR}/${SAUNTER_DATA_SUBDIR}" DIRECTORY)
file(MAKE_DIRECTORY "${saunter_data_parent}")
file(CREATE_LINK "${PROJECT_SOURCE_DIR}/data" "${PROJECT_BINARY_DIR}/${SAUNTER_DATA_SUBDIR}" SYMBOLIC)
install(DIRECTORY "${PROJECT_SOURCE_DIR}/data/" DESTINATION "${SAUNTER_DATA_SUBDIR}")
