# dem_tap_study's options (ctest DemTapStudy.*; see dem/CMakeLists.txt): each bad command line is
# refused with exit status 2 and one error line naming the option, before any work (the --work
# directory is not created).  Inputs: -DEXE= -DWORK=
file(REMOVE_RECURSE ${WORK})
set(cases
  "--seeds 12345,abc|--seeds"
  "--seeds 12345,12345|repeats 12345"
  "--seeds 12345,|--seeds"
  "--seeds -1|--seeds"
  "--seeds 99999999999|--seeds"
  "--seeds 12345 --beds 2|given with --beds"
  "--first-seed 7 --seeds 12345|given with --first-seed"
  "--beds 1|one bed: --seeds S"
  "--stiffness 0.1,-1|--stiffness"
  "--cloud-step 1,8|cloud step factor"
  "--quench 0,2|--quench"
  "--quench 1|quench held taps"
  "--quench-settle 300 --landed-hold 600|--quench-settle"
  "--quench 1 --landed-hold 600 --quench-settle -5|--quench-settle"
  "--frobnicate 1|unknown option")
foreach(c IN LISTS cases)
  string(FIND "${c}" "|" bar)
  string(SUBSTRING "${c}" 0 ${bar} cmd)
  math(EXPR bar "${bar} + 1")
  string(SUBSTRING "${c}" ${bar} -1 expected)
  separate_arguments(parts UNIX_COMMAND "${cmd}")
  execute_process(COMMAND ${EXE} ${parts} --work ${WORK} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(STRIP "${err}" err)
  string(FIND "${err}" "\n" newline)
  string(FIND "${err}" "${expected}" found)
  if(NOT rc EQUAL 2 OR NOT newline EQUAL -1 OR found EQUAL -1 OR NOT out STREQUAL "")
    message(FATAL_ERROR "dem_tap_study ${parts}: exit ${rc} (want 2), stderr '${err}' (want one line with '${expected}'), stdout '${out}'")
  endif()
  if(EXISTS ${WORK})
    message(FATAL_ERROR "dem_tap_study ${parts}: created ${WORK} before refusing")
  endif()
endforeach()
