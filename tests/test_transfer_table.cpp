// The reciprocity transfer table with rubblequake::diffusion alone (no deal.II): the k-d tree
// lookup against a scan of every triangle, the off-surface error, exact interpolation of data
// that the scheme reproduces, and the "table" loading model (its checks of the patch,
// diffusivity, damping and frame, and its agreement with the cuboid it was tabulated from).
#include <gtest/gtest.h>

#include "support.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <utility>

#include "rubblequake/core/errors.h"
#include "rubblequake/diffusion/patch_signal.h"
#include "rubblequake/diffusion/transfer_table.h"

using namespace rubblequake;
using namespace rubblequake::diffusion;

namespace {


// The paper's ellipsoid (semi-axes 267.5, 147, 104.5 m), triangulated on a latitude-longitude
// grid with single vertices at the poles (+-z): n_lat bands, n_lon meridians.  The vertices lie
// on the ellipsoid, as a Gmsh mesh's boundary vertices do.
void ellipsoid_surface(TransferTable& t, int n_lat, int n_lon) {
  const Vec3 s{267.5, 147.0, 104.5};
  t.sites.push_back({0, 0, s[2]});
  for (int i = 1; i < n_lat; ++i) {
    const double th = M_PI * i / n_lat;
    for (int j = 0; j < n_lon; ++j) {
      const double ph = 2 * M_PI * j / n_lon;
      t.sites.push_back({s[0] * std::sin(th) * std::cos(ph), s[1] * std::sin(th) * std::sin(ph), s[2] * std::cos(th)});
    }
  }
  t.sites.push_back({0, 0, -s[2]});
  const std::size_t south = t.sites.size() - 1;
  auto ring = [&](int i, int j) { return static_cast<std::size_t>(1 + (i - 1) * n_lon + (j % n_lon)); };
  for (int j = 0; j < n_lon; ++j) t.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
  for (int i = 1; i + 1 < n_lat; ++i)
    for (int j = 0; j < n_lon; ++j) {
      t.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      t.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  for (int j = 0; j < n_lon; ++j) t.triangles.push_back({south, ring(n_lat - 1, j + 1), ring(n_lat - 1, j)});
}

// The table the closed-form cuboid gives on that surface, as a finite-element table would be
// laid out: patch X2, eps and d eps/dt at 40 samples per decade from 1e-2 s to 5e3 s (the
// bounding-box cuboid has equilibrated by 4 L^2 / (pi^2 K) = 58 s).
TransferTable cuboid_table(const LoadingSpec& spec, int n_lat = 16, int n_lon = 32) {
  TransferTable t;
  t.patch = spec.patch;
  t.diffusivity = spec.diffusion.diffusivity;
  t.damping_rate = spec.diffusion.damping_rate();
  t.source_width = spec.diffusion.source_width;
  ellipsoid_surface(t, n_lat, n_lon);
  t.times.push_back(0.0);
  for (int k = 0; k <= 40 * 6; ++k) {
    const double tk = 1e-2 * std::pow(10.0, k / 40.0);
    if (tk > 5e3) break;
    t.times.push_back(tk);
  }
  const Cuboid box = cuboid_for(spec.body, spec.cuboid_choice);
  const Vec3 xp = ellipsoid_to_cuboid(spec.patch, spec.body.axes, box);
  for (const Vec3& y : t.sites) {
    const CuboidSignal sig(box, spec.diffusion, ellipsoid_to_cuboid(y, spec.body.axes, box), xp);
    std::vector<double> v{0.0}, r{0.0};
    for (std::size_t k = 1; k < t.times.size(); ++k) {
      double le, rate;
      sig.log_value_and_rate(t.times[k], le, rate);
      v.push_back(std::exp(le));
      r.push_back(std::exp(le) * rate);
    }
    t.values.push_back(v);
    t.rates.push_back(r);
  }
  t.volume = spec.body.ellipsoid_volume();
  return t;
}

// The paper's body and patch X2, with a Gaussian source of 10 m (the table's sites include X2
// itself, where a delta source is singular).
LoadingSpec paper_spec() {
  LoadingSpec spec;
  spec.diffusion.source_width = 10.0;
  return spec;
}

}  // namespace

// The k-d tree search must return the exact nearest point of the triangulation: the same
// distance as a scan over every triangle (to round-off, 1e-9 m on a 535 m body) for points
// near the surface, deep inside and far outside.
TEST(TransferTable, KdTreeLookupEqualsBruteForceScan) {
  TransferTable t;
  ellipsoid_surface(t, 24, 48);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), scale(0.0, 2.0);
  int n = 0;
  for (int i = 0; i < 3000; ++i) {
    Vec3 d{u(rng), u(rng), u(rng)};
    const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (r < 1e-3) continue;
    const double f = i % 3 == 0 ? 0.98 + 0.04 * scale(rng) / 2 : scale(rng);  // a third near the surface
    const Vec3 p{267.5 * f * d[0] / r, 147.0 * f * d[1] / r, 104.5 * f * d[2] / r};
    const auto a = t.nearest(p), b = t.nearest_by_scan(p);
    ASSERT_NEAR(a.distance, b.distance, 1e-9) << "point " << i;
    ++n;
  }
  EXPECT_GT(n, 2900);
}

