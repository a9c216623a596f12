// Reciprocity of the damped diffusion operator and the transfer table built on it
// (rubblequake::diffusion::fem::TransferTable).
#include <gtest/gtest.h>

#include "fem_small_box.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "rubblequake/diffusion/cuboid_signal.h"
#include "rubblequake/diffusion/fem/fem_diffusion.h"
#include "rubblequake/diffusion/metrics.h"
#include "rubblequake/meshes/meshes.h"

using namespace rubblequake;
using namespace rubblequake::diffusion;

namespace {

// Same small box as test_fem_diffusion: L^2/K = 1 s, sigma = 0.1 m.
DiffusionParameters parameters() { return rq_test::small_box_parameters(); }
const Cuboid kBox = rq_test::kSmallBox;
const Vec3 kPatch{0.5, 0.4, 0.0};      // X: centre of the bottom face
// 2 sigma from X on the same face and 3 sigma from the face x = L (a mesh vertex).  Closer to an
// edge the restricted-and-renormalised Gaussian of the FEM and the image-folded one of the
// closed form differ by the Gaussian's mass beyond the edge (2 sigma: Phi(-2) = 2.3 %, which
// shows up as a 2 % difference in eps): reciprocity holds for the operator, not for two
// differently truncated sources.
const Vec3 kSameFace{0.7, 0.4, 0.0};
const Vec3 kOtherFace{0.5, 0.8, 0.3};  // on the face y = W, 0.5 m from X (a mesh vertex)

// Structured Q2 hexahedra with h = 0.1 m = sigma: every surface point is resolved equally
// well, whichever end the source is at (max error vs the closed form 0.2 %, FemConvergence).
fem::FemDiffusion make_solver() {
  fem::FemOptions o;
  o.degree = 2;
  o.end_time = 100.0;  // past the fall-off (eps = 1e-4 eps_p at ~75 s)
  o.samples_per_decade = 20;
  o.relative_tolerance = 1e-6;
  return fem::FemDiffusion(kBox, {10, 8, 6}, parameters(), o);
}

double peak_time(const Vec3& a, const Vec3& b) {
  return compute_metrics(CuboidSignal(kBox, parameters(), a, b)).peak_time;
}

}  // namespace

// G(x, y, t) = G(y, x, t) for a self-adjoint operator.  With Gaussian sources on flat faces
// (restricted and renormalised = folded by the images, up to an edge image e^-8 ~ 3e-4 for the
// source 2 sigma from x = 0) the signals with source and receiver swapped agree in the
// continuum; the FEM's two runs differ only by their discretisation errors (<= 0.2 % each), so
// they must agree to 1 % from the peak on.  (The other-face pair is checked through the
// transfer table below.)
TEST(FemReciprocity, SwappingSourceAndReceiverGivesTheSameSignal) {
  const fem::FemDiffusion solver = make_solver();
  const fem::FemSolution from_patch = solver.solve(kPatch, {kSameFace});
  const fem::FemSolution from_site = solver.solve(kSameFace, {kPatch});
  ASSERT_EQ(from_patch.times, from_site.times);
  const double tp = peak_time(kPatch, kSameFace);
  double worst = 0.0;
  for (std::size_t k = 0; k < from_patch.times.size(); ++k)
    if (from_patch.times[k] >= tp)
      worst = std::max(worst, std::abs(from_patch.epsilon[0][k] / from_site.epsilon[0][k] - 1.0));
  std::printf("reciprocity: max relative difference %.2e\n", worst);
  EXPECT_LT(worst, 0.01);
}

