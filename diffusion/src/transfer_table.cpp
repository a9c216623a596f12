// Lookup and interpolation of the reciprocity transfer table (no deal.II, no HDF5 here).
#include "rubblequake/diffusion/transfer_table.h"

#include <nanoflann.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "rubblequake/core/errors.h"

namespace rubblequake::diffusion {

double hermite_interpolate(const std::vector<double>& times, const std::vector<double>& values,
                           const std::vector<double>& rates, double t) {
  if (times.empty()) throw RunError("empty time series");
  if (!(t >= 0.0) || t > times.back() * (1 + 1e-12))
    throw InputError("time", "got " + format_number(t) + " s", "[0, " + format_number(times.back()) + "] s");
  const auto it = std::upper_bound(times.begin(), times.end(), t);
  const std::size_t k = it == times.begin() ? 0 : static_cast<std::size_t>(it - times.begin()) - 1;
  if (k + 1 >= times.size()) return values.back();
  const double t0 = times[k], h = times[k + 1] - t0, u = (t - t0) / h;
  const double h00 = (1 + 2 * u) * (1 - u) * (1 - u), h10 = u * (1 - u) * (1 - u);
  const double h01 = u * u * (3 - 2 * u), h11 = u * u * (u - 1);
  return h00 * values[k] + h10 * h * rates[k] + h01 * values[k + 1] + h11 * h * rates[k + 1];
}

double hermite_derivative(const std::vector<double>& times, const std::vector<double>& values,
                          const std::vector<double>& rates, double t) {
  if (times.empty()) throw RunError("empty time series");
  if (!(t >= 0.0) || t > times.back() * (1 + 1e-12))
    throw InputError("time", "got " + format_number(t) + " s", "[0, " + format_number(times.back()) + "] s");
  const auto it = std::upper_bound(times.begin(), times.end(), t);
  const std::size_t k = it == times.begin() ? 0 : static_cast<std::size_t>(it - times.begin()) - 1;
  if (k + 1 >= times.size()) return rates.back();
  const double t0 = times[k], h = times[k + 1] - t0, u = (t - t0) / h;
  const double d00 = 6 * u * (u - 1), d10 = (1 - u) * (1 - 3 * u);
  const double d01 = -d00, d11 = u * (3 * u - 2);
  return (d00 * values[k] + d01 * values[k + 1]) / h + d10 * rates[k] + d11 * rates[k + 1];
}

namespace {

using V3 = std::array<double, 3>;
V3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Closest point of triangle (a, b, c) to p, as barycentric weights (Voronoi-region method).
std::array<double, 3> closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const V3 ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const V3 bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const V3 cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {1 - v - w, v, w};
}

void check_geometry(const TransferTable& t) {
  if (t.triangles.empty()) throw RunError("transfer table has no surface triangles");
  for (const auto& tr : t.triangles)
    for (std::size_t v : tr)
      if (v >= t.sites.size()) throw RunError("transfer table: a triangle names a site that does not exist");
  if (!t.edge_sites.empty() && t.edge_sites.size() != t.triangles.size())
    throw RunError("transfer table: edge_sites does not have one entry per triangle");
  for (const auto& tr : t.edge_sites)
    for (std::size_t v : tr)
      if (v >= t.sites.size()) throw RunError("transfer table: an edge midpoint names a site that does not exist");
}

// The six quadratic (P2) shape functions of the triangle at barycentric (l0, l1, l2), in the
// node order v0 v1 v2 m01 m12 m20, and their derivatives along a = l1 and b = l2 (l0 = 1 - a - b).
struct P2Shape {
  std::array<double, 6> n{}, da{}, db{};
  explicit P2Shape(const std::array<double, 3>& l) {
    const double l0 = l[0], l1 = l[1], l2 = l[2];
    n = {l0 * (2 * l0 - 1), l1 * (2 * l1 - 1), l2 * (2 * l2 - 1), 4 * l0 * l1, 4 * l1 * l2, 4 * l2 * l0};
    da = {-(4 * l0 - 1), 4 * l1 - 1, 0.0, 4 * (l0 - l1), 4 * l2, -4 * l2};
    db = {-(4 * l0 - 1), 0.0, 4 * l2 - 1, -4 * l1, 4 * l1, 4 * (l0 - l2)};
  }
};

// (a, b) clamped onto the reference triangle a, b >= 0, a + b <= 1.
void clamp_to_triangle(double& a, double& b) {
  a = std::max(a, 0.0);
  b = std::max(b, 0.0);
  const double s = a + b;
  if (s > 1.0) {
    a /= s;
    b /= s;
  }
}

}  // namespace

