// FEM eigen solve of the sphere at the accuracy target of the issue (breathing mode within
// 0.5 % of Lamb): the 7-cell ball refined once, FE_Q(2)^3 + MappingQ(2) (1551 DoFs, error
// 0.07 %), and the next two meshes for the cost of going further.  Reported counters: DoFs,
// the relative error of the breathing frequency, and the split of the time into assembly,
// UMFPACK factorisations and ARPACK iterations.
#include <benchmark/benchmark.h>

#include <cmath>

#include "rubblequake/modal/fem_modes.h"
#include "rubblequake/modal/lamb.h"

using namespace rubblequake::modal;

static void BM_FemSphereBreathing(benchmark::State& state) {
  FemModalOptions o;
  o.axes = {324.0, 324.0, 324.0};  // full lengths: R = 162 m
  o.refinements = static_cast<unsigned>(state.range(0));
  o.fe_degree = static_cast<unsigned>(state.range(1));
  const double lamb = lamb_breathing_frequency(o.p_wave_speed, 162.0, o.poisson);
  FemModalResult r;
  for (auto _ : state) {
    r = solve_fem_modes(o);
    benchmark::DoNotOptimize(r.modes.data());
  }
  state.counters["dofs"] = static_cast<double>(r.n_dofs);
  state.counters["modes"] = static_cast<double>(r.modes.size());
  state.counters["err_percent"] = 100.0 * std::fabs(r.breathing_frequency() / lamb - 1.0);
  state.counters["assemble_s"] = r.setup_seconds;
  state.counters["factorize_s"] = r.factorize_seconds;
  state.counters["arpack_s"] = r.eigen_seconds;
}
BENCHMARK(BM_FemSphereBreathing)
    ->Args({0, 2})
    ->Args({1, 2})
    ->Args({1, 3})
    ->Args({2, 2})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

BENCHMARK_MAIN();
