// Finite-element damped diffusion (rubblequake::diffusion::fem) against the physics it must
// reproduce: exact energy bookkeeping, the closed-form cuboid signal of eq. 2.4, convergence
// under refinement, and well-defined receivers and errors.
#include <gtest/gtest.h>

#include "support.h"

#include "fem_small_box.h"
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "rubblequake/core/errors.h"
#include "rubblequake/diffusion/cuboid_signal.h"
#include "rubblequake/diffusion/fem/fem_diffusion.h"
#include "rubblequake/diffusion/metrics.h"
#include "rubblequake/meshes/meshes.h"

using namespace rubblequake;
using namespace rubblequake::diffusion;

namespace {


// A small box and a large diffusivity keep every solve to seconds: the box diffusion time
// L^2 / K is 1 s, the source width sigma = 0.1 m is 1/10 of the box, and damping
// 2 pi f / Q = 0.126 / s takes the plateau down by 1e-4 (the fall-off of eq. 3.16) by ~75 s.
DiffusionParameters small_box_parameters() { return rq_test::small_box_parameters(); }
const Cuboid kBox = rq_test::kSmallBox;
const Vec3 kSource{0.5, 0.4, 0.0};  // centre of the bottom face, 4 sigma from the nearest edge

// Gmsh tetrahedra, P2, refined to h0 = 0.04 = 0.4 sigma within 0.12 m of the source and
// h = 0.2 elsewhere (about 4e3 DoFs).
const std::string& cuboid_mesh() {
  static const std::string path = [] {
    meshes::MeshSpec spec;
    spec.shape = meshes::Shape::Cuboid;
    spec.axes = {kBox.length, kBox.width, kBox.height};
    spec.size = 0.2;
    meshes::LocalRefinement r;
    r.centre = kSource;
    r.size = 0.04;
    r.radius = 0.12;
    spec.refinement = r;
    const std::string p = rq_test::temp_path("cuboid.msh");
    meshes::generate_mesh(spec, p);
    return p;
  }();
  return path;
}

// Receivers 2, 3, 3.6 and 8.8 sigma from the source: on the source face, inside, and in the
// far corner.
const std::vector<Vec3> kReceivers{{0.7, 0.4, 0.0}, {0.5, 0.4, 0.3}, {0.5, 0.7, 0.2}, {0.0, 0.0, 0.6}};

const fem::FemSolution& cuboid_solution() {
  static const fem::FemSolution solution = [] {
    fem::FemOptions o;
    o.end_time = 100.0;
    o.samples_per_decade = 20;
    o.relative_tolerance = 1e-5;
    o.absolute_tolerance = 1e-8;
    const fem::FemDiffusion solver(cuboid_mesh(), small_box_parameters(), o);
    fem::FemSolution s = solver.solve(kSource, kReceivers);
    std::printf("cuboid P2 tetrahedra: %zu cells, %zu DoFs, %zu samples, %ld Jacobian factorisations, "
                "%ld solves, %.2f s\n",
                s.n_cells, s.n_dofs, s.times.size(), s.n_jacobian_setups, s.n_linear_solves, s.wall_seconds);
    return s;
  }();
  return solution;
}

}  // namespace

