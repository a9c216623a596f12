// The "fem" PatchSignal (a direct finite-element solve per impact) against the closed-form
// cuboid signal of eq. 2.4 on a cuboid mesh, with the frames right: PatchSignal points are in
// the BODY frame (centred), the Gmsh cuboid mesh is [0,L]x[0,W]x[0,H], the closed form works
// in the box frame.  And the registry, the surface checks and the equilibrated tail.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "fem_small_box.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/diffusion/cuboid_signal.h"
#include "rubblequake/diffusion/fem/fem_patch_signal.h"
#include "rubblequake/diffusion/metrics.h"
#include "rubblequake/diffusion/patch_signal.h"
#include "rubblequake/meshes/meshes.h"

using namespace rubblequake;
using namespace rubblequake::diffusion;

namespace {

const Cuboid kBox = rq_test::kSmallBox;  // 1 x 0.8 x 0.6 m, L^2/K = 1 s, sigma = 0.1 m
const Vec3 kCentre{0.5, 0.4, 0.3};
// Box frame: the impact at the centre of the bottom face, the patch 2 sigma from it on the same
// face (receiver 0 of test_fem_diffusion, where the FEM on this mesh is 0.63 % below the
// closed form at the peak and within 0.63 % of it from the peak on).
const Vec3 kSiteBox{0.5, 0.4, 0.0}, kPatchBox{0.7, 0.4, 0.0};
Vec3 body(const Vec3& box) { return {box[0] - kCentre[0], box[1] - kCentre[1], box[2] - kCentre[2]}; }

// The Gmsh mesh of test_fem_diffusion's FemVsClosedForm: P2 tetrahedra, h = 0.2 m, refined to
// h0 = 0.04 m = 0.4 sigma within 0.12 m of the impact site (~4e3 DoFs).
const std::string& cuboid_mesh() {
  static const std::string path = [] {
    meshes::MeshSpec spec;
    spec.shape = meshes::Shape::Cuboid;
    spec.axes = {kBox.length, kBox.width, kBox.height};
    spec.size = 0.2;
    meshes::LocalRefinement r;
    r.centre = kSiteBox;
    r.size = 0.04;
    r.radius = 0.12;
    spec.refinement = r;
    const char* dir = std::getenv("TMPDIR");
    const std::string p = std::string(dir ? dir : "/tmp") + "/rq_test_fem_patch_" + std::to_string(::getpid()) + ".msh";
    meshes::generate_mesh(spec, p);
    return p;
  }();
  return path;
}

LoadingSpec small_box_spec() {
  LoadingSpec spec;
  spec.diffusion = rq_test::small_box_parameters();
  spec.patch = body(kPatchBox);
  return spec;
}

}  // namespace

