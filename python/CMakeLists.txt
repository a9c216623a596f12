# The Python package `rubblequake` (docs/python.md): the pybind11 module _rubblequake (bindings of
# rubblequake::history, diffusion, gravity and pipeline, linked statically like the command line)
# and the pure-Python part beside it (load_run, the plotting helpers).  Debian's python3 and
# pybind11-dev (scripts/install-deps.sh).  Not in the sanitizer build: an ASan-instrumented
# extension cannot be loaded into an uninstrumented python (top-level CMakeLists.txt).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)  # Debian's, the one with numpy, h5py, matplotlib, pytest
endif()
find_package(Python3 COMPONENTS Interpreter Development)
if(Python3_FOUND)
  find_package(pybind11 CONFIG)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  # Not silently: a build without the package would also run none of its tests.
  if(RQ_WITH_PYTHON)
    message(FATAL_ERROR "rubblequake: no Python 3 development files or pybind11 for ${Python3_EXECUTABLE} "
                        "(scripts/install-deps.sh installs python3-dev's pieces and pybind11-dev); "
                        "-DRQ_WITH_PYTHON=OFF builds without the Python package")
  endif()
  message(STATUS "rubblequake: RQ_WITH_PYTHON=OFF and no pybind11: the Python package is not built")
  return()
endif()
message(STATUS "rubblequake: the Python package for ${Python3_EXECUTABLE} (${Python3_VERSION})")

pybind11_add_module(_rubblequake MODULE src/module.cpp)
target_compile_definitions(_rubblequake PRIVATE RQ_VERSION="${PROJECT_VERSION}")
target_link_libraries(_rubblequake PRIVATE rq_pipeline rq_history rq_diffusion rq_diffusion_fem rq_gravity rq_core
                                           rq_warnings)
# Built into build/python/rubblequake/ together with a copy of the pure-Python sources, so that
# PYTHONPATH=build/python imports the whole package (the tests use the sources themselves).
set(RQ_PY_BUILD_DIR ${CMAKE_CURRENT_BINARY_DIR}/rubblequake)
set_target_properties(_rubblequake PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${RQ_PY_BUILD_DIR})
file(GLOB RQ_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rubblequake/*.py)
set(RQ_PY_COPIES)
foreach(f ${RQ_PY_SOURCES})
  get_filename_component(n ${f} NAME)
  add_custom_command(OUTPUT ${RQ_PY_BUILD_DIR}/${n} DEPENDS ${f}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${RQ_PY_BUILD_DIR}/${n})
  list(APPEND RQ_PY_COPIES ${RQ_PY_BUILD_DIR}/${n})
endforeach()
add_custom_target(rq_python_sources ALL DEPENDS ${RQ_PY_COPIES})
add_dependencies(_rubblequake rq_python_sources)

# Installed as <prefix>/lib/python3/dist-packages/rubblequake (Debian's layout; docs/python.md
# says which PYTHONPATH finds it).
set(RQ_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages CACHE STRING
    "where the Python package rubblequake is installed, relative to the prefix")
install(TARGETS _rubblequake LIBRARY DESTINATION ${RQ_PYTHON_INSTALL_DIR}/rubblequake)
install(FILES ${RQ_PY_SOURCES} DESTINATION ${RQ_PYTHON_INSTALL_DIR}/rubblequake)

if(RQ_BUILD_TESTS)
  # pytest on python/tests: the package is the pure-Python sources (python/rubblequake), and
  # their __init__.py extends the package's path (pkgutil.extend_path) to the built module's
  # folder, the second entry of PYTHONPATH.
  add_test(NAME Python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(Python.pytest PROPERTIES
    TIMEOUT 300
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR}:${CMAKE_CURRENT_BINARY_DIR};RQ_EXE=$<TARGET_FILE:rubblequake>;MPLBACKEND=Agg;RQ_VERSION=${PROJECT_VERSION}")
endif()