// eps = exp(-2 pi f t / Q) phi and phi's integral is conserved by the Galerkin/BDF scheme
// (A 1 = 0, exact LU solves), so int eps dV / V equals exp(-2 pi f t / Q) up to round-off and
// the 1e-14 tolerance of the initial projection.  1e-6 is the acceptance bound; the measured
// deviation is ~1e-13.  The mesh is an ellipsoid, to show it holds on any mesh, and the run
// goes to 1000 s, where the body has long since equilibrated and eps = exp(-2 pi f t / Q)
// pointwise (phi = 1 is the discrete steady state with int phi = V).
TEST(FemEnergy, TotalEnergyDecaysExactlyAsDamping) {
  meshes::MeshSpec spec;
  spec.shape = meshes::Shape::Ellipsoid;
  spec.axes = {2.0, 1.2, 0.9};  // full lengths: semi-axes 1, 0.6, 0.45
  spec.size = 0.3;
  meshes::LocalRefinement r;
  r.centre = {1.0, 0.0, 0.0};
  r.size = 0.08;
  r.radius = 0.2;
  spec.refinement = r;
  const std::string path = rq_test::temp_path("ellipsoid.msh");
  meshes::generate_mesh(spec, path);
  DiffusionParameters p = small_box_parameters();
  p.source_width = 0.15;
  fem::FemOptions o;
  o.end_time = 1000.0;
  o.samples_per_decade = 10;
  const fem::FemDiffusion solver(path, p, o);
  const fem::FemSolution s = solver.solve({1.0, 0.0, 0.0}, {{0.0, 0.0, 0.0}, {0.0, 0.6, 0.0}});
  ASSERT_GT(s.times.size(), 50u);
  EXPECT_NEAR(s.times.back(), 1000.0, 1e-9);
  double worst = 0.0;
  for (std::size_t k = 0; k < s.times.size(); ++k) {
    const double exact = std::exp(-p.damping_rate() * s.times[k]);
    worst = std::max(worst, std::abs(s.total_energy[k] / exact - 1.0));
  }
  std::printf("max |E(t) / (V exp(-2 pi f t/Q)) - 1| = %.2e over %zu samples, %zu DoFs\n", worst, s.times.size(),
              s.n_dofs);
  EXPECT_LT(worst, 1e-6);
  // Late-time plateau: after 100 body diffusion times eps is uniform, = exp(-2 pi f t / Q),
  // at an interior receiver and a surface receiver (1e-6: the IDA absolute tolerance 1e-8 on
  // phi and the decay of the slowest mode, exp(-K pi^2 t / a^2) ~ 0, are far below it).
  for (std::size_t k = 0; k < s.times.size(); ++k) {
    if (s.times[k] < 100.0) continue;
    const double exact = std::exp(-p.damping_rate() * s.times[k]);
    EXPECT_NEAR(s.epsilon[0][k] / exact, 1.0, 1e-6) << "t = " << s.times[k];
    EXPECT_NEAR(s.epsilon[1][k] / exact, 1.0, 1e-6) << "t = " << s.times[k];
  }
}

// The FEM on a Gmsh cuboid mesh reproduces the closed form cuboid_epsilon (same sigma): at the
// peak and over the whole decay, for receivers at >= 2 sigma.  The 2 % bound is the acceptance
// criterion; the measured errors (0.2-0.9 %) come from resolving the initial Gaussian with
// h0 = 0.4 sigma, and fall with refinement (FemConvergence).
TEST(FemVsClosedForm, CuboidMeshMatchesClosedFormWithinTwoPercent) {
  const fem::FemSolution& s = cuboid_solution();
  const DiffusionParameters p = small_box_parameters();
  for (std::size_t r = 0; r < kReceivers.size(); ++r) {
    const CuboidSignal exact(kBox, p, kSource, kReceivers[r]);
    ASSERT_GE(exact.distance(), 2.0 * p.source_width - 1e-12);
    const SignalMetrics me = compute_metrics(exact);
    const SignalMetrics mf = s.metrics(r);
    EXPECT_NEAR(mf.peak_value / me.peak_value, 1.0, 0.02) << "receiver " << r;
    // The sampled peak time is refined by a parabola in ln t through samples 1/20 decade
    // apart; 3 % covers that and the spatial error.
    EXPECT_NEAR(mf.peak_time / me.peak_time, 1.0, 0.03) << "receiver " << r;
    // Fall-off (eps = 1e-4 eps_p) happens on the plateau: an eps error e shifts it by
    // e / (2 pi f / Q) ~ 0.1 s of ~70 s.
    EXPECT_NEAR(mf.fall_off_time / me.fall_off_time, 1.0, 0.01) << "receiver " << r;
    EXPECT_NEAR(mf.integral / me.integral, 1.0, 0.02) << "receiver " << r;
    double worst = 0.0;
    for (std::size_t k = 0; k < s.times.size(); ++k) {
      if (s.times[k] < me.peak_time) continue;
      const double e = cuboid_epsilon(kBox, p, kSource, kReceivers[r], s.times[k]);
      worst = std::max(worst, std::abs(s.epsilon[r][k] / e - 1.0));
    }
    std::printf("receiver %zu at %.2f m: peak %.4f (closed form %.4f), worst decay error %.2e\n", r,
                exact.distance(), mf.peak_value, me.peak_value, worst);
    EXPECT_LT(worst, 0.02) << "receiver " << r;
  }
}