// One solve with the source at X gives, at every surface site y, the signal at X for an impact
// at y.  At mesh nodes the table is the FEM solution itself, so it must match a direct solve
// with the roles swapped (source at y, receiver X; done for the other-face site) to the
// reciprocity bound (1 %) and the closed form to the FEM's accuracy (2 %).  Between nodes the
// Q2 table interpolates quadratically on six-node triangles (each boundary quadrilateral split
// in two, its centre node the midpoint of the diagonal).  Inside a surface cell, half-way between
// samples in ln t, it is within the FEM's own 2 % of the closed form (measured 0.89 %, as with
// the linear table's 0.9 %: on this mesh, h = sigma, the rest is the FEM and the Hermite
// interpolation in time, not the interpolation on the surface).
TEST(FemTransferTable, OneSolveGivesTheSignalAtThePatchForEveryImpactSite) {
  const fem::FemDiffusion solver = make_solver();
  const fem::TransferTable table = solver.transfer_table(kPatch);
  // The 2 (10x8 + 10x6 + 8x6) = 376 boundary quadrilaterals, two triangles each; the sites are
  // the 11x9x7 grid vertices minus the 9x7x5 interior ones (378), then the Q2 nodes of the 752
  // boundary edges (4 per quadrilateral, each shared by two) and of the 376 face centres.
  EXPECT_EQ(table.triangles.size(), 4u * (80 + 60 + 48));
  ASSERT_TRUE(table.quadratic());
  EXPECT_EQ(table.edge_sites.size(), table.triangles.size());
  EXPECT_EQ(table.sites.size(), 11u * 9 * 7 - 9u * 7 * 5 + 752 + 376);
  // One sample per output time: IDA reports the final time twice (the second a rounding error
  // later), and a duplicate made the plateau slope of the last two samples round-off / round-off.
  // The output times are ~ln(10)/20 apart in ln t (12 %): 1e-6 relative separates them safely.
  for (std::size_t k = 2; k < table.times.size(); ++k)
    EXPECT_GT(table.times[k], table.times[k - 1] * (1.0 + 1e-6)) << "sample " << k << " of " << table.times.size();
  const DiffusionParameters p = parameters();
  const fem::FemSolution direct = solver.solve(kOtherFace, {kPatch});
  for (const Vec3& site : {kSameFace, kOtherFace}) {
    EXPECT_LT(table.nearest(site).distance, 1e-12);
    const std::vector<double> sig = table.signal(site);
    const double tp = peak_time(kPatch, site);
    double worst_direct = 0.0, worst_exact = 0.0;
    for (std::size_t k = 0; k < table.times.size(); ++k) {
      if (table.times[k] < tp) continue;
      if (site == kOtherFace) worst_direct = std::max(worst_direct, std::abs(sig[k] / direct.epsilon[0][k] - 1.0));
      worst_exact = std::max(worst_exact, std::abs(sig[k] / cuboid_epsilon(kBox, p, site, kPatch, table.times[k]) - 1.0));
    }
    std::printf("table at (%g, %g, %g): vs direct swapped solve %.2e, vs closed form %.2e\n", site[0], site[1],
                site[2], worst_direct, worst_exact);
    EXPECT_LT(worst_direct, 0.01);
    EXPECT_LT(worst_exact, 0.02);
    // Peak and fall-off metrics of the table signal against the closed form.
    const SignalMetrics mt = table.metrics(site), me = compute_metrics(CuboidSignal(kBox, p, site, kPatch));
    EXPECT_NEAR(mt.peak_value / me.peak_value, 1.0, 0.02);
    EXPECT_NEAR(mt.fall_off_time / me.fall_off_time, 1.0, 0.01);
  }
  // Between sites and between samples: a point inside a surface cell, off the surface by 1 mm
  // (projected back), at times half-way (in ln t) between samples.
  const Vec3 inside{0.15, 0.45, -0.001};
  EXPECT_NEAR(table.nearest(inside).distance, 0.001, 1e-12);
  const Vec3 on_face{0.15, 0.45, 0.0};
  const double tp = peak_time(kPatch, on_face);
  double worst = 0.0;
  for (std::size_t k = 0; k + 1 < table.times.size(); ++k) {
    const double t = std::sqrt(std::max(table.times[k], 1e-12) * table.times[k + 1]);
    if (t < tp) continue;
    worst = std::max(worst, std::abs(table.epsilon(inside, t) / cuboid_epsilon(kBox, p, on_face, kPatch, t) - 1.0));
  }
  std::printf("table between sites and samples: max error vs closed form %.2e\n", worst);
  EXPECT_LT(worst, 0.02);
}

