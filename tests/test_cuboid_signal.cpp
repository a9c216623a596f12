// The closed-form cuboid signal of eq. 2.4: energy conservation up to the Q damping,
// reciprocity, reflection symmetry, the Q -> inf and late-time limits, the free-space limit at
// early times and the finite (Gaussian) source.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "rubblequake/core/errors.h"
#include "rubblequake/diffusion/cuboid_signal.h"
#include "rubblequake/diffusion/paper_cases.h"

using namespace rubblequake;
using namespace rubblequake::diffusion;

namespace {
const Cuboid box{535.0, 294.0, 209.0};
DiffusionParameters paper() { return DiffusionParameters{}; }

// Composite Simpson rule over the box with n intervals per axis (n even).
double volume_integral(const DiffusionParameters& p, const Vec3& src, double t, int n) {
  auto w = [n](int i) { return (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0); };
  double sum = 0.0;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      for (int k = 0; k <= n; ++k) {
        const Vec3 x{box.length * i / n, box.width * j / n, box.height * k / n};
        sum += w(i) * w(j) * w(k) * cuboid_epsilon(box, p, src, x, t);
      }
  return sum * (box.length / (3.0 * n)) * (box.width / (3.0 * n)) * (box.height / (3.0 * n));
}
}  // namespace

// The volume integral of eps equals V exp(-2 pi f t / Q) (eq. 2.1 with insulated faces loses
// energy only by damping).  Simpson on 48^3 points resolves profiles of width sqrt(2Kt) >= 100 m
// (t >= 2.5 s) on cells of <= 11 m to ~1e-7; tolerance 1e-6.
TEST(CuboidGreen, ConservesEnergyUpToDamping) {
  DiffusionParameters p = paper();
  p.quality = 3.0;  // strong damping so that the factor is visible: lambda = 0.041 /s
  const Vec3 src{400.0, 294.0, 60.0};
  for (double t : {2.5, 10.0, 60.0}) {
    const double integral = volume_integral(p, src, t, 48);
    EXPECT_NEAR(integral / box.volume(), std::exp(-p.damping_rate() * t), 1e-6) << "t=" << t;
  }
}

TEST(CuboidGreen, ReciprocalInSourceAndReceiver) {
  const Vec3 a{10.0, 294.0, 30.0}, b{300.0, 100.0, 209.0};
  for (double t : {0.05, 1.0, 30.0, 1000.0}) {
    const double ab = CuboidSignal(box, paper(), a, b)(t), ba = CuboidSignal(box, paper(), b, a)(t);
    EXPECT_NEAR(ab, ba, 1e-14 * ab) << "t=" << t;
  }
}

TEST(CuboidGreen, SymmetricUnderReflectionOfTheBox) {
  const Vec3 a{10.0, 294.0, 30.0}, b{300.0, 100.0, 209.0};
  const Vec3 ar{box.length - a[0], a[1], box.height - a[2]}, br{box.length - b[0], b[1], box.height - b[2]};
  for (double t : {0.05, 1.0, 30.0}) {
    const double v = CuboidSignal(box, paper(), a, b)(t);
    EXPECT_NEAR(CuboidSignal(box, paper(), ar, br)(t), v, 1e-13 * v);
  }
}

// The damping enters only as exp(-2 pi f t / Q): the ratio to the undamped signal is exact,
// and Q -> inf is the undamped signal.
TEST(CuboidGreen, QualityFactorOnlyScalesByExpDamping) {
  DiffusionParameters inf = paper();
  inf.quality = std::numeric_limits<double>::infinity();
  DiffusionParameters huge = paper();
  huge.quality = 1e15;
  const Vec3 a{267.5, 294.0, 104.5}, b{317.5, 294.0, 104.5};
  for (double t : {0.1, 1.0, 100.0, 1e4}) {
    const double damped = CuboidSignal(box, paper(), b, a)(t), undamped = CuboidSignal(box, inf, b, a)(t);
    EXPECT_NEAR(damped / undamped, std::exp(-paper().damping_rate() * t), 1e-14);
    EXPECT_NEAR(CuboidSignal(box, huge, b, a)(t), undamped, 1e-9 * undamped);
  }
}

// Late times: the energy is uniform, eps = exp(-2 pi f t / Q) (the first mode left decays as
// exp(-pi^2 K t / L^2) = 1e-30 at t = 1e4 s).
TEST(CuboidGreen, LateTimeLimitIsTheDampedMean) {
  const CuboidSignal s(box, paper(), {0.0, 0.0, 0.0}, {535.0, 294.0, 209.0});
  for (double t : {1e4, 5e4}) EXPECT_NEAR(s(t), std::exp(-paper().damping_rate() * t), 1e-14);
}

// Early times at a face: the half-space solution, twice the free-space Gaussian
// 2 V / (4 pi K t)^{3/2} exp(-r^2 / 4Kt) (the faces z = 0, H are 104.5 m away; their images,
// 209 m off, contribute 2 exp(-209^2/(4 K t)) = 4e-24 relative at t = 0.1 s).
TEST(CuboidGreen, EarlyTimeIsTheHalfSpaceSolution) {
  const Vec3 x{267.5, 294.0, 104.5}, x0{317.5, 294.0, 104.5};
  const double K = paper().diffusivity, t = 0.1, r = 50.0;
  const double expect = std::exp(-paper().damping_rate() * t) * 2.0 * box.volume() /
                        std::pow(4.0 * M_PI * K * t, 1.5) * std::exp(-r * r / (4.0 * K * t));
  EXPECT_NEAR(CuboidSignal(box, paper(), x0, x)(t), expect, 1e-12 * expect);
}

