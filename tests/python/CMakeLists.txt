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
# the prefix alone, from a directory outside both trees, with its stubs beside it and the shipped
# data found under the prefix's share/saunter.
add_test(NAME install.python
  COMMAND ${Python_EXECUTABLE} -c "import saunter, sys, os; assert saunter.__file__.startswith(sys.argv[1]), saunter.__file__; here = os.path.dirname(saunter.__file__); assert all(os.path.exists(os.path.join(here, f)) for f in ('__init__.pyi', '_saunter.pyi', 'py.typed')), os.listdir(here); assert str(saunter.data_dir()) == os.path.realpath(os.path.join(sys.argv[1], 'share', 'saunter')), saunter.data_dir(); r = saunter.fixed_point(slope=0.078, guess='0.39,-1.7,-0.9'); assert abs(r.gait.state[0] - 0.399463) < 1e-6, r; print(repr(r))"
          ${PROJECT_BINARY_DIR}/tests/install_test/prefix
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(install.python PROPERTIES
  LABELS install
  FIXTURES_REQUIRED saunter_installed
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/tests/install_test/prefix/${SAUNTER_INSTALL_PYTHONDIR}")

# The package as users install it (docs/python.md, "Install"): the wheel built by python3 -m build
# into a fresh venv, and pip install of the checkout into another, each imported from outside both
# trees and running a job on the shipped data. Both package this build as it is (nothing compiled
# again) and both run cmake --build on it, hence the lock; skipped (77) without python3-venv/-build.
add_test(NAME install.wheel
  COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/packaging_check.py wheel ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
add_test(NAME install.pip_checkout
  COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/packaging_check.py checkout ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(install.wheel install.pip_checkout PROPERTIES
  LABELS "install;python" SKIP_RETURN_CODE 77 RESOURCE_LOCK saunter_build_tree TIMEOUT 600
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")

# The type stubs: mypy on correct and wrong calls, and mypy.stubtest against the runtime.
add_test(NAME python.stubs
  COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/stubs_check.py ${PROJECT_BINARY_DIR})
set_tests_properties(python.stubs PROPERTIES LABELS python SKIP_RETURN_CODE 77 TIMEOUT 600
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
