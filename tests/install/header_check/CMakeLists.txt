# Compiles every installed saunter header on its own (one translation unit each), against only the
# installed tree and the public dependencies the package finds: a header that leans on another
# include, on a header that is not installed, or on a private dependency's headers fails here.
cmake_minimum_required(VERSION 3.20)
project(saunter_header_check LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(saunter REQUIRED)
get_target_property(include_dirs saunter::core INTERFACE_INCLUDE_DIRECTORIES)
list(GET include_dirs 0 include_dir)
file(GLOB_RECURSE headers RELATIVE ${include_dir} ${include_dir}/saunter/*.hpp)
if(NOT headers)
  message(FATAL_ERROR "no saunter headers under ${include_dir}")
endif()
set(sources "")
foreach(h IN LISTS headers)
  string(MAKE_C_IDENTIFIER "${h}" name)
  set(tu ${CMAKE_CURRENT_BINARY_DIR}/tu/${name}.cpp)
  file(CONFIGURE OUTPUT ${tu} CONTENT "#include \"${h}\"\n")
  list(APPEND sources ${tu})
endforeach()
list(LENGTH headers count)
message(STATUS "saunter header check: ${count} headers")

add_library(header_check OBJECT ${sources})
# Every exported library (app too, once installed), for their include directories and public dependencies.
set(libs saunter::util saunter::core saunter::analysis saunter::learn)
if(TARGET saunter::app)
  list(APPEND libs saunter::app)
endif()
target_link_libraries(header_check PRIVATE ${libs})
target_compile_options(header_check PRIVATE -Wall -Wextra -Wpedantic)
