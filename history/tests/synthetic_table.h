#pragma once
// A transfer table of patch X on the Itokawa-sized ellipsoid built from the closed-form cuboid
// signal instead of a finite-element solve (a test and benchmark fixture): sites on a
// latitude-longitude triangulation of the true ellipsoid, eps(t) at X for an impact at each site
// from eq. 2.4 (site and X mapped by ellipsoid_to_cuboid), sampled at t = 0 and 1e-3 s * 1.2^k up
// to ~2,000 s (the plateau; the table model continues it by e^{-lambda t}).  An odd number of
// rings keeps X1, X2 (on the equator) off the vertices.  A table model
// reading it must then reproduce the cuboid model up to the interpolation error.
#include <cmath>
#include <string>

#include "rubblequake/diffusion/cuboid_signal.h"
#include "rubblequake/diffusion/paper_cases.h"
#include "rubblequake/diffusion/transfer_table.h"

namespace rq_test {

inline rubblequake::diffusion::TransferTable synthetic_table(const rubblequake::Vec3& patch, int rings = 25,
                                                             const rubblequake::diffusion::DiffusionParameters& dp = {}) {
  using namespace rubblequake;
  using namespace rubblequake::diffusion;
  const Body body;  // 535 x 294 x 209 m
  const Cuboid box = cuboid_for(body, CuboidChoice::BoundingBox);
  const double a = 0.5 * body.axes[0], b = 0.5 * body.axes[1], c = 0.5 * body.axes[2];
  const double pi = 3.14159265358979323846;
  TransferTable t;
  t.patch = patch;
  t.source_width = 0.0;
  t.diffusivity = dp.diffusivity;
  t.damping_rate = dp.damping_rate();
  t.volume = box.volume();
  t.times.push_back(0.0);
  for (double s = 1e-3; s < 2000.0; s *= 1.2) t.times.push_back(s);
  const int n = rings, m = 2 * rings;
  t.sites.push_back({0, 0, c});
  for (int i = 1; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double th = pi * i / n, ph = 2 * pi * j / m;
      t.sites.push_back({a * std::sin(th) * std::cos(ph), b * std::sin(th) * std::sin(ph), c * std::cos(th)});
    }
  t.sites.push_back({0, 0, -c});
  auto idx = [&](int i, int j) { return static_cast<std::size_t>(1 + (i - 1) * m + (j % m)); };
  for (int j = 0; j < m; ++j) t.triangles.push_back({0, idx(1, j), idx(1, j + 1)});
  for (int i = 1; i < n - 1; ++i)
    for (int j = 0; j < m; ++j) {
      t.triangles.push_back({idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)});
      t.triangles.push_back({idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)});
    }
  const std::size_t south = t.sites.size() - 1;
  for (int j = 0; j < m; ++j) t.triangles.push_back({idx(n - 1, j + 1), idx(n - 1, j), south});
  const Vec3 x = ellipsoid_to_cuboid(patch, body.axes, box);
  for (const Vec3& s : t.sites) {
    const CuboidSignal sig(box, dp, ellipsoid_to_cuboid(s, body.axes, box), x);
    std::vector<double> v(t.times.size(), 0.0), r(t.times.size(), 0.0);
    for (std::size_t k = 1; k < t.times.size(); ++k) {
      double le, rt;
      sig.log_value_and_rate(t.times[k], le, rt);
      v[k] = std::exp(le);
      r[k] = v[k] * rt;
    }
    t.values.push_back(v);
    t.rates.push_back(r);
  }
  return t;
}

}  // namespace rq_test
