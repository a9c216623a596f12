// The closed-form gravity of a homogeneous triaxial ellipsoid (rubblequake::gravity).
#include <gtest/gtest.h>

#include <boost/math/special_functions/ellint_rd.hpp>
#include <boost/math/special_functions/ellint_rf.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/gravity/gravity.h"

using namespace rubblequake;
using namespace rubblequake::gravity;
using constants::pi;

namespace {
double norm(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }
const Vec3 kSemi{267.5, 147.0, 104.5};  // the paper's 535 x 294 x 209 m body
const double kRho = 1900.0;

/// g_i = -2 pi G rho a b c x_i \int_l^inf du / ((a_i^2+u) Delta(u)) by composite Simpson on
/// u = l + L^2 (t/(1-t))^2, t in [0,1], L^2 = a_max^2 + l (so that the integrand varies on the
/// scale of t itself): an independent check of the Carlson reduction.
Vec3 quadrature_acceleration(const Vec3& s, double rho, const Vec3& x, double l) {
  const int n = 20000;  // Simpson error ~ n^-4: far below 1e-12 relative for this smooth integrand
  const double L2 = std::max({s[0] * s[0], s[1] * s[1], s[2] * s[2]}) + l;
  Vec3 g{0, 0, 0};
  for (int i = 0; i < 3; ++i) {
    double sum = 0.0;
    for (int k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      double f = 0.0;
      if (k < n) {
        const double q = t / (1.0 - t), u = l + L2 * q * q, du = L2 * 2.0 * t / std::pow(1.0 - t, 3);
        const double delta = std::sqrt((s[0] * s[0] + u) * (s[1] * s[1] + u) * (s[2] * s[2] + u));
        f = du / ((s[i] * s[i] + u) * delta);
      }
      sum += f * (k == 0 || k == n ? 1.0 : (k % 2 ? 4.0 : 2.0));
    }
    g[i] = -2.0 * pi * G * rho * s[0] * s[1] * s[2] * x[i] * sum / (3.0 * n);
  }
  return g;
}
}  // namespace

TEST(Carlson, MatchesPublishedValuesAndBoost) {
  // Carlson (1995), Numer. Algorithms 10, 13-26, sec. 3 test values (14 digits quoted): the
  // implementation's relative error is < 1e-15, so 1e-13 leaves room for the quoted rounding.
  EXPECT_NEAR(carlson_rf(1.0, 2.0, 0.0), 1.3110287771461, 1e-13);
  EXPECT_NEAR(carlson_rf(2.0, 3.0, 4.0), 0.58408284167715, 1e-13);
  EXPECT_NEAR(carlson_rd(0.0, 2.0, 1.0), 1.7972103521034, 1e-13);
  EXPECT_NEAR(carlson_rd(2.0, 3.0, 4.0), 0.16510527294261, 1e-13);
  // Against Boost.Math over arguments spanning 8 decades (as for lambda >> a^2 far away).
  for (double x : {1e-3, 0.7, 3.0, 1e5})
    for (double y : {0.2, 5.0, 2e4})
      for (double z : {0.01, 1.0, 1e6}) {
        EXPECT_NEAR(carlson_rf(x, y, z) / boost::math::ellint_rf(x, y, z), 1.0, 4e-15);
        EXPECT_NEAR(carlson_rd(x, y, z) / boost::math::ellint_rd(x, y, z), 1.0, 4e-15);
      }
  // Equal arguments: R_F(x,x,x) = x^{-1/2}, R_D(x,x,x) = x^{-3/2}.
  EXPECT_NEAR(carlson_rf(4.0, 4.0, 4.0), 0.5, 1e-16);
  EXPECT_NEAR(carlson_rd(4.0, 4.0, 4.0), 0.125, 1e-16);
}

TEST(Ellipsoid, SphereLimitIsLinearInsideAndInverseSquareOutside) {
  const double R = 150.0;
  const HomogeneousEllipsoid s({R, R, R}, kRho);
  const double GM = G * s.mass();
  for (double r : {10.0, 75.0, 149.0}) {
    const Vec3 x{0.6 * r, -0.48 * r, 0.64 * r};  // |x| = r
    const Vec3 g = s.acceleration(x);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(g[i], -4.0 / 3.0 * pi * G * kRho * x[i], 1e-14 * GM / (R * R));
    EXPECT_NEAR(s.potential(x), 2.0 * pi * G * kRho * (R * R - r * r / 3.0), 1e-14 * GM / R);
  }
  for (double r : {150.0 + 1e-6, 200.0, 1e4}) {
    const Vec3 x{0.0, 0.8 * r, -0.6 * r};
    EXPECT_NEAR(norm(s.acceleration(x)) / (GM / (r * r)), 1.0, 1e-13);
    EXPECT_NEAR(s.potential(x) / (GM / r), 1.0, 1e-13);
  }
}