// A Gaussian source of width sigma is the delta solution at t + sigma^2/2K, with the damping
// counted from t = 0 only.  At t = 0 in the interior it is the normalised Gaussian itself,
// V (2 pi sigma^2)^{-3/2} exp(-r^2 / 2 sigma^2).
TEST(CuboidGreen, GaussianSourceIsTheDeltaSolutionShiftedInTime) {
  DiffusionParameters p = paper();
  p.source_width = 5.0;
  const double ts = 25.0 / (2.0 * p.diffusivity);
  const Vec3 src{200.0, 150.0, 100.0}, rec{204.0, 147.0, 100.0};
  const double r2 = 16.0 + 9.0;
  const double at0 = box.volume() * std::pow(2.0 * M_PI * 25.0, -1.5) * std::exp(-r2 / 50.0);
  EXPECT_NEAR(CuboidSignal(box, p, src, rec)(0.0), at0, 1e-12 * at0);
  for (double t : {0.01, 1.0, 100.0}) {
    const double delta_later = CuboidSignal(box, paper(), src, rec)(t + ts);
    EXPECT_NEAR(CuboidSignal(box, p, src, rec)(t), delta_later * std::exp(p.damping_rate() * ts), 1e-13 * delta_later);
  }
}

// The fast evaluation against the plain mode sum of eq. 2.4 with enough terms.
TEST(CuboidGreen, MatchesThePlainModeSumOfEq24) {
  const CuboidSignal s(box, paper(), {317.5, 294.0, 104.5}, {267.5, 294.0, 104.5});
  for (double t : {0.5, 5.0, 50.0}) {
    const int n = NeumannKernel1D::modes_needed(paper().diffusivity * t / (535.0 * 535.0), 1e-16);  // longest axis needs most
    EXPECT_NEAR(s.truncated_mode_sum(t, n), s(t), 1e-11 * s(t)) << "t=" << t;
  }
}

TEST(CuboidGreen, RejectsBadInputNamingTheParameter) {
  auto param_of = [](auto&& f) {
    try { f(); } catch (const InputError& e) { return e.parameter(); }
    return std::string("none");
  };
  const Vec3 in{10, 10, 10}, out{600, 10, 10};
  EXPECT_EQ(param_of([&] { CuboidSignal(box, paper(), in, out); }), "receiver");
  EXPECT_EQ(param_of([&] { CuboidSignal(box, paper(), out, in); }), "source");
  DiffusionParameters p = paper();
  p.diffusivity = -1;
  EXPECT_EQ(param_of([&] { CuboidSignal(box, p, in, {20, 10, 10}); }), "diffusivity");
  p = paper();
  p.quality = 0;
  EXPECT_EQ(param_of([&] { CuboidSignal(box, p, in, {20, 10, 10}); }), "quality");
  p = paper();
  p.frequency = 0;
  EXPECT_EQ(param_of([&] { CuboidSignal(box, p, in, {20, 10, 10}); }), "frequency");
  p = paper();
  p.source_width = -1;
  EXPECT_EQ(param_of([&] { CuboidSignal(box, p, in, {20, 10, 10}); }), "source-width");
  EXPECT_EQ(param_of([&] { CuboidSignal(box, paper(), in, in); }), "receiver");
  p = paper();
  p.source_width = 1.0;
  EXPECT_NO_THROW(CuboidSignal(box, p, in, in));
}

// The ellipsoid -> cuboid map sends the ends of the axes to the face centres (the paper's X1,
// X2, X3), keeps the centre, keeps surface points on the surface, and rejects outside points.
TEST(EllipsoidToCuboid, MapsPatchPointsToFaceCentresAndSurfaceToSurface) {
  const Vec3 axes{535.0, 294.0, 209.0};
  for (int i = 1; i <= 3; ++i) {
    Vec3 p{0, 0, 0};
    p[i - 1] = axes[i - 1] / 2;
    const Vec3 q = ellipsoid_to_cuboid(p, axes, box), x = patch_point(box, i);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(q[k], x[k], 1e-9);
  }
  const Vec3 c = ellipsoid_to_cuboid({0, 0, 0}, axes, box);
  EXPECT_NEAR(c[0], box.length / 2, 1e-12);
  for (double th : {0.3, 1.1, 2.0}) {
    for (double ph : {0.2, 1.5, 4.0}) {
      const Vec3 s{axes[0] / 2 * std::sin(th) * std::cos(ph), axes[1] / 2 * std::sin(th) * std::sin(ph), axes[2] / 2 * std::cos(th)};
      const Vec3 q = ellipsoid_to_cuboid(s, axes, box);
      double on_face = 1e300;
      for (int k = 0; k < 3; ++k) on_face = std::min({on_face, std::fabs(q[k]), std::fabs(q[k] - box.extent(k))});
      EXPECT_LT(on_face, 1e-9);
      EXPECT_TRUE(box.contains(q));
    }
  }
  EXPECT_THROW(ellipsoid_to_cuboid({300.0, 0, 0}, axes, box), InputError);
}
