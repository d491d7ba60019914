add_library(saunter_analysis
  src/walk_summary.cpp
  src/finite_difference_jacobian.cpp
  src/periodic_map.cpp
  src/floquet.cpp
  src/fixed_point.cpp
  src/fixed_point_search.cpp
  src/continuation.cpp
  src/bifurcation_curve.cpp
  src/design_map.cpp
  src/closed_loop.cpp
  src/energy_baseline.cpp
  src/perturbed_starts.cpp
  src/comparison_checkpoint.cpp
  src/controller_comparison.cpp
  src/orbit_diagram.cpp
  src/orbit_gaits.cpp
  src/lyapunov_blocks.cpp
  src/orbit_checkpoint.cpp
  src/walk_terrain.cpp
  src/gait_table.cpp src/policy_evaluation.cpp src/metastability_walks.cpp
  src/metastability_chain.cpp src/mfpt_extrapolation.cpp src/first_passage_estimate.cpp
  src/basin_grid.cpp src/attractor_registry.cpp src/basin_map.cpp src/basin_output.cpp src/cell_mapping.cpp src/basin_sweep.cpp src/detail/sparse_graph.cpp src/detail/item_codec.cpp
  src/detail/codim2_test_functions.cpp src/detail/pd_normal_form.cpp
  src/stats/stratified_bootstrap.cpp src/stats/robust_aggregate.cpp src/stats/probability_of_improvement.cpp
  src/stats/permutation_test.cpp src/stats/performance_profile.cpp src/stats/distributions.cpp src/stats/welch_test.cpp src/stats/power_analysis.cpp
)
add_library(saunter::analysis ALIAS saunter_analysis)
target_include_directories(saunter_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(saunter_analysis PUBLIC saunter::core PRIVATE saunter_warnings NLopt::nlopt SuiteSparse::SuiteSparse)
saunter_precompile(saunter_analysis)
