# rubblequake::gravity — the gravity of the body at its surface: homogeneous ellipsoid (closed
# form), polyhedron shape models (Werner & Scheeres 1996), spin, effective gravity and slope;
# reading and checking .obj/.stl shape models.  Pure C++ (nanoflann for the k-d tree, header
# only); std::thread (in glibc >= 2.34's libc, no extra link flag); no deal.II, no LAMMPS.  See docs/gravity.md.
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
rq_add_library(gravity
  SOURCES src/ellipsoid.cpp src/polyhedron.cpp src/surface.cpp src/surface_check.cpp src/gravity.cpp
  PUBLIC_DEPS rq_core)
target_include_directories(rq_gravity SYSTEM PRIVATE ${NANOFLANN_INCLUDE_DIR})
set_property(GLOBAL APPEND PROPERTY RQ_APP_LIBS rq_gravity)

rq_add_test(test_gravity_ellipsoid SOURCES ${PROJECT_SOURCE_DIR}/tests/test_gravity_ellipsoid.cpp LIBS rubblequake::gravity)
rq_add_test(test_gravity_polyhedron SOURCES ${PROJECT_SOURCE_DIR}/tests/test_gravity_polyhedron.cpp LIBS rubblequake::gravity)
rq_add_test(test_gravity_surface SOURCES ${PROJECT_SOURCE_DIR}/tests/test_gravity_surface.cpp LIBS rubblequake::gravity)
rq_add_benchmark(bench_gravity SOURCES ${PROJECT_SOURCE_DIR}/bench/bench_gravity.cpp LIBS rubblequake::gravity)

# The .prm subsection (deal.II ParameterHandler), a separate target so that rq_gravity itself
# never needs deal.II.
if(RQ_WITH_DEALII)
  add_library(rq_gravity_prm STATIC src/parameters.cpp)
  target_link_libraries(rq_gravity_prm PUBLIC rq_gravity PRIVATE rq_dealii $<BUILD_INTERFACE:rq_warnings>)
  set_target_properties(rq_gravity_prm PROPERTIES EXPORT_NAME gravity_prm OUTPUT_NAME rubblequake_gravity_prm)
  set_property(GLOBAL APPEND PROPERTY RQ_PRM_LIBS rq_gravity_prm)
  rq_add_test(test_gravity_prm SOURCES ${PROJECT_SOURCE_DIR}/tests/test_gravity_prm.cpp LIBS rq_gravity_prm rq_dealii)
endif()