// The registry's options (end time 2 L^2 / K = 2 s, then the equilibrated tail) with the time
// stepping of test_fem_diffusion's FemVsClosedForm (IDA rtol 1e-5, 20 samples per decade) to
// keep the solve to seconds.  Against the closed form at the same box-frame points: peak value
// and the signal from the peak to the end within 1 % (measured 0.63 % at this receiver on this
// mesh), the peak time within 3 % (parabolic refinement of samples 1/20 decade apart), the
// fall-off (on the tail, ~56 s) within 1 % and the integral within 2 %.
TEST(FemPatchSignal, AgreesWithTheClosedFormCuboidOnACuboidMesh) {
  const LoadingSpec spec = small_box_spec();
  fem::FemOptions o = fem::fem_patch_options(1.0, spec.diffusion);
  EXPECT_DOUBLE_EQ(o.end_time, 2.0);
  o.relative_tolerance = 1e-5;
  o.samples_per_decade = 20;
  const auto model = fem::make_fem_patch_signal(spec, cuboid_mesh(), o);
  EXPECT_EQ(model->model_name(), "fem:" + cuboid_mesh());
  EXPECT_NEAR(model->volume(), kBox.volume(), 1e-9 * kBox.volume());  // flat faces: exact
  EXPECT_DOUBLE_EQ(model->damping_rate(), spec.diffusion.damping_rate());
  const auto signal = model->at(body(kSiteBox));
  const CuboidSignal exact(kBox, spec.diffusion, kSiteBox, kPatchBox);
  const SignalMetrics me = compute_metrics(exact), mf = signal->metrics();
  std::printf("fem patch signal: peak %.4f at %.4g s (closed form %.4f at %.4g s), fall-off %.2f s (%.2f s)\n",
              mf.peak_value, mf.peak_time, me.peak_value, me.peak_time, mf.fall_off_time, me.fall_off_time);
  EXPECT_NEAR(mf.peak_value / me.peak_value, 1.0, 0.01);
  EXPECT_NEAR(mf.peak_time / me.peak_time, 1.0, 0.03);
  EXPECT_NEAR(mf.fall_off_time / me.fall_off_time, 1.0, 0.01);
  EXPECT_NEAR(mf.integral / me.integral, 1.0, 0.02);
  double worst = 0.0;
  for (double t = me.peak_time; t <= 2.0; t *= 1.05) worst = std::max(worst, std::abs(signal->epsilon(t) / exact(t) - 1.0));
  std::printf("worst relative error from the peak to 2 s: %.2e\n", worst);
  EXPECT_LT(worst, 0.01);
  // The equilibrated tail: eps = exp(-2 pi f t / Q) exactly after equilibration (1e-6: the IDA
  // tolerances), and its rate is -2 pi f / Q eps.
  for (double t : {5.0, 20.0, 60.0}) {
    EXPECT_NEAR(signal->epsilon(t) / exact(t), 1.0, 1e-5) << t;
    EXPECT_NEAR(signal->rate(t) / (-spec.diffusion.damping_rate() * signal->epsilon(t)), 1.0, 1e-12) << t;
  }
  // Before the end: the rate is the derivative of the interpolant (central difference, 1e-4).
  const double t = 2.0 * me.peak_time, dt = 1e-4 * t;
  EXPECT_NEAR(signal->rate(t), (signal->epsilon(t + dt) - signal->epsilon(t - dt)) / (2 * dt),
              1e-3 * std::abs(signal->rate(t)) + 1e-9);
}

// Sites and the patch must lie on the mesh surface (body frame); interior and outside points
// and points given in the mesh's own [0,L] frame by mistake are InputErrors naming the point;
// "fem" without a mesh, or with a missing one, is an InputError too.
TEST(FemPatchSignal, PointsOffTheSurfaceAndMissingMeshesAreInputErrors) {
  fem::register_fem_patch_signal();
  const LoadingSpec spec = small_box_spec();
  const auto model = make_patch_signal("fem:" + cuboid_mesh(), spec);  // as a later stage would
  EXPECT_EQ(model->model_name(), "fem:" + cuboid_mesh());
  for (const Vec3& bad : {Vec3{0.0, 0.0, 0.0}, Vec3{2.0, 0.0, 0.0}, Vec3{0.2, 0.1, 0.0}}) {
    try {
      model->at(bad);
      FAIL() << "impact site " << bad[0] << ", " << bad[1] << ", " << bad[2] << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.parameter(), "impact site");
    }
  }
  LoadingSpec wrong = spec;
  wrong.patch = kPatchBox;  // box frame: (0.7, 0.4, 0) is outside the centred box
  try {
    make_patch_signal("fem:" + cuboid_mesh(), wrong);
    FAIL() << "a patch in the box frame was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "patch");
  }
  EXPECT_THROW(make_patch_signal("fem", spec), InputError);
  EXPECT_THROW(make_patch_signal("fem:/nonexistent/mesh.msh", spec), InputError);
  bool listed = false;
  for (const auto& [name, summary] : patch_signal_models()) listed = listed || name == "fem";
  EXPECT_TRUE(listed);
}
