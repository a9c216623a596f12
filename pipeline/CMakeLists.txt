# rubblequake::pipeline — the whole chain as a library (rubblequake/pipeline/pipeline.h): the
# run's parameters (run_parameters.h, read through the stages' registry of stage_parameters.h),
# the cached artifacts (meshes, transfer tables, beds), the ensemble's rank groups, resume and the
# reports.  `rubblequake run` (app/cmd_run.cpp) is option parsing and one call of it.  deal.II,
# LAMMPS and MPI are private: pipeline.h, run_parameters.h and stage_parameters.h need none.
find_package(nlohmann_json REQUIRED)
get_property(RQ_PRM_LIBS GLOBAL PROPERTY RQ_PRM_LIBS)
rq_add_library(pipeline
  SOURCES src/run_parameters.cpp src/ranks.cpp src/artifacts.cpp src/pipeline.cpp
  PUBLIC_DEPS rq_core rq_diffusion rq_history rq_gravity rq_modal rq_output
  PRIVATE_DEPS rq_core_prm rq_diffusion_prm ${RQ_PRM_LIBS} rq_modal_fem rq_diffusion_fem rq_meshes rq_dem rq_dem_prm
               rq_hdf5io rq_dealii MPI::MPI_C nlohmann_json::nlohmann_json)

# The stages' parameter-file declarers (stage_parameters.h): every pipeline/prm_<stage>.cpp
# registers one.  An object library, so that the registrations are linked into whatever links it
# (a static library would drop them).  A stage whose declarer lives in its own rq_<stage>_prm
# target adds that target to the global property RQ_PRM_LIBS.
file(GLOB RQ_STAGE_PARAMETER_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/prm_*.cpp)
add_library(rq_stage_parameters OBJECT ${RQ_STAGE_PARAMETER_FILES})
target_link_libraries(rq_stage_parameters PUBLIC rq_pipeline rq_core_prm rq_diffusion_prm ${RQ_PRM_LIBS} PRIVATE rq_warnings)
