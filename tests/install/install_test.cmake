# The installed package, end to end (CTest label `install`), in three steps run with cmake -P:
#   MODE=install   cmake --install the build into WORK_DIR/prefix, then check the installed headers:
#                  none includes a header of a private dependency or a saunter header not installed.
#   MODE=consumer  configure, build and run examples/consumer against the prefix alone; check its
#                  output and that it was compiled with saunter's -march (EXPECT_FLAGS).
#   MODE=headers   configure and build tests/install/header_check: every installed header on its own.
# Inputs: MODE, BUILD_DIR, SOURCE_DIR, WORK_DIR, GENERATOR, CXX_COMPILER, EXPECT_FLAGS.
cmake_minimum_required(VERSION 3.20)

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " cmd "${ARGN}")
    message(FATAL_ERROR "failed (${rc}): ${cmd}\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

set(prefix ${WORK_DIR}/prefix)
# Only the prefix: no path of the source or build tree, and no system-wide saunter.
set(configure_args -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_PREFIX_PATH=${prefix}
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)

if(MODE STREQUAL "install")
  # Installed over the previous run's prefix, so that files which did not change keep their times
  # and the header check recompiles only what changed; files this install did not write are removed,
  # so the prefix holds exactly the install (install_manifest.txt).
  run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
  file(STRINGS ${BUILD_DIR}/install_manifest.txt manifest)
  file(GLOB_RECURSE present ${prefix}/*)
  foreach(f IN LISTS present)
    if(NOT f IN_LIST manifest)
      file(REMOVE ${f})
    endif()
  endforeach()
  foreach(f lib/cmake/saunter/saunterConfig.cmake lib/cmake/saunter/saunterConfigVersion.cmake
            lib/cmake/saunter/saunterTargets.cmake lib/libsaunter_util.a lib/libsaunter_core.a lib/libsaunter_analysis.a
            lib/libsaunter_learn.a lib/libsaunter_app.a include/saunter/analysis/fixed_point.hpp
            include/saunter/app/fixed_point_job.hpp)
    if(NOT EXISTS ${prefix}/${f})
      message(FATAL_ERROR "not installed: ${f}")
    endif()
  endforeach()
  # Private dependencies (linked privately, their headers must not reach a consumer): SUNDIALS,
  # NLopt, SuiteSparse, toml++, libpng, and oneTBB (the parallel engine keeps it out of its header).
  set(private "^(cvode|cvodes|ida|idas|arkode|kinsol|sundials|nvector|sunnonlinsol|sunlinsol|sunmatrix|sunmemory)/|^nlopt|^(cs|umfpack|cholmod|SuiteSparse_config|amd|colamd|camd|ccolamd)\\.h$|^suitesparse/|^toml\\+\\+/|^png\\.h$|^pngconf\\.h$|^(tbb|oneapi)/")
  file(GLOB_RECURSE headers RELATIVE ${prefix}/include ${prefix}/include/*)
  set(problems "")
  foreach(h IN LISTS headers)
    file(STRINGS ${prefix}/include/${h} lines REGEX "^[ \t]*#[ \t]*include")
    foreach(line IN LISTS lines)
      if(line MATCHES "#[ \t]*include[ \t]*[<\"]([^>\"]+)[>\"]")
        set(inc ${CMAKE_MATCH_1})
        if(inc MATCHES "${private}")
          string(APPEND problems "\n  ${h} includes <${inc}> (a private dependency)")
        elseif(inc MATCHES "^saunter/" AND NOT EXISTS ${prefix}/include/${inc})
          string(APPEND problems "\n  ${h} includes ${inc}, which is not installed")
        endif()
      endif()
    endforeach()
  endforeach()
  if(problems)
    message(FATAL_ERROR "installed headers:${problems}")
  endif()
  # The private helpers of the fast path (lib/src/sim/detail) are not installed: no public header needs them.
  file(GLOB private_installed ${prefix}/include/saunter/sim/detail/*)
  if(private_installed)
    message(FATAL_ERROR "installed: ${private_installed} (private headers of lib/src/sim/detail)")
  endif()
  list(LENGTH headers count)
  message(STATUS "installed into ${prefix}; ${count} headers, none includes a private dependency")

elseif(MODE STREQUAL "consumer")
  set(build ${WORK_DIR}/consumer)
  file(REMOVE_RECURSE ${build})
  run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/consumer -B ${build} ${configure_args}
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_EXPORT_COMPILE_COMMANDS=ON)
  run(${CMAKE_COMMAND} --build ${build})
  # The consumer compiles with saunter's code-generation flags (the same -march as the libraries).
  file(READ ${build}/compile_commands.json commands)
  foreach(flag IN LISTS EXPECT_FLAGS)
    string(FIND "${commands}" "${flag}" at)
    if(at EQUAL -1)
      message(FATAL_ERROR "the consumer was not compiled with ${flag}:\n${commands}")
    endif()
  endforeach()
  run(${build}/arc_foot_gait)
  message(STATUS "arc_foot_gait:\n${run_output}")
  # Newton's gait and multipliers (docs/analysis.md, tests/golden/fixed_point_newton), and a basin
  # whose every cell has an outcome, many of them on the gait.
  foreach(expected
      "fixed point: theta1 0\\.399463, dtheta1 -1\\.63313, dtheta2 1\\.75185 \\(5 Newton iterations"
      "multiplier: 0\\.116262 \\+ 0\\.297063i" "multiplier: 0\\.116262 - 0\\.297063i" "multiplier: -0\\.024421 \\+ 0i"
      "stable, spectral radius 0\\.319003"
      "basin 400 cells: converged [1-9][0-9]*, .*attractors 1\n")
    if(NOT run_output MATCHES "${expected}")
      message(FATAL_ERROR "arc_foot_gait: no match for '${expected}' in:\n${run_output}")
    endif()
  endforeach()

elseif(MODE STREQUAL "headers")
  # Kept between runs: a header is compiled again only when it, or what it includes, changed (the
  # first run compiles every header, each parsing Eigen: minutes on two cores).
  set(build ${WORK_DIR}/headers)
  # No build type: -O0, as the check is about what compiles, not about code.
  run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install/header_check -B ${build} ${configure_args})
  run(${CMAKE_COMMAND} --build ${build} --parallel 2)  # ~80 translation units, each parsing Eigen
  message(STATUS "every installed header compiles on its own")

else()
  message(FATAL_ERROR "install_test.cmake: MODE must be install, consumer or headers")
endif()
