include(GoogleTest)

set(saunter_test_sources
  test_support.cpp
  alloc_counter.cpp
  util/parallel_test.cpp
  model/arc_foot_biped_test.cpp
  model/simplest_walker_test.cpp
  model/rimless_wheel_test.cpp
  model/parameter_direction_test.cpp
  sim/dop853_test.cpp
  sim/step_map_test.cpp
  sim/terrain_test.cpp
  sim/ensemble_step_map_test.cpp
  sim/simd_target_test.cpp
  sim/step_jacobian_test.cpp
  sim/step_parameter_jacobian_test.cpp
  sim/integrator_agreement_test.cpp
  sim/sensitivity_agreement_test.cpp
  control/controller_test.cpp
  io/io_test.cpp
  analysis/walk_summary_test.cpp
  analysis/metastability_walks_test.cpp
  analysis/orbit_diagram_test.cpp
  analysis/fixed_point_test.cpp
  analysis/continuation_test.cpp
  analysis/bifurcation_curve_test.cpp analysis/detail/codim2_test_functions_test.cpp analysis/detail/pd_normal_form_test.cpp
  analysis/controller_comparison_test.cpp
  cli/cli_test.cpp
  cli/bifurcation_cli_test.cpp
  cli/analysis_cli_test.cpp cli/compare_cli_test.cpp
  analysis/attractor_registry_test.cpp analysis/basin_map_test.cpp analysis/cell_mapping_test.cpp analysis/basin_sweep_test.cpp cli/basin_cli_test.cpp io/png_image_test.cpp io/partial_results_test.cpp
  learn/mlp_test.cpp learn/ddpg_learner_test.cpp learn/shipped_policy_test.cpp
  learn/sum_tree_test.cpp learn/replay_buffer_test.cpp
  util/binary_codec_test.cpp
  util/resources_test.cpp util/atomic_file_test.cpp util/format_test.cpp util/output_lock_test.cpp util/output_path_test.cpp util/output_set_test.cpp
  learn/learn_fixtures.cpp learn/unit_lanes_test.cpp
  learn/walking_env_test.cpp analysis/policy_evaluation_test.cpp cli/evaluate_cli_test.cpp
  learn/trainer_test.cpp cli/train_cli_test.cpp cli/shipped_policy_cli_test.cpp cli/learning_study_cli_test.cpp
  golden/golden_files.cpp cli/golden_cli_test.cpp app/jobs_test.cpp analysis/sparse_graph_test.cpp
  analysis/metastability_chain_test.cpp analysis/mfpt_extrapolation_test.cpp analysis/first_passage_estimate_test.cpp
  control/energy_schedule_test.cpp analysis/energy_baseline_test.cpp
  app/plot_job_test.cpp app/study_job_test.cpp app/shipped_data_test.cpp cli/study_cli_test.cpp app/detail/csv_table_test.cpp app/detail/gnuplot_script_test.cpp app/detail/plot_style_test.cpp app/detail/child_process_test.cpp app/study_html_test.cpp app/result_table_test.cpp app/basin_sweep_table_test.cpp app/orbit_table_test.cpp app/learning_table_test.cpp app/learning_statistics_test.cpp app/metastability_job_test.cpp app/run_inputs_test.cpp app/model_spec_test.cpp
  cli/plot_cli_test.cpp cli/bad_input_test.cpp cli/design_map_cli_test.cpp
  analysis/stats/stratified_bootstrap_test.cpp analysis/stats/robust_aggregate_test.cpp analysis/stats/probability_of_improvement_test.cpp
  analysis/stats/performance_profile_test.cpp analysis/stats/distributions_test.cpp analysis/stats/welch_test_test.cpp analysis/stats/power_analysis_test.cpp analysis/stats/permutation_test_test.cpp
)
# The threaded tests alone (the ThreadSanitizer stage of scripts/sanitize.sh builds only these):
# the parallel loop, the trainer and its replay, basins, cell maps, basin sweeps, orbit diagrams,
# evaluations, comparisons, the metastability walks and chain, and the CLI runs that use threads, signals and output locks.
set(saunter_threaded_test_sources test_support.cpp alloc_counter.cpp util/parallel_test.cpp sim/ensemble_step_map_test.cpp
  learn/learn_fixtures.cpp learn/trainer_test.cpp learn/replay_buffer_test.cpp analysis/basin_map_test.cpp analysis/cell_mapping_test.cpp
  analysis/basin_sweep_test.cpp analysis/orbit_diagram_test.cpp analysis/policy_evaluation_test.cpp analysis/attractor_registry_test.cpp
  cli/basin_cli_test.cpp cli/bifurcation_cli_test.cpp cli/evaluate_cli_test.cpp cli/train_cli_test.cpp
  cli/learning_study_cli_test.cpp analysis/controller_comparison_test.cpp cli/compare_cli_test.cpp
  analysis/metastability_walks_test.cpp analysis/metastability_chain_test.cpp analysis/bifurcation_curve_test.cpp
  analysis/stats/stratified_bootstrap_test.cpp)