TEST(Ellipsoid, CarlsonFormMatchesDirectQuadratureInsideAndOutside) {
  const HomogeneousEllipsoid e(kSemi, kRho);
  for (const Vec3& x : {Vec3{100.0, 50.0, -30.0}, Vec3{0.0, 0.0, 104.5}, Vec3{400.0, -200.0, 150.0}, Vec3{20.0, 300.0, 0.0}}) {
    const Vec3 g = e.acceleration(x), q = quadrature_acceleration(kSemi, kRho, x, e.confocal_lambda(x));
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(g[i], q[i], 1e-10 * norm(q)) << "component " << i;
  }
}

TEST(Ellipsoid, ConfocalLambdaSolvesTheDefiningEquationAndFieldIsContinuousAtTheSurface) {
  const HomogeneousEllipsoid e(kSemi, kRho);
  const Vec3 x{500.0, -100.0, 300.0};
  const double l = e.confocal_lambda(x);
  double f = 0.0;
  for (int i = 0; i < 3; ++i) f += x[i] * x[i] / (kSemi[i] * kSemi[i] + l);
  EXPECT_NEAR(f, 1.0, 1e-14);
  // Just inside and just outside a surface point (1e-9 relative = 0.1 um): g and U continuous
  // (their jump vanishes; a change of ~1e-9 relative is the expected variation over 0.1 um).
  const Vec3 p = e.radial_projection({1.0, 2.0, 3.0});
  const Vec3 in{p[0] * (1 - 1e-9), p[1] * (1 - 1e-9), p[2] * (1 - 1e-9)};
  const Vec3 out{p[0] * (1 + 1e-9), p[1] * (1 + 1e-9), p[2] * (1 + 1e-9)};
  const Vec3 gi = e.acceleration(in), go = e.acceleration(out);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(gi[i], go[i], 1e-8 * norm(gi));
  EXPECT_NEAR(e.potential(in), e.potential(out), 1e-8 * e.potential(in));
}

TEST(Ellipsoid, AccelerationIsTheGradientOfThePotential) {
  const HomogeneousEllipsoid e(kSemi, kRho);
  // Central differences, h = 0.01 m: truncation h^2 U'''/6 ~ 1e-4 * 1e-10 / 6 relative to
  // |g| ~ 1e-4 m/s^2 is < 1e-9; round-off 1e-16 U / h ~ 1e-14 * 0.06 = 6e-16 m/s^2.
  const double h = 0.01;
  for (const Vec3& x : {Vec3{100.0, 50.0, -30.0}, Vec3{400.0, -200.0, 150.0}}) {
    const Vec3 g = e.acceleration(x);
    for (int i = 0; i < 3; ++i) {
      Vec3 xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      EXPECT_NEAR((e.potential(xp) - e.potential(xm)) / (2 * h), g[i], 1e-8 * norm(g));
    }
  }
}

TEST(Ellipsoid, LaplacianIsMinusFourPiGRhoInsideAndZeroOutside) {
  const HomogeneousEllipsoid e(kSemi, kRho);
  const double target = -4.0 * pi * G * kRho;  // -1.59e-6 s^-2
  // Second differences, h = 1 m.  Inside U is an exact quadratic, so only round-off counts:
  // 1e-15 U / h^2 ~ 6e-17 s^-2 = 4e-11 of the target.  Outside, at >= 1.4 times the long
  // semi-axis, truncation h^2 U''''/12 <~ 2 GM/r^5 ~ 1e-13 s^-2 = 1e-7 of the target.
  const double h = 1.0;
  auto laplacian = [&](const Vec3& x) {
    double s = 0.0;
    for (int i = 0; i < 3; ++i) {
      Vec3 xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      s += (e.potential(xp) - 2.0 * e.potential(x) + e.potential(xm)) / (h * h);
    }
    return s;
  };
  for (const Vec3& x : {Vec3{0, 0, 0}, Vec3{100.0, 50.0, -30.0}, Vec3{-200.0, 40.0, 20.0}})
    EXPECT_NEAR(laplacian(x) / target, 1.0, 1e-7);
  for (const Vec3& x : {Vec3{400.0, -200.0, 150.0}, Vec3{0.0, 0.0, 380.0}, Vec3{-100.0, 500.0, 0.0}})
    EXPECT_LT(std::abs(laplacian(x) / target), 1e-6);
}

