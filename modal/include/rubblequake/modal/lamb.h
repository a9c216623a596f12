#pragma once
// Free vibrations of a homogeneous, isotropic, traction-free elastic sphere (Lamb 1882).
//
// Displacements are u = grad(phi) + curl curl(r psi) (spheroidal) or curl(r chi) (toroidal)
// with phi, psi, chi proportional to j_n(k r) Y_n^m.  The traction-free surface r = R gives
// one frequency equation per angular order n.  Everything here is dimensionless except the
// *_frequency helpers, which return Hz for v_p in m/s and R in m.  Derivations: docs/modal.md.
//
// Notation: xi = omega R / v_p (P-wave), eta = omega R / v_s (shear), beta = v_s / v_p with
// beta^2 = (1 - 2 nu) / (2 (1 - nu)) for Poisson's ratio nu in (-1, 0.5).
#include <vector>

namespace rubblequake::modal {

/// beta^2 = (v_s / v_p)^2 = (1 - 2 nu) / (2 (1 - nu)); throws InputError unless -1 < nu < 0.5.
double shear_to_p_speed_ratio_squared(double nu);

/// Radial (n = 0, breathing) frequency function, regular at xi = 0:
///   F0(xi) = xi j0(xi) - 4 beta^2 j1(xi) = sin(xi) - 4 beta^2 j1(xi),
/// which is sigma_rr(R) / (k (lambda + 2 mu)) for u_r = j1(k r).  Its positive roots are
/// the breathing mode (first root) and its overtones.
double lamb_radial_function(double xi, double nu);

/// The first `count` positive roots xi_0 < xi_1 < ... of F0 (omega R / v_p of 0S0, 1S0, ...).
std::vector<double> lamb_radial_roots(double nu, int count);

/// Frequency in Hz of the radial mode with the given overtone number (0 = breathing mode):
/// f = xi_overtone v_p / (2 pi R).
double lamb_breathing_frequency(double p_wave_speed, double radius, double nu, int overtone = 0);

/// Character of the exact breathing mode u = j1(xi r / R) e_r (the FEM identifies its
/// discrete counterpart by these):
///   volumetric participation  K (int div u dV)^2 / (V int (lambda (div u)^2 + 2 mu eps:eps) dV),
///   radial participation      (int u . x dV)^2 / (int u . u dV  int x . x dV).
/// Both are dimensionless, depend on nu only, and are computed by composite Simpson quadrature
/// (2000 panels, relative error ~1e-12).
struct BreathingModeCharacter {
  double volumetric_participation;
  double radial_participation;
};
BreathingModeCharacter lamb_breathing_character(double nu);

/// Spheroidal frequency determinant D_n(eta) for angular order n >= 1 at eta = omega R / v_s
/// (2x2 determinant of the radial and tangential tractions, in units of mu; see docs/modal.md).
double spheroidal_determinant(int n, double eta, double nu);

/// The first `count` positive roots (omega R / v_s) of D_n, n >= 1.  For n = 1 the rigid
/// translation (eta = 0) is not counted.
std::vector<double> spheroidal_roots(int n, double nu, int count);

/// Toroidal frequency function T_n(eta) = (n - 1) j_n(eta) - eta j_{n+1}(eta), n >= 1 (the
/// tangential traction of u = curl(r j_n(k r) Y_n)); independent of nu.  n = 1 is a rigid rotation.
double toroidal_function(int n, double eta);
/// The first `count` positive roots (omega R / v_s) of T_n, n >= 2.
std::vector<double> toroidal_roots(int n, int count);

/// Frequency in Hz of the fundamental quadrupole spheroidal mode 0S2.
double quadrupole_frequency(double p_wave_speed, double radius, double nu);
/// Frequency in Hz of the fundamental toroidal quadrupole 0T2 (eta = 2.5011, any nu).
double toroidal_quadrupole_frequency(double p_wave_speed, double radius, double nu);

/// The lowest elastic frequency of the sphere in Hz: the smallest fundamental over the radial,
/// spheroidal (n = 1..6) and toroidal (n = 2..6) families.  For nu = 1/4 it is 0T2, not 0S2.
double lowest_sphere_frequency(double p_wave_speed, double radius, double nu);

/// Radius of the sphere with the volume of an ellipsoid with full axes (a, b, c):
/// R = (a b c / 8)^(1/3).
double equal_volume_radius(double a, double b, double c);

}  // namespace rubblequake::modal
