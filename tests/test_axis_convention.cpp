// One axis convention: every length of a body is a FULL length.  The same full axes given to
// Body, meshes::MeshSpec, diffusion::fem::FemOptions::curved_axes and modal::FemModalOptions
// must describe the same ellipsoid: the generated mesh spans the axes, and the body volume
// pi/6 A B C comes back from each of them.  A stage that read its axes as semi-axes would be off
// by a factor 2 in length and 8 in volume, far outside every tolerance below.
#include <gtest/gtest.h>

#include "support.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "rubblequake/core/properties.h"
#include "rubblequake/diffusion/fem/fem_diffusion.h"
#include "rubblequake/diffusion/parameters.h"
#include "rubblequake/meshes/meshes.h"
#include "rubblequake/modal/fem_modes.h"

using namespace rubblequake;

namespace {
}  // namespace

// The defaults agree: a MeshSpec is the default Body's ellipsoid unless told otherwise.
TEST(AxisConvention, MeshSpecDefaultIsTheDefaultBody) {
  const meshes::MeshSpec spec;
  const Body body;
  EXPECT_EQ(spec.shape, meshes::Shape::Ellipsoid);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(spec.axes[k], body.axes[k]) << k;
  // pi/6 ABC two ways (4/3 pi (A/2)(B/2)(C/2) and pi/6 ABC): equal to round-off.
  EXPECT_NEAR(spec.exact_volume() / body.ellipsoid_volume(), 1.0, 1e-14);
}

TEST(AxisConvention, BodyMeshCurvedFemAndModalFemAgreeOnTheEllipsoid) {
  const Body body;  // Itokawa-like, full axes 535 x 294 x 209 m
  const double A = body.axes[0], B = body.axes[1], C = body.axes[2];
  const double exact = M_PI / 6.0 * A * B * C;
  ASSERT_NEAR(body.ellipsoid_volume() / exact, 1.0, 1e-14);

  // The mesh: h = 40 m (the ratio h / c = 0.38 of the meshes tests, ~2e3 tetrahedra).
  meshes::MeshSpec spec;
  spec.shape = meshes::Shape::Ellipsoid;
  spec.axes = body.axes;
  spec.size = 40.0;
  const std::string path = rq_test::temp_path("itokawa.msh");
  const meshes::MeshInfo info = meshes::generate_mesh(spec, path);
  EXPECT_NEAR(spec.exact_volume() / exact, 1.0, 1e-14);
  // Its bounding box is the axes: the nodes lie on or inside the ellipsoid (1e-9: Gmsh's
  // round-off), and the extreme node at each end of an axis is within a sagitta h^2 / c of the
  // apex (the meshes tests' bound, c = 104.5 m the smallest semi-axis), so the extent is within
  // 2 h^2 / c = 31 m (<= 15 % of the shortest axis; half or double the axes is 50-100 % off).
  const double sagitta = spec.size * spec.size / (0.5 * C);
  for (int k = 0; k < 3; ++k) {
    const double extent = info.bbox_max[k] - info.bbox_min[k];
    std::printf("axis %d: given %.1f m, mesh extent %.3f m\n", k, body.axes[k], extent);
    EXPECT_LE(extent, body.axes[k] * (1.0 + 1e-9)) << k;
    EXPECT_GT(extent, body.axes[k] - 2.0 * sagitta) << k;
    EXPECT_LT(std::abs(info.bbox_max[k] + info.bbox_min[k]), sagitta) << k;  // centred at the origin
  }
  // The faceted volume is inscribed, O(h^2) short: below the ellipsoid, within (h/c)^2 / 2.
  EXPECT_LT(info.volume, exact);
  EXPECT_GT(info.volume, exact * (1.0 - 0.5 * std::pow(spec.size / (0.5 * C), 2)));

  // The curved FEM geometry with the same axes: the guard rejects a boundary vertex more than
  // 1e-3 off x^2/a^2 + y^2/b^2 + z^2/c^2 = 1 (so semi-axes read as full lengths, or the reverse,
  // would throw), and the quadratic boundary brings the volume within 1e-3 of pi/6 ABC (O(h^3):
  // 1.5e-4 at the same h / c in the FEM tests).
  diffusion::DiffusionParameters p;
  p.source_width = 20.0;
  diffusion::fem::FemOptions o;
  o.curved_axes = body.axes;
  const diffusion::fem::FemDiffusion curved(path, p, o);
  std::printf("volume / (pi/6 ABC): faceted mesh %.6f, curved FEM %.6f\n", info.volume / exact, curved.volume() / exact);
  EXPECT_NEAR(curved.volume() / exact, 1.0, 1e-3);

  // The modal FEM with the same axes: the 7-cell ball refined once and mapped onto the
  // ellipsoid, Q2 on MappingQ2.  Its FE volume is the body's to the geometry error of the
  // quadratic boundary (measured 1.9e-3; 0.2 % on the sphere on this mesh; 1e-2 bound, against a
  // factor 8 for a semi-/full-axis mix-up).
  modal::FemModalOptions m;
  m.shape = modal::BodyShape::Ellipsoid;
  m.axes = {A, B, C};
  m.fe_degree = 2;
  m.refinements = 1;
  m.n_lowest = 1;
  m.min_breathing_participation = 0.0;  // only the geometry is checked here
  const modal::FemModalResult r = modal::solve_fem_modes(m);
  std::printf("modal FEM volume / (pi/6 ABC): %.6f\n", r.volume / exact);
  EXPECT_NEAR(r.volume / exact, 1.0, 1e-2);
  std::remove(path.c_str());
}