TEST(Ellipsoid, PaperBodyGravityAtX1X2X3) {
  // The issue quotes, for 535 x 294 x 209 m at 1900 kg/m^3, 6.7e-5 (X1), 8.0e-5 (X2) and
  // 8.3e-5 (X3) m/s^2 and a spin of 12.132 h taking 5.5e-6 m/s^2 off at X1.  They are given to
  // two digits, so each must agree within half a unit of the second digit.  Not tuned: these
  // follow from the closed form alone (the other tests establish it).
  Body body;  // paper defaults: FULL axes 535, 294, 209 m
  const SurfaceGravity x1 = ellipsoid_surface_gravity(body, named_point(body, "X1"));
  const SurfaceGravity x2 = ellipsoid_surface_gravity(body, named_point(body, "X2"));
  const SurfaceGravity x3 = ellipsoid_surface_gravity(body, named_point(body, "X3"));
  EXPECT_NEAR(x1.g_magnitude(), 6.7e-5, 0.05e-5);
  EXPECT_NEAR(x2.g_magnitude(), 8.0e-5, 0.05e-5);
  EXPECT_NEAR(x3.g_magnitude(), 8.3e-5, 0.05e-5);
  // omega^2 a with omega = 2 pi / 43675.2 s: exact.
  const double w = 2.0 * pi / (12.132 * 3600.0);
  EXPECT_NEAR(x1.g_centrifugal_magnitude(), w * w * 267.5, 1e-18);
  EXPECT_NEAR(x1.g_centrifugal_magnitude(), 5.5e-6, 0.05e-6);
  EXPECT_NEAR(x1.g_effective_magnitude(), x1.g_magnitude() - w * w * 267.5, 1e-18);
  EXPECT_NEAR(x3.g_centrifugal_magnitude(), 0.0, 1e-20);  // on the spin axis
  // At the ends of the axes g_eff is along the normal by symmetry: level ground.
  for (const auto* s : {&x1, &x2, &x3}) EXPECT_LT(s->slope_deg, 1e-9);
  EXPECT_NEAR(effective_gravity_magnitude(body, named_point(body, "X2")), x2.g_effective_magnitude(), 0.0);
}

TEST(Ellipsoid, SlopeIsTheAngleBetweenMinusGEffAndTheNormal) {
  EXPECT_NEAR(slope_deg({0, 0, -1}, {0, 0, 1}), 0.0, 1e-14);
  EXPECT_NEAR(slope_deg({-1, 0, -1}, {0, 0, 1}), 45.0, 1e-12);
  EXPECT_NEAR(slope_deg({0, 0, 1}, {0, 0, 1}), 180.0, 1e-12);
  // Off the axes of the ellipsoid the attraction is not along the normal: a slope > 0 that the
  // spin changes (it pulls outwards from the z axis).
  Body body;
  const HomogeneousEllipsoid e({267.5, 147.0, 104.5}, body.bulk_density);
  const Vec3 p = e.radial_projection({1.0, 1.0, 0.5});
  const SurfaceGravity s = ellipsoid_surface_gravity(body, p);
  EXPECT_GT(s.slope_deg, 1.0);
  EXPECT_LT(s.slope_deg, 60.0);
  Body still = body;
  still.spin_period = INFINITY;
  EXPECT_NE(ellipsoid_surface_gravity(still, p).slope_deg, s.slope_deg);
}

TEST(GravityChoice, ConstantAndLocalAndTheirErrors) {
  Body body;
  const Vec3 x1 = named_point(body, "X1");
  EXPECT_EQ(parse_gravity_choice("constant").at(body, x1), 8.5e-5);
  EXPECT_EQ(parse_gravity_choice("constant:1e-4").at(body, x1), 1e-4);
  EXPECT_NEAR(parse_gravity_choice("local").at(body, x1), effective_gravity_magnitude(body, x1), 0.0);
  EXPECT_NEAR(parse_gravity_choice("local:no-spin").at(body, x1), ellipsoid_surface_gravity(body, x1).g_magnitude(), 0.0);
  EXPECT_EQ(parse_gravity_choice("local").name(), "local");
  EXPECT_EQ(parse_gravity_choice("constant:0.0001").name(), "constant:0.0001");
  EXPECT_THROW(parse_gravity_choice("constant:-1"), InputError);
  EXPECT_THROW(parse_gravity_choice("constant:abc"), InputError);
  EXPECT_THROW(parse_gravity_choice("uniform"), InputError);
  try {
    parse_gravity_choice("local").at(body, {10.0, 0.0, 0.0});  // not on the surface
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "point");
  }
  Body bad = body;
  bad.spin_period = -1.0;
  try {
    ellipsoid_surface_gravity(bad, x1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "spin-period");
  }
  EXPECT_THROW(HomogeneousEllipsoid({1, 1, 1}, 0.0), InputError);
}

