# rubblequake — impact-induced seismic shaking on rubble-pile asteroids.
#
# Each pipeline stage is its own library target (rubblequake::core, rubblequake::diffusion, ...)
# with a small public header set.  Stages that need deal.II or LAMMPS keep those dependencies
# out of their public headers, so that a research code linking only rubblequake::diffusion
# never sees deal.II or LAMMPS.
cmake_minimum_required(VERSION 3.18)
project(rubblequake VERSION 0.1.0 LANGUAGES CXX C
        DESCRIPTION "Impact-induced seismic shaking and regolith segregation on rubble-pile asteroids")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RQ_BUILD_TESTS "Build the GoogleTest suites" ON)
option(RQ_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(RQ_WITH_DEALII "Build the deal.II-based parts (parameter files, FEM)" ON)
option(RQ_WITH_PYTHON "Build the Python package (pybind11; required unless OFF)" ON)
option(RQ_SANITIZE "Instrument rubblequake's own code with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

# The sanitizer build (docs/testing.md): every target this project defines is compiled and linked
# with ASan + UBSan, at -O1 -g so that reports carry line numbers and the suite stays fast enough
# for CI.  The Debian libraries (deal.II, LAMMPS, OpenMPI, HDF5, ...) are prebuilt and therefore
# not instrumented.  Any UBSan finding aborts the test (-fno-sanitize-recover).
set(RQ_SANITIZE_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
if(RQ_SANITIZE)
  add_compile_options(${RQ_SANITIZE_FLAGS} -O1 -g)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Warnings for our own code only.
add_library(rq_warnings INTERFACE)
target_compile_options(rq_warnings INTERFACE -Wall -Wextra -Wpedantic)

if(RQ_WITH_DEALII)
  find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR})
  # rq_dealii: deal.II as one keyword-style interface target (deal_ii_setup_target() uses the
  # plain target_link_libraries signature, which cannot be mixed with ours).  Link it PRIVATE
  # so that no public rubblequake header needs deal.II.
  include(${DEAL_II_TARGET_CONFIG})  # defines the imported deal.II targets
  add_library(rq_dealii INTERFACE)
  # Installed (as rubblequake::dealii, a private link item of the FEM stages) it carries only
  # the link line: its include directories and compile flags are for our own build.
  target_include_directories(rq_dealii SYSTEM INTERFACE "$<BUILD_INTERFACE:${DEAL_II_INCLUDE_DIRS}>")
  target_compile_definitions(rq_dealii INTERFACE "$<BUILD_INTERFACE:${DEAL_II_USER_DEFINITIONS};${DEAL_II_USER_DEFINITIONS_RELEASE}>")
  separate_arguments(_rq_dealii_flags UNIX_COMMAND "${DEAL_II_CXX_FLAGS_RELEASE}")
  if(RQ_SANITIZE)  # deal.II's -O2 and loop unrolling would come after (and undo) the -O1 above
    list(FILTER _rq_dealii_flags EXCLUDE REGEX "^-(O[0-9s]?|funroll.*)$")
  endif()
  target_compile_options(rq_dealii INTERFACE "$<BUILD_INTERFACE:$<$<COMPILE_LANGUAGE:CXX>:${_rq_dealii_flags}>>")
  separate_arguments(_rq_dealii_ldflags UNIX_COMMAND "${DEAL_II_LINKER_FLAGS} ${DEAL_II_LINKER_FLAGS_RELEASE}")
  target_link_options(rq_dealii INTERFACE ${_rq_dealii_ldflags})
  target_link_libraries(rq_dealii INTERFACE ${DEAL_II_TARGET_RELEASE})
endif()

# Helper: declare a rubblequake stage library with an exported alias rubblequake::<name>.
function(rq_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(rq_${name} ${ARG_SOURCES})
  add_library(rubblequake::${name} ALIAS rq_${name})
  set_target_properties(rq_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME rubblequake_${name})
  target_include_directories(rq_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(rq_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS} $<BUILD_INTERFACE:rq_warnings>)
endfunction()


# HDF5 for tables and time series: the OpenMPI flavour (libhdf5_openmpi), the one deal.II 9.4
# links (libhdf5-dev also installs a serial flavour), so that no process loads both flavours.
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(MPI REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(WARNING "found a serial HDF5; deal.II links the MPI flavour (libhdf5-openmpi-dev)")
endif()

if(RQ_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(RQ_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Test and benchmark helpers for the stage folders below.
function(rq_add_test name)
  if(RQ_BUILD_TESTS)
    cmake_parse_arguments(ARG "" "TIMEOUT;PROCESSORS" "SOURCES;LIBS" ${ARGN})
    add_executable(${name} ${ARG_SOURCES})
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main rq_warnings)
    if(NOT ARG_TIMEOUT)
      set(ARG_TIMEOUT 60)
    endif()
    if(NOT ARG_PROCESSORS)
      set(ARG_PROCESSORS 1)
    endif()
    if(RQ_SANITIZE)  # instrumented code at -O1 runs slower; the limit guards against hangs
      math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * 3")
    endif()
    # PROCESSORS: a test that starts mpirun -np N itself reserves N of ctest -j's slots.
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${ARG_TIMEOUT} PROCESSORS ${ARG_PROCESSORS})
  endif()
endfunction()
function(rq_add_benchmark name)
  if(RQ_BUILD_BENCHMARKS)
    cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
    add_executable(${name} ${ARG_SOURCES})
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark rq_warnings)
  endif()
endfunction()

# Each stage's folder builds its own library; validation programs are built from validation/,
# benchmarks from bench/, tests from tests/ (the stage folders register the tests of their units).
add_subdirectory(core)
add_subdirectory(gravity)
add_subdirectory(diffusion)
add_subdirectory(meshes)
if(RQ_WITH_DEALII)
  # The finite-element solver of diffusion/ (needs meshes/): its own target, so that
  # rubblequake::diffusion never depends on deal.II.
  add_subdirectory(diffusion/fem ${CMAKE_BINARY_DIR}/diffusion_fem)
endif()
add_subdirectory(history)
add_subdirectory(modal)
add_subdirectory(output)
add_subdirectory(dem)  # the regolith bin (LAMMPS); before app/, which links RQ_APP_LIBS
add_subdirectory(pipeline)  # the whole chain as a library, before app/ (its command line)
add_subdirectory(app)
if(NOT RQ_SANITIZE)  # an ASan-instrumented extension cannot load into an uninstrumented python
  add_subdirectory(python)  # the Python package (pybind11), docs/python.md
endif()
add_subdirectory(validation)
add_subdirectory(tests)
add_subdirectory(bench)

# ---- installation and the exported CMake package --------------------------------------------
# Every stage library is installed and exported as rubblequake::<stage>.  They are static
# libraries: their private dependencies (deal.II, LAMMPS, Gmsh, HDF5, MPI) reach a consumer only
# as $<LINK_ONLY:...> link items, never as include directories or compile flags, and
# rubblequakeConfig.cmake find_dependency()s the packages those link items name (docs/library.md
# says why static + find_dependency rather than shared libraries).  rq_hdf5io (HDF5 + MPI) and
# rq_dealii (deal.II as one link item) are exported for that reason only; their headers are not.
set(RQ_INSTALLED_LIBRARIES rq_core rq_hdf5io rq_gravity rq_diffusion rq_modal rq_history rq_meshes rq_output)
foreach(t rq_diffusion_fem rq_modal_fem rq_dem rq_dealii rq_core_prm rq_diffusion_prm rq_gravity_prm rq_history_prm rq_dem_prm
          rq_pipeline)
  if(TARGET ${t})
    list(APPEND RQ_INSTALLED_LIBRARIES ${t})
  endif()
endforeach()
if(TARGET rq_dealii)
  set_target_properties(rq_dealii PROPERTIES EXPORT_NAME dealii)
endif()
install(TARGETS ${RQ_INSTALLED_LIBRARIES} EXPORT rubblequakeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The public headers of every stage, the .prm readers' parameters.h (rq_<stage>_prm, deal.II
# private; rubblequake::pipeline reads a .prm through them) and the pipeline's.  Excluded:
# hdf5_file.h (rq_hdf5io's, not exported as an interface).
set(RQ_HEADER_DIRS core/include gravity/include diffusion/include meshes/include modal/include
                   history/include output/include)
if(TARGET rq_diffusion_fem)
  list(APPEND RQ_HEADER_DIRS diffusion/fem/include)
endif()
if(TARGET rq_dem)
  list(APPEND RQ_HEADER_DIRS dem/include)
endif()
if(TARGET rq_pipeline)
  list(APPEND RQ_HEADER_DIRS pipeline/include)
endif()
foreach(d ${RQ_HEADER_DIRS})
  install(DIRECTORY ${d}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN hdf5_file.h EXCLUDE)
endforeach()
if(NOT TARGET rq_modal_fem)  # without deal.II only Lamb's sphere and the material relations
  install(CODE "file(REMOVE \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_INCLUDEDIR}/rubblequake/modal/fem_modes.h\"
                              \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_INCLUDEDIR}/rubblequake/modal/seismic_frequency.h\")")
endif()
set(RQ_CONFIG_WITH_DEALII ${RQ_WITH_DEALII})
set(RQ_CONFIG_WITH_DEM OFF)
if(TARGET rq_dem)
  set(RQ_CONFIG_WITH_DEM ON)
endif()
install(EXPORT rubblequakeTargets NAMESPACE rubblequake::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rubblequake)
configure_package_config_file(cmake/rubblequakeConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/rubblequakeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rubblequake)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/rubblequakeConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/rubblequakeConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/rubblequakeConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rubblequake)
