// Scaling of the distributed finite-element solver: the transfer table of patch X2 = (0, 147, 0) m
// on the Itokawa-sized ellipsoid (the bench_fem case: K = 2000 m^2/s, f = 0.0197 Hz, Q = 1500,
// sigma = 20 m, P2 tetrahedra of size h, h/4 within 2 sigma of X2, 0 ... 1e5 s, 20 samples per
// decade), timed on however many ranks it is started with.
//
//   mpirun -np N bench_fem_mpi [h=30] [serial]
//
// "serial": on one rank, the serial solver (LU / SSOR-CG by linear_solver = auto) instead of
// the distributed one (AMG-CG), which otherwise runs on one rank too, so that 1 -> N ranks
// compares the same algorithm.  Rank 0 prints one line of key=value pairs.
#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "rubblequake/diffusion/fem/fem_diffusion.h"
#include "rubblequake/meshes/meshes.h"

using namespace rubblequake;
using namespace rubblequake::diffusion;

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const double h = argc > 1 ? std::atof(argv[1]) : 30.0;
  const bool serial = argc > 2 && std::strcmp(argv[2], "serial") == 0;
  const double sigma = 20.0;
  meshes::MeshSpec spec;
  spec.shape = meshes::Shape::Ellipsoid;
  spec.axes = {535.0, 294.0, 209.0};  // full lengths (Body::axes)
  spec.size = h;
  meshes::LocalRefinement r;
  r.centre = {0.0, 147.0, 0.0};
  r.size = h / 4;
  r.radius = 2.0 * sigma;
  spec.refinement = r;
  const char* tmp = std::getenv("TMPDIR");
  const std::string path = std::string(tmp ? tmp : "/tmp") + "/rq_bench_fem_mpi_itokawa.msh";
  if (rank == 0) meshes::generate_mesh(spec, path);
  MPI_Barrier(MPI_COMM_WORLD);
  DiffusionParameters p;
  p.source_width = sigma;
  fem::FemOptions o;
  o.end_time = 1e5;
  o.samples_per_decade = 20;
  o.distributed_on_one_rank = !serial;
  const auto t0 = std::chrono::steady_clock::now();
  const fem::FemDiffusion solver(path, p, o);
  MPI_Barrier(MPI_COMM_WORLD);
  const double setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const fem::TransferTable table = solver.transfer_table({0.0, 147.0, 0.0});
  const fem::FemRunStats& s = table.stats;
  if (rank == 0)
    std::printf("ranks=%d solver=%s h=%g cells=%zu dofs=%zu sites=%zu samples=%zu setup_s=%.2f solve_wall_s=%.2f "
                "jacobian_setups=%ld newton_solves=%ld cg_iterations=%ld s_per_step=%.3e s_per_setup=%.3e\n",
                size, serial && size == 1 ? "serial-auto" : "distributed-amg-cg", h, s.n_cells, s.n_dofs,
                table.sites.size(), table.times.size(), setup, s.wall_seconds, s.n_jacobian_setups,
                s.n_linear_solves, s.n_cg_iterations, s.wall_seconds / static_cast<double>(s.n_linear_solves),
                s.factorization_seconds / static_cast<double>(s.n_jacobian_setups));
  MPI_Finalize();
  return 0;
}
