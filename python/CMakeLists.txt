# The Python module `saunter`: the pure-Python package python/saunter/ and its extension
# saunter._saunter (pybind11), a thin client of the application layer like the CLI.
#
# The build tree holds an importable package: PYTHONPATH=<build>/python (the .py files are copied
# there at build time, beside the extension). `cmake --install` puts it in SAUNTER_INSTALL_PYTHONDIR.
set(saunter_python_sources
  src/module.cpp
  src/convert.cpp
  src/errors.cpp
  src/job_runner.cpp
  src/models.cpp
  src/controllers.cpp
  src/step_map.cpp
  src/results.cpp
  src/jobs_gaits.cpp
  src/jobs_design.cpp
  src/jobs_basins.cpp
  src/jobs_learning.cpp
  src/jobs_plot.cpp
  src/jobs_study.cpp
  src/jobs_metastability.cpp
)
# NO_EXTRAS: no LTO (it would only lengthen the link; the hot code is in the static libraries).
pybind11_add_module(saunter_python MODULE NO_EXTRAS ${saunter_python_sources})
target_link_libraries(saunter_python PRIVATE saunter::app saunter::analysis saunter::learn saunter::core saunter_warnings)
saunter_precompile(saunter_python <pybind11/pybind11.h> <pybind11/numpy.h> <pybind11/stl.h>)
set_target_properties(saunter_python PROPERTIES
  OUTPUT_NAME _saunter
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/saunter
  CXX_VISIBILITY_PRESET hidden)

# The pure-Python part, copied beside the extension whenever it changes (py.typed: the package has
# type stubs, PEP 561).
file(GLOB saunter_python_package CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/saunter/*.py)
list(APPEND saunter_python_package ${CMAKE_CURRENT_SOURCE_DIR}/saunter/py.typed)
set(saunter_python_copied "")
foreach(src IN LISTS saunter_python_package)
  get_filename_component(name ${src} NAME)
  set(dst ${CMAKE_CURRENT_BINARY_DIR}/saunter/${name})
  add_custom_command(OUTPUT ${dst} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${dst} DEPENDS ${src}
                     COMMENT "saunter python: ${name}" VERBATIM)
  list(APPEND saunter_python_copied ${dst})
endforeach()
add_custom_target(saunter_python_package ALL DEPENDS ${saunter_python_copied})
add_dependencies(saunter_python saunter_python_package)

# The type stubs, made from the built module (make_stubs.py: the job functions' keywords and types
# from their option tables, the classes from pybind11's signatures), so that they follow every
# change of the runtime. The wheel (pyproject.toml, build_backend.py) builds this target.
set(saunter_python_stubs ${CMAKE_CURRENT_BINARY_DIR}/saunter/__init__.pyi ${CMAKE_CURRENT_BINARY_DIR}/saunter/_saunter.pyi)
add_custom_command(OUTPUT ${saunter_python_stubs}
  COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR} PYTHONDONTWRITEBYTECODE=1
          ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/make_stubs.py ${CMAKE_CURRENT_BINARY_DIR}/saunter
  DEPENDS saunter_python $<TARGET_FILE:saunter_python> ${saunter_python_copied} ${CMAKE_CURRENT_SOURCE_DIR}/make_stubs.py
  COMMENT "saunter python: type stubs from the built module" VERBATIM)
add_custom_target(saunter_python_stubs ALL DEPENDS ${saunter_python_stubs})

# site-packages of the interpreter's version under the prefix, where PYTHONPATH points (Debian's
# python3 reads /usr/local/lib/python3.X/dist-packages: lib/python3.X/dist-packages for /usr/local).
set(SAUNTER_INSTALL_PYTHONDIR
  "${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages"
  CACHE STRING "Where the Python package saunter is installed, relative to the prefix")
install(TARGETS saunter_python LIBRARY DESTINATION ${SAUNTER_INSTALL_PYTHONDIR}/saunter)
install(FILES ${saunter_python_package} ${saunter_python_stubs} DESTINATION ${SAUNTER_INSTALL_PYTHONDIR}/saunter)
