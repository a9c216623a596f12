#pragma once
// Material relations of the seismic model (paper eqs. 2.8, 2.9, 2.12, 3.22, fig:pwave), each
// explicit and in SI units.  See docs/modal.md for the equations and for where the paper's
// numbers differ.
namespace rubblequake::modal {

/// Poisson's ratio of the body where none is given: a Poisson solid, lambda = mu (docs/modal.md).
/// The one place of this default: FemModalOptions::poisson, SeismicFrequencyInputs::poisson and
/// the run's "Poisson ratio" (app/parameters.h) take it from here.
inline constexpr double default_poisson_ratio = 0.25;

/// Isotropic elastic constants.
struct Lame {
  double lambda;  ///< first Lame parameter, Pa
  double mu;      ///< shear modulus, Pa
};

/// How a quoted "v_p" is to be read.
enum class SpeedConvention {
  PWave,  ///< v_p = sqrt((lambda + 2 mu) / rho): the true P-wave speed of an isotropic solid
  Bar     ///< v_p = sqrt(Y / rho): the paper's eq. 2.9, the bar (rod) velocity
};

/// Lame parameters from the P-wave speed v_p (m/s), Poisson's ratio nu in (-1, 0.5) and
/// density rho (kg/m^3): M = rho v_p^2 = lambda + 2 mu, mu = M (1 - 2 nu) / (2 (1 - nu)),
/// lambda = M nu / (1 - nu).
Lame lame_from_p_wave_speed(double p_wave_speed, double nu, double density);

/// P-wave modulus M = lambda + 2 mu = Y (1 - nu) / ((1 + nu)(1 - 2 nu)), Pa.
double p_wave_modulus_from_young(double young, double nu);
/// Young's modulus Y = M (1 + nu)(1 - 2 nu) / (1 - nu), Pa.
double young_from_p_wave_modulus(double p_wave_modulus, double nu);
/// Bulk modulus K = lambda + 2 mu / 3, Pa.
double bulk_modulus(const Lame& l);

/// The paper's eq. 2.9 read literally: Y = rho v^2 (v is then the bar velocity), Pa.
double young_from_bar_velocity(double bar_velocity, double density);
/// True P-wave speed sqrt(M / rho) of a solid whose bar velocity sqrt(Y / rho) is given:
/// v_p = v_bar sqrt((1 - nu) / ((1 + nu)(1 - 2 nu))).
double p_wave_speed_from_bar_velocity(double bar_velocity, double nu);
/// The P-wave speed to use in the elastic solvers for a quoted speed and its convention.
double p_wave_speed(double quoted_speed, double nu, SpeedConvention convention);

/// Lithostatic confining pressure p_c = rho g d (eq. 3.22), Pa; rho in kg/m^3 (the bulk
/// density averaged over the depth), g in m/s^2, d in m (d >= 0).
double confining_pressure(double density, double gravity, double depth);

/// Hardin & Richart type modulus fit (eq. 2.12): Y = B (e_c - e)^2 / (1 + e) p^(1/2).
/// B in Pa^(1/2) (so that Y is in Pa for p in Pa), e the void ratio, e_c > e.
double hardin_richart_modulus(double coefficient_B, double e_c, double void_ratio, double pressure);
/// v_p = sqrt(Y(p) / rho) with Y from hardin_richart_modulus: v_p proportional to p^(1/4).
double hardin_richart_p_wave_speed(double coefficient_B, double e_c, double void_ratio,
                                   double pressure, double density);
/// The p^(1/4) extrapolation of fig:pwave: v_p(p) = v_ref (p / p_ref)^(1/4) from one
/// reference point (v_ref at p_ref) of the fit.
double extrapolate_p_wave_speed(double v_ref, double p_ref, double pressure);

/// Void ratio e = n / (1 - n) from porosity n in [0, 1).
double void_ratio_from_porosity(double porosity);

/// Seismic diffusivity K_s = v_p l_s / 3 (eq. 2.8), m^2/s.
double seismic_diffusivity(double p_wave_speed, double mean_free_path);
/// The inverse of eq. 2.8: v_p = 3 K_s / l_s, m/s.
double p_wave_speed_from_diffusivity(double diffusivity, double mean_free_path);

}  // namespace rubblequake::modal
