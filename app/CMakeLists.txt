# The command line.  rq_appsupport holds the executable's shared parts (option parsing, options
# built from the declared parameters, the `signature` subcommand's job; --json outputs are
# nlohmann::ordered_json, header only); the run's parameters and the whole chain are
# rubblequake::pipeline (pipeline/), run directories and figures rubblequake::output (output/),
# which the validation programs use as well.  Every app/cmd_*.cpp is a self-registering subcommand.
find_package(nlohmann_json REQUIRED)
add_library(rq_appsupport STATIC cli.cpp parameter_options.cpp signature_job.cpp signal_options.cpp)
target_include_directories(rq_appsupport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rq_appsupport PUBLIC rq_pipeline rq_diffusion rq_history rq_gravity rq_modal rq_output nlohmann_json::nlohmann_json PRIVATE rq_core_prm rq_diffusion_prm rq_history_prm rq_gravity_prm rq_modal_fem rq_hdf5io rq_dealii rq_warnings)

file(GLOB RQ_SUBCOMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(rubblequake main.cpp ${RQ_SUBCOMMANDS})
target_compile_definitions(rubblequake PRIVATE RQ_VERSION="${PROJECT_VERSION}")
get_property(RQ_APP_LIBS GLOBAL PROPERTY RQ_APP_LIBS)
target_link_libraries(rubblequake PRIVATE rq_pipeline rq_appsupport ${RQ_APP_LIBS} MPI::MPI_C rq_warnings)
set_target_properties(rubblequake PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS rubblequake RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
