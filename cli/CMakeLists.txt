add_executable(saunter main.cpp cli_common.cpp bifurcation.cpp simulate.cpp models.cpp fixed_point.cpp continue.cpp)
target_link_libraries(saunter PRIVATE saunter::analysis saunter::core CLI11::CLI11 saunter_warnings)
