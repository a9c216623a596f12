// A research code using only the installed closed-form signal.  It checks the peak of an impact
// 50 m away on a face against the half-space value 2 V (4 pi K t)^{-3/2} e^{-3/2} at
// t = r^2/(6K) (walls >= 104 m away change it by < 1e-9) and exits 0 on agreement.
#include <cmath>
#include <cstdio>

#include <rubblequake/diffusion/metrics.h>

int main() {
  using namespace rubblequake::diffusion;
  const Cuboid box{535.0, 294.0, 209.0};
  DiffusionParameters p;
  p.quality = INFINITY;
  const SignalMetrics m = compute_metrics(CuboidSignal(box, p, {317.5, 294.0, 104.5}, {267.5, 294.0, 104.5}));
  const double tp = 2500.0 / (6.0 * p.diffusivity);
  const double vp = 2.0 * box.volume() * std::pow(4.0 * M_PI * p.diffusivity * tp, -1.5) * std::exp(-1.5);
  std::printf("peak %.12g at %.12g s (half-space: %.12g at %.12g s)\n", m.peak_value, m.peak_time, vp, tp);
  return std::fabs(m.peak_value / vp - 1.0) < 1e-9 && std::fabs(m.peak_time / tp - 1.0) < 1e-6 ? 0 : 1;
}
