# Installation of the libraries as the CMake package `saunter` (find_package(saunter) gives saunter::util,
# saunter::core, saunter::analysis, saunter::learn, ...). One call per library target:
#
#   saunter_install_library(<target> [EXPORT_NAME <name>])   # the name after saunter::, default: <target> without "saunter_"
#
# and one saunter_install_package() after the last of them.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(SAUNTER_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/saunter" CACHE STRING
  "Where the saunter CMake package files are installed, relative to the prefix")
mark_as_advanced(SAUNTER_INSTALL_CMAKEDIR)

# Installs <target> into the export set saunterTargets, with the headers of its public include
# directories. Those directories are rewritten as $<BUILD_INTERFACE:dir> plus
# $<INSTALL_INTERFACE:include>, so a target keeps its plain target_include_directories(... PUBLIC
# ${CMAKE_CURRENT_SOURCE_DIR}/include) and adding a library to the package stays this one call.
# Only *.hpp under those directories is installed: private headers belong in src/ (e.g. lib/src/sim/detail/).
function(saunter_install_library target)
  cmake_parse_arguments(arg "" "EXPORT_NAME" "" ${ARGN})
  if(NOT arg_EXPORT_NAME)
    string(REGEX REPLACE "^saunter_" "" arg_EXPORT_NAME "${target}")
  endif()
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${arg_EXPORT_NAME})

  get_target_property(dirs ${target} INTERFACE_INCLUDE_DIRECTORIES)
  if(dirs)
    set(rewritten "")
    get_property(installed GLOBAL PROPERTY SAUNTER_INSTALLED_HEADER_DIRS)
    foreach(dir IN LISTS dirs)
      if(dir MATCHES "^\\$<")  # already a generator expression: the target chose for itself
        list(APPEND rewritten "${dir}")
        continue()
      endif()
      list(APPEND rewritten "$<BUILD_INTERFACE:${dir}>")
      if(NOT dir IN_LIST installed)  # lib/include is shared by util, core and learn: install it once
        install(DIRECTORY "${dir}/" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
        set_property(GLOBAL APPEND PROPERTY SAUNTER_INSTALLED_HEADER_DIRS "${dir}")
        list(APPEND installed "${dir}")
      endif()
    endforeach()
    list(APPEND rewritten "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
    list(REMOVE_DUPLICATES rewritten)
    set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${rewritten}")
  endif()

  install(TARGETS ${target} EXPORT saunterTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

# The export set, saunterConfig.cmake (with the find_dependency calls) and saunterConfigVersion.cmake.
function(saunter_install_package)
  install(EXPORT saunterTargets NAMESPACE saunter:: FILE saunterTargets.cmake DESTINATION ${SAUNTER_INSTALL_CMAKEDIR})
  # Static libraries carry their private link dependencies ($<LINK_ONLY:...>) to the consumer's link
  # line, so the package must find those too (their libraries, not their headers).
  get_target_property(core_type saunter_core TYPE)
  if(core_type STREQUAL "STATIC_LIBRARY")
    set(SAUNTER_STATIC_LIBRARIES ON)
  else()
    set(SAUNTER_STATIC_LIBRARIES OFF)
  endif()
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/saunterConfig.cmake.in
    ${PROJECT_BINARY_DIR}/saunterConfig.cmake INSTALL_DESTINATION ${SAUNTER_INSTALL_CMAKEDIR})
  # Same major version, and before 1.0 the same minor one: the 0.x interfaces are not stable.
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/saunterConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/saunterConfig.cmake ${PROJECT_BINARY_DIR}/saunterConfigVersion.cmake
    ${PROJECT_SOURCE_DIR}/cmake/FindSuiteSparse.cmake ${PROJECT_SOURCE_DIR}/cmake/FindCmarkGfm.cmake
    DESTINATION ${SAUNTER_INSTALL_CMAKEDIR})
endfunction()
