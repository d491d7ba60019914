add_executable(saunter main.cpp cli_common.cpp simulate.cpp models.cpp fixed_point.cpp continue.cpp bifurcation.cpp
  compare.cpp basin.cpp basin_sweep.cpp basin_flags.cpp evaluate.cpp train.cpp learning_study.cpp training_flags.cpp suggestions.cpp
  plot.cpp)
target_link_libraries(saunter PRIVATE saunter::app CLI11::CLI11 saunter_warnings)
include(GNUInstallDirs)
install(TARGETS saunter RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
