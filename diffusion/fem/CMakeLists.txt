# rubblequake::diffusion_fem — the finite-element solver of eq. 2.1 on any mesh (deal.II,
# SUNDIALS IDA).  deal.II is a private dependency: the public header fem_diffusion.h includes
# only rubblequake headers, and rubblequake::diffusion itself never links deal.II.
# Added from meshes/CMakeLists.txt (see there).
if(NOT TARGET ${DEAL_II_TARGET_RELEASE})
  include(${DEAL_II_TARGET_CONFIG})  # defines the imported deal.II library targets
endif()
rq_add_library(diffusion_fem
  SOURCES src/fem_diffusion.cpp
  PUBLIC_DEPS rq_diffusion rq_core
  PRIVATE_DEPS rq_meshes ${DEAL_II_TARGET_RELEASE})
# deal.II 9.4's imported target carries only link libraries; its include directories and
# definitions come from the config variables (what deal_ii_setup_target would add).
target_include_directories(rq_diffusion_fem SYSTEM PRIVATE ${DEAL_II_INCLUDE_DIRS})
target_compile_definitions(rq_diffusion_fem PRIVATE ${DEAL_II_USER_DEFINITIONS})
set_property(GLOBAL APPEND PROPERTY RQ_APP_LIBS rq_diffusion_fem)

rq_add_test(test_fem_diffusion SOURCES ${PROJECT_SOURCE_DIR}/tests/test_fem_diffusion.cpp
  LIBS rubblequake::diffusion_fem rubblequake::meshes TIMEOUT 120)
