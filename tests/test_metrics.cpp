// Signal metrics: the peak is a true maximum, the fall-off obeys its definition (eq. 3.16),
// and the integral agrees with an independent quadrature.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "rubblequake/core/errors.h"
#include "rubblequake/diffusion/metrics.h"

using namespace rubblequake;
using namespace rubblequake::diffusion;

namespace {
const Cuboid box{535.0, 294.0, 209.0};
const Vec3 X2{267.5, 294.0, 104.5};

// Independent reference: composite Simpson in u = ln t on a fine grid (4000 intervals per
// decade), plus the closed-form tail beyond the last point.
double simpson_log(const CuboidSignal& s, double t0, double t1) {
  const int n = 2 * static_cast<int>(2000 * std::log10(t1 / t0));
  const double a = std::log(t0), b = std::log(t1), h = (b - a) / n;
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double u = a + i * h, t = std::exp(u);
    sum += ((i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0)) * s(t) * t;
  }
  return sum * h / 3.0;
}
}  // namespace

TEST(SignalMetrics, PeakIsATrueMaximum) {
  for (double d : {25.0, 50.0, 120.0, 250.0}) {
    const CuboidSignal s(box, DiffusionParameters{}, {X2[0] + d, X2[1], X2[2]}, X2);
    const SignalMetrics m = compute_metrics(s);
    double f, rate;
    s.log_value_and_rate(m.peak_time, f, rate);
    EXPECT_NEAR(rate * m.peak_time, 0.0, 1e-9) << "d=" << d;  // d ln eps / d ln t = 0
    EXPECT_NEAR(std::exp(f), m.peak_value, 1e-14 * m.peak_value);
    for (double r : {0.999, 1.001, 0.9, 1.1, 0.5, 2.0}) EXPECT_LT(s(m.peak_time * r), m.peak_value) << "d=" << d;
    // A dense scan (200 points per decade over 1e-4..1e4 s) finds nothing higher.
    for (double lt = -4; lt <= 4; lt += 0.005) EXPECT_LE(s(std::pow(10.0, lt)), m.peak_value * (1 + 1e-15));
  }
}

// Far from the walls the peak of the free-space Green's function is at r^2/(6K) with value
// V (4 pi K t)^{-3/2} e^{-3/2}; on a face the half-space doubles the value.  In the paper's
// cuboid, a receiver 50 m from an impact on the face y = W: walls >= 104 m away shift the
// peak time by < 1e-9 (images ~ exp(-27) at t = 0.2 s, see test_cuboid_signal).
TEST(SignalMetrics, PeakOfTheHalfSpaceSolution) {
  DiffusionParameters p;
  p.quality = std::numeric_limits<double>::infinity();
  const CuboidSignal s(box, p, {X2[0] + 50.0, X2[1], X2[2]}, X2);
  const SignalMetrics m = compute_metrics(s);
  const double K = p.diffusivity, tp = 2500.0 / (6.0 * K);
  EXPECT_NEAR(m.peak_time, tp, 1e-6 * tp);
  const double vp = 2.0 * box.volume() * std::pow(4.0 * M_PI * K * tp, -1.5) * std::exp(-1.5);
  EXPECT_NEAR(m.peak_value, vp, 1e-9 * vp);
}

TEST(SignalMetrics, FallOffObeysItsDefinition) {
  for (double d : {25.0, 50.0, 250.0}) {
    for (double frac : {1e-4, 1e-2}) {
      const CuboidSignal s(box, DiffusionParameters{}, {X2[0] + d, X2[1], X2[2]}, X2);
      MetricOptions o;
      o.fall_off_fraction = frac;
      const SignalMetrics m = compute_metrics(s, o);
      EXPECT_NEAR(s(m.fall_off_time), frac * m.peak_value, 1e-9 * frac * m.peak_value);
      // before t_f the signal is above the threshold (it is the *first* crossing)
      for (int i = 1; i < 400; ++i) {
        const double t = m.peak_time * std::pow(m.fall_off_time / m.peak_time, i / 400.0);
        EXPECT_GT(s(t), frac * m.peak_value) << "t=" << t;
      }
    }
  }
}

// With Q = 1500 a receiver 50 m away peaks at eps_p ~ 39 >> 1e4 * eps_mean is false, so the
// signal falls to 1e-4 of its peak only by damping on the uniform plateau, where eps =
// exp(-2 pi f t / Q) exactly: t_f = ln(1 / (1e-4 eps_p)) / lambda.
TEST(SignalMetrics, FallOffOnThePlateauIsSetByTheDamping) {
  const DiffusionParameters p;
  const CuboidSignal s(box, p, {X2[0] + 50.0, X2[1], X2[2]}, X2);
  const SignalMetrics m = compute_metrics(s);
  EXPECT_NEAR(m.fall_off_time, std::log(1.0 / (1e-4 * m.peak_value)) / p.damping_rate(), 1e-9 * m.fall_off_time);
}