// The escape speed against the sphere's closed forms: sqrt(2 G M / R) without spin,
// sqrt(2 (G M / R - omega^2 R^2 / 2)) at the equator of a spinning sphere (Jacobi's integral in
// the rotating frame), the pole unaffected by the spin, and sqrt(2 g R) under a constant g.
TEST(EscapeSpeed, SphereClosedFormsWithAndWithoutSpinAndUnderConstantGravity) {
  Body sphere;
  sphere.axes = {300.0, 300.0, 300.0};  // R = 150 m
  sphere.bulk_density = 1900.0;
  sphere.spin_period = 12.132 * 3600.0;
  const double R = 150.0, GM = rubblequake::gravity::G * sphere.bulk_density * 4.0 / 3.0 * pi * R * R * R;
  const double w = 2 * pi / sphere.spin_period;
  const GravityChoice local = parse_gravity_choice("local"), no_spin = parse_gravity_choice("local:no-spin");
  EXPECT_NEAR(escape_speed(sphere, {0, 0, R}, no_spin), std::sqrt(2 * GM / R), 1e-12);
  EXPECT_NEAR(escape_speed(sphere, {0, 0, R}, local), std::sqrt(2 * GM / R), 1e-12);  // on the spin axis
  EXPECT_NEAR(escape_speed(sphere, {R, 0, 0}, local), std::sqrt(2 * (GM / R - 0.5 * w * w * R * R)), 1e-12);
  EXPECT_NEAR(escape_speed(sphere, {R, 0, 0}, parse_gravity_choice("constant:8.5e-5")), std::sqrt(2 * 8.5e-5 * R), 1e-15);
  // The paper's body: about 0.16 m/s, the speed at which surface fines leave the wall at Gamma_3.
  const Body itokawa;
  const Vec3 x2 = named_point(itokawa, "X2");
  EXPECT_NEAR(escape_speed(itokawa, x2, local), 0.162, 0.001);
  EXPECT_NEAR(escape_speed(itokawa, x2, parse_gravity_choice("constant")), std::sqrt(2 * 8.5e-5 * std::cbrt(535.0 * 294 * 209 / 8)), 1e-15);
  std::printf("escape speed at X2: local %.4f m/s, constant %.4f m/s\n", escape_speed(itokawa, x2, local), escape_speed(itokawa, x2, parse_gravity_choice("constant")));
  EXPECT_THROW(escape_speed(itokawa, {1, 2, 3}, local), InputError);  // not on the surface
}

// The inverse-square radius of the gravity above a surface point: the sphere's own radius without
// spin (the one-sided difference over 1 m on R = 150 m: its error is about 4 (1 m / R)^2 = 1.8e-4
// relative, 0.026 m; 0.05 m allowed), the
// equal-volume radius under a constant g; the paper's body at X2 printed for docs/gravity.md.
TEST(GravityRadius, SphereRadiusWithoutSpinAndTheEqualVolumeRadiusUnderConstantGravity) {
  Body sphere;
  sphere.axes = {300.0, 300.0, 300.0};
  EXPECT_NEAR(gravity_radius(sphere, {0, 0, 150.0}, parse_gravity_choice("local:no-spin")), 150.0, 0.05);
  EXPECT_NEAR(gravity_radius(sphere, {0, 0, 150.0}, parse_gravity_choice("local")), 150.0, 0.05);  // pole: no spin term
  EXPECT_NEAR(gravity_radius(sphere, {150.0, 0, 0}, parse_gravity_choice("constant")), 150.0, 1e-12);
  const Body itokawa;
  const double r = gravity_radius(itokawa, named_point(itokawa, "X2"), parse_gravity_choice("local"));
  std::printf("gravity radius at X2: %.4g m (local), %.4g m (constant)\n", r,
              gravity_radius(itokawa, named_point(itokawa, "X2"), parse_gravity_choice("constant")));
  EXPECT_GT(r, 100.0);
  EXPECT_LT(r, 1000.0);
}
