# The installed package, end to end (CTest label `install`), in three steps run with cmake -P:
#   MODE=install   cmake --install the build into WORK_DIR/prefix, then check the installed headers:
#                  none includes a header of a private dependency or a saunter header not installed.
#   MODE=consumer  configure, build and run examples/consumer against the prefix alone; check its
#                  output and that it was compiled with saunter's -march (EXPECT_FLAGS).
#   MODE=headers   configure and build tests/install/header_check: every installed header on its own.
#   MODE=relocated the prefix copied to a fresh folder outside both trees, then run with the source and
#                  build trees hidden (a private mount namespace, `unshare -rm`, with an empty tmpfs over
#                  each; where that is not allowed, run beside them): `saunter study --quick`, `saunter
#                  evaluate` of the shipped policy, examples/consumer built and run against the copy, and
#                  the one-line errors when the shipped data is missing. MODE=relocated-inner is that run.
# Inputs: MODE, BUILD_DIR, SOURCE_DIR, WORK_DIR, GENERATOR, CXX_COMPILER, EXPECT_FLAGS (consumer),
# RELOCATED (relocated-inner: the folder holding the copies).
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
  foreach(f share/saunter/policies/arc-foot-ddpg-per.json share/saunter/models/arc_foot.toml share/saunter/initial_states.csv bin/saunter)
    if(NOT EXISTS ${prefix}/${f})
      message(FATAL_ERROR "not installed: ${f}")
    endif()
  endforeach()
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

elseif(MODE STREQUAL "relocated")
  # A fresh folder outside the source and build trees (removed at the end, kept if the test fails).
  if(DEFINED ENV{TMPDIR} AND IS_DIRECTORY "$ENV{TMPDIR}")
    set(tmp "$ENV{TMPDIR}")
  else()
    set(tmp /tmp)
  endif()
  string(RANDOM LENGTH 10 tag)
  file(REAL_PATH ${tmp} tmp)  # the program names its data by its canonical path
  set(relocated ${tmp}/saunter-relocated-${tag})
  file(MAKE_DIRECTORY ${relocated})
  file(COPY ${prefix} DESTINATION ${relocated})
  file(COPY ${SOURCE_DIR}/examples/consumer DESTINATION ${relocated})
  file(COPY ${CMAKE_CURRENT_LIST_FILE} DESTINATION ${relocated})
  # No path of the source tree compiled into the program (the build tree's share/saunter is a link
  # to the source data/, so this covers a compile-time data path too).
  file(STRINGS ${relocated}/prefix/bin/saunter found REGEX "${SOURCE_DIR}/")
  if(found)
    list(GET found 0 first)
    message(FATAL_ERROR "bin/saunter holds a path of the source tree: ${first}")
  endif()
  set(inner ${CMAKE_COMMAND} -DMODE=relocated-inner -DRELOCATED=${relocated} -DBUILD_DIR=${BUILD_DIR}
    -DSOURCE_DIR=${SOURCE_DIR} -DGENERATOR=${GENERATOR} -DCXX_COMPILER=${CXX_COMPILER} -P ${relocated}/install_test.cmake)
  set(inner_line "")
  foreach(arg IN LISTS inner)  # each word quoted for sh (the generator may hold spaces)
    string(APPEND inner_line " '${arg}'")
  endforeach()
  # The build tree first: it may lie inside the source tree, which is hidden second.
  execute_process(COMMAND unshare -rm sh -c "mount -t tmpfs none '${BUILD_DIR}' && mount -t tmpfs none '${SOURCE_DIR}' && true"
    RESULT_VARIABLE ns_rc OUTPUT_QUIET ERROR_QUIET)
  if(ns_rc EQUAL 0)
    run(unshare -rm sh -c "mount -t tmpfs none '${BUILD_DIR}' && mount -t tmpfs none '${SOURCE_DIR}' && exec ${inner_line}")
  else()
    message(STATUS "no private mount namespace here (unshare -rm): running with the trees in place, from the copy")
    run(${inner})
  endif()
  message(STATUS "${run_output}")
  file(REMOVE_RECURSE ${relocated})

