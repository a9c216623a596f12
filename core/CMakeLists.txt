rq_add_library(core SOURCES src/errors.cpp src/properties.cpp src/schedule.cpp src/content_key.cpp)

# HDF5 writing helpers for run outputs.  A separate target so that rubblequake::core and
# rubblequake::diffusion see neither HDF5's nor MPI's headers (hdf5_file.h does not include
# hdf5.h).  rubblequake::diffusion links it privately for the transfer-table files, so it is
# installed with the package (no headers): HDF5 and MPI by library path, not as imported
# targets, so that a consumer needs no find_package(MPI).
add_library(rq_hdf5io STATIC src/hdf5_file.cpp src/schedule_hdf5.cpp)
set_target_properties(rq_hdf5io PROPERTIES EXPORT_NAME hdf5io OUTPUT_NAME rubblequake_hdf5io)
target_include_directories(rq_hdf5io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(rq_hdf5io SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS} ${MPI_C_INCLUDE_DIRS})
target_link_libraries(rq_hdf5io PUBLIC rq_core PRIVATE ${HDF5_C_LIBRARIES} ${MPI_C_LIBRARIES} $<BUILD_INTERFACE:rq_warnings>)

# rq_core_prm: the .prm subsections of the value types above (rubblequake/core/parameters.h),
# deal.II's ParameterHandler linked privately so that rq_core stays deal.II-free.
if(TARGET rq_dealii)
  add_library(rq_core_prm STATIC src/parameters.cpp)
  find_package(nlohmann_json REQUIRED)
  target_link_libraries(rq_core_prm PUBLIC rq_core PRIVATE rq_dealii $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> $<BUILD_INTERFACE:rq_warnings>)
  set_target_properties(rq_core_prm PROPERTIES EXPORT_NAME core_prm OUTPUT_NAME rubblequake_core_prm)
endif()
