// A shape model meshed with `generate_surface_mesh` gives the same FEM signal as the built-in
// ellipsoid mesh, within the discretisation error (rubblequake::meshes + diffusion::fem).
#include <gtest/gtest.h>

#include "support.h"
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "fem_small_box.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/diffusion/fem/fem_diffusion.h"
#include "rubblequake/gravity/surface.h"
#include "rubblequake/meshes/meshes.h"

using namespace rubblequake;
using namespace rubblequake::diffusion;
using rq_test::small_box_parameters;

namespace {
// Semi-axes of a small ellipsoid with the paper body's proportions (535 : 294 : 209), scaled
// to 1 m so that L^2/K = 1 s with K = 1 m^2/s: every solve takes about a second.
const Vec3 kSemi{1.0, 294.0 / 535.0, 209.0 / 535.0};
}  // namespace

TEST(SurfaceMesh, ShapeModelMeshHasTheSurfacesVolumeAndRejectsBadInput) {
  const gravity::TriangleSurface s = gravity::make_ellipsoid_surface(kSemi, 4);
  const std::string stl = rq_test::temp_path("body.stl");
  gravity::write_surface(s, stl);
  const gravity::TriangleSurface r = gravity::read_surface(stl);
  const double v_surface = gravity::check_surface(r).volume;
  const meshes::MeshInfo info = meshes::generate_surface_mesh(r, 0.15, std::nullopt, rq_test::temp_path("body.msh"));
  EXPECT_GT(info.n_tetrahedra, 500u);
  EXPECT_GT(info.min_tet_volume, 0.0);
  // Remeshing the surface at h = 0.15 replaces the fine facets by chords of length h: an
  // O(h^2 / R^2) deficit, (0.15 / 0.4)^2 / 8 ~ 2 % for the smallest radius of curvature; allow 4 %.
  EXPECT_NEAR(info.volume / v_surface, 1.0, 0.04);
  EXPECT_THROW(meshes::generate_surface_mesh(r, -1.0, std::nullopt, rq_test::temp_path("x.msh")), InputError);
  EXPECT_THROW(meshes::generate_surface_mesh(r, 0.1, std::nullopt, rq_test::temp_path("x.txt")), InputError);
  meshes::LocalRefinement ref;
  ref.centre = {0.0, kSemi[1], 0.0};
  ref.size = 0.05;
  const meshes::MeshInfo refined = meshes::generate_surface_mesh(r, 0.15, ref, rq_test::temp_path("body_ref.msh"));
  EXPECT_GT(refined.n_tetrahedra, info.n_tetrahedra);
}

