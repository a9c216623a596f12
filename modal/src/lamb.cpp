#include "rubblequake/modal/lamb.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"

namespace rubblequake::modal {
namespace {

void require_poisson(double nu) {
  if (!(nu > -1.0 && nu < 0.5))
    throw InputError("poisson", "got " + format_number(nu), "-1 < nu < 0.5");
}

void require_count(int count) {
  if (count < 1 || count > 1000)
    throw InputError("count", "got " + std::to_string(count), "1 ... 1000");
}

// Spherical Bessel function j_n and its first two derivatives at x > 0.  j_n'' follows from
// the spherical Bessel equation x^2 j'' + 2 x j' + (x^2 - n(n+1)) j = 0.
struct SphBessel {
  double j, dj, d2j;
};
SphBessel sph_bessel_derivs(int n, double x) {
  const double j = std::sph_bessel(static_cast<unsigned>(n), x);
  const double dj = (n == 0) ? -std::sph_bessel(1u, x)
                             : std::sph_bessel(static_cast<unsigned>(n - 1), x) - (n + 1) / x * j;
  const double d2j = -2.0 / x * dj - (1.0 - n * (n + 1) / (x * x)) * j;
  return {j, dj, d2j};
}

// Bisection on a bracket [a, b] with f(a) f(b) < 0, down to adjacent doubles.  Bisection
// never fails and costs ~60 evaluations, which is negligible here.
double bisect(const std::function<double(double)>& f, double a, double b) {
  double fa = f(a);
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (a + b);
    if (m <= a || m >= b) break;
    const double fm = f(m);
    if (fm == 0.0) return m;
    if ((fm < 0.0) == (fa < 0.0)) {
      a = m;
      fa = fm;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

// The first `count` sign changes of f on (x_start, inf), scanned with step dx (the roots of
// all the frequency functions here are spaced by about pi, so dx = 0.02 cannot skip a pair).
std::vector<double> scan_roots(const std::function<double(double)>& f, double x_start, double f_start,
                               double dx, int count) {
  std::vector<double> roots;
  double a = x_start, fa = f_start;
  while (static_cast<int>(roots.size()) < count) {
    const double b = a + dx;
    const double fb = f(b);
    if (fb == 0.0) {
      roots.push_back(b);
      a = b + 1e-9;
      fa = f(a);
      continue;
    }
    if ((fa < 0.0) != (fb < 0.0)) roots.push_back(bisect(f, a, b));
    a = b;
    fa = fb;
  }
  return roots;
}

}  // namespace

double shear_to_p_speed_ratio_squared(double nu) {
  require_poisson(nu);
  return (1.0 - 2.0 * nu) / (2.0 * (1.0 - nu));
}

double lamb_radial_function(double xi, double nu) {
  const double b2 = shear_to_p_speed_ratio_squared(nu);
  if (xi == 0.0) return 0.0;
  return std::sin(xi) - 4.0 * b2 * std::sph_bessel(1u, xi);
}

std::vector<double> lamb_radial_roots(double nu, int count) {
  require_count(count);
  const double b2 = shear_to_p_speed_ratio_squared(nu);
  // F0(xi) / xi -> 1 - 4 beta^2 / 3 = (1 + nu) / (3 (1 - nu)) > 0 as xi -> 0: scanning
  // F0 / xi from that limit finds the fundamental even when nu -> -1 pushes it towards 0.
  auto g = [b2](double x) { return (std::sin(x) - 4.0 * b2 * std::sph_bessel(1u, x)) / x; };
  return scan_roots(g, 0.0, 1.0 - 4.0 * b2 / 3.0, 0.02, count);
}

double lamb_breathing_frequency(double p_wave_speed, double radius, double nu, int overtone) {
  require_positive("vp", p_wave_speed, "m/s");
  require_positive("radius", radius, "m");
  if (overtone < 0 || overtone > 999)
    throw InputError("overtone", "got " + std::to_string(overtone), "0 ... 999");
  const double xi = lamb_radial_roots(nu, overtone + 1).back();
  return xi * p_wave_speed / (constants::two_pi * radius);
}

BreathingModeCharacter lamb_breathing_character(double nu) {
  const double b2 = shear_to_p_speed_ratio_squared(nu);
  const double xi = lamb_radial_roots(nu, 1)[0];
  // Units: R = 1, M = lambda + 2 mu = 1.  u = j1(xi r), div u = xi j0(xi r), eps_rr = du/dr,
  // eps_thth = eps_phph = u / r; int div u dV = 4 pi u(1) (divergence theorem).
  const double mu = b2, lambda = 1.0 - 2.0 * b2, bulk = lambda + 2.0 * mu / 3.0;
  const int n = 2000;  // even
  double energy = 0.0, ux = 0.0, uu = 0.0, xx = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double r = static_cast<double>(i) / n;
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    double u = 0.0, du = xi / 3.0, div = xi, u_over_r = xi / 3.0;  // limits at r = 0
    if (i > 0) {
      const double x = xi * r;
      const double j0 = std::sph_bessel(0u, x), j1 = std::sph_bessel(1u, x);
      u = j1;
      du = xi * (j0 - 2.0 * j1 / x);
      div = xi * j0;
      u_over_r = j1 / r;
    }
    const double shell = 4.0 * constants::pi * r * r * w;
    energy += (lambda * div * div + 2.0 * mu * (du * du + 2.0 * u_over_r * u_over_r)) * shell;
    ux += u * r * shell;
    uu += u * u * shell;
    xx += r * r * shell;
  }
  const double g = 4.0 * constants::pi * std::sph_bessel(1u, xi);
  const double volume = 4.0 / 3.0 * constants::pi;
  // The common Simpson factor h/3 cancels in both ratios except in the energy: restore it.
  const double h3 = 1.0 / (3.0 * n);
  return {bulk * g * g / (volume * energy * h3), ux * ux / (uu * xx)};
}

// Traction-free conditions for the spheroidal field of order n at r = R = 1, v_s = 1, mu = 1,
// so that eta = k (shear wavenumber) and h = beta eta (P wavenumber):
//   phi = A j_n(h r) Y,  psi = B j_n(k r) Y,  u = grad phi + curl curl (r psi)
//   U(r) = A h j_n'(h r) + B n(n+1) j_n(k r)/r,   V(r) = A j_n(h r)/r + B [j_n(k r)/r + k j_n'(k r)]
//   sigma_rr / mu:     A [2 h^2 j_n''(h) - (lambda/mu) h^2 j_n(h)] + B 2 n(n+1) [k j_n'(k) - j_n(k)]
//   sigma_rtheta / mu: A [2 h j_n'(h) - 2 j_n(h)] + B [k^2 j_n''(k) + (n(n+1) - 2) j_n(k)]
double spheroidal_determinant(int n, double eta, double nu) {
  if (n < 1) throw InputError("angular order", "got " + std::to_string(n), ">= 1 (n = 0 is lamb_radial_function)");
  const double b2 = shear_to_p_speed_ratio_squared(nu);
  const double lam_over_mu = 1.0 / b2 - 2.0;
  const double k = eta, h = std::sqrt(b2) * eta;
  const SphBessel P = sph_bessel_derivs(n, h), S = sph_bessel_derivs(n, k);
  const double nn = n * (n + 1.0);
  const double a11 = 2.0 * h * h * P.d2j - lam_over_mu * h * h * P.j;
  const double a12 = 2.0 * nn * (k * S.dj - S.j);
  const double a21 = 2.0 * h * P.dj - 2.0 * P.j;
  const double a22 = k * k * S.d2j + (nn - 2.0) * S.j;
  return a11 * a22 - a12 * a21;
}

std::vector<double> spheroidal_roots(int n, double nu, int count) {
  require_count(count);
  shear_to_p_speed_ratio_squared(nu);
  auto f = [n, nu](double x) { return spheroidal_determinant(n, x, nu); };
  // D_n vanishes like a power of eta at 0; start the scan just above it.
  const double x0 = 1e-3;
  return scan_roots(f, x0, f(x0), 0.02, count);
}

double toroidal_function(int n, double eta) {
  if (n < 1) throw InputError("angular order", "got " + std::to_string(n), ">= 1");
  return (n - 1.0) * std::sph_bessel(static_cast<unsigned>(n), eta) -
         eta * std::sph_bessel(static_cast<unsigned>(n + 1), eta);
}

std::vector<double> toroidal_roots(int n, int count) {
  require_count(count);
  if (n < 2) throw InputError("angular order", "got " + std::to_string(n), ">= 2 (n = 1 is a rigid rotation)");
  auto f = [n](double x) { return toroidal_function(n, x); };
  const double x0 = 1e-3;
  return scan_roots(f, x0, f(x0), 0.02, count);
}

double quadrupole_frequency(double p_wave_speed, double radius, double nu) {
  require_positive("vp", p_wave_speed, "m/s");
  require_positive("radius", radius, "m");
  const double vs = p_wave_speed * std::sqrt(shear_to_p_speed_ratio_squared(nu));
  return spheroidal_roots(2, nu, 1)[0] * vs / (constants::two_pi * radius);
}

double toroidal_quadrupole_frequency(double p_wave_speed, double radius, double nu) {
  require_positive("vp", p_wave_speed, "m/s");
  require_positive("radius", radius, "m");
  const double vs = p_wave_speed * std::sqrt(shear_to_p_speed_ratio_squared(nu));
  return toroidal_roots(2, 1)[0] * vs / (constants::two_pi * radius);
}

double lowest_sphere_frequency(double p_wave_speed, double radius, double nu) {
  require_positive("vp", p_wave_speed, "m/s");
  require_positive("radius", radius, "m");
  const double b = std::sqrt(shear_to_p_speed_ratio_squared(nu));
  // Fundamentals in units of omega R / v_p.  Low orders suffice: the fundamental of order n
  // grows with n (roughly like n for large n), and the scan covers the orders that compete for
  // the minimum over -1 < nu < 0.5 (0S1 for strongly auxetic nu, 0S2 for nu < ~-0.1, 0T2 above).
  double xi = lamb_radial_roots(nu, 1)[0];
  for (int n = 1; n <= 6; ++n) xi = std::min(xi, b * spheroidal_roots(n, nu, 1)[0]);
  for (int n = 2; n <= 6; ++n) xi = std::min(xi, b * toroidal_roots(n, 1)[0]);
  return xi * p_wave_speed / (constants::two_pi * radius);
}

double equal_volume_radius(double a, double b, double c) {
  require_positive("axes", a, "m");
  require_positive("axes", b, "m");
  require_positive("axes", c, "m");
  return std::cbrt(a * b * c / 8.0);
}

}  // namespace rubblequake::modal
