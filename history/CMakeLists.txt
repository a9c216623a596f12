# rubblequake::history — impactor limits, populations, seeded stochastic histories, loads at a
# patch through any loading model (diffusion::PatchSignal) and EE/SEE/LI shaking schedules.
# Public headers depend on rubblequake::core and rubblequake::diffusion only (no deal.II,
# LAMMPS, HDF5 or MPI).
# Ensembles run on std::thread; the thread library is a build-time dependency only (in glibc
# >= 2.34 it is part of libc), so an installed rubblequake::history needs no find_package(Threads).
find_package(Threads REQUIRED)
rq_add_library(history
  SOURCES src/ellipsoid.cpp src/population.cpp src/shaking_setup.cpp src/limits.cpp src/sampling.cpp
          src/loading.cpp src/schedules.cpp src/history.cpp src/comparison.cpp
  PUBLIC_DEPS rq_diffusion $<BUILD_INTERFACE:Threads::Threads>)

# The .prm subsection "History" (declared and parsed beside the options it fills); deal.II is
# private to this target, so rubblequake::history itself stays deal.II-free.
if(TARGET rq_dealii)
  add_library(rq_history_prm STATIC src/parameters.cpp)
  target_link_libraries(rq_history_prm PUBLIC rq_history PRIVATE rq_dealii $<BUILD_INTERFACE:rq_warnings>)
  set_target_properties(rq_history_prm PROPERTIES EXPORT_NAME history_prm OUTPUT_NAME rubblequake_history_prm)
  set_property(GLOBAL APPEND PROPERTY RQ_PRM_LIBS rq_history_prm)
endif()

rq_add_test(test_history_geometry SOURCES tests/test_history_geometry.cpp LIBS rubblequake::history)
rq_add_test(test_history_population SOURCES tests/test_history_population.cpp LIBS rubblequake::history)
rq_add_test(test_history_sampling SOURCES tests/test_history_sampling.cpp LIBS rubblequake::history)
rq_add_test(test_history_loading SOURCES tests/test_history_loading.cpp LIBS rubblequake::history)
if(TARGET test_history_loading)
  target_include_directories(test_history_loading PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
endif()
rq_add_test(test_history_comparison SOURCES tests/test_history_comparison.cpp LIBS rubblequake::history)
if(TARGET test_history_comparison)
  target_include_directories(test_history_comparison PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
endif()
rq_add_test(test_history_schedule SOURCES tests/test_history_schedule.cpp LIBS rubblequake::history)
rq_add_test(test_history_ensemble SOURCES tests/test_history_ensemble.cpp LIBS rubblequake::history)
rq_add_benchmark(bench_history SOURCES ${PROJECT_SOURCE_DIR}/bench/bench_history.cpp LIBS rubblequake::history)
if(TARGET bench_history)
  target_include_directories(bench_history PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
endif()
