// Gmsh mesh generation and reading (rubblequake::meshes).
#include <gtest/gtest.h>

#include "support.h"
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "rubblequake/core/errors.h"
#include "rubblequake/meshes/meshes.h"

using namespace rubblequake;
using namespace rubblequake::meshes;

namespace {
void write_file(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}
bool one_line(const std::string& s) { return s.find('\n') == std::string::npos && !s.empty(); }
}  // namespace

TEST(MeshGeneration, CuboidIsExactAndSpansTheBox) {
  MeshSpec spec;
  spec.shape = Shape::Cuboid;
  spec.axes = {2.0, 1.5, 1.0};
  spec.size = 0.25;
  const MeshInfo info = generate_mesh(spec, rq_test::temp_path("cuboid.msh"));
  EXPECT_EQ(info.dimension, 3);
  EXPECT_GT(info.n_tetrahedra, 100u);
  EXPECT_GT(info.min_tet_volume, 0.0);
  // Flat faces are meshed exactly, so the tetrahedra tile the box up to round-off in the sum
  // of ~1e3 volumes (relative 1e-12 is ~1e4 ulps).
  EXPECT_NEAR(info.volume / spec.exact_volume(), 1.0, 1e-12);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(info.bbox_min[k], 0.0, 1e-12);
    EXPECT_NEAR(info.bbox_max[k], spec.axes[k], 1e-12);
  }
}

// Linear tetrahedra whose boundary nodes lie on the ellipsoid inscribe it: the volume is too
// small by ~ (2/3) x sagitta x area, with sagitta ~ h^2 kappa / 8, so the relative deficit is
// O(h^2) and halving h divides it by ~4.
TEST(MeshGeneration, EllipsoidVolumeConvergesAtSecondOrder) {
  MeshSpec spec;
  spec.shape = Shape::Ellipsoid;
  spec.axes = {2.0, 1.2, 0.9};  // full lengths: semi-axes a, b, c = 1, 0.6, 0.45
  const double a = 1.0, b = 0.6, c = 0.45;
  const double exact = spec.exact_volume();
  EXPECT_NEAR(exact, 3.14159265358979 / 6.0 * 2.0 * 1.2 * 0.9, 1e-12);  // pi/6 ABC, full axes
  double deficit[2];
  const double h[2] = {0.2, 0.1};
  for (int i = 0; i < 2; ++i) {
    spec.size = h[i];
    const MeshInfo info = generate_mesh(spec, rq_test::temp_path("ellipsoid.msh"));
    EXPECT_EQ(info.dimension, 3);
    EXPECT_GT(info.min_tet_volume, 0.0);
    deficit[i] = 1.0 - info.volume / exact;
    // Inscribed: never larger than the ellipsoid (1e-12 allows round-off).
    EXPECT_GT(deficit[i], -1e-12);
    // The sagitta bound with the largest curvature kappa_max = a / c^2 of the ellipsoid gives
    // deficit <= (h kappa_max)^2 / 8 x (2/3) x (area/volume) x (1/kappa_max); we use the
    // simpler, looser (h / c)^2 / 2, which holds for any inscribed mesh with edges <= h.
    EXPECT_LT(deficit[i], 0.5 * std::pow(h[i] / c, 2)) << "h = " << h[i];
    // Nodes lie on or inside the ellipsoid; the extreme node along each axis is within a
    // sagitta-sized distance h^2 / c of the apex.
    const double semi[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(info.bbox_max[k], semi[k] * (1.0 + 1e-9));
      EXPECT_GT(info.bbox_max[k], semi[k] - h[i] * h[i] / c);
    }
  }
  // Second order: the ratio is 4 for a perfectly self-similar mesh; unstructured surface
  // meshes scatter it, and [2.5, 6.5] still excludes first (2) and third (8) order.
  const double ratio = deficit[0] / deficit[1];
  std::printf("ellipsoid volume deficit: h=%g %.4e, h=%g %.4e, ratio %.3f\n", h[0], deficit[0], h[1],
              deficit[1], ratio);
  EXPECT_GT(ratio, 2.5);
  EXPECT_LT(ratio, 6.5);
}

