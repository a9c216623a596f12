// Shape models: reading .obj/.stl, the checks (closed, manifold, oriented, not self-intersecting)
// and scaling (rubblequake::gravity surface.h).
#include <gtest/gtest.h>

#include "support.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/gravity/surface.h"

using namespace rubblequake;
using namespace rubblequake::gravity;
namespace fs = std::filesystem;

namespace {
const Vec3 kSemi{267.5, 147.0, 104.5};

std::string tmp(const std::string& name) { return rq_test::temp_path(name); }

void write_ascii_stl(const TriangleSurface& s, const std::string& path) {
  std::ofstream out(path);
  out.precision(17);
  out << "solid test\n";
  for (std::size_t f = 0; f < s.n_facets(); ++f) {
    const Vec3 n = s.facet_normal(f);
    out << " facet normal " << n[0] << ' ' << n[1] << ' ' << n[2] << "\n  outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const Vec3& v = s.vertices[s.triangles[f][k]];
      out << "   vertex " << v[0] << ' ' << v[1] << ' ' << v[2] << "\n";
    }
    out << "  endloop\n endfacet\n";
  }
  out << "endsolid test\n";
}

/// The InputError message of check_surface (or "" if it passes).
std::string check_message(const TriangleSurface& s) {
  try {
    check_surface(s, "--surface");
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "--surface");
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << "one line";
    return m;
  }
  return "";
}
}  // namespace

TEST(Surface, EllipsoidSurfaceIsClosedOrientedAndHasTheRightVolume) {
  const TriangleSurface s = make_ellipsoid_surface(kSemi, 4);
  const SurfaceReport r = check_surface(s);
  EXPECT_EQ(r.n_facets, 5120u);
  EXPECT_EQ(r.euler_characteristic, 2);  // a sphere
  const double v = 4.0 / 3.0 * constants::pi * kSemi[0] * kSemi[1] * kSemi[2];
  // Inscribed polyhedron: a small positive deficit (2.2e-3 at level 4, O(h^2)).
  EXPECT_LT(r.volume, v);
  EXPECT_GT(r.volume, 0.997 * v);
  // Symmetric about the origin: the centroid is at 0 to round-off.
  const Vec3 c = s.centroid();
  for (double x : c) EXPECT_LT(std::abs(x), 1e-9);
}

TEST(Surface, ObjAndStlRoundTripsGiveTheSameSurface) {
  const TriangleSurface s = make_ellipsoid_surface(kSemi, 3);
  const std::string obj = tmp("e.obj"), bstl = tmp("e.stl"), astl = tmp("e_ascii.stl");
  write_surface(s, obj);
  write_surface(s, bstl);
  write_ascii_stl(s, astl);
  for (const std::string& f : {obj, bstl, astl}) {
    const TriangleSurface r = read_surface(f);
    EXPECT_EQ(r.n_facets(), s.n_facets()) << f;
    EXPECT_EQ(r.vertices.size(), s.vertices.size()) << f;  // STL's repeated vertices merged
    // .obj keeps 17 digits; STL stores floats (relative 6e-8): volume to 1e-6.
    EXPECT_NEAR(r.signed_volume() / s.signed_volume(), 1.0, 1e-6) << f;
    EXPECT_EQ(check_message(r), "") << f;
  }
  // Units: a shape model in km scaled to m.
  EXPECT_NEAR(read_surface(obj, "surface", 1000.0).signed_volume() / s.signed_volume(), 1e9, 1e-3);
  // Polygons are fanned, negative (relative) indices and v/vt/vn tokens accepted.
  const std::string quad = tmp("cube.obj");
  std::ofstream(quad) << "# unit cube\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                         "f 1 4 3 2\nf 5 6 7 8\nf 1/1 2/1 6/1 5/1\nf 2//1 3//1 7//1 6//1\nf 3 4 8 7\nf -8 -4 -1 -5\n";
  const TriangleSurface cube = read_surface(quad);
  EXPECT_EQ(cube.n_facets(), 12u);
  EXPECT_EQ(check_message(cube), "");
  EXPECT_NEAR(cube.signed_volume(), 1.0, 1e-15);
  EXPECT_NEAR(cube.centroid()[2], 0.5, 1e-15);
}

TEST(Surface, BadFilesAreOneLineInputErrors) {
  EXPECT_THROW(read_surface(tmp("missing.obj")), InputError);
  const std::string txt = tmp("bad.txt");
  std::ofstream(txt) << "hello\n";
  EXPECT_THROW(read_surface(txt), InputError);
  const std::string obj = tmp("bad.obj");
  std::ofstream(obj) << "v 0 0 0\nv 1 0 0\nf 1 2 7\n";
  try {
    read_surface(obj, "--surface");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "--surface");
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
  const std::string stl = tmp("bad.stl");
  std::ofstream(stl) << "not an stl at all";
  EXPECT_THROW(read_surface(stl), InputError);
}