// Between samples, epsilon_at interpolates with cubic Hermite polynomials using the IDA
// derivative; at sample times it returns the samples.  Midpoints must match the closed form
// as well as the samples do (2 %).
TEST(FemVsClosedForm, InterpolationBetweenSamplesFollowsTheClosedForm) {
  const fem::FemSolution& s = cuboid_solution();
  const DiffusionParameters p = small_box_parameters();
  const CuboidSignal exact(kBox, p, kSource, kReceivers[1]);
  const double peak = compute_metrics(exact).peak_time;
  EXPECT_DOUBLE_EQ(s.epsilon_at(1, s.times[10]), s.epsilon[1][10]);
  for (std::size_t k = 0; k + 1 < s.times.size(); ++k) {
    const double t = std::sqrt(std::max(s.times[k], 1e-12) * s.times[k + 1]);
    if (t < peak) continue;
    EXPECT_NEAR(s.epsilon_at(1, t) / exact(t), 1.0, 0.02) << "t = " << t;
  }
  EXPECT_THROW(s.epsilon_at(1, 2.0 * s.times.back()), InputError);
}

// Convergence under uniform refinement on structured hexahedral meshes of the same box (the
// closed form is the exact solution).  The error measure is the largest relative error over
// the receivers at >= 2 sigma and the samples from the peak to 0.3 s (after that the signal is
// on the plateau, which is exact).  Time errors are held far below the spatial ones (IDA
// relative tolerance 1e-8).  h = 0.2 m = 2 sigma does not resolve the source and is
// pre-asymptotic (90 % error for Q1); the bounds apply from h = sigma on.
namespace {
double hex_error(int degree, int n) {
  const DiffusionParameters p = small_box_parameters();
  fem::FemOptions o;
  o.end_time = 0.3;
  o.samples_per_decade = 20;
  o.relative_tolerance = 1e-8;
  o.absolute_tolerance = 1e-10;
  o.degree = degree;
  const std::vector<Vec3> receivers{kReceivers[0], kReceivers[1], kReceivers[2]};
  const fem::FemDiffusion solver(kBox, {5 * n, 4 * n, 3 * n}, p, o);
  const fem::FemSolution s = solver.solve(kSource, receivers);
  double worst = 0.0;
  for (std::size_t r = 0; r < receivers.size(); ++r) {
    const CuboidSignal exact(kBox, p, kSource, receivers[r]);
    const double peak = compute_metrics(exact).peak_time;
    for (std::size_t k = 0; k < s.times.size(); ++k)
      if (s.times[k] >= peak) worst = std::max(worst, std::abs(s.epsilon[r][k] / exact(s.times[k]) - 1.0));
  }
  std::printf("Q%d, h = %.4f m (%zu DoFs): max relative error %.3e\n", degree, 0.2 / n, s.n_dofs, worst);
  return worst;
}
}  // namespace

// Q1: second order, so halving h from sigma to sigma/2 must divide the error by >= 3
// (observed 4.3).
TEST(FemConvergence, Q1ErrorFallsAtSecondOrder) {
  const double coarse = hex_error(1, 2), fine = hex_error(1, 4);
  EXPECT_GT(coarse / fine, 3.0);
  EXPECT_LT(fine, 0.02);
}

// Q2: third order or better at these points; from h = 2 sigma to h = sigma the error falls by
// 30 (pre-asymptotic start); >= 8 (third order) is required.
TEST(FemConvergence, Q2ErrorFallsAtThirdOrderOrBetter) {
  const double coarse = hex_error(2, 1), fine = hex_error(2, 2);
  EXPECT_GT(coarse / fine, 8.0);
  EXPECT_LT(fine, 0.005);
}

