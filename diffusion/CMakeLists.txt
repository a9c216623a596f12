# rubblequake::diffusion — closed-form damped seismic-energy diffusion in a cuboid (eq. 2.4),
# its signal metrics and the conversion to surface shaking (eqs. 2.5, 2.6, 2.10).
# The reciprocity transfer table (lookup, HDF5 files, the "table" loading model) is here too:
# plain C++, HDF5 through rq_hdf5io privately.  Public headers depend on rubblequake::core only.
rq_add_library(diffusion
  SOURCES src/neumann_kernel.cpp src/cuboid_signal.cpp src/metrics.cpp src/shaking.cpp src/paper_cases.cpp src/patch_signal.cpp
          src/transfer_table.cpp src/transfer_table_io.cpp src/table_patch_signal.cpp src/table_damping.cpp
  PUBLIC_DEPS rq_core
  PRIVATE_DEPS rq_hdf5io)

# rq_diffusion_prm: the stage's .prm subsections (rubblequake/diffusion/parameters.h), deal.II
# private so that rubblequake::diffusion stays deal.II-free.
if(TARGET rq_dealii)
  add_library(rq_diffusion_prm STATIC src/parameters.cpp)
  target_link_libraries(rq_diffusion_prm PUBLIC rq_diffusion rq_core_prm PRIVATE rq_dealii $<BUILD_INTERFACE:rq_warnings>)
  set_target_properties(rq_diffusion_prm PROPERTIES EXPORT_NAME diffusion_prm OUTPUT_NAME rubblequake_diffusion_prm)
endif()
