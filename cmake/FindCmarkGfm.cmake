# libcmark-gfm and its extensions library (Debian libcmark-gfm-dev, libcmark-gfm-extensions-dev),
# which render the study's report.html with GitHub-flavoured tables. Debian ships a pkg-config file
# for the pair but no CMake config: pkg-config gives the hints, find_path/find_library decide, so
# that the package is found alike by the Release and the sanitizer (clang) builds and by consumers.
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(PC_CmarkGfm QUIET libcmark-gfm)
endif()
find_path(CmarkGfm_INCLUDE_DIR cmark-gfm.h HINTS ${PC_CmarkGfm_INCLUDE_DIRS})
find_path(CmarkGfm_EXTENSIONS_INCLUDE_DIR cmark-gfm-core-extensions.h HINTS ${PC_CmarkGfm_INCLUDE_DIRS})
find_library(CmarkGfm_LIBRARY cmark-gfm HINTS ${PC_CmarkGfm_LIBRARY_DIRS})
find_library(CmarkGfm_EXTENSIONS_LIBRARY cmark-gfm-extensions HINTS ${PC_CmarkGfm_LIBRARY_DIRS})
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(CmarkGfm REQUIRED_VARS CmarkGfm_INCLUDE_DIR CmarkGfm_EXTENSIONS_INCLUDE_DIR
  CmarkGfm_LIBRARY CmarkGfm_EXTENSIONS_LIBRARY)
if(CmarkGfm_FOUND AND NOT TARGET CmarkGfm::CmarkGfm)
  add_library(CmarkGfm::CmarkGfm INTERFACE IMPORTED)
  set_target_properties(CmarkGfm::CmarkGfm PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${CmarkGfm_INCLUDE_DIR};${CmarkGfm_EXTENSIONS_INCLUDE_DIR}"
    # The extensions library calls into the core one: it comes first on the link line.
    INTERFACE_LINK_LIBRARIES "${CmarkGfm_EXTENSIONS_LIBRARY};${CmarkGfm_LIBRARY}")
endif()
mark_as_advanced(CmarkGfm_INCLUDE_DIR CmarkGfm_EXTENSIONS_INCLUDE_DIR CmarkGfm_LIBRARY CmarkGfm_EXTENSIONS_LIBRARY)