// On the curved ellipsoid (P2 tetrahedra on CurvedGeometry, whose boundary faces are the same
// six-node quadratic triangles the table interpolates on), the quadratic table at any surface
// point is the finite-element solution's own trace there: the table's eps at the point it
// locates equals deal.II's point evaluation of the same solve at that point, at every sample,
// to 1e-6 of the peak (the two differ only in the inversion of the mapping, Newton to ~1e-10 of
// a cell in both; measured 1.5e-15).  The linear table of the same solve (vertices only) is off
// by the interpolation error, of the order of the peak itself here, where h = 60 m resolves the
// sigma = 30 m source coarsely (measured 1.6): the check can fail.  The point evaluation is that
// of FemDiffusion::solve's receivers, so this also checks the point location on tetrahedra
// (deal.II 9.4 accepts a neighbour cell whose unit point is outside the reference tetrahedron;
// before point_location.cpp checked it, 6 of these 12 points came back off by up to 28 %).
TEST(FemTransferTable, QuadraticTableIsTheSolutionsTraceOnTheCurvedEllipsoid) {
  const Body body;  // 535 x 294 x 209 m
  meshes::MeshSpec spec;
  spec.shape = meshes::Shape::Ellipsoid;
  spec.axes = body.axes;
  spec.size = 60.0;
  const std::string mesh =
      (std::filesystem::temp_directory_path() / ("rq_fem_transfer_" + std::to_string(::getpid()) + ".msh")).string();
  meshes::generate_mesh(spec, mesh);
  DiffusionParameters p;  // K = 0.002 km^2/s
  p.source_width = 30.0;
  fem::FemOptions o;
  o.degree = 2;
  o.curved_axes = body.axes;
  o.end_time = 20.0;  // past the peak at every point within ~150 m of X
  o.samples_per_decade = 10;
  const fem::FemDiffusion solver(mesh, p, o);
  const Vec3 patch{0.0, 0.5 * body.axes[1], 0.0};  // X2, a boundary vertex of the Gmsh mesh
  const fem::TransferTable table = solver.transfer_table(patch);
  ASSERT_TRUE(table.quadratic());
  fem::TransferTable linear = table;
  linear.edge_sites.clear();
  linear.reindex();

  // Surface points at 10-150 m from X on the true ellipsoid, located on the table's surface.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> points;
  std::vector<fem::TransferTable::SurfacePoint> located;
  while (points.size() < 12) {
    Vec3 d{patch[0] + 150.0 * u(rng), patch[1], patch[2] + 150.0 * u(rng)};
    const double r = std::sqrt(std::pow(2 * d[0] / body.axes[0], 2) + std::pow(2 * d[1] / body.axes[1], 2) +
                               std::pow(2 * d[2] / body.axes[2], 2));
    for (double& c : d) c /= r;
    if (distance(d, patch) < 10.0) continue;
    located.push_back(table.locate(d));
    points.push_back(table.point_of(located.back()));
  }
  const fem::FemSolution direct = solver.solve(patch, points);
  ASSERT_EQ(direct.times, table.times);
  double worst_trace = 0.0, worst_linear = 0.0;
  for (std::size_t r = 0; r < points.size(); ++r) {
    EXPECT_LT(direct.receiver_offsets[r], 1e-6) << r;  // the point is on the mesh's curved surface
    const std::vector<double> q = table.signal_at(located[r]), l = linear.signal(points[r]);
    const double peak = *std::max_element(direct.epsilon[r].begin(), direct.epsilon[r].end());
    for (std::size_t k = 0; k < q.size(); ++k) {
      worst_trace = std::max(worst_trace, std::abs(q[k] - direct.epsilon[r][k]) / peak);
      worst_linear = std::max(worst_linear, std::abs(l[k] - direct.epsilon[r][k]) / peak);
    }
  }
  std::printf("quadratic table vs point evaluation: %.2e of the peak; linear table: %.2e\n", worst_trace, worst_linear);
  EXPECT_LT(worst_trace, 1e-6);
  EXPECT_GT(worst_linear, 1e-3);
  std::filesystem::remove(mesh);
}
