// rubblequake gravity: the command line (values, files, bad input -> one line and exit 2).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support.h"
#include "rubblequake/gravity/gravity.h"
#include "rubblequake/gravity/surface.h"

using rq_test::run_rubblequake;
using namespace rubblequake;
namespace fs = std::filesystem;

namespace {
fs::path scratch() {
  static const fs::path d = rq_test::fresh_dir("scratch");
  return d;
}
void expect_one_line_error(const rq_test::Result& r, const std::string& parameter) {
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err.rfind("rubblequake: error: " + parameter, 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}
}  // namespace

TEST(GravityCli, JsonAtX1X2X3MatchesTheLibraryAndHelpSaysFullAxes) {
  const Body body;
  for (const char* p : {"X1", "X2", "X3"}) {
    const auto r = run_rubblequake(std::string("gravity --point ") + p + " --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    const auto ref = gravity::ellipsoid_surface_gravity(body, gravity::named_point(body, p));
    // JSON carries 17 significant digits: equal to the library to 1e-15 relative.
    EXPECT_NEAR(j["g_magnitude"].get<double>(), ref.g_magnitude(), 1e-15 * ref.g_magnitude());
    EXPECT_NEAR(j["g_effective_magnitude"].get<double>(), ref.g_effective_magnitude(), 1e-15 * ref.g_magnitude());
    EXPECT_NEAR(j["slope_deg"].get<double>(), 0.0, 1e-9);
  }
  // Scaling a shape model: the same shape at 8x the volume has 2x the surface gravity at X1.
  const fs::path dd = scratch();
  gravity::TriangleSurface e = gravity::make_ellipsoid_surface({267.5, 147.0, 104.5}, 3);
  gravity::write_surface(e, (dd / "e.obj").string());
  const double v = e.signed_volume();
  const auto g1 = nlohmann::json::parse(run_rubblequake("gravity --surface " + (dd / "e.obj").string() + " --spin-period inf --point X1 --json").out);
  const auto g8 = nlohmann::json::parse(run_rubblequake("gravity --surface " + (dd / "e.obj").string() + " --spin-period inf --point X1 --json --scale-volume " +
                                                        std::to_string(8 * v)).out);
  EXPECT_NEAR(g8["g_magnitude"].get<double>() / g1["g_magnitude"].get<double>(), 2.0, 1e-5);  // g ~ rho G L
  const auto h = run_rubblequake("gravity --help");
  EXPECT_EQ(h.status, 0);
  EXPECT_NE(h.out.find("FULL lengths"), std::string::npos);
  EXPECT_NE(h.out.find("SECONDS"), std::string::npos);
}

TEST(GravityCli, ShapeModelFileGivesTheEllipsoidWithinTheMeshError) {
  const fs::path d = scratch();
  const std::string obj = (d / "ell.obj").string(), stl = (d / "ell.stl").string();
  const auto w = run_rubblequake("gravity --surface-level 4 --export-surface " + obj + " --json");
  ASSERT_EQ(w.status, 0) << w.err;
  gravity::write_surface(gravity::read_surface(obj), stl);
  for (const std::string& f : {obj, stl}) {
    const auto r = run_rubblequake("gravity --surface " + f + " --point X2 --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    const double ref = gravity::effective_gravity_magnitude(Body{}, {0.0, 147.0, 0.0});
    // Level 4 (5120 facets): the O(h^2) error of the inscribed mesh is 2.5e-3 (see the
    // polyhedron convergence table); allow 5e-3.
    EXPECT_NEAR(j["g_effective_magnitude"].get<double>() / ref, 1.0, 5e-3) << f;
    EXPECT_LT(j["slope_deg"].get<double>(), 1e-6);  // X2 is a vertex: symmetric vertex normal
  }
  // A surface point that is a vertex, given as coordinates.
  const auto s = gravity::read_surface(obj);
  const Vec3 v = s.vertices[100];
  char buf[200];
  std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g", v[0], v[1], v[2]);
  EXPECT_EQ(run_rubblequake("gravity --surface " + obj + " --point " + buf).status, 0);
}

TEST(GravityCli, OutWritesVtuCsvAndSummary) {
  const fs::path d = scratch() / "map";
  fs::remove_all(d);
  const auto r = run_rubblequake("gravity --surface-level 2 --out " + d.string());
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"surface.vtu", "surface.csv", "summary.md", "gravity_map.gp"}) EXPECT_TRUE(fs::exists(d / f)) << f;
  std::ifstream csv(d / "surface.csv");
  std::string line;
  int rows = -1;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 162);  // level-2 icosphere: 10 4^2 + 2 vertices
  std::ifstream vtu(d / "surface.vtu");
  const std::string text((std::istreambuf_iterator<char>(vtu)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("NumberOfCells=\"320\""), std::string::npos);
  EXPECT_NE(text.find("slope_deg"), std::string::npos);
}

TEST(GravityCli, BadInputIsOneLineAndExitTwo) {
  expect_one_line_error(run_rubblequake("gravity --density -1"), "--density");
  expect_one_line_error(run_rubblequake("gravity --spin-period 0"), "--spin-period");
  expect_one_line_error(run_rubblequake("gravity --spin-period -5"), "--spin-period");
  expect_one_line_error(run_rubblequake("gravity --point 1,2,3"), "--point");
  expect_one_line_error(run_rubblequake("gravity --point X4"), "--point");
  expect_one_line_error(run_rubblequake("gravity --axes 1,2"), "--axes");
  const fs::path d = scratch();
  gravity::TriangleSurface s = gravity::make_ellipsoid_surface({100, 80, 60}, 2);
  gravity::TriangleSurface open = s;
  open.triangles.pop_back();
  gravity::write_surface(open, (d / "open.obj").string());
  expect_one_line_error(run_rubblequake("gravity --surface " + (d / "open.obj").string()), "--surface");
  gravity::TriangleSurface inv = s;
  for (auto& t : inv.triangles) std::swap(t[1], t[2]);
  gravity::write_surface(inv, (d / "inv.stl").string());
  const auto ri = run_rubblequake("gravity --surface " + (d / "inv.stl").string());
  expect_one_line_error(ri, "--surface");
  EXPECT_NE(ri.err.find("inverted"), std::string::npos);
  gravity::write_surface(s, (d / "ok.obj").string());
  expect_one_line_error(run_rubblequake("gravity --surface " + (d / "ok.obj").string() + " --point 500,0,0"), "--point");
  expect_one_line_error(run_rubblequake("gravity --surface " + (d / "missing.obj").string()), "--surface");
  expect_one_line_error(run_rubblequake("gravity --surface " + (d / "ok.obj").string() + " --axes 1,2,3"), "--axes");
}

TEST(MeshSurfaceCli, ShapeModelIsMeshedAndBadSurfacesAreOneLineErrors) {
  const fs::path d = scratch();
  gravity::TriangleSurface s = gravity::make_ellipsoid_surface({267.5, 147.0, 104.5}, 3);
  gravity::write_surface(s, (d / "body.stl").string());
  const auto r = run_rubblequake("mesh --surface " + (d / "body.stl").string() + " --size 60 --out " + (d / "body.msh").string() + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["tetrahedra"].get<double>(), 100.0);
  // Remeshed at h = 60 m on radii of curvature >= 40 m: chords cut off a few per cent.
  EXPECT_NEAR(j["relative_volume_difference"].get<double>(), 0.0, 0.08);
  EXPECT_TRUE(fs::exists(d / "body.msh"));
  // Scaled to a mean (volume-equivalent) radius of 100 m before meshing.
  const auto rs = run_rubblequake("mesh --surface " + (d / "body.stl").string() + " --scale-mean-radius 100 --recentre --size 40 --out " +
                                  (d / "small.msh").string() + " --json");
  ASSERT_EQ(rs.status, 0) << rs.err;
  EXPECT_NEAR(nlohmann::json::parse(rs.out)["surface_volume"].get<double>() / (4.0 / 3.0 * M_PI * 1e6), 1.0, 1e-9);
  gravity::TriangleSurface flipped = s;
  std::swap(flipped.triangles[3][0], flipped.triangles[3][1]);
  gravity::write_surface(flipped, (d / "flipped.obj").string());
  const auto rf = run_rubblequake("mesh --surface " + (d / "flipped.obj").string() + " --size 60 --out " + (d / "f.msh").string());
  expect_one_line_error(rf, "--surface");
  EXPECT_NE(rf.err.find("facet 4"), std::string::npos) << rf.err;
  EXPECT_FALSE(fs::exists(d / "f.msh"));
  expect_one_line_error(run_rubblequake("mesh --surface " + (d / "body.stl").string() + " --size -1 --out " + (d / "g.msh").string()), "--size");
  expect_one_line_error(run_rubblequake("mesh --surface " + (d / "body.stl").string() + " --shape sphere --radius 3 --size 1 --out " + (d / "g.msh").string()), "--surface");
}