// A site farther from the surface than the stated tolerance (a quarter of the longest edge) is
// an InputError naming the impact site, not moved to the surface; sites on the smooth
// ellipsoid between vertices (off the facets by the chord sag) are accepted.
TEST(TransferTable, OffSurfaceSiteIsAnInputError) {
  LoadingSpec spec = paper_spec();
  const TransferTable t = cuboid_table(spec);
  const double tol = t.surface_tolerance();
  EXPECT_GT(tol, 0.0);
  // between vertices on the true ellipsoid: latitude 45 deg, longitude 10 deg
  const double th = M_PI / 4, ph = M_PI / 18;
  const Vec3 on{267.5 * std::sin(th) * std::cos(ph), 147.0 * std::sin(th) * std::sin(ph), 104.5 * std::cos(th)};
  EXPECT_LT(t.nearest(on).distance, tol);
  EXPECT_NO_THROW(t.epsilon(on, 10.0));
  const Vec3 inside{0.0, 0.5 * 147.0, 0.0};  // 73.5 m below X2
  try {
    t.epsilon(inside, 10.0);
    FAIL() << "a site 73.5 m inside the body was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "impact site");
  }
  const auto model = make_patch_signal("cuboid", spec);  // the same contract for the other models
  EXPECT_THROW(model->at(inside), InputError);
}

// Interpolation reproduces what it should exactly: data linear in position (barycentric on a
// triangle) and cubic in time (Hermite), to round-off (1e-12 relative).
TEST(TransferTable, InterpolationIsExactForLinearInSpaceCubicInTime) {
  TransferTable t;
  ellipsoid_surface(t, 8, 16);
  t.times = {0.0, 0.5, 1.5, 3.0};
  auto p = [](double s) { return 1.0 + s + s * s - 0.1 * s * s * s; };
  auto dp = [](double s) { return 1.0 + 2 * s - 0.3 * s * s; };
  for (const Vec3& y : t.sites) {
    const double g = 1.0 + 1e-3 * y[0] - 2e-3 * y[2];
    std::vector<double> v, r;
    for (double s : t.times) {
      v.push_back(p(s) * g);
      r.push_back(dp(s) * g);
    }
    t.values.push_back(v);
    t.rates.push_back(r);
  }
  const auto& tri = t.triangles[40];
  Vec3 q{0, 0, 0};
  const double w[3] = {0.3, 0.5, 0.2};
  for (int i = 0; i < 3; ++i)
    for (int c = 0; c < 3; ++c) q[c] += w[i] * t.sites[tri[i]][c];
  const double g = 1.0 + 1e-3 * q[0] - 2e-3 * q[2];
  for (double s : {0.0, 0.2, 0.5, 1.1, 2.9, 3.0}) {
    EXPECT_NEAR(t.epsilon(q, s), p(s) * g, 1e-12 * p(s) * g) << s;
    EXPECT_NEAR(t.rate(q, s), dp(s) * g, 1e-11 * std::fabs(dp(s) * g) + 1e-12) << s;
  }
  EXPECT_THROW(t.epsilon(q, 3.5), InputError);  // past the last sample
}

