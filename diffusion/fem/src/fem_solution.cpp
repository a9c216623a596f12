// Interpolation of finite-element time series and of the reciprocity table (no deal.II here).
#include <algorithm>
#include <cmath>
#include <limits>

#include "rubblequake/core/errors.h"
#include "rubblequake/diffusion/fem/fem_diffusion.h"

namespace rubblequake::diffusion::fem {
namespace {

// Cubic Hermite interpolation of (times, values, rates) at t: exact for cubics, and continuous
// with its first derivative at the samples.
double hermite(const std::vector<double>& times, const std::vector<double>& values,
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

}  // namespace

double FemSolution::epsilon_at(std::size_t receiver, double t) const {
  if (receiver >= epsilon.size()) throw InputError("receiver", "index out of range", "< number of receivers");
  return hermite(times, epsilon[receiver], epsilon_rate[receiver], t);
}

SignalMetrics FemSolution::metrics(std::size_t receiver, double fall_off_fraction) const {
  if (receiver >= epsilon.size()) throw InputError("receiver", "index out of range", "< number of receivers");
  return metrics_from_samples(times, epsilon[receiver], fall_off_fraction, damping_rate);
}

TransferTable::SurfacePoint TransferTable::nearest(const Vec3& p) const {
  if (triangles.empty()) throw RunError("transfer table has no surface triangles");
  SurfacePoint best;
  best.distance = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < triangles.size(); ++k) {
    const auto& tri = triangles[k];
    const auto w = closest_on_triangle(p, sites[tri[0]], sites[tri[1]], sites[tri[2]]);
    Vec3 q{0, 0, 0};
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 3; ++c) q[c] += w[i] * sites[tri[i]][c];
    const double d = distance(p, q);
    if (d < best.distance) {
      best.distance = d;
      best.triangle = k;
      best.weights = w;
    }
  }
  return best;
}

double TransferTable::epsilon(const Vec3& impact_site, double t) const {
  const SurfacePoint sp = nearest(impact_site);
  double e = 0.0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t s = triangles[sp.triangle][i];
    if (sp.weights[i] != 0.0) e += sp.weights[i] * hermite(times, values[s], rates[s], t);
  }
  return e;
}

std::vector<double> TransferTable::signal(const Vec3& impact_site) const {
  const SurfacePoint sp = nearest(impact_site);
  std::vector<double> out(times.size(), 0.0);
  for (int i = 0; i < 3; ++i) {
    const std::size_t s = triangles[sp.triangle][i];
    for (std::size_t k = 0; k < times.size(); ++k) out[k] += sp.weights[i] * values[s][k];
  }
  return out;
}

SignalMetrics TransferTable::metrics(const Vec3& impact_site, double fall_off_fraction) const {
  return metrics_from_samples(times, signal(impact_site), fall_off_fraction, damping_rate);
}

}  // namespace rubblequake::diffusion::fem
