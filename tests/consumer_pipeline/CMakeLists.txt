# An outside research code running the whole chain through the installed rubblequake::pipeline:
# it reads a .prm and runs frequency -> loading -> history -> bed -> shake -> outputs as
# `rubblequake run` does.  Only rubblequake headers; no deal.II, LAMMPS or MPI include directory
# in its compile flags (run_consumer.cmake checks flags.make).
cmake_minimum_required(VERSION 3.18)
project(rubblequake_consumer_pipeline LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(rubblequake 0.1 REQUIRED)
add_executable(consumer_pipeline main.cpp)
target_link_libraries(consumer_pipeline PRIVATE rubblequake::pipeline)
