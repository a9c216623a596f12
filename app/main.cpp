// rubblequake — the command line.  `rubblequake <subcommand> [options]`; see --help.
#include <algorithm>
#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "cli.h"
#include "parameters.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/diffusion/fem/fem_patch_signal.h"
#include "rubblequake/pipeline/loading.h"

#ifndef RQ_VERSION
#define RQ_VERSION "unknown"
#endif

namespace {
void usage(std::ostream& out) {
  out << "usage: rubblequake <subcommand> [options]\n"
         "       rubblequake --version | --help | --print-parameters\n\n"
         "Impact-induced seismic shaking on rubble-pile asteroids: seismic energy diffusion,\n"
         "surface shaking at a patch, collisional histories and regolith segregation.\n"
         "All quantities are SI (m, s, kg, J, m^2/s); the paper's km^2/s and years are converted\n"
         "at the edges (0.002 km^2/s = 2000 m^2/s).\n\nsubcommands:\n";
  // One column for the summaries, two spaces right of the longest name.
  std::size_t width = 0;
  for (const auto& [name, cmd] : rubblequake::app::subcommands())
    if (name.find(':') == std::string::npos) width = std::max(width, name.size());
  for (const auto& [name, cmd] : rubblequake::app::subcommands()) {
    if (name.find(':') != std::string::npos) continue;  // internal model hooks
    std::string left = "  " + name;
    left.resize(width + 4, ' ');
    out << left << cmd.summary << "\n";
  }
  out << "\n'rubblequake <subcommand> --help' describes each.  Errors: one line on stderr; exit\n"
         "status 2 for bad input, 1 for a failed run.\n";
}
}  // namespace

static int run(int argc, char** argv) {
  using namespace rubblequake;
  // Loading models from libraries other than rubblequake::diffusion ("cuboid" is built in).
  diffusion::fem::register_fem_patch_signal();
  pipeline::register_fem_table_patch_signal();  // "fem-table:...": tables cached in runs/cache
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (args.empty()) {
      usage(std::cerr);
      return 2;
    }
    const std::string first = args[0];
    if (first == "--help" || first == "-h" || first == "help") {
      usage(std::cout);
      return 0;
    }
    if (first == "--version") {
      std::cout << "rubblequake " << RQ_VERSION << "\n";
      return 0;
    }
    if (first == "--print-parameters") {
      app::print_parameters(std::cout);
      return 0;
    }
    const auto& cmds = app::subcommands();
    const auto it = cmds.find(first);
    if (it == cmds.end() || first.find(':') != std::string::npos) {
      std::string known;
      for (const auto& [name, cmd] : cmds)
        if (name.find(':') == std::string::npos) known += (known.empty() ? "" : ", ") + name;
      throw InputError(first, "unknown subcommand", known);
    }
    return it->second.run(std::vector<std::string>(args.begin() + 1, args.end()));
  } catch (const InputError& e) {
    std::cerr << "rubblequake: error: " << e.what() << "\n";
    return 2;
  } catch (const RunError& e) {
    std::cerr << "rubblequake: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n') c = ' ';
    std::cerr << "rubblequake: error: " << what << "\n";
    return 1;
  }
}

// MPI: initialised only when a launcher started the program (mpirun / mpiexec set these), so
// that a plain `rubblequake ...` never depends on an MPI runtime and runs exactly as before.
// Under mpirun every rank parses the same command line (bad input fails alike on every rank,
// before any communication: exit 2, one line); ranks other than 0 write nothing.  With more than
// one rank only `signal --model fem`, `shake` and `run` are run (the distributed FEM solver, the
// LAMMPS bin, and the run's ensemble members in groups of ranks); the other subcommands would
// each run redundantly and write the same files.  A run error (exit 1) aborts the whole job,
// since the other ranks may be waiting in a collective operation.
namespace {
bool started_by_mpi_launcher() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
}
// True for the subcommands that do distributed work under mpirun: the LAMMPS bin (`shake`), the
// run's ensemble members in rank groups (`run`) and the distributed FEM solve (`signal --model fem`).
bool runs_distributed(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "shake") == 0) return true;  // LAMMPS bin: distributed too
  if (argc >= 2 && std::strcmp(argv[1], "run") == 0) return true;    // ensemble members in rank groups
  if (argc < 2 || std::strcmp(argv[1], "signal") != 0) return false;
  for (int i = 2; i < argc; ++i)
    if (std::strcmp(argv[i], "--model=fem") == 0 || (std::strcmp(argv[i], "--model") == 0 && i + 1 < argc &&
                                                      std::strcmp(argv[i + 1], "fem") == 0))
      return true;
  return false;
}
}  // namespace

int main(int argc, char** argv) {
  if (!started_by_mpi_launcher()) return run(argc, argv);
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (rank != 0) {
    if (!std::freopen("/dev/null", "w", stdout) || !std::freopen("/dev/null", "w", stderr)) MPI_Abort(MPI_COMM_WORLD, 1);
  }
  int status = 0;
  if (size > 1 && !runs_distributed(argc, argv)) {
    std::cerr << "rubblequake: error: mpirun with " << size
              << " ranks: only 'signal --model fem', 'shake' and 'run' run distributed (run the others without mpirun)\n";
    status = 2;
  } else {
    status = run(argc, argv);
  }
  std::cout.flush();
  std::fflush(stdout);
  if (status == 1 && size > 1) MPI_Abort(MPI_COMM_WORLD, 1);
  MPI_Finalize();
  return status;
}
