// The paper's numbers that follow from eq. 2.4-2.6 and 2.10, recomputed: the impactor-size
// limits D_min and D_c under both energy normalisations, the source width they need, and
// the fall-off times.  Prints markdown tables for docs/paper-reproduction.md.
//
//   paper_numbers [--equal-volume]
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>

#include "rubblequake/core/constants.h"
#include "rubblequake/diffusion/metrics.h"
#include "rubblequake/diffusion/paper_cases.h"
#include "rubblequake/diffusion/shaking.h"

using namespace rubblequake;
using namespace rubblequake::diffusion;

namespace {
double bisect(const std::function<double(double)>& f, double lo, double hi) {
  // f increasing in x on [lo, hi] (geometric bisection)
  for (int i = 0; i < 200; ++i) {
    const double mid = std::sqrt(lo * hi);
    (f(mid) > 0 ? hi : lo) = mid;
  }
  return std::sqrt(lo * hi);
}
}  // namespace

int main(int argc, char** argv) {
  const bool equal_volume = argc > 1 && !std::strcmp(argv[1], "--equal-volume");
  const Body body;
  const Cuboid box = cuboid_for(body, equal_volume ? CuboidChoice::EqualVolume : CuboidChoice::BoundingBox);
  const SeismicProperties props;
  const DiffusionParameters dp;
  ShakingModel model;
  model.volume = box.volume();
  model.surface_density = body.bulk_density;
  model.surface_gravity = body.surface_gravity;
  model.frequency = dp.frequency;
  const Vec3 X = patch_point(box, 2), far{0.0, 0.0, 0.0};
  Impactor imp;

  auto gamma_at = [&](double D, const Vec3& src, const Vec3& rec, double sigma, double N) {
    DiffusionParameters p = dp;
    p.source_width = sigma;
    Impactor i = imp;
    i.diameter = D;
    ShakingModel m = model;
    m.normalisation_factor = N;
    const SignalMetrics met = compute_metrics(CuboidSignal(box, p, src, rec));
    return shaking_from_peak(met.peak_value, i.seismic_energy(props.efficiency), m).gamma;
  };

  std::printf("# rubblequake: the paper's impactor-size limits recomputed\n\n");
  std::printf("Cuboid %s: %.1f x %.1f x %.1f m (V = %.4g m^3); K = %g m^2/s, f = %g Hz, Q = %g; eta = %g,"
              " v_i = %g m/s, impactor density %g kg/m^3; rho_a = %g kg/m^3, g = %g m/s^2.\n\n",
              equal_volume ? "equal-volume" : "bounding-box", box.length, box.width, box.height, box.volume(),
              dp.diffusivity, dp.frequency, dp.quality, props.efficiency, imp.velocity, imp.density,
              model.surface_density, model.surface_gravity);

  // D_min: Gamma = 1 at the farthest point (sec:limits).
  const double g_far = gamma_at(0.015, X, far, 0.0, 1.0);
  const double d_global = 0.015 * std::pow(1.0 / g_far, 2.0 / 3.0);
  const double N = paper_implied_factor(box, dp, props, imp, model);
  std::printf("## D_min (Gamma = 1 at the point farthest from an impact at X)\n\n");
  std::printf("| quantity | paper | conserving | paper-implied (N = %.4g) |\n|---|---|---|---|\n", N);
  std::printf("| Gamma at the farthest point, D = 0.015 m | 1 | %.3g | %.3g |\n", g_far, g_far * std::sqrt(N));
  std::printf("| D_min (m) | 0.015 | %.3g | 0.015 (by construction) |\n\n", d_global);

  // D_c: Gamma = 100 at the impact point; needs a finite source width sigma.
  std::printf("## D_c (Gamma = 100 at the point of impact, D = 0.1 m) and the source width\n\n");
  std::printf("| sigma (m) | Gamma at impact point, conserving | Gamma, paper-implied |\n|---|---|---|\n");
  for (double s : {0.05, 0.1, 0.3, 0.6, 1.0, 3.0, 10.0, 30.0, 100.0})
    std::printf("| %g | %.4g | %.4g |\n", s, gamma_at(0.1, X, X, s, 1.0), gamma_at(0.1, X, X, s, N));
  const double s_cons = bisect([&](double s) { return 100.0 - gamma_at(0.1, X, X, s, 1.0); }, 1e-3, 1e3);
  const double s_paper = bisect([&](double s) { return 100.0 - gamma_at(0.1, X, X, s, N); }, 1e-3, 1e3);
  std::printf("\nsigma for Gamma = 100 at the impact point of D_c = 0.1 m: conserving %.4g m (%.3g impactor "
              "diameters), paper-implied %.4g m.\n\n", s_cons, s_cons / 0.1, s_paper);

  // Fall-off times (eq. 3.16) against distance, receiver X, impacts along +x on the same face.
  std::printf("## Fall-off time (eq. 3.16, 1e-4 of the peak) against distance from X\n\n");
  std::printf("| distance (m) | peak eps | peak time (s) | fall-off (s) | integral (s) |\n|---|---|---|---|---|\n");
  for (double d : {10.0, 25.0, 50.0, 100.0, 150.0, 200.0, 250.0}) {
    const SignalMetrics m = compute_metrics(CuboidSignal(box, dp, {X[0] + d, X[1], X[2]}, X));
    std::printf("| %g | %.4g | %.4g | %.4g | %.4g |\n", d, m.peak_value, m.peak_time, m.fall_off_time, m.integral);
  }
  const SignalMetrics mf = compute_metrics(CuboidSignal(box, dp, far, X));
  std::printf("| farthest corner (%.0f m) | %.4g | %.4g | %.4g | %.4g |\n\n", distance(far, X), mf.peak_value,
              mf.peak_time, mf.fall_off_time, mf.integral);

  // fig:ehistory: share of the impact-point peak that reaches X at 28 m and 313 m.
  std::printf("## eps_p at X relative to eps_p at the impact point (fig:ehistory: 94.87 %% at 28 m, 50.55 %% at 313 m)\n\n");
  std::printf("| sigma (m) | 28 m | 313 m (corner direction) |\n|---|---|---|\n");
  const Vec3 d313{X[0] + 267.5, X[1] - 147.0, X[2] + 0.0};
  for (double s : {0.6, 5.0, 50.0}) {
    DiffusionParameters p = dp;
    p.source_width = s;
    const Vec3 s28{X[0] + 28.0, X[1], X[2]};
    const double at_x28 = compute_metrics(CuboidSignal(box, p, s28, X)).peak_value;
    const double at_src28 = compute_metrics(CuboidSignal(box, p, s28, s28)).peak_value;
    const Vec3 s313{std::min(box.length, d313[0]), d313[1], d313[2]};
    const double at_x313 = compute_metrics(CuboidSignal(box, p, s313, X)).peak_value;
    const double at_src313 = compute_metrics(CuboidSignal(box, p, s313, s313)).peak_value;
    std::printf("| %g | %.3g %% | %.3g %% (%.0f m) |\n", s, 100 * at_x28 / at_src28, 100 * at_x313 / at_src313,
                distance(s313, X));
  }
  std::printf("\n");
  return 0;
}
