add_executable(saunter main.cpp cli_common.cpp bifurcation.cpp simulate.cpp models.cpp fixed_point.cpp continue.cpp compare.cpp basin.cpp basin_sweep.cpp basin_common.cpp evaluate.cpp train.cpp learning_setup.cpp learning_study.cpp)
target_link_libraries(saunter PRIVATE saunter::analysis saunter::learn saunter::core CLI11::CLI11 saunter_warnings)
