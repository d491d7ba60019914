add_executable(saunter main.cpp cli_common.cpp simulate.cpp models.cpp fixed_point.cpp continue.cpp bifurcation.cpp
  compare.cpp basin.cpp basin_sweep.cpp basin_flags.cpp evaluate.cpp train.cpp learning_study.cpp training_flags.cpp suggestions.cpp
  plot.cpp study.cpp process_group.cpp)
target_link_libraries(saunter PRIVATE saunter::app CLI11::CLI11 saunter_warnings)
if(SAUNTER_HAVE_MPI)
  target_link_libraries(saunter PRIVATE saunter_dist)
  target_compile_definitions(saunter PRIVATE SAUNTER_HAVE_MPI)
endif()
include(GNUInstallDirs)
install(TARGETS saunter RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
