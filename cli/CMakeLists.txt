# Everything of the command line but main(): the `saunter` executable, and the CLI fuzz target
# (fuzz/), which parses argument lists with the same subcommands.
add_library(saunter_cli_objects OBJECT cli_common.cpp command_table.cpp simulate.cpp models.cpp fixed_point.cpp
  continue.cpp design_map.cpp bifurcation.cpp compare.cpp metastability.cpp basin.cpp basin_sweep.cpp evaluate.cpp train.cpp
  learning_study.cpp suggestions.cpp plot.cpp study.cpp process_group.cpp)
target_link_libraries(saunter_cli_objects PUBLIC saunter::app CLI11::CLI11 PRIVATE saunter_warnings)
target_include_directories(saunter_cli_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
saunter_precompile(saunter_cli_objects <CLI/CLI.hpp>)
if(SAUNTER_HAVE_MPI)
  target_link_libraries(saunter_cli_objects PUBLIC saunter_dist)
  target_compile_definitions(saunter_cli_objects PUBLIC SAUNTER_HAVE_MPI)
endif()

# cpu_check.cpp refuses, in one line, a CPU without the extensions of SAUNTER_ARCH (instead of a
# SIGILL); it is compiled for baseline x86-64 so that it runs there, and build_target.cpp (compiled
# like the rest) tells it what the rest may use.
add_executable(saunter main.cpp build_target.cpp cpu_check.cpp)
target_link_libraries(saunter PRIVATE saunter_cli_objects saunter_warnings)
target_compile_definitions(saunter PRIVATE SAUNTER_ARCH_NAME="${SAUNTER_ARCH}")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(cpu_check.cpp PROPERTIES COMPILE_OPTIONS "-march=x86-64;-mtune=generic")
endif()
include(GNUInstallDirs)
install(TARGETS saunter RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
