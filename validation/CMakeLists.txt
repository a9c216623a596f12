# Validation executables: compare models with each other, with references, with the paper.
add_executable(fig_signature fig_signature.cpp)
target_link_libraries(fig_signature PRIVATE rq_diffusion rq_output rq_warnings)
add_executable(paper_numbers paper_numbers.cpp)
target_link_libraries(paper_numbers PRIVATE rq_diffusion rq_warnings)
set_target_properties(fig_signature paper_numbers PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# The cuboid against the finite-element ellipsoid: at one point, and swept over the surface.
if(TARGET rq_diffusion_fem)
  add_executable(cuboid_vs_ellipsoid cuboid_vs_ellipsoid.cpp)
  target_link_libraries(cuboid_vs_ellipsoid PRIVATE rq_diffusion_fem rq_meshes rq_warnings)
  add_executable(cuboid_vs_ellipsoid_sweep cuboid_vs_ellipsoid_sweep.cpp)
  target_link_libraries(cuboid_vs_ellipsoid_sweep PRIVATE rq_diffusion_fem rq_meshes rq_output rq_warnings)
  # The FEM solver against eq. 2.4 under refinement (the table of docs/fem-diffusion.md).
  add_executable(fem_refinement_table fem_refinement_table.cpp)
  target_link_libraries(fem_refinement_table PRIVATE rq_diffusion_fem rq_meshes rq_warnings)
  set_target_properties(cuboid_vs_ellipsoid cuboid_vs_ellipsoid_sweep fem_refinement_table PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
# FEM modes against Lamb under refinement, and the Itokawa-like ellipsoid.
if(TARGET rq_modal_fem)
  add_executable(modal_convergence modal_convergence.cpp)
  target_link_libraries(modal_convergence PRIVATE rubblequake::modal_fem rq_warnings)
  set_target_properties(modal_convergence PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
# The cuboid against the ellipsoid's transfer table through the whole chain: histories, schedules
# and the regolith bin (docs/fem-diffusion.md section 7c).
if(TARGET rq_diffusion_fem AND TARGET rq_modal_fem AND TARGET rq_dem)
  add_executable(cuboid_vs_ellipsoid_segregation cuboid_vs_ellipsoid_segregation.cpp)
  target_link_libraries(cuboid_vs_ellipsoid_segregation PRIVATE rq_diffusion_fem rq_meshes rubblequake::history
                        rubblequake::modal_fem rubblequake::dem rq_output rq_pipeline rq_warnings)
  set_target_properties(cuboid_vs_ellipsoid_segregation PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
# rubblequake run: a 2-member ci ensemble on 1 rank and under mpirun -np 2, timed side by side.
add_executable(run_ensemble_ranks run_ensemble_ranks.cpp)
target_compile_definitions(run_ensemble_ranks PRIVATE RQ_EXE="$<TARGET_FILE:rubblequake>"
  RQ_MPIEXEC="${MPIEXEC_EXECUTABLE}" RQ_MPIEXEC_NUMPROC_FLAG="${MPIEXEC_NUMPROC_FLAG}")
add_dependencies(run_ensemble_ranks rubblequake)
target_link_libraries(run_ensemble_ranks PRIVATE rq_warnings)
set_target_properties(run_ensemble_ranks PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