// Fall-off in the diffusive decay: with strong damping and a near receiver the signal drops by
// 1e4 before the box equilibrates; the integral is then all numerical.
TEST(SignalMetrics, IntegralAgreesWithIndependentQuadrature) {
  for (double Q : {1500.0, 0.5}) {
    DiffusionParameters p;
    p.quality = Q;
    for (double d : {10.0, 50.0, 200.0}) {
      const CuboidSignal s(box, p, {X2[0] + d, X2[1], X2[2]}, X2);
      const SignalMetrics m = compute_metrics(s);
      const double t0 = 0.01 * d * d / (6.0 * p.diffusivity);
      const double t_eq = s.equilibration_time();
      double ref;
      if (m.fall_off_time <= t_eq) {
        ref = simpson_log(s, t0, m.fall_off_time);
      } else {
        const double lam = p.damping_rate();
        ref = simpson_log(s, t0, t_eq) + (std::exp(-lam * t_eq) - std::exp(-lam * m.fall_off_time)) / lam;
      }
      // Simpson with h = 1.2e-4 in ln t has relative error ~1e-12; the 10-point Gauss rule on
      // half-decade panels is good to ~1e-9 for these profiles: tolerance 1e-8.
      EXPECT_NEAR(m.integral, ref, 1e-8 * ref) << "Q=" << Q << " d=" << d;
    }
  }
}

TEST(SignalMetrics, UndampedSignalNeverFallsOff) {
  DiffusionParameters p;
  p.quality = std::numeric_limits<double>::infinity();
  const SignalMetrics near = compute_metrics(CuboidSignal(box, p, {X2[0] + 50.0, X2[1], X2[2]}, X2));
  EXPECT_TRUE(std::isfinite(near.peak_time));
  EXPECT_TRUE(std::isinf(near.fall_off_time));
  EXPECT_TRUE(std::isinf(near.integral));
  // From the far corner eps rises monotonically to the mean 1: the supremum is at t -> inf.
  const SignalMetrics far = compute_metrics(CuboidSignal(box, p, {0.0, 0.0, 0.0}, {535.0, 294.0, 209.0}));
  EXPECT_TRUE(std::isinf(far.peak_time));
  EXPECT_NEAR(far.peak_value, 1.0, 1e-12);
}

// A receiver at the centre of a Gaussian source sees the energy only leave: the peak is at
// t = 0 with the value V (2 pi sigma^2)^{-3/2} x 2 (half-space: the source sits on a face).
TEST(SignalMetrics, ReceiverInsideTheSourcePeaksAtTimeZero) {
  DiffusionParameters p;
  p.source_width = 2.0;
  const SignalMetrics m = compute_metrics(CuboidSignal(box, p, X2, X2));
  EXPECT_EQ(m.peak_time, 0.0);
  const double expect = 2.0 * box.volume() * std::pow(2.0 * M_PI * 4.0, -1.5);
  EXPECT_NEAR(m.peak_value, expect, 1e-10 * expect);
}

// The tabulated-signal metrics (used for finite-element time series) agree with the closed
// form when given a dense sampling: 100 samples per decade resolve the peak to ~1e-4.
TEST(SignalMetrics, TabulatedMetricsAgreeWithClosedForm) {
  const CuboidSignal s(box, DiffusionParameters{}, {X2[0] + 50.0, X2[1], X2[2]}, X2);
  const SignalMetrics m = compute_metrics(s);
  std::vector<double> t, v;
  for (double lt = -3; lt <= 5.5; lt += 0.01) {
    t.push_back(std::pow(10.0, lt));
    v.push_back(s(t.back()));
  }
  const SignalMetrics mt = metrics_from_samples(t, v);
  EXPECT_NEAR(mt.peak_value, m.peak_value, 1e-4 * m.peak_value);
  EXPECT_NEAR(mt.peak_time, m.peak_time, 1e-2 * m.peak_time);
  EXPECT_NEAR(mt.fall_off_time, m.fall_off_time, 1e-3 * m.fall_off_time);
  EXPECT_NEAR(mt.integral, m.integral, 1e-3 * m.integral);
}

TEST(SignalMetrics, RejectsBadOptions) {
  const CuboidSignal s(box, DiffusionParameters{}, {X2[0] + 50.0, X2[1], X2[2]}, X2);
  MetricOptions o;
  o.fall_off_fraction = 1.5;
  EXPECT_THROW(compute_metrics(s, o), InputError);
  EXPECT_THROW(metrics_from_samples({1, 2}, {1, 2}), InputError);
  EXPECT_THROW(metrics_from_samples({1, 3, 2}, {1, 2, 3}), InputError);
}