namespace detail {

struct SurfaceIndex {
  // The geometry, copied: the index stays valid for every copy of the table.
  std::vector<Vec3> vertices;
  std::vector<std::array<std::size_t, 3>> triangles;
  std::vector<std::array<std::size_t, 3>> edge_sites;  // empty: linear table
  std::vector<Vec3> centroids;
  double max_radius = 0.0;  // largest centroid-to-vertex distance of any triangle, m
  double longest_edge = 0.0;

  // nanoflann dataset adaptor over the centroids.
  std::size_t kdtree_get_point_count() const { return centroids.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return centroids[i][d]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }

  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, SurfaceIndex>, SurfaceIndex, 3,
                                                   std::size_t>;
  std::unique_ptr<Tree> tree;

  SurfaceIndex(const std::vector<Vec3>& v, const std::vector<std::array<std::size_t, 3>>& t,
               const std::vector<std::array<std::size_t, 3>>& e)
      : vertices(v), triangles(t), edge_sites(e) {
    centroids.reserve(t.size());
    for (const auto& tr : t) {
      Vec3 c{0, 0, 0};
      for (std::size_t i : tr)
        for (int d = 0; d < 3; ++d) c[d] += v[i][d] / 3.0;
      centroids.push_back(c);
      for (int i = 0; i < 3; ++i) {
        max_radius = std::max(max_radius, distance(c, v[tr[i]]));
        longest_edge = std::max(longest_edge, distance(v[tr[i]], v[tr[(i + 1) % 3]]));
      }
    }
    tree = std::make_unique<Tree>(3, *this, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    tree->buildIndex();
  }
  SurfaceIndex(const SurfaceIndex&) = delete;
  SurfaceIndex& operator=(const SurfaceIndex&) = delete;

  TransferTable::SurfacePoint exact(const Vec3& p, std::size_t k) const {
    const auto& tri = triangles[k];
    TransferTable::SurfacePoint sp;
    sp.triangle = k;
    sp.weights = closest_on_triangle(p, vertices[tri[0]], vertices[tri[1]], vertices[tri[2]]);
    Vec3 q{0, 0, 0};
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 3; ++c) q[c] += sp.weights[i] * vertices[tri[i]][c];
    sp.distance = distance(p, q);
    if (!edge_sites.empty()) refine_on_quadratic(p, sp);
    return sp;
  }

  // The image of (l0, l1, l2) on the quadratic triangle k.
  Vec3 quadratic_point(std::size_t k, const P2Shape& s) const {
    const auto &tri = triangles[k], &mid = edge_sites[k];
    const std::array<std::size_t, 6> node{tri[0], tri[1], tri[2], mid[0], mid[1], mid[2]};
    Vec3 x{0, 0, 0};
    for (int i = 0; i < 6; ++i)
      for (int c = 0; c < 3; ++c) x[c] += s.n[i] * vertices[node[i]][c];
    return x;
  }