// The iterative linear solver (SSOR-CG to 1e-8, then the constant-mode correction) gives the
// same signal as the exact LU path up to the time-stepping tolerance (IDA rtol 1e-6 on both:
// 1e-4 allows for their different Newton histories), and the correction keeps the total
// energy exact (1e-6, as for LU).
TEST(FemLinearSolver, ConjugateGradientsMatchDirectAndConserveEnergy) {
  const DiffusionParameters p = small_box_parameters();
  fem::FemOptions o;
  o.end_time = 100.0;
  o.samples_per_decade = 10;
  o.linear_solver = "direct";
  const fem::FemDiffusion direct(kBox, {5, 4, 3}, p, o);
  o.linear_solver = "cg";
  const fem::FemDiffusion iterative(kBox, {5, 4, 3}, p, o);
  const fem::FemSolution a = direct.solve(kSource, {kReceivers[1]});
  const fem::FemSolution b = iterative.solve(kSource, {kReceivers[1]});
  ASSERT_EQ(a.times.size(), b.times.size());
  EXPECT_GT(b.n_cg_iterations, 0);
  double worst = 0.0, energy = 0.0;
  for (std::size_t k = 0; k < a.times.size(); ++k) {
    worst = std::max(worst, std::abs(b.epsilon[0][k] / a.epsilon[0][k] - 1.0));
    energy = std::max(energy, std::abs(b.total_energy[k] / std::exp(-p.damping_rate() * b.times[k]) - 1.0));
  }
  std::printf("CG vs LU: max relative difference %.2e, energy error %.2e, %ld CG iterations in %ld solves\n", worst,
              energy, b.n_cg_iterations, b.n_linear_solves);
  EXPECT_LT(worst, 1e-4);
  EXPECT_LT(energy, 1e-6);
  o.linear_solver = "gmres";
  EXPECT_THROW(fem::FemDiffusion(kBox, {2, 2, 2}, p, o), InputError);
}

// Quadratic geometry on the ellipsoid: the mesh volume deficit of the faceted mesh (O(h^2),
// 3.6e-2 at h = 0.2 for axes 1, 0.6, 0.45; meshes tests) must shrink by at least 10x (a
// quadratic surface interpolant is O(h^3) off; measured 3.6e-2 -> 1.5e-4), the energy stays exactly
// conserved, and a receiver on the true surface is found (moved by far less than a cell).
TEST(FemGeometry, CurvedEllipsoidBoundaryRemovesMostOfTheVolumeDeficit) {
  meshes::MeshSpec spec;
  spec.shape = meshes::Shape::Ellipsoid;
  spec.axes = {2.0, 1.2, 0.9};  // full lengths: semi-axes 1, 0.6, 0.45
  spec.size = 0.2;
  const std::string path = rq_test::temp_path("curved.msh");
  meshes::generate_mesh(spec, path);
  DiffusionParameters p = small_box_parameters();
  p.source_width = 0.2;
  fem::FemOptions o;
  o.end_time = 10.0;
  o.samples_per_decade = 5;
  const fem::FemDiffusion faceted(path, p, o);
  o.curved_axes = spec.axes;  // full lengths, as MeshSpec::axes
  const fem::FemDiffusion curved(path, p, o);
  const double exact = spec.exact_volume();
  const double d_faceted = 1.0 - faceted.volume() / exact, d_curved = std::abs(1.0 - curved.volume() / exact);
  std::printf("volume deficit: faceted %.3e, curved %.3e\n", d_faceted, d_curved);
  EXPECT_GT(d_faceted, 0.0);
  EXPECT_LT(d_curved, 0.1 * d_faceted);
  const double c = std::cos(0.7), s = std::sin(0.7);
  const Vec3 on_surface{c * std::cos(0.4), 0.6 * c * std::sin(0.4), 0.45 * s};
  const fem::FemSolution sol = curved.solve({1.0, 0.0, 0.0}, {on_surface, {0.0, 0.0, 0.0}});
  std::printf("surface receiver moved by %.2e m\n", sol.receiver_offsets[0]);
  EXPECT_LT(sol.receiver_offsets[0], 0.01 * spec.size);
  double energy = 0.0;
  for (std::size_t k = 0; k < sol.times.size(); ++k)
    energy = std::max(energy, std::abs(sol.total_energy[k] / std::exp(-p.damping_rate() * sol.times[k]) - 1.0));
  EXPECT_LT(energy, 1e-6);
  // Late times: uniform eps = exp(-2 pi f t/Q) (L^2/K ~ 1 s, t = 10 s).
  EXPECT_NEAR(sol.epsilon[1].back() / std::exp(-p.damping_rate() * sol.times.back()), 1.0, 1e-4);
  o.curved_axes = Vec3{2.0, 0.0, 2.0};
  EXPECT_THROW(fem::FemDiffusion(path, p, o), InputError);
  // Axes that are not the mesh's: half (the semi-axes given as full lengths; accepted before:
  // every boundary node has r ~ 2 > 0.5), 1.9x, and 1 % too long are rejected; the guard holds
  // Gmsh's vertices to 1e-3.
  for (const Vec3& wrong : {Vec3{1.0, 0.6, 0.45}, Vec3{3.8, 2.28, 1.71}, Vec3{2.02, 1.212, 0.909}}) {
    o.curved_axes = wrong;
    try {
      fem::FemDiffusion bent(path, p, o);
      FAIL() << "axes " << wrong[0] << ", " << wrong[1] << ", " << wrong[2] << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.parameter(), "curved-axes");
    }
  }
}

