# The Python module's tests (pytest), one CTest per file so that `ctest -j` runs them side by side,
# against the module in the build tree (PYTHONPATH=<build>/python) and the saunter command built
# here (SAUNTER_EXE, for the comparisons with the CLI). A machine without pytest or NumPy skips them
# (run_pytest.py exits 77).
file(GLOB saunter_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(test_file IN LISTS saunter_python_tests)
  get_filename_component(name ${test_file} NAME_WE)
  string(REGEX REPLACE "^test_" "" name ${name})
  add_test(NAME python.${name}
    COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.py ${test_file}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python.${name} PROPERTIES
    SKIP_RETURN_CODE 77
    LABELS python
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SAUNTER_EXE=$<TARGET_FILE:saunter>;SAUNTER_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
endforeach()

# The installed module (label install, after install.prefix has installed the build): imported from
# the prefix alone, from a directory outside both trees.
add_test(NAME install.python
  COMMAND ${Python_EXECUTABLE} -c "import saunter, sys; assert saunter.__file__.startswith(sys.argv[1]), saunter.__file__; r = saunter.fixed_point(slope=0.078, guess='0.39,-1.7,-0.9'); assert abs(r.gait.state[0] - 0.399463) < 1e-6, r; print(repr(r))"
          ${PROJECT_BINARY_DIR}/tests/install_test/prefix
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(install.python PROPERTIES
  LABELS install
  FIXTURES_REQUIRED saunter_installed
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/tests/install_test/prefix/${SAUNTER_INSTALL_PYTHONDIR}")
