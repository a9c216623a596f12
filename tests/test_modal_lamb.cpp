// Lamb's free elastic sphere: radial (breathing) modes, the spheroidal and toroidal
// quadrupoles, and the input checks.  Reference numbers are independent of this code: the
// nu = 1/4 breathing root xi = 2.5634 (f0 = 0.40798 v_p / R, docs/paper-reproduction.md, checked item 2, also the
// classical Lamb 1882 / Love value "f0 = 0.41 v_p / R" of the paper's eq. 2.13), the nu = 1/4
// 0S2 root omega R / v_s = 2.6399 (Lamb 1882 as quoted in the issue) and the closed-form
// limits worked out in docs/modal.md.
#include <gtest/gtest.h>

#include <cmath>

#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/modal/lamb.h"

using namespace rubblequake::modal;
using rubblequake::InputError;
constexpr double pi = rubblequake::constants::pi;

// The roots are bisected to adjacent doubles, so F0(xi) is zero up to |F0'| * ulp(xi) ~ 1e-15.
// 1e-12 (the issue's bound) leaves three orders of margin for the rounding of sin and j1.
TEST(LambRadial, RootsSatisfyTheFrequencyEquation) {
  for (double nu : {-0.9, -0.5, 0.0, 0.1, 0.25, 1.0 / 3.0, 0.45, 0.499}) {
    const auto roots = lamb_radial_roots(nu, 8);
    ASSERT_EQ(roots.size(), 8u);
    for (std::size_t i = 0; i < roots.size(); ++i) {
      EXPECT_LT(std::fabs(lamb_radial_function(roots[i], nu)), 1e-12) << "nu=" << nu << " i=" << i;
      if (i > 0) {
        EXPECT_GT(roots[i], roots[i - 1]);
      }
    }
  }
}

// The explicit trigonometric form of the same condition, xi cot xi = 1 - xi^2 / (4 beta^2)
// (docs/modal.md), checked at the roots: an independent reading of the equation that catches a
// wrong Bessel function or factor.  Tolerance 1e-9: cot amplifies rounding near its poles.
TEST(LambRadial, RootsSatisfyTheCotangentForm) {
  for (double nu : {-0.5, 0.0, 0.25, 0.4}) {
    const double b2 = shear_to_p_speed_ratio_squared(nu);
    for (double xi : lamb_radial_roots(nu, 5))
      EXPECT_NEAR(xi / std::tan(xi), 1.0 - xi * xi / (4.0 * b2), 1e-9 * (1.0 + xi * xi)) << "nu=" << nu;
  }
}

// docs/paper-reproduction.md, checked item 2: for nu = 1/4, f0 = 0.40798 v_p / R.  The reference has five digits,
// so the tolerance is half a unit in the fifth: 5e-6.
TEST(LambRadial, BreathingModeForQuarterPoissonIs040798VpOverR) {
  const double xi = lamb_radial_roots(0.25, 1)[0];
  EXPECT_NEAR(xi, 2.5635, 1e-4);  // the issue's 2.5635 (four decimals)
  EXPECT_NEAR(xi / (2.0 * pi), 0.40798, 5e-6);
  // In Hz for the paper's v_p = 8 m/s and R = 162 m: 0.02015 Hz (docs/paper-reproduction.md, checked item 2).
  EXPECT_NEAR(lamb_breathing_frequency(8.0, 162.0, 0.25), 0.02015, 5e-6);
}

// Overtones: F0 = 0 is tan xi = -a xi / (xi^2 - a) with a = 4 beta^2, so the n-th root
// (n = 1, 2, ...) is xi = n pi - a / (n pi) + r_n with |r_n| <= 2 a^2 / (n pi)^3 (the next term of
// the expansion, a^2 (2 - a/3) / xi^3, with 0 < a < 3).  The test uses that bound as tolerance.
TEST(LambRadial, OvertonesApproachNPiMinusFourBetaSquaredOverNPi) {
  for (double nu : {0.0, 0.25, 0.45}) {
    const double a = 4.0 * shear_to_p_speed_ratio_squared(nu);
    const auto roots = lamb_radial_roots(nu, 20);
    for (int n = 5; n <= 20; ++n) {
      const double x = n * pi;
      EXPECT_NEAR(roots[n - 1], x - a / x, 2.0 * a * a / (x * x * x)) << "nu=" << nu << " n=" << n;
    }
  }
}