  // Gauss-Newton on min |p - x(a, b)|^2 over the quadratic triangle, from the flat triangle's
  // barycentric coordinates (a few iterations: x is within O(h^2 / R) of the flat triangle).
  void refine_on_quadratic(const Vec3& p, TransferTable::SurfacePoint& sp) const {
    const auto &tri = triangles[sp.triangle], &mid = edge_sites[sp.triangle];
    const std::array<std::size_t, 6> node{tri[0], tri[1], tri[2], mid[0], mid[1], mid[2]};
    double a = sp.weights[1], b = sp.weights[2];
    for (int it = 0; it < 12; ++it) {
      const P2Shape s({1 - a - b, a, b});
      Vec3 x{0, 0, 0}, xa{0, 0, 0}, xb{0, 0, 0};
      for (int i = 0; i < 6; ++i)
        for (int c = 0; c < 3; ++c) {
          x[c] += s.n[i] * vertices[node[i]][c];
          xa[c] += s.da[i] * vertices[node[i]][c];
          xb[c] += s.db[i] * vertices[node[i]][c];
        }
      const V3 r = sub(p, x), ja{xa[0], xa[1], xa[2]}, jb{xb[0], xb[1], xb[2]};
      const double m00 = dot(ja, ja), m01 = dot(ja, jb), m11 = dot(jb, jb);
      const double g0 = dot(ja, r), g1 = dot(jb, r), det = m00 * m11 - m01 * m01;
      if (!(det > 0)) break;
      const double da = (m11 * g0 - m01 * g1) / det, db = (m00 * g1 - m01 * g0) / det;
      const double a0 = a, b0 = b;
      a += da;
      b += db;
      clamp_to_triangle(a, b);
      if (std::fabs(a - a0) + std::fabs(b - b0) < 1e-13) break;
    }
    sp.weights = {1 - a - b, a, b};
    sp.distance = distance(p, quadratic_point(sp.triangle, P2Shape(sp.weights)));
  }

  TransferTable::SurfacePoint nearest(const Vec3& p) const {
    // Upper bound from the few nearest centroids.
    const std::size_t k = std::min<std::size_t>(8, centroids.size());
    std::array<std::size_t, 8> idx{};
    std::array<double, 8> d2{};
    const std::size_t found = tree->knnSearch(p.data(), k, idx.data(), d2.data());
    TransferTable::SurfacePoint best;
    best.distance = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < found; ++i) {
      const auto sp = exact(p, idx[i]);
      if (sp.distance < best.distance || (sp.distance == best.distance && sp.triangle < best.triangle)) best = sp;
    }
    // Any triangle closer than best has |p - centroid| <= best + max_radius.
    const double r = best.distance + max_radius;
    const double r2 = r * r * (1.0 + 1e-12) + 1e-300;
    std::vector<std::pair<std::size_t, double>> matches;
    tree->radiusSearch(p.data(), r2, matches, nanoflann::SearchParams(32, 0.0f, false));
    for (const auto& m : matches) {
      const auto sp = exact(p, m.first);
      if (sp.distance < best.distance || (sp.distance == best.distance && sp.triangle < best.triangle)) best = sp;
    }
    return best;
  }
};

}  // namespace detail

std::shared_ptr<const detail::SurfaceIndex> TransferTable::index() const {
  auto idx = std::atomic_load(&index_cache);
  if (idx && idx->vertices.size() == sites.size() && idx->triangles.size() == triangles.size() &&
      idx->edge_sites.size() == edge_sites.size())
    return idx;
  check_geometry(*this);
  std::shared_ptr<const detail::SurfaceIndex> made = std::make_shared<detail::SurfaceIndex>(sites, triangles, edge_sites);
  std::atomic_store(&index_cache, made);
  return made;
}

void TransferTable::reindex() const { std::atomic_store(&index_cache, std::shared_ptr<const detail::SurfaceIndex>()); }

TransferTable::SurfacePoint TransferTable::nearest(const Vec3& p) const { return index()->nearest(p); }