// The "table" model read from a file agrees with the cuboid model it was tabulated from, at the
// table's vertices (where it is the data): peak within 0.2 % (parabolic refinement on samples
// 40 per decade apart: the ln-peak curvature error ~ (Delta ln t)^2 / 24 ~ 1.4e-4), fall-off
// within 0.2 % (linear ln-interpolation and the closed-form tail), and its eps(t) equals the
// cuboid's at sample times to 1e-12; after the last sample it continues exp(-lambda t).
TEST(TablePatchSignal, AgreesWithTheCuboidItWasMadeFrom) {
  LoadingSpec spec = paper_spec();
  const TransferTable made = cuboid_table(spec);
  const std::string file = rq_test::temp_path("model.h5");
  save_transfer_table(made, file);
  const auto table = make_patch_signal("table:" + file, spec);
  const auto cuboid = make_patch_signal("cuboid", spec);
  EXPECT_EQ(table->model_name(), "table:" + file);
  EXPECT_NEAR(table->volume(), spec.body.ellipsoid_volume(), 1e-9 * spec.body.ellipsoid_volume());
  EXPECT_DOUBLE_EQ(table->damping_rate(), spec.diffusion.damping_rate());
  for (std::size_t i : {std::size_t{40}, std::size_t{200}, std::size_t{333}}) {
    const Vec3 y = made.sites[i];
    const SignalMetrics a = table->metrics(y), b = cuboid->metrics(y);
    EXPECT_NEAR(a.peak_value / b.peak_value, 1.0, 2e-3) << i;
    EXPECT_NEAR(a.fall_off_time / b.fall_off_time, 1.0, 2e-3) << i;
    const auto s = table->at(y), c = cuboid->at(y);
    for (std::size_t k : {std::size_t{50}, std::size_t{120}})
      EXPECT_NEAR(s->epsilon(made.times[k]), c->epsilon(made.times[k]), 1e-12 * c->epsilon(made.times[k]));
    const double T = made.times.back();
    EXPECT_NEAR(s->epsilon(2 * T) / s->epsilon(T), std::exp(-spec.diffusion.damping_rate() * T), 1e-12);
    EXPECT_NEAR(s->rate(2 * T), -spec.diffusion.damping_rate() * s->epsilon(2 * T), 1e-15);
  }
  std::filesystem::remove(file);
}

// A table made for another patch, diffusivity, damping rate or frame is an InputError naming
// the mismatch; so is a missing file or no file at all.
TEST(TablePatchSignal, MismatchedTableIsAnInputError) {
  LoadingSpec spec = paper_spec();
  TransferTable t = cuboid_table(spec, 6, 12);
  const std::string file = rq_test::temp_path("mismatch.h5");
  save_transfer_table(t, file);
  auto message = [&](const LoadingSpec& s, const std::string& name) -> std::string {
    try {
      make_patch_signal(name, s);
    } catch (const InputError& e) {
      EXPECT_EQ(e.parameter(), "loading");
      return e.what();
    }
    ADD_FAILURE() << "no error for " << name;
    return "";
  };
  EXPECT_NO_THROW(make_patch_signal("table:" + file, spec));
  LoadingSpec other = spec;
  other.patch = {267.5, 0.0, 0.0};
  EXPECT_NE(message(other, "table:" + file).find("patch"), std::string::npos);
  other = spec;
  other.diffusion.diffusivity = 1000.0;
  EXPECT_NE(message(other, "table:" + file).find("diffusivity"), std::string::npos);
  other = spec;
  other.diffusion.quality = 1000.0;
  EXPECT_NE(message(other, "table:" + file).find("damping"), std::string::npos);
  // a table in the cuboid frame [0, L] x [0, W] x [0, H] (not centred)
  for (Vec3& y : t.sites)
    for (int d = 0; d < 3; ++d) y[d] += 0.5 * spec.body.axes[d];
  t.patch = spec.patch;
  save_transfer_table(t, file);
  EXPECT_NE(message(spec, "table:" + file).find("span"), std::string::npos);
  std::filesystem::remove(file);
  EXPECT_THROW(make_patch_signal("table:" + file, spec), InputError);  // missing file
  EXPECT_NE(message(spec, "table").find("file"), std::string::npos);   // no file named
}

