# rubblequake::diffusion_fem — the finite-element solver of eq. 2.1 on any mesh (deal.II,
# SUNDIALS IDA).  deal.II is a private dependency: the public header fem_diffusion.h includes
# only rubblequake headers, and rubblequake::diffusion itself never links deal.II.
# Added from the top-level CMakeLists.txt after meshes/.
rq_add_library(diffusion_fem
  SOURCES src/fem_diffusion.cpp src/diffusion_solver.cpp src/ida_driver.cpp src/curved_geometry.cpp
          src/point_location.cpp src/surface_sites.cpp src/fem_solution.cpp
          src/fem_patch_signal.cpp
  PUBLIC_DEPS rq_diffusion rq_core
  PRIVATE_DEPS rq_meshes rq_dealii rq_hdf5io)
set_property(GLOBAL APPEND PROPERTY RQ_APP_LIBS rq_diffusion_fem)

rq_add_test(test_fem_diffusion SOURCES ${PROJECT_SOURCE_DIR}/tests/test_fem_diffusion.cpp
  LIBS rubblequake::diffusion_fem rubblequake::meshes TIMEOUT 120)
rq_add_test(test_fem_transfer SOURCES ${PROJECT_SOURCE_DIR}/tests/test_fem_transfer.cpp
  LIBS rubblequake::diffusion_fem rubblequake::meshes TIMEOUT 300)  # 22 s CPU alone; the limit guards a hang, not a timing
rq_add_test(test_fem_patch_signal SOURCES ${PROJECT_SOURCE_DIR}/tests/test_fem_patch_signal.cpp
  LIBS rubblequake::diffusion_fem rubblequake::meshes TIMEOUT 120)
rq_add_test(test_fem_transfer_io SOURCES ${PROJECT_SOURCE_DIR}/tests/test_fem_transfer_io.cpp
  LIBS rubblequake::diffusion_fem)

rq_add_test(test_transfer_cli SOURCES ${PROJECT_SOURCE_DIR}/tests/test_transfer_cli.cpp LIBS rq_diffusion_fem TIMEOUT 120)
if(TARGET test_transfer_cli)
  target_compile_definitions(test_transfer_cli PRIVATE RQ_EXE="$<TARGET_FILE:rubblequake>")
  add_dependencies(test_transfer_cli rubblequake)
endif()

# The distributed solver under mpirun (2 ranks) and, as the same program's 1-rank reference, without
# mpirun (MPI singleton: the "distributed" solver is then the serial one).  MPI's C API is all the
# test calls itself; the environment lets Open MPI run as root (containers) and on machines with
# fewer than 2 slots.
find_package(MPI REQUIRED COMPONENTS C)
if(RQ_BUILD_TESTS)
  add_executable(test_fem_mpi ${PROJECT_SOURCE_DIR}/tests/test_fem_mpi.cpp)
  target_link_libraries(test_fem_mpi PRIVATE rq_diffusion_fem rq_meshes GTest::gtest MPI::MPI_C rq_warnings)
  set(_rq_mpi_env "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMP_NUM_THREADS=1")
  add_test(NAME test_fem_mpi_np2
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 ${MPIEXEC_PREFLAGS} $<TARGET_FILE:test_fem_mpi>
                   ${MPIEXEC_POSTFLAGS})
  set_tests_properties(test_fem_mpi_np2 PROPERTIES TIMEOUT 120 PROCESSORS 2 ENVIRONMENT "${_rq_mpi_env}")
  add_test(NAME test_fem_mpi_np1 COMMAND $<TARGET_FILE:test_fem_mpi>)
  set_tests_properties(test_fem_mpi_np1 PROPERTIES TIMEOUT 120 ENVIRONMENT "${_rq_mpi_env}")
endif()
