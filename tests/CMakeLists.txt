# One test executable per unit under test; each test names the physics it checks.
rq_add_test(test_neumann_kernel SOURCES test_neumann_kernel.cpp LIBS rubblequake::diffusion)
rq_add_test(test_cuboid_signal SOURCES test_cuboid_signal.cpp LIBS rubblequake::diffusion)
rq_add_test(test_metrics SOURCES test_metrics.cpp LIBS rubblequake::diffusion)
rq_add_test(test_shaking SOURCES test_shaking.cpp LIBS rubblequake::diffusion)
rq_add_test(test_schedule SOURCES test_schedule.cpp LIBS rubblequake::core)
rq_add_test(test_patch_signal SOURCES test_patch_signal.cpp LIBS rubblequake::diffusion)
rq_add_test(test_transfer_table SOURCES test_transfer_table.cpp LIBS rubblequake::diffusion)
rq_add_test(test_parameters SOURCES test_parameters.cpp LIBS rq_pipeline rq_appsupport rq_dem_prm rq_dealii)
rq_add_test(test_cli SOURCES test_cli.cpp)
# The command line's CSV column tables (app/output.h): header, rows and column numbers by name.
rq_add_test(test_csv_columns SOURCES test_csv_columns.cpp LIBS rq_appsupport)
# rubblequake run: the whole pipeline on a small ci bin (docs/pipeline.md).
rq_add_test(test_pipeline SOURCES test_pipeline.cpp LIBS rq_hdf5io TIMEOUT 300)  # nlohmann/json.hpp: header only
if(TARGET test_pipeline)
  target_compile_definitions(test_pipeline PRIVATE RQ_EXE="$<TARGET_FILE:rubblequake>")
  add_dependencies(test_pipeline rubblequake)
endif()
# rubblequake::pipeline in-process: equal to the command line, stopped and resumed by its option.
rq_add_test(test_artifact_store SOURCES test_artifact_store.cpp LIBS rq_pipeline)
rq_add_test(test_pipeline_library SOURCES test_pipeline_library.cpp LIBS rq_pipeline rubblequake::history TIMEOUT 300)
if(TARGET test_pipeline_library)
  target_compile_definitions(test_pipeline_library PRIVATE RQ_EXE="$<TARGET_FILE:rubblequake>")
  add_dependencies(test_pipeline_library rubblequake)
endif()
# The stage registry: stages added by a research code's own file (their registration is global,
# so they have an executable of their own).
rq_add_test(test_pipeline_stages SOURCES test_pipeline_stages.cpp LIBS rq_pipeline rq_hdf5io TIMEOUT 300)
# rubblequake run on ensembles: every member shakes a bin; 1 rank and mpirun -np 2 (two groups of
# one rank) give bit-identical members; a killed run's temporary is removed by --resume.
rq_add_test(test_run_ensemble SOURCES test_run_ensemble.cpp LIBS rq_output TIMEOUT 300 PROCESSORS 2)
if(TARGET test_run_ensemble)
  target_compile_definitions(test_run_ensemble PRIVATE RQ_EXE="$<TARGET_FILE:rubblequake>"
    RQ_MPIEXEC="${MPIEXEC_EXECUTABLE}" RQ_MPIEXEC_NUMPROC_FLAG="${MPIEXEC_NUMPROC_FLAG}")
  add_dependencies(test_run_ensemble rubblequake)
endif()
# rubblequake::dem's tables of its outputs: metrics.csv's columns (the figure scripts' column
# numbers) and a shake result's JSON keys (shake --json, result.json, member.json).
if(TARGET rq_dem)
  rq_add_test(test_series_columns SOURCES test_series_columns.cpp LIBS rubblequake::dem)  # nlohmann/json.hpp: header only
endif()
target_compile_definitions(test_cli PRIVATE RQ_EXE="$<TARGET_FILE:rubblequake>")
add_dependencies(test_cli rubblequake)

# An outside project finds the installed package and links rubblequake::diffusion alone.
# In the sanitizer build (RQ_SANITIZE) the installed static libraries are instrumented, so the
# consumer is compiled and linked with the same -fsanitize flags (FLAGS, one space-separated string).
set(_rq_consumer_flags "")
if(RQ_SANITIZE)
  string(REPLACE ";" " " _rq_san "${RQ_SANITIZE_FLAGS}")
  set(_rq_consumer_flags "-DFLAGS=${_rq_san}")
endif()
add_test(NAME Install.ConsumerLinksDiffusionWithoutDealII
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer ${_rq_consumer_flags}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(Install.ConsumerLinksDiffusionWithoutDealII PROPERTIES TIMEOUT 120)
rq_add_test(test_hdf5_file SOURCES test_hdf5_file.cpp LIBS rq_hdf5io ${HDF5_C_LIBRARIES} MPI::MPI_C)
target_include_directories(test_hdf5_file SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})