TEST(MeshGeneration, SphereVolumeWithinSecondOrderGeometricError) {
  MeshSpec spec;
  spec.shape = Shape::Sphere;
  spec.axes = {2.0, 2.0, 2.0};  // diameter 2: R = 1
  spec.size = 0.15;
  const MeshInfo info = generate_mesh(spec, rq_test::temp_path("sphere.msh"));
  const double deficit = 1.0 - info.volume / spec.exact_volume();
  // Inscribed polyhedron with edges ~h on a sphere: deficit ~ h^2 / (4 R^2) = 5.6e-3; allow a
  // factor 2 either way for the spread of edge lengths around h.
  EXPECT_GT(deficit, 0.25 * 0.25 * spec.size * spec.size);
  EXPECT_LT(deficit, 2.0 * 0.25 * spec.size * spec.size);
}

// With refine-near the elements within the refinement radius have about h0^3 / h^3 the volume
// of those far away.
TEST(MeshGeneration, LocalRefinementShrinksElementsNearThePoint) {
  MeshSpec spec;
  spec.shape = Shape::Cuboid;
  spec.axes = {1.0, 1.0, 0.5};
  spec.size = 0.2;
  const MeshInfo coarse = generate_mesh(spec, rq_test::temp_path("coarse.msh"));
  LocalRefinement r;
  r.centre = {0.5, 0.5, 0.0};
  r.size = 0.04;
  r.radius = 0.15;
  spec.refinement = r;
  const MeshInfo fine = generate_mesh(spec, rq_test::temp_path("refined.msh"));
  // A ball of radius 0.15 (half of it inside the box) holds ~(pi 0.15^3 2/3) / (0.118 h0^3)
  // ~ 1e3 tetrahedra of size h0 = 0.04, against ~ 0.5 / (0.118 x 0.2^3) ~ 500 in the whole
  // coarse mesh: the refined mesh must have several times more tetrahedra.
  EXPECT_GT(fine.n_tetrahedra, 3 * coarse.n_tetrahedra);
  EXPECT_NEAR(fine.volume / spec.exact_volume(), 1.0, 1e-12);
}

TEST(MeshReading, RoundTripReportsTheSameMesh) {
  MeshSpec spec;
  spec.shape = Shape::Sphere;
  spec.axes = {4.0, 4.0, 4.0};  // diameter 4: R = 2
  spec.size = 0.6;
  const std::string path = rq_test::temp_path("roundtrip.msh");
  const MeshInfo written = generate_mesh(spec, path);
  const MeshInfo read = read_mesh_info(path);
  EXPECT_EQ(read.dimension, 3);
  EXPECT_EQ(read.n_tetrahedra, written.n_tetrahedra);
  EXPECT_EQ(read.n_nodes, written.n_nodes);
  // ASCII MSH stores coordinates with 16 significant digits.
  EXPECT_NEAR(read.volume / written.volume, 1.0, 1e-12);
}

TEST(MeshReading, RejectsMissingFile) {
  try {
    read_mesh_info(rq_test::temp_path("does_not_exist.msh"), "mesh");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "mesh");
    EXPECT_TRUE(one_line(e.what())) << e.what();
  }
}

TEST(MeshReading, RejectsFileThatIsNotAMesh) {
  const std::string path = rq_test::temp_path("garbage.msh");
  write_file(path, "this is not a mesh\n1 2 3\n");
  EXPECT_THROW(read_mesh_info(path), InputError);
  const std::string truncated = rq_test::temp_path("truncated.msh");
  write_file(truncated, "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 3 1 3\n");
  try {
    read_mesh_info(truncated);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_TRUE(one_line(e.what())) << e.what();
  }
}

TEST(MeshReading, RejectsSurfaceMesh) {
  const std::string path = rq_test::temp_path("triangle.msh");
  write_file(path,
             "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0 0\n2 1 0 0\n3 0 1 0\n$EndNodes\n"
             "$Elements\n1\n1 2 0 1 2 3\n$EndElements\n");
  try {
    read_mesh_info(path);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no 3-D elements"), std::string::npos) << e.what();
    EXPECT_TRUE(one_line(e.what())) << e.what();
  }
}

