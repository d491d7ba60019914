# What the Python module needs, found before the libraries are configured (they are compiled
# position-independent for it). Sets SAUNTER_PYTHON_FOUND; leaves pybind11 and Python (FindPython)
# found for python/CMakeLists.txt.
#
# The interpreter: -DPython_EXECUTABLE=... if given, else the first of `python3` on PATH and
# /usr/bin/python3 that imports NumPy, because a pyenv or virtualenv python3 first on PATH may lack
# the Debian packages (python3-numpy, python3-pytest) the module and its tests use.
set(SAUNTER_PYTHON_FOUND OFF)
if(NOT Python_EXECUTABLE)
  foreach(candidate python3 /usr/bin/python3)
    find_program(saunter_python_candidate NAMES ${candidate} NO_CACHE)
    if(saunter_python_candidate)
      execute_process(COMMAND ${saunter_python_candidate} -c "import numpy"
                      RESULT_VARIABLE saunter_numpy_rc OUTPUT_QUIET ERROR_QUIET)
      if(saunter_numpy_rc EQUAL 0)
        set(Python_EXECUTABLE ${saunter_python_candidate} CACHE FILEPATH "Python interpreter of the saunter module")
        break()
      endif()
    endif()
    unset(saunter_python_candidate)
  endforeach()
endif()
# Not REQUIRED: without the headers (python3-dev) or pybind11 the rest of saunter builds as before.
find_package(Python 3.7 COMPONENTS Interpreter Development.Module QUIET)
if(Python_FOUND AND Python_Development.Module_FOUND)
  set(PYBIND11_FINDPYTHON ON)  # pybind11's FindPython mode: reuses the Python found above
  find_package(pybind11 2.6 CONFIG QUIET)
  if(pybind11_FOUND)
    set(SAUNTER_PYTHON_FOUND ON)
  endif()
endif()
