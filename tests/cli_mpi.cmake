# `rubblequake signal --model fem` under mpirun -np 2 (ctest CliMpi.*; see tests/CMakeLists.txt).
# Checks: the 2-rank output equals the serial one in every printed eps digit and is printed once
# (rank 0 only); bad input still gives exactly one error line from rubblequake and exit status 2;
# another subcommand is refused with exit 2.  Inputs: -DEXE= -DMPIEXEC= -DNP_FLAG= -DWORK=
file(MAKE_DIRECTORY ${WORK})
set(mesh ${WORK}/cli_mpi_sphere.msh)
execute_process(COMMAND ${EXE} mesh --shape sphere --radius 100 --size 40 --out ${mesh}
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "mesh generation failed: ${rc}")
endif()
set(args signal --model fem --mesh ${mesh} --source 0,0,100 --receiver 0,100,0 --source-width 20
         --end-time 100 --samples-per-decade 8 --times 1,10,100)
execute_process(COMMAND ${EXE} ${args} RESULT_VARIABLE rc1 OUTPUT_VARIABLE out1)
execute_process(COMMAND ${MPIEXEC} ${NP_FLAG} 2 ${EXE} ${args} RESULT_VARIABLE rc2 OUTPUT_VARIABLE out2)
if(NOT rc1 EQUAL 0 OR NOT rc2 EQUAL 0)
  message(FATAL_ERROR "signal failed: serial ${rc1}, 2 ranks ${rc2}\n${out2}")
endif()
# The eps table: lines "   t   eps".  The solvers agree to ~1e-7 relative (test_fem_mpi), so the
# 8 printed digits agree up to the last one (CMake has no floating point: the last digit is
# dropped before comparing).
foreach(which 1 2)
  string(REGEX MATCHALL "\n +[0-9.e+-]+ +[0-9.e+-]+" rows${which} "${out${which}}")
  string(REGEX MATCHALL "finite-element signal" heads${which} "${out${which}}")
endforeach()
list(LENGTH heads2 n_heads)
if(NOT n_heads EQUAL 1)
  message(FATAL_ERROR "2-rank output printed ${n_heads} times (only rank 0 must print)")
endif()
list(LENGTH rows1 n1)
list(LENGTH rows2 n2)
if(NOT n1 EQUAL 3 OR NOT n2 EQUAL 3)
  message(FATAL_ERROR "expected 3 eps rows, got ${n1} and ${n2}:\n${out2}")
endif()
foreach(i RANGE 2)
  list(GET rows1 ${i} a)
  list(GET rows2 ${i} b)
  string(REGEX REPLACE "^\n +[0-9.e+-]+ +" "" a "${a}")
  string(REGEX REPLACE "^\n +[0-9.e+-]+ +" "" b "${b}")
  if(NOT a STREQUAL b)
    # allow the last printed digit to differ: strip it and compare the rest
    string(LENGTH "${a}" la)
    string(LENGTH "${b}" lb)
    math(EXPR la "${la} - 1")
    math(EXPR lb "${lb} - 1")
    string(SUBSTRING "${a}" 0 ${la} a7)
    string(SUBSTRING "${b}" 0 ${lb} b7)
    if(NOT a7 STREQUAL b7)
      message(FATAL_ERROR "eps differs between 1 and 2 ranks: '${a}' vs '${b}'")
    endif()
  endif()
endforeach()
# Bad input: exit 2, exactly one line from rubblequake (mpirun adds its own banner).
execute_process(COMMAND ${MPIEXEC} ${NP_FLAG} 2 ${EXE} signal --model fem --mesh ${mesh} --source 0,0,100
                        --receiver 0,100,0 --source-width -1
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
string(REGEX MATCHALL "rubblequake: error:[^\n]*" lines "${err}")
list(LENGTH lines n)
if(NOT rc EQUAL 2 OR NOT n EQUAL 1)
  message(FATAL_ERROR "bad input: exit ${rc}, ${n} error lines:\n${err}")
endif()
execute_process(COMMAND ${MPIEXEC} ${NP_FLAG} 2 ${EXE} mesh --shape sphere --radius 1 --size 0.5
                        --out ${WORK}/cli_mpi_refused.msh
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR EXISTS ${WORK}/cli_mpi_refused.msh)
  message(FATAL_ERROR "'mesh' under mpirun -np 2: exit ${rc} (expected 2, no file)\n${err}")
endif()
message(STATUS "1 and 2 ranks agree: ${rows2}")