option(SAUNTER_TESTS_THREADED_ONLY "Build saunter_tests from the threaded tests alone (the ThreadSanitizer stage)" OFF)
if(SAUNTER_TESTS_THREADED_ONLY)
  add_executable(saunter_tests ${saunter_threaded_test_sources})
else()
  add_executable(saunter_tests ${saunter_test_sources})
endif()
target_link_libraries(saunter_tests PRIVATE saunter::app saunter::analysis saunter::learn saunter::core GTest::gtest_main saunter_warnings)
# lib/src: the tests of private helpers (sim/detail/dop853.hpp) include them from where they live.
target_include_directories(saunter_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/lib/src)
target_compile_definitions(saunter_tests PRIVATE
  SAUNTER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SAUNTER_EXE="$<TARGET_FILE:saunter>")
add_dependencies(saunter_tests saunter)
saunter_precompile(saunter_tests <gtest/gtest.h>)
# The fault-injection tests (label fault, docs/reliability.md): a study signalled at each boundary,
# writes that fail part-way, edited stage and checkpoint files, competing runs and lock folders,
# a missing TMPDIR; with fault.disk_full below, `ctest -L fault` runs them alone. Each test is
# discovered once: the fault ones with the label, the others without.
set(saunter_fault_tests "StudyJob.AStopAtEachBoundary*:StudyJob.AStoppedStudy*:StudyCli.ASignalBetweenJobsOrStages*:StudyJob.WritesTheReportAndReusesItsStages:OutputLock.*:OutputSet.*:AtomicFileTest.*:AtomicFile.*:Cli.AFailedWrite*:BasinCli.ASecondRun*:PartialResultsTest.*:LearningStudyCli.AnInterruptedStudyResumes*:TrainCli.AnInterruptedRunResumes*")
gtest_discover_tests(saunter_tests DISCOVERY_TIMEOUT 60 WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  TEST_FILTER "${saunter_fault_tests}" PROPERTIES LABELS fault)
gtest_discover_tests(saunter_tests DISCOVERY_TIMEOUT 60 WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  TEST_FILTER "-${saunter_fault_tests}")

if(SAUNTER_BUILD_BENCHMARKS)
  add_executable(saunter_bench bench/step_map_bench.cpp bench/learn_bench.cpp)
  target_link_libraries(saunter_bench PRIVATE saunter::learn saunter::core benchmark::benchmark saunter_warnings)
endif()

# The scripted tests run with the module's interpreter (python/cmake/SaunterPython.cmake: the first
# python3 that imports NumPy, Debian's where a pyenv or venv python3 comes first on PATH), not with
# whichever python3 FindPython3 would take from PATH.
if(Python_EXECUTABLE)
  set(Python3_EXECUTABLE "${Python_EXECUTABLE}")
endif()
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  # Every command on a full disk (a small tmpfs; needs root, else skipped): one line naming the file,
  # exit 1, the earlier files as they were, and a rerun with room that completes the set.
  add_test(NAME fault.disk_full COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/fault/disk_full.py
    $<TARGET_FILE:saunter> ${PROJECT_SOURCE_DIR})
  set_tests_properties(fault.disk_full PROPERTIES LABELS fault SKIP_RETURN_CODE 77 TIMEOUT 900 COST 300)
  # The ensemble's per-target kernels stay inside their dispatch: no function of the binaries uses
  # an instruction beyond SAUNTER_ARCH unless it is a kernel's (scripts/check_simd_dispatch.py).
  set(_saunter_dispatch_arch "")
  if(SAUNTER_ARCH_RUNS)
    set(_saunter_dispatch_arch "${SAUNTER_ARCH}")
  endif()
  set(_saunter_dispatch_binaries $<TARGET_FILE:saunter>)
  if(TARGET saunter_python)
    list(APPEND _saunter_dispatch_binaries $<TARGET_FILE:saunter_python>)
  endif()
  add_test(NAME simd_dispatch COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/check_simd_dispatch.py
    ${_saunter_dispatch_binaries} --arch=${_saunter_dispatch_arch})
  # The layers run one way (docs/architecture.md): every include of the tree is checked.
  add_test(NAME layering COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/check_layers.py)
  # docs/plotting.md as a user runs it: its commands, then its pandas/matplotlib snippets (skipped,
  # exit 77, where no Python has pandas and matplotlib).
  add_test(NAME plotting_docs COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/check_plotting_docs.py
    $<TARGET_FILE:saunter> ${PROJECT_SOURCE_DIR}/docs/plotting.md)
  set_tests_properties(plotting_docs PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900 COST 800)
  # The generated blocks of docs/ (docs/compare.md's table) are what their runs give now: a number
  # there cannot go stale (scripts/docs_tables.py --update writes them after a change moves them).
  add_test(NAME docs_tables COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/docs_tables.py
    $<TARGET_FILE:saunter> --check)
  set_tests_properties(docs_tables PROPERTIES TIMEOUT 300 COST 600)