// A finite-element series ends on the plateau (here at 1000 s, after equilibration at ~540 s);
// with the damping rate the tabulated metrics continue it as exp(-lambda t) and recover the
// closed-form fall-off and integral (the samples carry ~1e-4 interpolation error).
TEST(SignalMetrics, TabulatedMetricsExtendTheEquilibratedTail) {
  const DiffusionParameters p;
  const CuboidSignal s(box, p, {X2[0] + 50.0, X2[1], X2[2]}, X2);
  const SignalMetrics m = compute_metrics(s);
  std::vector<double> t, v;
  for (double lt = -3; lt <= 3.0 + 1e-9; lt += 0.01) {
    t.push_back(std::pow(10.0, lt));
    v.push_back(s(t.back()));
  }
  EXPECT_TRUE(std::isinf(metrics_from_samples(t, v).fall_off_time));
  const SignalMetrics mt = metrics_from_samples(t, v, 1e-4, p.damping_rate());
  EXPECT_NEAR(mt.fall_off_time, m.fall_off_time, 1e-4 * m.fall_off_time);
  EXPECT_NEAR(mt.integral, m.integral, 1e-3 * m.integral);
}

// A series whose final time was recorded twice (the FEM tables written before the solver kept
// one sample per output time end with two samples ~1e-13 s apart): the plateau slope must be
// taken over distinct times.  Over the duplicate it is round-off / round-off: here the values
// differ by one part in 1e-15 over a relative time step of 1e-16, a "slope" of ~10, so without
// the rule the equilibrated series below would be refused.  With it, the result is that of the
// series without the duplicate.
TEST(SignalMetrics, ADuplicatedFinalSampleDoesNotDecideThePlateau) {
  const DiffusionParameters p;
  const CuboidSignal s(box, p, {X2[0] + 50.0, X2[1], X2[2]}, X2);
  std::vector<double> t, v;
  for (double lt = -3; lt <= 3.5 + 1e-9; lt += 0.05) {
    t.push_back(std::pow(10.0, lt));
    v.push_back(s(t.back()));
  }
  const SignalMetrics clean = metrics_from_samples(t, v, 1e-4, p.damping_rate());
  t.push_back(t.back() * (1.0 + 2.3e-16));
  v.push_back(v.back() * (1.0 + 1e-15));
  const SignalMetrics dup = metrics_from_samples(t, v, 1e-4, p.damping_rate());
  EXPECT_NEAR(dup.fall_off_time, clean.fall_off_time, 1e-9 * clean.fall_off_time);
  EXPECT_NEAR(dup.integral, clean.integral, 1e-9 * clean.integral);
}

// metrics_from_samples' equilibrated tail needs a series that ends on the plateau.  The paper's
// bounding-box cuboid (L = 535 m, K = 2000 m^2/s: 4 L^2/(pi^2 K) = 58 s) sampled 40 times per
// decade to 5 s has not equilibrated: that must be an InputError naming the end time, not a
// fall-off computed from an exponential tail that does not hold.  Sampled to 5000 s, the same
// series gives the closed form's fall-off to 0.1 % (log-linear interpolation and the tail).
TEST(SignalMetrics, SamplesEndingBeforeEquilibriumAreAnError) {
  const Cuboid box{535.0, 294.0, 209.0};
  const DiffusionParameters p;
  const CuboidSignal s(box, p, {317.5, 294.0, 104.5}, {267.5, 294.0, 104.5});
  auto series = [&](double end, std::vector<double>& t, std::vector<double>& v) {
    t = {0.0};
    v = {0.0};
    for (int k = 0; 1e-2 * std::pow(10.0, k / 40.0) <= end; ++k) {
      t.push_back(1e-2 * std::pow(10.0, k / 40.0));
      v.push_back(s(t.back()));
    }
  };
  std::vector<double> t, v;
  series(5.0, t, v);
  try {
    metrics_from_samples(t, v, 1e-4, p.damping_rate());
    FAIL() << "a series ending at 5 s was taken as equilibrated";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "end time");
    EXPECT_NE(std::string(e.what()).find("equilibrated"), std::string::npos);
  }
  series(5000.0, t, v);
  const SignalMetrics a = metrics_from_samples(t, v, 1e-4, p.damping_rate()), b = compute_metrics(s);
  EXPECT_NEAR(a.fall_off_time / b.fall_off_time, 1.0, 1e-3);
}
