# A program outside the saunter tree that uses the installed libraries:
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<saunter prefix> && cmake --build build-consumer
cmake_minimum_required(VERSION 3.20)
project(saunter_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

# Brings saunter::app, saunter::analysis, saunter::core, ... and with them saunter's -march (saunter::arch).
find_package(saunter 0.1 REQUIRED)

add_executable(arc_foot_gait main.cpp)
target_link_libraries(arc_foot_gait PRIVATE saunter::app saunter::analysis saunter::core)