// The ParaView index: the .pvd is written under a temporary name and renamed; a rename that
// fails (here: the .pvd name is taken by a directory) is a run error, not a silent success
// with no index.
TEST(FemOutput, FailedPvdRenameIsRunError) {
  const DiffusionParameters p = small_box_parameters();
  fem::FemOptions o;
  o.end_time = 0.5;
  o.samples_per_decade = 4;
  o.vtu_prefix = rq_test::temp_path("snapshots");
  o.vtu_times = {0.1};
  const std::string pvd = o.vtu_prefix + ".pvd";
  ASSERT_EQ(::mkdir(pvd.c_str(), 0700), 0);
  const fem::FemDiffusion solver(kBox, {2, 2, 2}, p, o);
  EXPECT_THROW(solver.solve(kSource, {kReceivers[1]}), RunError);
  ::rmdir(pvd.c_str());
  solver.solve(kSource, {kReceivers[1]});
  std::FILE* f = std::fopen(pvd.c_str(), "r");
  EXPECT_NE(f, nullptr);
  if (f) std::fclose(f);
  std::remove(pvd.c_str());
  std::remove((o.vtu_prefix + "_0.vtu").c_str());
  std::remove((pvd + ".tmp").c_str());
}

// Receivers: interior and surface points are found; a point on the true curved surface that
// lies just outside the faceted mesh is moved onto it (by less than a cell); a point far
// outside is an input error naming "receiver".
TEST(FemReceivers, SurfacePointsAreFoundAndOutsidePointsRejected) {
  meshes::MeshSpec spec;
  spec.shape = meshes::Shape::Sphere;
  spec.axes = {2.0, 2.0, 2.0};  // diameter 2: the unit sphere
  spec.size = 0.4;
  const std::string path = rq_test::temp_path("sphere.msh");
  meshes::generate_mesh(spec, path);
  DiffusionParameters p = small_box_parameters();
  p.source_width = 0.3;
  fem::FemOptions o;
  o.end_time = 0.01;
  o.samples_per_decade = 4;
  const fem::FemDiffusion solver(path, p, o);
  const double c = std::cos(0.3), s = std::sin(0.3);
  // (cos .3 sin .3, sin^2 .3, cos .3) is on the unit sphere but not a mesh node.
  const fem::FemSolution sol = solver.solve({0.0, 0.0, 1.0}, {{0.0, 0.0, 0.0}, {c * s, s * s, c}});
  EXPECT_EQ(sol.receiver_offsets[0], 0.0);
  EXPECT_LT(sol.receiver_offsets[1], solver.max_cell_diameter());
  for (double e : sol.epsilon[1]) EXPECT_TRUE(std::isfinite(e));
  EXPECT_THROW(solver.solve({0.0, 0.0, 1.0}, {{3.0, 0.0, 0.0}}), InputError);
  try {
    solver.solve({0.0, 0.0, 1.0}, {{0.0, 5.0, 0.0}});
    FAIL() << "a receiver 4 m outside the unit sphere was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "receiver");
  }
}

TEST(FemInput, RejectsBadMeshesAndDeltaSources) {
  const DiffusionParameters p = small_box_parameters();
  EXPECT_THROW(fem::FemDiffusion(rq_test::temp_path("missing.msh"), p), InputError);
  const std::string surface = rq_test::temp_path("surface.msh");
  std::FILE* f = std::fopen(surface.c_str(), "w");
  std::fputs("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0 0\n2 1 0 0\n3 0 1 0\n$EndNodes\n"
             "$Elements\n1\n1 2 0 1 2 3\n$EndElements\n",
             f);
  std::fclose(f);
  try {
    fem::FemDiffusion solver(surface, p);
    FAIL() << "surface mesh accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "mesh");
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
  DiffusionParameters delta = p;
  delta.source_width = 0.0;
  EXPECT_THROW(fem::FemDiffusion(kBox, {2, 2, 2}, delta), InputError);
  fem::FemOptions o;
  o.degree = 3;
  EXPECT_THROW(fem::FemDiffusion(kBox, {2, 2, 2}, p, o), InputError);
}

