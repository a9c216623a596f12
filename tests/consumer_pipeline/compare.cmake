# ctest driver: the installed rubblequake::pipeline in an outside program (consumer_pipeline,
# built and run by run_consumer.cmake from the shared install) against `rubblequake run --preset
# ci` on the same small .prm: the outcome must be equal to the last digit (the same library code,
# serial LAMMPS from the same restart).
#   -DBUILD=<build tree> -DSRC=<this folder> -DRUN_CONSUMER=<run_consumer.cmake> -DEXE=<rubblequake>
#   [-DFLAGS="<compile and link flags>"]
foreach(v BUILD SRC RUN_CONSUMER EXE)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "compare.cmake needs -D${v}=...")
  endif()
endforeach()
set(work ${BUILD}/consumer_pipeline-work)
file(REMOVE_RECURSE ${work})
file(MAKE_DIRECTORY ${work})
# The SEE schedule, as tests/support.h's small run (the default `all` writes 62 MB of schedule).
file(WRITE ${work}/small.prm "subsection History\n set Schedule = see\nend\n"
                             "subsection Regolith bin\n subsection Bed\n  set Fines S count = 150\n  set Medium M count = 2\n"
                             "  set Large L count = 0\n  set Box x = 1.6\n  set Box y = 1.6\n  set Box height = 12\n end\n"
                             " subsection Shaking\n  set Budget time = 2\n end\nend\n")
set(extra "")
if(DEFINED FLAGS AND NOT FLAGS STREQUAL "")
  set(extra "-DFLAGS=${FLAGS}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -DBUILD=${BUILD} -DSRC=${SRC} -DNAME=consumer_pipeline -DINSTALL=0
                        "-DARGS=${work}/small.prm|${work}/library|${work}/cache" ${extra} -P ${RUN_CONSUMER}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the consumer failed (${rc}):\n${out}\n${err}")
endif()
execute_process(COMMAND ${EXE} run --preset ci --no-figures --no-bed-cache --parameters ${work}/small.prm
                        --out ${work}/cli --cache ${work}/cache --json
                RESULT_VARIABLE rc OUTPUT_VARIABLE cli ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "rubblequake run failed (${rc}):\n${err}")
endif()
file(READ ${work}/library/result.json lib)
foreach(key frequency_hz d_min_m d_max_m impacts_per_bin grains bed_depth_m zcom_medium_initial zcom_medium_final
            boulders_in_upper_layer boulders_total energy_fraction_delivered steps stop_reason taps grains_escaped)
  string(JSON a GET "${lib}" ${key})
  string(JSON b GET "${cli}" ${key})
  if(NOT a STREQUAL b)
    message(FATAL_ERROR "${key}: the library gives ${a}, rubblequake run ${b}")
  endif()
  message(STATUS "${key}: ${a} (both)")
endforeach()
