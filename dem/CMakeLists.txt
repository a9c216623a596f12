# rubblequake::dem — the regolith bin (sec:dem, sec:simbox, tab-gs): a bed of grains shaken by a
# ShakingSchedule in LAMMPS, driven in this process through the LAMMPS library interface.
# LAMMPS is linked privately: the public headers (options.h, bin.h, lammps.h) need neither LAMMPS
# nor MPI nor deal.II.
find_package(LAMMPS REQUIRED)
find_package(nlohmann_json REQUIRED)
rq_add_library(dem
  SOURCES src/options.cpp src/lammps.cpp src/bin.cpp src/shake_state.cpp src/output.cpp src/result_json.cpp src/calibration.cpp
  PUBLIC_DEPS rq_core
  PRIVATE_DEPS LAMMPS::lammps MPI::MPI_C nlohmann_json::nlohmann_json rq_hdf5io)
set_property(GLOBAL APPEND PROPERTY RQ_APP_LIBS rq_dem)

# The bin's .prm subsection ("Regolith bin"), deal.II privately (ASPECT pattern).
if(RQ_WITH_DEALII)
  add_library(rq_dem_prm STATIC src/parameters.cpp)
  target_link_libraries(rq_dem_prm PUBLIC rq_dem PRIVATE rq_core_prm rq_dealii $<BUILD_INTERFACE:rq_warnings>)
  set_target_properties(rq_dem_prm PROPERTIES EXPORT_NAME dem_prm OUTPUT_NAME rubblequake_dem_prm)
  set_property(GLOBAL APPEND PROPERTY RQ_APP_LIBS rq_dem_prm)
endif()

# Tests (tests/), benchmark (bench/) and validation (validation/) of this stage.
rq_add_test(test_dem_contact SOURCES ${PROJECT_SOURCE_DIR}/tests/test_dem_contact.cpp LIBS rubblequake::dem)
rq_add_test(test_dem_shake_state SOURCES ${PROJECT_SOURCE_DIR}/tests/test_dem_shake_state.cpp LIBS rubblequake::dem)
rq_add_test(test_dem_bed SOURCES ${PROJECT_SOURCE_DIR}/tests/test_dem_bed.cpp LIBS rubblequake::dem TIMEOUT 120)
rq_add_test(test_dem_shake SOURCES ${PROJECT_SOURCE_DIR}/tests/test_dem_shake.cpp LIBS rubblequake::dem TIMEOUT 120)
rq_add_test(test_dem_energy SOURCES ${PROJECT_SOURCE_DIR}/tests/test_dem_energy.cpp LIBS rubblequake::dem TIMEOUT 120)
rq_add_test(test_dem_schedule_file SOURCES ${PROJECT_SOURCE_DIR}/tests/test_dem_schedule_file.cpp LIBS rubblequake::dem rq_hdf5io)
if(RQ_WITH_DEALII)
  rq_add_test(test_dem_parameters SOURCES ${PROJECT_SOURCE_DIR}/tests/test_dem_parameters.cpp LIBS rq_dem_prm)
  rq_add_test(test_dem_cli SOURCES ${PROJECT_SOURCE_DIR}/tests/test_dem_cli.cpp LIBS nlohmann_json::nlohmann_json TIMEOUT 180)
  if(TARGET test_dem_cli)
    target_include_directories(test_dem_cli PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  endif()
  if(TARGET test_dem_cli)
    target_compile_definitions(test_dem_cli PRIVATE RQ_EXE="$<TARGET_FILE:rubblequake>" RQ_LMP="$<TARGET_FILE:LAMMPS::lmp>"
                               RQ_MPIEXEC="${MPIEXEC_EXECUTABLE}")
    add_dependencies(test_dem_cli rubblequake)
  endif()
endif()
rq_add_benchmark(bench_dem SOURCES ${PROJECT_SOURCE_DIR}/bench/bench_dem.cpp LIBS rubblequake::dem nlohmann_json::nlohmann_json)
if(TARGET bench_dem)
  target_compile_definitions(bench_dem PRIVATE RQ_LMP="$<TARGET_FILE:LAMMPS::lmp>")
  if(RQ_WITH_DEALII)  # the rubblequake executable (app/) exists only with deal.II
    target_compile_definitions(bench_dem PRIVATE RQ_EXE="$<TARGET_FILE:rubblequake>")
    target_link_libraries(bench_dem PRIVATE rq_dem_prm)  # BM_CliShake prints its parameters
    add_dependencies(bench_dem rubblequake)
  endif()
endif()
add_executable(dem_brazil_nut ${PROJECT_SOURCE_DIR}/validation/dem_brazil_nut.cpp)
target_link_libraries(dem_brazil_nut PRIVATE rubblequake::dem rq_warnings)
set_target_properties(dem_brazil_nut PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# The quiet threshold of the bin (docs/dem.md § 4): shaken beds against an unshaken control.
add_executable(dem_quiet_threshold ${PROJECT_SOURCE_DIR}/validation/dem_quiet_threshold.cpp)
target_link_libraries(dem_quiet_threshold PRIVATE rubblequake::dem rq_warnings)
set_target_properties(dem_quiet_threshold PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# Taps followed to rest, per contact stiffness and time step (docs/dem.md § 9): the softening and
# time-step studies.
add_executable(dem_tap_study ${PROJECT_SOURCE_DIR}/validation/dem_tap_study.cpp)
target_link_libraries(dem_tap_study PRIVATE rubblequake::dem rq_warnings)
set_target_properties(dem_tap_study PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
add_test(NAME DemTapStudy.BadOptionsExitTwoBeforeWork
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:dem_tap_study> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/tap_study_options
                 -P ${PROJECT_SOURCE_DIR}/tests/tap_study_options.cmake)
set_tests_properties(DemTapStudy.BadOptionsExitTwoBeforeWork PROPERTIES TIMEOUT 60)
# The Brazil-nut validation as a test (about 30 s on the shared 2-core machine).
add_test(NAME DemValidation.BrazilNutRisesAtGamma3NotBelowOne COMMAND dem_brazil_nut --cycles 40
         --work ${CMAKE_CURRENT_BINARY_DIR}/brazil_nut)
set_tests_properties(DemValidation.BrazilNutRisesAtGamma3NotBelowOne PROPERTIES TIMEOUT 150)
# Its similarity check in small: one bed, two cycles at Earth g and at g_A with the system scaled
# (docs/dem.md § 8); the first cycle must repeat to rounding.  The 5-bed, 40-cycle version is the
# validation run (dem_brazil_nut --similarity 8.5e-5 --seeds 5 --seed 1).
add_test(NAME DemValidation.SimilarityAtAsteroidGravityRepeatsTheEarthRun COMMAND dem_brazil_nut --similarity 8.5e-5
         --seeds 1 --cycles 2 --work ${CMAKE_CURRENT_BINARY_DIR}/brazil_nut_similarity)
set_tests_properties(DemValidation.SimilarityAtAsteroidGravityRepeatsTheEarthRun PROPERTIES TIMEOUT 120)
