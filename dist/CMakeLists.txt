# The distributed layer: saunter's parallel loops over the ranks of an MPI job (ItemDistributor
# over MPI). Only util below it; MPI stays in here (the CLI links it when MPI is found).
add_library(saunter_dist src/mpi_distributor.cpp)
target_include_directories(saunter_dist PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(saunter_dist PUBLIC saunter::util PRIVATE MPI::MPI_CXX saunter_warnings)