TEST(SurfaceMesh, FemSignalOnTheShapeModelMatchesTheBuiltInEllipsoid) {
  // h = 0.1 m, linear elements: ~4500 cells, ~1000 unknowns.  (P2 at h = 0.2 m, 600 cells:
  // the shape-model and built-in peaks still differed by 6 % and 23 % in time, because the node
  // placement near the patch dominates; P2 at h = 0.14 m agreed to 0.5 %, but took ~1 min on the
  // shared machine.)  Built-in ellipsoid (OpenCASCADE sphere dilated) at h and at h/sqrt(2):
  // their difference measures the discretisation error at h.
  const double h = 0.1;
  auto builtin = [&](double size, const std::string& name) {
    meshes::MeshSpec spec;
    spec.shape = meshes::Shape::Ellipsoid;
    spec.axes = {2 * kSemi[0], 2 * kSemi[1], 2 * kSemi[2]};  // full lengths
    spec.size = size;
    const std::string path = rq_test::temp_path(name);
    meshes::generate_mesh(spec, path);
    return path;
  };
  const std::string coarse = builtin(h, "builtin.msh"), fine = builtin(h / std::sqrt(2.0), "builtin_fine.msh");
  // The shape-model route: a surface file of the same ellipsoid, read, checked, meshed at h.
  const std::string obj = rq_test::temp_path("ellipsoid.obj");
  gravity::write_surface(gravity::make_ellipsoid_surface(kSemi, 4), obj);
  const gravity::TriangleSurface s = gravity::read_surface(obj);
  gravity::check_surface(s);
  const std::string shape = rq_test::temp_path("shape.msh");
  meshes::generate_surface_mesh(s, h, std::nullopt, shape);

  DiffusionParameters p = small_box_parameters();
  p.source_width = 0.25;
  fem::FemOptions o;
  o.degree = 1;      // linear elements: a fifth of the P2 unknowns, so the three solves take seconds
  o.end_time = 0.3;  // the peak at the patch comes at 0.055 s
  o.samples_per_decade = 10;
  const Vec3 source{0.0, kSemi[1], 0.0};      // impact at the end of the middle axis
  const Vec3 patch{0.0, 0.0, kSemi[2]};        // patch X3 at the end of the short axis
  const Vec3 interior{0.3, 0.1, 0.0};
  auto run = [&](const std::string& mesh) {
    const fem::FemDiffusion solver(mesh, p, o);
    fem::FemSolution sol = solver.solve(source, {patch, interior});
    std::printf("%s: %zu cells, volume %.5f, h %.3f..%.3f, receiver moved %.2e m\n", mesh.c_str(), solver.n_cells(),
                solver.volume(), solver.min_cell_diameter(), solver.max_cell_diameter(), sol.receiver_offsets[0]);
    return sol;
  };
  const fem::FemSolution a = run(coarse), b = run(fine), c = run(shape);
  // Only the peak is compared: the series ends at 0.3 s, long before the body equilibrates, so the
  // metrics are taken without the equilibrated tail (tail_damping_rate = 0; the fall-off is then
  // +inf, which metrics_from_samples allows, instead of an error about the unknown tail).
  auto peak_metrics = [](const fem::FemSolution& sol) {
    return metrics_from_samples(sol.times, sol.epsilon[0], 1e-4, 0.0);
  };
  const SignalMetrics ma = peak_metrics(a), mb = peak_metrics(b), mc = peak_metrics(c);

  const double err_peak = std::abs(ma.peak_value / mb.peak_value - 1.0);
  const double err_time = std::abs(ma.peak_time / mb.peak_time - 1.0);
  std::printf("peak eps at X3: built-in h %.5f, built-in h/sqrt2 %.5f, shape model h %.5f\n", ma.peak_value,
              mb.peak_value, mc.peak_value);
  std::printf("peak time at X3: built-in h %.5f s, h/sqrt2 %.5f s, shape model h %.5f s\n", ma.peak_time,
              mb.peak_time, mc.peak_time);
  // Same signal within the discretisation error: the shape-model mesh differs from the built-in
  // one at h by at most ~2x the built-in mesh's own change under refinement (plus 1 %, since the
  // two coarse meshes place their nodes differently and the refinement difference can be small
  // by chance).
  EXPECT_NEAR(mc.peak_value / ma.peak_value, 1.0, 2.0 * err_peak + 0.01);
  EXPECT_NEAR(mc.peak_time / ma.peak_time, 1.0, 2.0 * err_time + 0.01);
  // The interior receiver at t = 0.1 s (after its peak) and 0.3 s (a third of the way to
  // equilibrium).  Earlier, on the steep rise, P1 at this h is not converged (the two built-in
  // meshes differ by 7 % at 0.02 s), so the comparison there says little.
  auto at = [](const fem::FemSolution& sol, double t) { return sol.epsilon_at(1, t); };
  for (double t : {0.1, 0.3}) {
    const double err = std::abs(at(a, t) / at(b, t) - 1.0);
    std::printf("interior eps at %.2f s: built-in h %.5f, h/sqrt2 %.5f, shape model h %.5f\n", t, at(a, t), at(b, t), at(c, t));
    EXPECT_NEAR(at(c, t) / at(a, t), 1.0, 2.0 * err + 0.01) << "t = " << t;
  }
}