# The command line under mpirun -np 2 (signal --model fem distributed; errors; refusal of others).
add_test(NAME CliMpi.SignalFemUnderMpirunMatchesSerialAndErrorsStayOneLine
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:rubblequake> -DMPIEXEC=${MPIEXEC_EXECUTABLE}
                 -DNP_FLAG=${MPIEXEC_NUMPROC_FLAG} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_mpi
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_mpi.cmake)
set_tests_properties(CliMpi.SignalFemUnderMpirunMatchesSerialAndErrorsStayOneLine PROPERTIES TIMEOUT 120 PROCESSORS 2
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMP_NUM_THREADS=1")
rq_add_test(test_gravity_cli SOURCES test_gravity_cli.cpp LIBS rubblequake::gravity)  # nlohmann/json.hpp: header only
target_compile_definitions(test_gravity_cli PRIVATE RQ_EXE="$<TARGET_FILE:rubblequake>")
add_dependencies(test_gravity_cli rubblequake)

# A shape-model surface meshed by generate_surface_mesh against the built-in ellipsoid (FEM signal).
if(TARGET rq_diffusion_fem)
  rq_add_test(test_surface_mesh_fem SOURCES test_surface_mesh_fem.cpp
    LIBS rubblequake::diffusion_fem rubblequake::meshes rubblequake::gravity TIMEOUT 120)
  target_include_directories(test_surface_mesh_fem PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
# One axis convention (full lengths) across Body, MeshSpec, FemOptions::curved_axes and the modal FEM.
if(TARGET rq_diffusion_fem AND TARGET rq_modal_fem)
  rq_add_test(test_axis_convention SOURCES test_axis_convention.cpp
    LIBS rubblequake::diffusion_fem rubblequake::meshes rubblequake::modal_fem TIMEOUT 120)
endif()
rq_add_test(test_schedule_hdf5 SOURCES test_schedule_hdf5.cpp LIBS rq_hdf5io)
rq_add_test(test_history_cli SOURCES test_history_cli.cpp LIBS rq_hdf5io rubblequake::history TIMEOUT 120)
target_include_directories(test_history_cli PRIVATE ${PROJECT_SOURCE_DIR}/history/tests)
target_compile_definitions(test_history_cli PRIVATE RQ_EXE="$<TARGET_FILE:rubblequake>")
add_dependencies(test_history_cli rubblequake)

# Reliability: the same seed gives the same HDF5 content on 1 and 2 threads (rubblequake history).
rq_add_test(test_reliability SOURCES test_reliability.cpp LIBS ${HDF5_C_LIBRARIES} MPI::MPI_C TIMEOUT 120)
if(TARGET test_reliability)
  target_include_directories(test_reliability SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
  target_compile_definitions(test_reliability PRIVATE RQ_EXE="$<TARGET_FILE:rubblequake>")
  add_dependencies(test_reliability rubblequake)
endif()

# A second outside project on the same install (fixture RqInstall): a collision history with the
# closed-form loading, its schedule, and the `ci` bin through rubblequake::dem.  Then the same
# consumer shakes the saved bed on 1 and 2 MPI ranks: equal counts, z-COM of M within 1e-6.
set_tests_properties(Install.ConsumerLinksDiffusionWithoutDealII PROPERTIES FIXTURES_SETUP RqInstall)
if(TARGET rq_dem)
  add_test(NAME Install.ConsumerRunsHistoryScheduleAndCiBin
           COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer_dem
                   -DNAME=consumer_dem -DINSTALL=0 -DARGS=run|. ${_rq_consumer_flags} -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
  set_tests_properties(Install.ConsumerRunsHistoryScheduleAndCiBin PROPERTIES TIMEOUT 120
    FIXTURES_REQUIRED RqInstall FIXTURES_SETUP RqConsumerDem
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")
  # An outside program links the installed rubblequake::pipeline, reads a .prm and runs the ci chain
  # to the result `rubblequake run --preset ci` gives for the same file.
  add_test(NAME Install.ConsumerPipelineEqualsRubblequakeRun
           COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer_pipeline
                   -DRUN_CONSUMER=${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake -DEXE=$<TARGET_FILE:rubblequake>
                   ${_rq_consumer_flags} -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer_pipeline/compare.cmake)
  set_tests_properties(Install.ConsumerPipelineEqualsRubblequakeRun PROPERTIES TIMEOUT 240
    FIXTURES_REQUIRED RqInstall
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")
  add_test(NAME Install.ConsumerCiBinSameCountsOnOneAndTwoRanks
           COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DMPIEXEC=${MPIEXEC_EXECUTABLE}
                   -DNP_FLAG=${MPIEXEC_NUMPROC_FLAG} -DTOL=1e-6 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer_dem/mpi_compare.cmake)
  set_tests_properties(Install.ConsumerCiBinSameCountsOnOneAndTwoRanks PROPERTIES TIMEOUT 180 PROCESSORS 2
    FIXTURES_REQUIRED RqConsumerDem
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMP_NUM_THREADS=1")
endif()
