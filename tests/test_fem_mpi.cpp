// The distributed finite-element solver (FemOptions::distributed) under mpirun: registered to
// run on 2 ranks (diffusion/fem/CMakeLists.txt), it also passes on 1 rank, where the
// "distributed" run is the serial solver itself.  Each check compares the distributed solve
// with the serial solver (options.distributed = false), which every rank also runs on its own.
#include <gtest/gtest.h>

#include "fem_small_box.h"
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "rubblequake/diffusion/fem/fem_diffusion.h"
#include "rubblequake/meshes/meshes.h"

using namespace rubblequake;
using namespace rubblequake::diffusion;

namespace {

int rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

// Same small box as test_fem_diffusion (L^2/K = 1 s), f/Q = 1/50 so that the damping is visible
// (exp(-2 pi t / 50) = 0.69 at t = 3 s).
DiffusionParameters parameters() { return rq_test::small_box_parameters(); }
const Cuboid kBox = rq_test::kSmallBox;

// Tight time integration on both sides, so that the two runs (serial LU, distributed AMG-CG with
// different IDA step sequences) differ by far less than the 1e-5 asked for: IDA's local error
// test at rtol 1e-8 bounds the global error of each run by ~ (number of steps) x 1e-8 ~ 1e-6.
fem::FemOptions options() {
  fem::FemOptions o;
  o.degree = 2;
  o.end_time = 3.0;  // past the equilibration (L^2/K = 1 s): eps -> exp(-gamma t)
  o.time_scale = 1e-3;
  o.samples_per_decade = 10;
  o.relative_tolerance = 1e-8;
  o.absolute_tolerance = 1e-10;
  o.cg_tolerance = 1e-10;
  return o;
}

// max_k |a_k - b_k| / max(|b_k|, 1e-3 max|b|): relative where the signal has arrived, relative
// to the peak before (the leading edge is e^-large and meaningless relative to itself).
double relative_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double peak = 0.0, worst = 0.0;
  for (double v : b) peak = std::max(peak, std::abs(v));
  for (std::size_t k = 0; k < b.size(); ++k)
    worst = std::max(worst, std::abs(a[k] - b[k]) / std::max(std::abs(b[k]), 1e-3 * peak));
  return worst;
}

// int eps dV / V must be exp(-gamma t): the constant-mode correction makes every Newton solve
// conserve int phi exactly (round-off ~1e-14 per step; the initial projection's mass solve is
// converged to 1e-13), so 1e-6 leaves a wide margin and any error of the distributed assembly or
// of the reductions (a DoF counted twice or not at all) would show at O(1e-2).
double energy_error(const fem::FemSolution& s, double gamma) {
  double worst = 0.0;
  for (std::size_t k = 0; k < s.times.size(); ++k)
    worst = std::max(worst, std::abs(s.total_energy[k] * std::exp(gamma * s.times[k]) - 1.0));
  return worst;
}

}  // namespace

TEST(FemMpi, BoxSignalMatchesTheSerialSolverAndConservesEnergy) {
  const DiffusionParameters p = parameters();
  fem::FemOptions serial_options = options();
  serial_options.distributed = false;
  serial_options.linear_solver = "direct";
  const fem::FemDiffusion distributed(kBox, {6, 5, 4}, p, options());
  const fem::FemDiffusion serial(kBox, {6, 5, 4}, p, serial_options);
  EXPECT_EQ(distributed.n_dofs(), serial.n_dofs());
  EXPECT_NEAR(distributed.volume(), kBox.length * kBox.width * kBox.height, 1e-12);
  const Vec3 source{0.5, 0.4, 0.0};
  const std::vector<Vec3> receivers{{0.5, 0.4, 0.0}, {0.5, 0.8, 0.3}, {0.93, 0.11, 0.57}};
  const fem::FemSolution a = distributed.solve(source, receivers);
  const fem::FemSolution b = serial.solve(source, receivers);
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size > 1) {
    EXPECT_GT(a.n_cg_iterations, 0);  // the AMG-CG (distributed) path, not the LU one
  }
  ASSERT_EQ(a.times.size(), b.times.size());
  for (std::size_t k = 0; k < a.times.size(); ++k) ASSERT_DOUBLE_EQ(a.times[k], b.times[k]);
  const double gamma = p.damping_rate();
  EXPECT_LT(energy_error(a, gamma), 1e-6);
  EXPECT_LT(energy_error(b, gamma), 1e-6);
  for (std::size_t r = 0; r < receivers.size(); ++r) {
    const double d = relative_difference(a.epsilon[r], b.epsilon[r]);
    if (rank() == 0) std::printf("receiver %zu: distributed vs serial, max relative difference %.2e\n", r, d);
    EXPECT_LT(d, 1e-5);
  }
  // Every rank got the whole result (the reductions gave all ranks the same numbers).
  double mine = a.epsilon[1].back(), max_all = 0.0, min_all = 0.0;
  MPI_Allreduce(&mine, &max_all, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  MPI_Allreduce(&mine, &min_all, 1, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
  EXPECT_EQ(max_all, min_all);
}

// Tetrahedra (METIS-partitioned shared triangulation) with the curved ellipsoid geometry, and the
// transfer table: same sites, same values as the serial table.
TEST(FemMpi, EllipsoidTransferTableMatchesTheSerialOne) {
  meshes::MeshSpec spec;
  spec.shape = meshes::Shape::Ellipsoid;
  spec.axes = {2.0, 1.2, 0.9};  // full lengths: semi-axes 1, 0.6, 0.45
  spec.size = 0.2;
  const char* tmp = std::getenv("TMPDIR");
  const std::string path = std::string(tmp ? tmp : "/tmp") + "/rq_test_fem_mpi_ellipsoid.msh";
  if (rank() == 0) meshes::generate_mesh(spec, path);
  MPI_Barrier(MPI_COMM_WORLD);
  DiffusionParameters p = parameters();
  p.source_width = 0.2;
  fem::FemOptions o = options();
  o.end_time = 2.0;
  o.curved_axes = spec.axes;
  fem::FemOptions so = o;
  so.distributed = false;
  so.linear_solver = "direct";
  const fem::FemDiffusion distributed(path, p, o);
  const fem::FemDiffusion serial(path, p, so);
  EXPECT_NEAR(distributed.volume(), serial.volume(), 1e-12 * serial.volume());
  const Vec3 patch{0.0, 0.6, 0.0};
  const fem::TransferTable a = distributed.transfer_table(patch);
  const fem::TransferTable b = serial.transfer_table(patch);
  ASSERT_EQ(a.sites.size(), b.sites.size());
  ASSERT_EQ(a.times.size(), b.times.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < a.sites.size(); ++i) {
    for (int d = 0; d < 3; ++d) ASSERT_EQ(a.sites[i][d], b.sites[i][d]);
    worst = std::max(worst, relative_difference(a.values[i], b.values[i]));
  }
  if (rank() == 0)
    std::printf("transfer table: %zu sites, %zu DoFs, max relative difference %.2e\n", a.sites.size(),
                a.stats.n_dofs, worst);
  EXPECT_LT(worst, 1e-5);
}

// gtest's main with MPI around it; only rank 0 reports (the others' failures still set their
// exit status, which mpirun passes on).
int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  if (rank() != 0) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  const int result = RUN_ALL_TESTS();
  MPI_Finalize();
  return result;
}