// The volume recorded with the table survives the file; a table without it loads as 0.
TEST(TransferTable, VolumeRoundTrip) {
  LoadingSpec spec = paper_spec();
  TransferTable t = cuboid_table(spec, 4, 8);
  t.volume = 1.25e7;
  const std::string file = rq_test::temp_path("volume.h5");
  save_transfer_table(t, file);
  EXPECT_EQ(load_transfer_table(file).volume, 1.25e7);
  std::filesystem::remove(file);
}

namespace {

// Adds the midpoint node of every edge of t's triangles (shared between the two triangles of an
// edge) and names them in edge_sites: at the straight edge's midpoint (curved = false) or
// pushed radially onto the ellipsoid x^2/a^2 + y^2/b^2 + z^2/c^2 = 1 (curved = true), as the
// P2 boundary nodes of a curved finite-element geometry lie on the surface.
void add_midpoints(TransferTable& t, bool curved) {
  const Vec3 s{267.5, 147.0, 104.5};
  std::map<std::pair<std::size_t, std::size_t>, std::size_t> site_of_edge;
  auto mid = [&](std::size_t a, std::size_t b) {
    const auto key = std::minmax(a, b);
    auto it = site_of_edge.find(key);
    if (it != site_of_edge.end()) return it->second;
    Vec3 m{0, 0, 0};
    for (int c = 0; c < 3; ++c) m[c] = 0.5 * (t.sites[a][c] + t.sites[b][c]);
    if (curved) {
      const double r = std::sqrt(std::pow(m[0] / s[0], 2) + std::pow(m[1] / s[1], 2) + std::pow(m[2] / s[2], 2));
      for (int c = 0; c < 3; ++c) m[c] /= r;
    }
    t.sites.push_back(m);
    return site_of_edge.emplace(key, t.sites.size() - 1).first->second;
  };
  for (const auto& tr : t.triangles) t.edge_sites.push_back({mid(tr[0], tr[1]), mid(tr[1], tr[2]), mid(tr[2], tr[0])});
}

// Data f(x) p(s): quadratic in position (a finite-element P2 field's kind), cubic in time.
double f_quadratic(const Vec3& x) {
  return 1.0 + 1e-3 * x[0] - 2e-3 * x[2] + 2e-5 * x[0] * x[1] - 3e-5 * x[2] * x[2] + 1e-5 * x[1] * x[1];
}
double p_cubic(double s) { return 1.0 + s + s * s - 0.1 * s * s * s; }
double dp_cubic(double s) { return 1.0 + 2 * s - 0.3 * s * s; }
void fill_quadratic_data(TransferTable& t) {
  t.times = {0.0, 0.5, 1.5, 3.0};
  t.values.clear();
  t.rates.clear();
  for (const Vec3& y : t.sites) {
    std::vector<double> v, r;
    for (double s : t.times) {
      v.push_back(p_cubic(s) * f_quadratic(y));
      r.push_back(dp_cubic(s) * f_quadratic(y));
    }
    t.values.push_back(v);
    t.rates.push_back(r);
  }
  t.reindex();
}

}  // namespace