TransferTable::SurfacePoint TransferTable::nearest_by_scan(const Vec3& p) const {
  check_geometry(*this);
  SurfacePoint best;
  best.distance = std::numeric_limits<double>::infinity();
  const auto idx = index();
  for (std::size_t k = 0; k < triangles.size(); ++k) {
    const auto sp = idx->exact(p, k);
    if (sp.distance < best.distance) best = sp;
  }
  return best;
}

double TransferTable::surface_tolerance() const { return 0.25 * index()->longest_edge; }

TransferTable::SurfacePoint TransferTable::locate(const Vec3& site) const {
  const SurfacePoint sp = nearest(site);
  const double tol = surface_tolerance();
  if (!(sp.distance <= tol))
    throw InputError("impact site",
                     "(" + format_number(site[0]) + ", " + format_number(site[1]) + ", " + format_number(site[2]) +
                         ") m is " + format_number(sp.distance) + " m from the table's surface",
                     "a point within " + format_number(tol) +
                         " m (a quarter of the longest surface edge) of the surface, body frame");
  return sp;
}

std::size_t TransferTable::interpolation_nodes(const SurfacePoint& sp, std::array<std::size_t, 6>& node,
                                               std::array<double, 6>& w) const {
  const auto& tri = triangles[sp.triangle];
  if (edge_sites.empty()) {
    for (int i = 0; i < 3; ++i) {
      node[i] = tri[i];
      w[i] = sp.weights[i];
    }
    return 3;
  }
  const auto& mid = edge_sites[sp.triangle];
  const P2Shape s(sp.weights);
  for (int i = 0; i < 3; ++i) {
    node[i] = tri[i];
    node[3 + i] = mid[i];
  }
  w = s.n;
  return 6;
}

namespace {
// sum_i w_i f(site_i) over the interpolation nodes of `sp`.
template <class F>
double interpolate(const TransferTable& t, const TransferTable::SurfacePoint& sp, F&& f) {
  std::array<std::size_t, 6> node{};
  std::array<double, 6> w{};
  const std::size_t n = t.interpolation_nodes(sp, node, w);
  double e = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    if (w[i] != 0.0) e += w[i] * f(node[i]);
  return e;
}
}  // namespace

double TransferTable::epsilon_at(const SurfacePoint& sp, double t) const {
  return interpolate(*this, sp, [&](std::size_t s) { return hermite_interpolate(times, values[s], rates[s], t); });
}

double TransferTable::rate_at(const SurfacePoint& sp, double t) const {
  return interpolate(*this, sp, [&](std::size_t s) { return hermite_derivative(times, values[s], rates[s], t); });
}

Vec3 TransferTable::point_of(const SurfacePoint& sp) const {
  std::array<std::size_t, 6> node{};
  std::array<double, 6> w{};
  const std::size_t n = interpolation_nodes(sp, node, w);
  Vec3 x{0, 0, 0};
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) x[c] += w[i] * sites[node[i]][c];
  return x;
}

double TransferTable::sample_at(const SurfacePoint& sp, std::size_t k) const {
  return interpolate(*this, sp, [&](std::size_t s) { return values[s][k]; });
}

std::vector<double> TransferTable::signal_at(const SurfacePoint& sp) const {
  std::array<std::size_t, 6> node{};
  std::array<double, 6> w{};
  const std::size_t n = interpolation_nodes(sp, node, w);
  std::vector<double> out(times.size(), 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < times.size(); ++k) out[k] += w[i] * values[node[i]][k];
  return out;
}

double TransferTable::epsilon(const Vec3& impact_site, double t) const { return epsilon_at(locate(impact_site), t); }
double TransferTable::rate(const Vec3& impact_site, double t) const { return rate_at(locate(impact_site), t); }
std::vector<double> TransferTable::signal(const Vec3& impact_site) const { return signal_at(locate(impact_site)); }

SignalMetrics TransferTable::metrics(const Vec3& impact_site, double fall_off_fraction) const {
  return metrics_from_samples(times, signal(impact_site), fall_off_fraction, damping_rate);
}

}  // namespace rubblequake::diffusion
