# Debian's SuiteSparse 5.x ships no CMake config: find CXSparse, UMFPACK and CHOLMOD directly.
find_path(SuiteSparse_INCLUDE_DIR cs.h PATH_SUFFIXES suitesparse)
find_library(SuiteSparse_CXSPARSE_LIBRARY cxsparse)
find_library(SuiteSparse_UMFPACK_LIBRARY umfpack)
find_library(SuiteSparse_CHOLMOD_LIBRARY cholmod)
find_library(SuiteSparse_CONFIG_LIBRARY suitesparseconfig)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(SuiteSparse REQUIRED_VARS SuiteSparse_INCLUDE_DIR
  SuiteSparse_CXSPARSE_LIBRARY SuiteSparse_UMFPACK_LIBRARY SuiteSparse_CHOLMOD_LIBRARY SuiteSparse_CONFIG_LIBRARY)
if(SuiteSparse_FOUND AND NOT TARGET SuiteSparse::SuiteSparse)
  add_library(SuiteSparse::SuiteSparse INTERFACE IMPORTED)
  set_target_properties(SuiteSparse::SuiteSparse PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${SuiteSparse_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${SuiteSparse_CXSPARSE_LIBRARY};${SuiteSparse_UMFPACK_LIBRARY};${SuiteSparse_CHOLMOD_LIBRARY};${SuiteSparse_CONFIG_LIBRARY}")
endif()
mark_as_advanced(SuiteSparse_INCLUDE_DIR SuiteSparse_CXSPARSE_LIBRARY SuiteSparse_UMFPACK_LIBRARY
  SuiteSparse_CHOLMOD_LIBRARY SuiteSparse_CONFIG_LIBRARY)
