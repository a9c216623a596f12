// Material relations of the seismic model (eqs. 2.8, 2.9, 2.12, 3.22, fig:pwave): each is an
// identity of isotropic elasticity or a definition, so the tolerances are rounding-level
// (1e-12 relative) unless a paper number with few digits is compared.
#include <gtest/gtest.h>

#include <cmath>

#include "rubblequake/core/errors.h"
#include "rubblequake/modal/material.h"

using namespace rubblequake::modal;
using rubblequake::InputError;

// lambda + 2 mu = rho v_p^2 and lambda / (2 (lambda + mu)) = nu: the defining identities.
TEST(Material, LameParametersReproducePWaveSpeedAndPoisson) {
  for (double nu : {-0.5, 0.0, 0.25, 0.45}) {
    const Lame l = lame_from_p_wave_speed(8.0, nu, 1900.0);
    EXPECT_NEAR(l.lambda + 2.0 * l.mu, 1900.0 * 64.0, 1e-12 * 1900.0 * 64.0);
    EXPECT_NEAR(l.lambda / (2.0 * (l.lambda + l.mu)), nu, 1e-12);
  }
}

// For nu = 1/4: lambda = mu = M / 3 and K = 5 mu / 3 (Poisson solid).
TEST(Material, PoissonSolidHasEqualLameParameters) {
  const Lame l = lame_from_p_wave_speed(8.0, 0.25, 3200.0);
  EXPECT_NEAR(l.lambda, l.mu, 1e-12 * l.mu);
  EXPECT_NEAR(bulk_modulus(l), 5.0 / 3.0 * l.mu, 1e-12 * l.mu);
}

// Eq. 2.9 read literally (Y = rho v^2) is the bar velocity; the P-wave modulus is larger by
// (1 - nu) / ((1 + nu)(1 - 2 nu)) = 1.2 for nu = 1/4, so v_p = sqrt(1.2) v_bar = 1.0954 v_bar.
TEST(Material, BarVelocityOfEq29IsSlowerThanPWaveSpeed) {
  EXPECT_NEAR(young_from_bar_velocity(8.0, 3200.0), 204800.0, 1e-9);
  EXPECT_NEAR(p_wave_modulus_from_young(1.0, 0.25), 1.2, 1e-14);
  EXPECT_NEAR(young_from_p_wave_modulus(p_wave_modulus_from_young(7.0, 0.3), 0.3), 7.0, 1e-13);
  EXPECT_NEAR(p_wave_speed_from_bar_velocity(8.0, 0.25), 8.0 * std::sqrt(1.2), 1e-12);
  EXPECT_DOUBLE_EQ(p_wave_speed(8.0, 0.25, SpeedConvention::PWave), 8.0);
  EXPECT_DOUBLE_EQ(p_wave_speed(8.0, 0.25, SpeedConvention::Bar), p_wave_speed_from_bar_velocity(8.0, 0.25));
  // nu = 0: no lateral coupling, bar and P-wave speeds coincide.
  EXPECT_NEAR(p_wave_speed_from_bar_velocity(8.0, 0.0), 8.0, 1e-14);
}

// The paper's Y = 80 kPa with v_p = 8 m/s needs rho = 1250 kg/m^3, not its 3200 kg/m^3
// (tab:properties), which would give 204.8 kPa; 0.4 x 3200 = 1280 kg/m^3 gives 81.9 kPa.
TEST(Material, PaperYoungModulusMatchesRho1280NotRho3200) {
  EXPECT_NEAR(young_from_bar_velocity(8.0, 0.4 * 3200.0), 80e3, 0.03 * 80e3);
  EXPECT_GT(young_from_bar_velocity(8.0, 3200.0), 2.5 * 80e3);
}

// Eq. 3.22: p_c = (0.4 x 3200) x 8.5e-5 x 1 = 0.1088 Pa; the paper writes 0.108 (truncated),
// hence a tolerance of 1e-3 Pa.
TEST(Material, ConfiningPressureOfEq322) {
  EXPECT_NEAR(confining_pressure(0.4 * 3200.0, 8.5e-5, 1.0), 0.108, 1e-3);
  EXPECT_DOUBLE_EQ(confining_pressure(1900.0, 8.5e-5, 0.0), 0.0);
}

// Eq. 2.12 gives Y ~ p^(1/2), so v_p ~ p^(1/4): 16 times the pressure doubles the speed, and
// the extrapolation from any point of the fit reproduces the fit itself.
TEST(Material, HardinRichartFitScalesAsQuarterPower) {
  const double B = 2.0e5, ec = 2.17, e = 0.667, rho = 1900.0;
  const double v1 = hardin_richart_p_wave_speed(B, ec, e, 0.108, rho);
  const double v16 = hardin_richart_p_wave_speed(B, ec, e, 16 * 0.108, rho);
  EXPECT_NEAR(v16 / v1, 2.0, 1e-12);
  const double vref = hardin_richart_p_wave_speed(B, ec, e, 1e4, rho);
  EXPECT_NEAR(extrapolate_p_wave_speed(vref, 1e4, 0.108), v1, 1e-12 * v1);
  EXPECT_NEAR(hardin_richart_modulus(B, ec, e, 4.0), B * (ec - e) * (ec - e) / (1 + e) * 2.0, 1e-9);
  EXPECT_NEAR(void_ratio_from_porosity(0.4), 2.0 / 3.0, 1e-15);
}

// Eq. 2.8: K_s = v_p l_s / 3.  The paper's K_s = 0.002 km^2/s with l_s = the mean diameter
// ~ 300 m gives v_p = 20 m/s (paper: "about 20 m/s").
TEST(Material, DiffusivityOfEq28) {
  EXPECT_NEAR(seismic_diffusivity(20.0, 300.0), 2000.0, 1e-12);
  EXPECT_NEAR(p_wave_speed_from_diffusivity(2000.0, 300.0), 20.0, 1e-12);
}

TEST(Material, RejectsOutOfRangeInput) {
  EXPECT_THROW(lame_from_p_wave_speed(8.0, 0.5, 1900.0), InputError);
  EXPECT_THROW(lame_from_p_wave_speed(8.0, -1.0, 1900.0), InputError);
  EXPECT_THROW(lame_from_p_wave_speed(0.0, 0.25, 1900.0), InputError);
  EXPECT_THROW(lame_from_p_wave_speed(8.0, 0.25, -1.0), InputError);
  EXPECT_THROW(confining_pressure(1900.0, 8.5e-5, -1.0), InputError);
  EXPECT_THROW(hardin_richart_modulus(2e5, 0.5, 0.667, 1.0), InputError);  // e_c <= e
  EXPECT_THROW(void_ratio_from_porosity(1.0), InputError);
}
