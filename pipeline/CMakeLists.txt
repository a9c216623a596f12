# rubblequake::pipeline — the whole chain as a library (rubblequake/pipeline/pipeline.h): the
# run's parameters (run_parameters.h, read through the stages' registry of stage_parameters.h),
# the cached artifacts (meshes, transfer tables, beds), the ensemble's rank groups, resume and the
# reports.  `rubblequake run` (app/cmd_run.cpp) is option parsing and one call of it.  deal.II,
# LAMMPS and MPI are private: pipeline.h, stages.h, run_parameters.h and stage_parameters.h need none.
find_package(nlohmann_json REQUIRED)
get_property(RQ_PRM_LIBS GLOBAL PROPERTY RQ_PRM_LIBS)
rq_add_library(pipeline
  SOURCES src/run_parameters.cpp src/ranks.cpp src/artifact_store.cpp src/artifacts.cpp src/run_state.cpp src/stages.cpp src/ensemble.cpp src/pipeline.cpp
          src/stage_frequency.cpp src/stage_loading.cpp src/stage_history.cpp src/stage_bed.cpp src/stage_shake.cpp
          src/stage_outputs.cpp
  PUBLIC_DEPS rq_core rq_diffusion rq_history rq_gravity rq_modal rq_output rq_dem
  PRIVATE_DEPS rq_core_prm rq_diffusion_prm ${RQ_PRM_LIBS} rq_modal_fem rq_diffusion_fem rq_meshes rq_dem_prm
               rq_hdf5io rq_dealii MPI::MPI_C nlohmann_json::nlohmann_json)

# The built-in stages' parameter declarers are listed in the registry itself
# (src/run_parameters.cpp): a static library drops unreferenced self-registering objects, and the
# installed rubblequake::pipeline must read a .prm as the command line does.  A research code adds
# a stage of its own with RQ_REGISTER_STAGE_PARAMETERS in one of its files.