elseif(MODE STREQUAL "relocated-inner")
  set(prefix ${RELOCATED}/prefix)
  set(saunter ${prefix}/bin/saunter)
  if(EXISTS ${BUILD_DIR}/CMakeCache.txt OR EXISTS ${SOURCE_DIR}/CMakeLists.txt)
    message(STATUS "the source and build trees are in place (not hidden)")
  else()
    message(STATUS "the source and build trees are hidden")
  endif()
  # The quick study reads the shipped policy: its report names the installed copy.
  string(TIMESTAMP t0 "%s")
  run(${saunter} study --quick --threads 2 --out ${RELOCATED}/study)
  string(TIMESTAMP t1 "%s")
  math(EXPR seconds "${t1} - ${t0}")
  message(STATUS "saunter study --quick: ${seconds} s")
  file(READ ${RELOCATED}/study/compare/compare.meta.json meta)
  string(FIND "${meta}" "\"policy:${prefix}/share/saunter/policies/arc-foot-ddpg-per.json\"" at)
  if(at EQUAL -1 OR NOT EXISTS ${RELOCATED}/study/report.md)
    message(FATAL_ERROR "the study's comparison does not name the installed policy ${prefix}/share/saunter/policies/arc-foot-ddpg-per.json:\n${meta}")
  endif()
  run(${saunter} evaluate ${prefix}/share/saunter/policies/arc-foot-ddpg-per.json --slopes 2 --per-slope 1 --steps 20
    --window 5 --threads 2 --out ${RELOCATED}/evaluation.csv)
  if(NOT run_output MATCHES "wrote ${RELOCATED}/evaluation.csv" OR NOT EXISTS ${RELOCATED}/evaluation.csv)
    message(FATAL_ERROR "saunter evaluate of the installed policy:\n${run_output}")
  endif()
  # examples/consumer against the copied prefix alone.
  run(${CMAKE_COMMAND} -S ${RELOCATED}/consumer -B ${RELOCATED}/consumer-build -G ${GENERATOR}
    -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
    -DCMAKE_BUILD_TYPE=Release)
  run(${CMAKE_COMMAND} --build ${RELOCATED}/consumer-build)
  run(${RELOCATED}/consumer-build/arc_foot_gait)
  if(NOT run_output MATCHES "stable, spectral radius 0\\.319003")
    message(FATAL_ERROR "arc_foot_gait from the copied prefix:\n${run_output}")
  endif()
  # Without the shipped data, one line naming where it looked; SAUNTER_DATA_DIR overrides the lookup.
  file(RENAME ${prefix}/share/saunter ${prefix}/share/saunter.away)
  execute_process(COMMAND ${saunter} study --quick --out ${RELOCATED}/study-nodata RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  file(RENAME ${prefix}/share/saunter.away ${prefix}/share/saunter)
  string(REGEX MATCHALL "\n" lines "${err}")
  list(LENGTH lines count)
  if(NOT rc EQUAL 2 OR NOT count EQUAL 1 OR NOT err MATCHES "shipped data .*not found beside ${prefix}/bin/saunter: looked in .*${prefix}/share/saunter")
    message(FATAL_ERROR "saunter study without share/saunter (exit ${rc}):\n${err}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -E env SAUNTER_DATA_DIR=${RELOCATED}/nowhere ${saunter} study --quick
    --out ${RELOCATED}/study-nodata RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(NOT rc EQUAL 2 OR NOT err MATCHES "^[^\n]*SAUNTER_DATA_DIR=${RELOCATED}/nowhere: [^\n]*\n$")
    message(FATAL_ERROR "saunter study with SAUNTER_DATA_DIR naming no folder (exit ${rc}):\n${err}")
  endif()
  message(STATUS "from the copied prefix: study, evaluate, consumer and the missing-data errors as expected")

else()
  message(FATAL_ERROR "install_test.cmake: MODE must be install, consumer, headers, relocated or relocated-inner")
endif()