TEST(MeshReading, RejectsInvertedTetrahedron) {
  const std::string path = rq_test::temp_path("inverted.msh");
  // Nodes 1-2-3-4 in this order have a negative determinant.
  write_file(path,
             "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 0 1 0\n3 1 0 0\n4 0 0 1\n"
             "$EndNodes\n$Elements\n1\n1 4 0 1 2 3 4\n$EndElements\n");
  EXPECT_THROW(read_mesh_info(path), InputError);
}

TEST(MeshSpecification, RejectsBadInput) {
  EXPECT_THROW(parse_shape("cube"), InputError);
  EXPECT_EQ(parse_shape("ellipsoid"), Shape::Ellipsoid);
  MeshSpec spec;
  spec.shape = Shape::Sphere;
  spec.axes = {2.0, 0.0, 0.0};  // only the diameter D = 2 R in [0] is read for a sphere
  spec.size = -1.0;
  EXPECT_THROW(spec.validate(), InputError);
  spec.size = 0.1;
  EXPECT_NO_THROW(spec.validate());
  spec.size = 3.0;  // larger than the diameter
  EXPECT_THROW(spec.validate(), InputError);
  spec.size = 0.1;
  spec.refinement = LocalRefinement{{0, 0, 1}, 0.5, 0, 0};  // h0 > h
  EXPECT_THROW(spec.validate(), InputError);
  spec.shape = Shape::Cuboid;
  spec.axes = {1.0, -1.0, 1.0};
  spec.refinement.reset();
  EXPECT_THROW(spec.validate(), InputError);
  EXPECT_THROW(generate_mesh(MeshSpec{Shape::Cuboid, {1, 1, 1}, 0.5, std::nullopt}, rq_test::temp_path("x.vtk")), InputError);
}

// The size guard's element-count estimate (estimate_cost) against what Gmsh makes: uniform, and
// refined near a surface point as the run's built-in ellipsoid is (h = 40 m, h0 = 5 m within
// 30 m of X2).  Within 30 %: the guard refuses meshes that are orders of magnitude too large
// (the calibration meshes of docs/meshes.md are within 5 %; a refined region adds the error of
// the radial quadrature and of Gmsh's grading).
TEST(MeshCost, EstimateFollowsGmshWithinThirtyPercent) {
  MeshSpec uniform;
  uniform.shape = Shape::Ellipsoid;
  uniform.axes = {535.0, 294.0, 209.0};
  uniform.size = 25.0;
  const MeshSpec refined = ellipsoid_refined_near({535.0, 294.0, 209.0}, 40.0, {0.0, 147.0, 0.0}, 5.0, 30.0);
  MeshSpec cuboid;
  cuboid.shape = Shape::Cuboid;
  cuboid.axes = {100.0, 80.0, 60.0};
  cuboid.size = 8.0;
  for (const MeshSpec& spec : {uniform, refined, cuboid}) {
    const std::string path = rq_test::temp_path("cost.msh");
    const MeshInfo info = generate_mesh(spec, path);
    std::remove(path.c_str());
    const MeshCost c = estimate_cost(spec);
    EXPECT_NEAR(c.tetrahedra / static_cast<double>(info.n_tetrahedra), 1.0, 0.3)
        << to_string(spec.shape) << " h " << spec.size << ": estimate " << c.tetrahedra << ", Gmsh " << info.n_tetrahedra;
    EXPECT_GT(c.fem_bytes, c.mesh_bytes);
  }
  // Refinement can only add elements; the count grows as 1/h^3.
  MeshSpec half = uniform;
  half.size = uniform.size / 2;
  EXPECT_NEAR(estimate_cost(half).tetrahedra / estimate_cost(uniform).tetrahedra, 8.0, 1e-9);
  EXPECT_GT(estimate_cost(refined).tetrahedra, 4.6 * refined.exact_volume() / std::pow(40.0, 3));
  // A size the machine cannot hold is refused before Gmsh starts, naming the parameter.
  MeshSpec huge = uniform;
  huge.size = 0.05;
  try {
    require_fits_in_memory(huge, "size", false);
    FAIL() << "0.05 m on the ellipsoid must not fit";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "size");
    EXPECT_NE(std::string(e.what()).find("GiB"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(require_fits_in_memory(uniform, "size", true));
}