// Incompressible limit nu -> 1/2: beta -> 0 and the condition becomes sin xi = 0, xi0 -> pi.
// At nu = 0.4999, a = 4 beta^2 = 8.0e-4 and the root is pi - a / pi (as for the overtones)
// up to 2 a^2 / pi^3 = 4e-8: tolerance 1e-7.
TEST(LambRadial, IncompressibleLimitGivesPi) {
  const double a = 4.0 * shear_to_p_speed_ratio_squared(0.4999);
  EXPECT_NEAR(lamb_radial_roots(0.4999, 1)[0], pi - a / pi, 1e-7);
  EXPECT_NEAR(lamb_radial_roots(0.4999, 1)[0], pi, 3e-4);
}

// Near nu = -1 the bulk modulus vanishes and so does the breathing frequency: for small xi,
// F0 ~ xi (1 + nu) / (3 (1 - nu)) - xi^3 (1/6 - 2 beta^2 / 15), so xi0^2 -> (1+nu)/(3(1-nu)) /
// (1/6 - 2 beta^2/15).  At nu = -0.9999 the next order changes xi0 by a relative ~1e-4: 1e-3.
TEST(LambRadial, AuxeticLimitSendsTheBreathingModeToZero) {
  const double nu = -0.9999, b2 = shear_to_p_speed_ratio_squared(nu);
  const double expected = std::sqrt((1 + nu) / (3 * (1 - nu)) / (1.0 / 6.0 - 2.0 * b2 / 15.0));
  EXPECT_NEAR(lamb_radial_roots(nu, 1)[0], expected, 1e-3 * expected);
}

// 0S2 for nu = 1/4: omega R / v_s = 2.6399 (Lamb 1882; the issue's reference value, 4 decimals,
// hence 1e-4).  The determinant at the bisected root is |D'| * ulp ~ 1e-14 (D and D' are O(1-10)
// there); 1e-10 leaves margin for the Bessel-function rounding.
TEST(LambSpheroidal, QuadrupoleForQuarterPoissonIs26399) {
  const double eta = spheroidal_roots(2, 0.25, 1)[0];
  EXPECT_NEAR(eta, 2.6399, 1e-4);
  EXPECT_LT(std::fabs(spheroidal_determinant(2, eta, 0.25)), 1e-10);
}

// docs/paper-reproduction.md, checked item 2: for nu = 1/4 the quadrupole 0S2 lies below the breathing mode 0S0
// (omega R / v_p = 2.6399 / sqrt 3 = 1.524 against 2.563), and the toroidal 0T2 (a nu-free
// root of j2(x) = x j3(x), 2.5011) lies lower still: "first mode" is neither 0S0 nor 0S2.
TEST(LambSpheroidal, QuadrupoleLiesBelowTheBreathingModeForQuarterPoisson) {
  const double f0 = lamb_breathing_frequency(8.0, 162.0, 0.25);
  const double f2 = quadrupole_frequency(8.0, 162.0, 0.25);
  const double t2 = toroidal_quadrupole_frequency(8.0, 162.0, 0.25);
  EXPECT_LT(f2, 0.7 * f0);  // 0.5946 f0
  EXPECT_LT(t2, f2);
  EXPECT_DOUBLE_EQ(lowest_sphere_frequency(8.0, 162.0, 0.25), t2);
}