endif()

# report.html in a real browser (label browser): the committed study report (docs/study/report.md
# and its figures) rendered by the study's own code (saunter_report_html, without rerunning the
# study), opened in headless Chromium through the DevTools protocol (browser/report_in_chromium.py);
# skipped (exit 77) only where there is no chromium.
if(NOT SAUNTER_TESTS_THREADED_ONLY)
  add_executable(saunter_report_html browser/report_html_main.cpp)
  target_link_libraries(saunter_report_html PRIVATE saunter::app saunter_warnings)
  if(Python3_Interpreter_FOUND)
    add_test(NAME browser.report COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/browser/report_in_chromium.py
      --render $<TARGET_FILE:saunter_report_html> --report ${PROJECT_SOURCE_DIR}/docs/study/report.md
      --work ${CMAKE_CURRENT_BINARY_DIR}/browser_work)
    # The checker's own test: the page spoilt one way each (tables as text, an image that does not
    # decode, a console error, an exception, a table wider than the page, a blank page) must fail.
    add_test(NAME browser.checker COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/browser/report_in_chromium.py
      --render $<TARGET_FILE:saunter_report_html> --report ${PROJECT_SOURCE_DIR}/docs/study/report.md
      --work ${CMAKE_CURRENT_BINARY_DIR}/browser_checker_work --self-test)
    set_tests_properties(browser.report browser.checker PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 180)
  endif()
endif()

# MPI (docs/distributed.md): `mpirun -np 1/2/3 saunter <sweep>` writes the single-process run's
# files byte for byte, and a killed run resumes on another rank count (label mpi). As root mpirun
# needs --allow-run-as-root; --oversubscribe runs 3 ranks on fewer cores (for correctness only).
if(SAUNTER_HAVE_MPI AND Python3_Interpreter_FOUND AND MPIEXEC_EXECUTABLE)
  foreach(case bifurcation bifurcation-lanes bifurcation-continue basin basin-rough basin-cell basin-gcm basin-sweep basin-sweep-cell compare evaluate metastability learning-study train
               resume compare-resume basin-sweep-resume train-resume lost-rank)
    add_test(NAME mpi.${case} COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_identical.py ${case}
      --saunter $<TARGET_FILE:saunter> --mpirun ${MPIEXEC_EXECUTABLE} --work ${CMAKE_CURRENT_BINARY_DIR}/mpi_work)
    set_tests_properties(mpi.${case} PROPERTIES LABELS mpi TIMEOUT 900 RESOURCE_LOCK mpi)
  endforeach()
endif()

# The Python module (python/, docs/python.md): pytest, one CTest per file (label python).
if(SAUNTER_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# The installed package (label install): cmake --install into a prefix under the build tree, then
# examples/consumer and every installed header built against that prefix alone (install/install_test.cmake).
set(saunter_install_test ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
  -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_test -DGENERATOR=${CMAKE_GENERATOR} -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
  "-DEXPECT_FLAGS=$<TARGET_PROPERTY:saunter_arch,INTERFACE_COMPILE_OPTIONS>")
add_test(NAME install.prefix COMMAND ${saunter_install_test} -DMODE=install -P ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.cmake)
add_test(NAME install.consumer COMMAND ${saunter_install_test} -DMODE=consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.cmake)
add_test(NAME install.headers COMMAND ${saunter_install_test} -DMODE=headers -P ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.cmake)
# The installed saunter without its checkout: a copy of the prefix run with the source and build trees hidden.
add_test(NAME install.relocated COMMAND ${saunter_install_test} -DMODE=relocated -P ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.cmake)
set_tests_properties(install.prefix install.consumer install.headers install.relocated PROPERTIES LABELS install)
set_tests_properties(install.prefix PROPERTIES FIXTURES_SETUP saunter_installed)
set_tests_properties(install.consumer install.headers install.relocated PROPERTIES FIXTURES_REQUIRED saunter_installed)
# Started first: on a fresh build tree the header check is the longest test (every header compiled once).
set_tests_properties(install.prefix PROPERTIES COST 1000)
set_tests_properties(install.headers PROPERTIES COST 900)

# The jobs' option descriptions against the CLI made from them (links the CLI's objects, which the
# main test binary does not).
if(NOT SAUNTER_TESTS_THREADED_ONLY)
  add_executable(saunter_option_tests cli/option_spec_test.cpp)
  target_link_libraries(saunter_option_tests PRIVATE saunter_cli_objects GTest::gtest_main saunter_warnings)
  gtest_discover_tests(saunter_option_tests DISCOVERY_TIMEOUT 60)
endif()
