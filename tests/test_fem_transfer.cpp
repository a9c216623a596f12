// Reciprocity of the damped diffusion operator and the transfer table built on it
// (rubblequake::diffusion::fem::TransferTable).
#include <gtest/gtest.h>

#include "fem_small_box.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "rubblequake/diffusion/cuboid_signal.h"
#include "rubblequake/diffusion/fem/fem_diffusion.h"
#include "rubblequake/diffusion/metrics.h"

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
// at y.  At mesh vertices the table is the FEM solution itself, so it must match a direct solve
// with the roles swapped (source at y, receiver X; done for the other-face site) to the
// reciprocity bound (1 %) and the closed form to the FEM's accuracy (2 %).  Between vertices the table interpolates linearly on the surface triangles;
// inside a surface cell the linear interpolation error ~ h^2/8 |d2 eps/dx2| / eps is about
// 1 % near the peak (measured 0.9 %), so 3 % there.
TEST(FemTransferTable, OneSolveGivesTheSignalAtThePatchForEveryImpactSite) {
  const fem::FemDiffusion solver = make_solver();
  const fem::TransferTable table = solver.transfer_table(kPatch);
  // The 2 (10x8 + 10x6 + 8x6) boundary quadrilaterals, two triangles each; the sites are the
  // 11x9x7 grid vertices minus the 9x7x5 interior ones.
  EXPECT_EQ(table.triangles.size(), 4u * (80 + 60 + 48));
  EXPECT_EQ(table.sites.size(), 11u * 9 * 7 - 9u * 7 * 5);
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
  EXPECT_LT(worst, 0.03);
}