// A quadratic table (edge_sites) on flat triangles reproduces data quadratic in position
// exactly (1e-12 relative), where the linear table on the same vertices is off by the
// curvature of the data (the check that the test can fail: > 1e-4 here).
TEST(TransferTable, QuadraticInterpolationIsExactForQuadraticData) {
  TransferTable lin;
  ellipsoid_surface(lin, 8, 16);
  TransferTable quad = lin;
  add_midpoints(quad, false);
  fill_quadratic_data(quad);
  fill_quadratic_data(lin);
  ASSERT_TRUE(quad.quadratic());
  ASSERT_FALSE(lin.quadratic());
  double worst_linear = 0.0;
  for (std::size_t k : {3u, 40u, 77u, 120u}) {
    const auto& tri = quad.triangles[k];
    Vec3 q{0, 0, 0};
    const double w[3] = {0.3, 0.5, 0.2};
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 3; ++c) q[c] += w[i] * quad.sites[tri[i]][c];
    const auto sp = quad.locate(q);
    EXPECT_LT(sp.distance, 1e-9);
    EXPECT_NEAR(distance(quad.point_of(sp), q), 0.0, 1e-9);
    for (double s : {0.0, 0.2, 1.1, 3.0}) {
      const double exact = p_cubic(s) * f_quadratic(q);
      EXPECT_NEAR(quad.epsilon(q, s), exact, 1e-12 * exact) << k << " " << s;
      EXPECT_NEAR(quad.rate(q, s), dp_cubic(s) * f_quadratic(q), 1e-11 * std::fabs(dp_cubic(s) * f_quadratic(q)));
      worst_linear = std::max(worst_linear, std::fabs(lin.epsilon(q, s) / exact - 1.0));
    }
  }
  std::printf("quadratic data on flat triangles: linear table off by up to %.2e\n", worst_linear);
  EXPECT_GT(worst_linear, 1e-4);
}

// On a curved (isoparametric) quadratic triangle the lookup inverts the quadratic map: a point
// x(l) of the curved triangle is found at its own reference coordinates l (to 1e-9) at distance
// 0, and the value there is sum N_i(l) f(x_i), the P2 field's own value; a point on the true
// ellipsoid is found within the quadratic surface's O(h^3 / R^2) distance of it, much closer
// than the flat facets' O(h^2 / R) sagitta.
TEST(TransferTable, QuadraticLookupInvertsTheCurvedTriangle) {
  TransferTable t;
  ellipsoid_surface(t, 8, 16);
  add_midpoints(t, true);
  fill_quadratic_data(t);
  const std::array<std::array<double, 3>, 3> refs{{{0.3, 0.5, 0.2}, {0.1, 0.1, 0.8}, {0.45, 0.1, 0.45}}};
  for (std::size_t k : {20u, 40u, 77u, 130u})
    for (const auto& l : refs) {
      const auto& tri = t.triangles[k];
      const auto& mid = t.edge_sites[k];
      const double n[6] = {l[0] * (2 * l[0] - 1), l[1] * (2 * l[1] - 1), l[2] * (2 * l[2] - 1),
                           4 * l[0] * l[1],       4 * l[1] * l[2],       4 * l[2] * l[0]};
      const std::size_t node[6] = {tri[0], tri[1], tri[2], mid[0], mid[1], mid[2]};
      Vec3 x{0, 0, 0};
      double value = 0.0;
      for (int i = 0; i < 6; ++i) {
        for (int c = 0; c < 3; ++c) x[c] += n[i] * t.sites[node[i]][c];
        value += n[i] * f_quadratic(t.sites[node[i]]);
      }
      const auto sp = t.locate(x);
      EXPECT_EQ(sp.triangle, k);
      EXPECT_LT(sp.distance, 1e-9);
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(sp.weights[i], l[i], 1e-9) << k;
      EXPECT_NEAR(t.epsilon(x, 1.5), p_cubic(1.5) * value, 1e-12 * p_cubic(1.5) * value);
    }
  // Points on the ellipsoid itself: the quadratic surface is far closer than the facets.
  TransferTable flat;
  ellipsoid_surface(flat, 8, 16);
  fill_quadratic_data(flat);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst_quadratic = 0.0, worst_flat = 0.0;
  for (int i = 0; i < 200; ++i) {
    Vec3 d{u(rng), u(rng), u(rng)};
    const double r = std::sqrt(std::pow(d[0] / 267.5, 2) + std::pow(d[1] / 147.0, 2) + std::pow(d[2] / 104.5, 2));
    for (double& c : d) c /= r;
    worst_quadratic = std::max(worst_quadratic, t.nearest(d).distance);
    worst_flat = std::max(worst_flat, flat.nearest(d).distance);
  }
  std::printf("points on the ellipsoid: farthest from the quadratic surface %.3f m, from the facets %.3f m\n",
              worst_quadratic, worst_flat);
  EXPECT_LT(worst_quadratic, 0.25 * worst_flat);
}