// n = 1 contains the rigid translation at eta = 0, which is not an elastic mode and must not
// be reported; the first elastic dipole 0S1 for nu = 1/4 is at eta = 3.42 (docs/modal.md).
// n = 0 belongs to lamb_radial_function and is refused by the n >= 1 determinant.
TEST(LambSpheroidal, DipoleHasNoZeroFrequencyElasticRoot) {
  const auto r = spheroidal_roots(1, 0.25, 2);
  EXPECT_GT(r[0], 1.0);  // the rigid translation (eta = 0) is not reported
  EXPECT_THROW(spheroidal_determinant(0, 1.0, 0.25), InputError);
}

// Toroidal roots of (n-1) j_n - x j_{n+1}: for n = 2 the first root is 2.5011 (classical).
TEST(LambToroidal, QuadrupoleRootIs25011) {
  EXPECT_NEAR(toroidal_roots(2, 1)[0], 2.5011, 1e-4);
}

TEST(LambSphere, EqualVolumeRadiusOfItokawaEllipsoid) {
  // (535 * 294 * 209 / 8)^(1/3) = 160.17 m; a cube root of an exact product: 1e-12 relative.
  const double R = equal_volume_radius(535.0, 294.0, 209.0);
  EXPECT_NEAR(R * R * R, 535.0 * 294.0 * 209.0 / 8.0, 1e-12 * R * R * R);
  EXPECT_NEAR(R, 160.17, 0.01);
}

// Character of 0S0.  As nu -> -1, xi0 -> 0 and u = j1(xi r) -> xi r / 3, a uniform dilatation,
// so the volumetric participation tends to 1; as nu grows, div u = k j0(k r) becomes less
// uniform and the participation falls (towards the Cauchy-Schwarz ratio of j0(pi r) at
// nu -> 1/2).  Checked: monotone decrease in nu, the limit near nu = -1, and the nu = 1/4
// values 0.7664646 / 0.9720005 (evaluated independently with a 20000-point midpoint rule;
// tolerance 2e-6 covers the midpoint rule's O(h^2) error).
TEST(LambSphere, BreathingModeCharacter) {
  const auto c = lamb_breathing_character(0.25);
  EXPECT_NEAR(c.volumetric_participation, 0.7664646, 2e-6);
  EXPECT_NEAR(c.radial_participation, 0.9720005, 2e-6);
  double last = 1.0;
  for (double nu : {-0.5, 0.0, 0.25, 0.4, 0.49}) {
    const auto k = lamb_breathing_character(nu);
    EXPECT_LT(k.volumetric_participation, last) << nu;
    EXPECT_GT(k.volumetric_participation, 0.0);
    last = k.volumetric_participation;
  }
  // nu = -0.999: xi0 = 0.05, u deviates from uniform dilatation by O(xi^2) ~ 3e-3 in relative terms.
  EXPECT_NEAR(lamb_breathing_character(-0.999).volumetric_participation, 1.0, 1e-3);
}

// Bad input: one InputError naming the parameter and the allowed range.
TEST(LambInput, RejectsPoissonOutsideOpenIntervalAndNonPositiveSpeedOrRadius) {
  for (double nu : {-1.0, -1.5, 0.5, 0.7, std::nan("")}) {
    try {
      lamb_radial_roots(nu, 1);
      ADD_FAILURE() << "nu=" << nu << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.parameter(), "poisson");
      EXPECT_NE(std::string(e.what()).find("-1 < nu < 0.5"), std::string::npos);
    }
  }
  EXPECT_THROW(lamb_breathing_frequency(0.0, 162.0, 0.25), InputError);
  EXPECT_THROW(lamb_breathing_frequency(-8.0, 162.0, 0.25), InputError);
  EXPECT_THROW(lamb_breathing_frequency(8.0, 0.0, 0.25), InputError);
  EXPECT_THROW(lamb_breathing_frequency(8.0, -1.0, 0.25), InputError);
  EXPECT_THROW(lamb_radial_roots(0.25, 0), InputError);
  try {
    lamb_breathing_frequency(8.0, -1.0, 0.25);
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "radius");
    EXPECT_EQ(e.allowed(), "> 0 m");
  }
}
