// Cost of the finite-element transfer table of one patch on an Itokawa-sized ellipsoid
// (535 x 294 x 209 m, tab:properties: K = 2000 m^2/s, f = 0.0197 Hz, Q = 1500), from 0 to 1e5 s
// (past the fall-off of eq. 3.16).  Patch X2 = (0, 147, 0) m, Gaussian source sigma = 20 m, Gmsh
// P2 tetrahedra of size h elsewhere and h / 4 within 2 sigma of X2.  Counters: DoFs, cells,
// surface sites, IDA Jacobian factorisations and linear solves, and the time per linear solve
// ("time per step": IDA takes about one Newton iteration, i.e. one solve, per step here).
//
//   bench_fem [--benchmark_filter=...]      (each case runs once: a solve takes tens of seconds)
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

#include "rubblequake/diffusion/fem/fem_diffusion.h"
#include "rubblequake/meshes/meshes.h"

using namespace rubblequake;
using namespace rubblequake::diffusion;

static void BM_TransferTableItokawaX2(benchmark::State& state) {
  const double h = static_cast<double>(state.range(0));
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
  const std::string path = std::string(tmp ? tmp : "/tmp") + "/rq_bench_fem_itokawa.msh";
  meshes::generate_mesh(spec, path);
  DiffusionParameters p;
  p.source_width = sigma;
  fem::FemOptions o;
  o.end_time = 1e5;
  o.samples_per_decade = 20;
  const fem::FemDiffusion solver(path, p, o);
  fem::TransferTable table;
  for (auto _ : state) {
    table = solver.transfer_table({0.0, 147.0, 0.0});
    benchmark::DoNotOptimize(table.values.data());
  }
  const fem::FemRunStats& s = table.stats;
  state.counters["dofs"] = static_cast<double>(s.n_dofs);
  state.counters["cells"] = static_cast<double>(s.n_cells);
  state.counters["sites"] = static_cast<double>(table.sites.size());
  state.counters["samples"] = static_cast<double>(table.times.size());
  state.counters["factorisations"] = static_cast<double>(s.n_jacobian_setups);
  state.counters["solves"] = static_cast<double>(s.n_linear_solves);
  state.counters["s_per_solve"] = s.solve_seconds / static_cast<double>(s.n_linear_solves);
  state.counters["s_per_factorisation"] = s.factorization_seconds / static_cast<double>(s.n_jacobian_setups);
  state.counters["s_per_step_all_in"] = s.wall_seconds / static_cast<double>(s.n_linear_solves);
}
BENCHMARK(BM_TransferTableItokawaX2)->Arg(80)->Arg(50)->Arg(30)->Arg(20)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

BENCHMARK_MAIN();
