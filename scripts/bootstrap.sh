#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to a result:
#   scripts/bootstrap.sh run    install what is missing, build, run the main job (the whole chain,
#                               docs/pipeline.md) on the built-in default: every impact of the
#                               default history on the laptop bin, the schedule played to its end,
#                               on RQ_RANKS (2) MPI ranks, into runs/default/ (15.1 min on 2 idle
#                               cores; 13.0 once the bed is cached in runs/cache)
#   scripts/bootstrap.sh test   install what is missing, build, run the whole test suite (ctest),
#                               then build build-asan/ (RQ_SANITIZE=ON: AddressSanitizer +
#                               UndefinedBehaviorSanitizer) and run the suite again there
#                               (docs/testing.md; RQ_SANITIZERS=0 skips this second pass)
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-run}
case "$mode" in run|test) ;; *) echo "usage: scripts/bootstrap.sh run|test" >&2; exit 2 ;; esac

bash scripts/install-deps.sh
# OpenMPI refuses to start as root unless told; CI and containers run as root.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
jobs=${RQ_JOBS:-2}
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs"
if [ "$mode" = run ]; then
  # One bed shaken by LAMMPS on RQ_RANKS ranks (docs/pipeline.md, "--ranks-per-member").
  ranks=${RQ_RANKS:-2}
  case "$ranks" in ''|*[!0-9]*|0) echo "bootstrap.sh: RQ_RANKS '$ranks' (allowed: an integer >= 1)" >&2; exit 2 ;; esac
  if [ "$ranks" = 1 ]; then
    build/bin/rubblequake run --out runs/default
  else
    mpirun -np "$ranks" build/bin/rubblequake run --ranks-per-member "$ranks" --out runs/default
  fi
else
  ctest --test-dir build --output-on-failure -j"$jobs"
  if [ "${RQ_SANITIZERS:-1}" != 0 ]; then
    # The same suite with rubblequake's own code instrumented (the Debian libraries are not),
    # docs/testing.md.  Any ASan or UBSan finding fails the test.
    cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Release -DRQ_SANITIZE=ON -DRQ_BUILD_BENCHMARKS=OFF
    cmake --build build-asan -j"$jobs"
    san="strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
    export LSAN_OPTIONS="suppressions=$PWD/.ci/lsan.supp:print_suppressions=0"
    export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
    # Processes that start MPI (the rubblequake executable, LAMMPS in the bin, test_fem_mpi):
    # OpenMPI's MPI_Init allocates in components it loads and unloads again, so their leak
    # reports cannot be told from ours (no usable stack); those run without leak checking.
    mpi='^(AllClasses/DemRestitution\.|Dem(Bed|Cli|Contact|Energy|Shake|Validation)\.|RunEnsemble\.|RunManifest\.|CliMpi\.|CommandLine\.|Pipeline\.|PipelineLibrary\.|PipelineStages\.|Reliability\.|Install\.|test_fem_mpi|ZcomCompare\.)|Cli\.'
    # Not run here: FemConvergence.* (mesh-refinement studies, the two slowest tests under ASan;
    # the same assembly and time stepping run instrumented in every other Fem* test).
    skip='^FemConvergence\.'
    ASAN_OPTIONS="detect_leaks=1:$san" ctest --test-dir build-asan --output-on-failure -j"$jobs" -E "$mpi|$skip"
    ASAN_OPTIONS="detect_leaks=0:$san" ctest --test-dir build-asan --output-on-failure -j"$jobs" -R "$mpi"
  fi
fi
