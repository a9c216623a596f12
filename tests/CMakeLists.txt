# One test executable per unit under test; each test names the physics it checks.
rq_add_test(test_neumann_kernel SOURCES test_neumann_kernel.cpp LIBS rubblequake::diffusion)
rq_add_test(test_cuboid_signal SOURCES test_cuboid_signal.cpp LIBS rubblequake::diffusion)
rq_add_test(test_metrics SOURCES test_metrics.cpp LIBS rubblequake::diffusion)
rq_add_test(test_shaking SOURCES test_shaking.cpp LIBS rubblequake::diffusion)
rq_add_test(test_cli SOURCES test_cli.cpp)
target_compile_definitions(test_cli PRIVATE RQ_EXE="$<TARGET_FILE:rubblequake>")
add_dependencies(test_cli rubblequake)