TEST(Surface, OpenSurfaceNamesTheFirstFacetAtTheHole) {
  TriangleSurface s = make_ellipsoid_surface(kSemi, 2);
  s.triangles.erase(s.triangles.begin() + 10);  // the neighbours of old facet 11 now border a hole
  const std::string m = check_message(s);
  EXPECT_NE(m.find("open"), std::string::npos) << m;
  EXPECT_NE(m.find("facet "), std::string::npos) << m;
}

TEST(Surface, FlippedFacetIsNamed) {
  TriangleSurface s = make_ellipsoid_surface(kSemi, 2);
  std::swap(s.triangles[41][1], s.triangles[41][2]);
  const std::string m = check_message(s);
  // Facet 42 (1-based) traverses each of its edges in the same direction as its neighbours;
  // whichever comes first in file order is named, and facet 42 is later than some neighbours,
  // so the message names a facet <= 42 and says "oriented".
  EXPECT_NE(m.find("not consistently oriented"), std::string::npos) << m;
  EXPECT_NE(m.find("facet 42"), std::string::npos) << m;
}

TEST(Surface, InvertedSurfaceAndNonManifoldAndDegenerate) {
  TriangleSurface inv = make_ellipsoid_surface(kSemi, 2);
  for (auto& t : inv.triangles) std::swap(t[1], t[2]);
  EXPECT_NE(check_message(inv).find("inverted"), std::string::npos);

  TriangleSurface nm = make_ellipsoid_surface(kSemi, 2);
  nm.triangles.push_back(nm.triangles[5]);  // a facet doubled: its edges have 3 facets
  EXPECT_NE(check_message(nm).find("non-manifold"), std::string::npos) << check_message(nm);

  TriangleSurface deg = make_ellipsoid_surface(kSemi, 2);
  deg.triangles[7][2] = deg.triangles[7][1];
  EXPECT_NE(check_message(deg).find("facet 8: is degenerate"), std::string::npos) << check_message(deg);
}

TEST(Surface, SelfIntersectionIsFoundAndNamed) {
  // Two overlapping spheres in one file: closed, manifold and oriented, but crossing.
  // Different levels and an oblique shift, so that no edge meets the other mesh exactly at an
  // edge (a symmetric copy would; that case counts as contact and is found as well).
  TriangleSurface a = make_ellipsoid_surface({100, 100, 100}, 3);
  const TriangleSurface b = make_ellipsoid_surface({100, 100, 100}, 2);
  const int off = static_cast<int>(a.vertices.size());
  for (Vec3 v : b.vertices) a.vertices.push_back({v[0] + 120.0, v[1] + 7.0, v[2] + 3.0});
  for (auto t : b.triangles) a.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
  const std::string m = check_message(a);
  EXPECT_NE(m.find("intersects"), std::string::npos) << m;
  // Apart, the two spheres pass (a body of two lobes is legitimate as a file).
  TriangleSurface sym = a;
  for (std::size_t i = off; i < sym.vertices.size(); ++i) sym.vertices[i] = make_ellipsoid_surface({100, 100, 100}, 2).vertices[i - off];
  for (std::size_t i = off; i < sym.vertices.size(); ++i) sym.vertices[i][0] += 120.0;
  EXPECT_NE(check_message(sym).find("intersects"), std::string::npos);
  for (std::size_t i = off; i < a.vertices.size(); ++i) a.vertices[i][0] += 200.0;
  EXPECT_EQ(check_message(a), "");
}

TEST(Surface, ScalingToVolumeAndMeanRadius) {
  TriangleSurface s = make_ellipsoid_surface(kSemi, 3);
  s.scale_to_volume(1.0e7);
  EXPECT_NEAR(s.signed_volume(), 1.0e7, 1e-6);
  s.scale_to_mean_radius(160.0);
  EXPECT_NEAR(s.mean_radius(), 160.0, 1e-10);
  EXPECT_NEAR(s.signed_volume(), 4.0 / 3.0 * constants::pi * 160.0 * 160.0 * 160.0, 1e-4);
  EXPECT_THROW(s.scale_to_volume(-1.0), InputError);
  TriangleSurface moved = s;
  for (Vec3& v : moved.vertices) v[0] += 33.0;
  moved.recentre();
  EXPECT_LT(std::abs(moved.centroid()[0]), 1e-9);
}
