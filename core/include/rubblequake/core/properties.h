#pragma once
// Value types shared by all stages: the seismic properties of the body (tab:properties of the
// paper), the body itself and the impactor.  All quantities are SI.
#include "rubblequake/core/vec3.h"

namespace rubblequake {

/// Seismic properties of a rubble-pile body (paper, tab:properties).
struct SeismicProperties {
  double impact_velocity = 1.0e4;  ///< v_i, m/s (tab:properties: 10 km/s)
  double quality = 1500.0;         ///< Q, dimensionless; +inf means no viscous damping
  double diffusivity = 2000.0;     ///< K_s, m^2/s (tab:properties: 0.002 km^2/s)
  double efficiency = 1.0e-7;      ///< seismic efficiency eta, eq. 2.10
  double p_wave_speed = 8.0;       ///< v_p, m/s
  double frequency = 0.0197;       ///< seismic frequency f, Hz (eq. 2.14)
  double young_modulus = 8.0e4;    ///< Y, Pa (eq. 2.9 with v_p = 8 m/s)
  double grain_density = 3200.0;   ///< rho of tab:properties ("bulk density" there), kg/m^3

  /// Damping rate of eq. 2.1, 2 pi f / Q, in 1/s (0 when Q is infinite).
  double damping_rate() const;
  /// Throws InputError naming the first parameter out of range.
  void validate() const;
};

/// The asteroid: an Itokawa-like triaxial ellipsoid by default (paper, sec:results).
struct Body {
  Vec3 axes{535.0, 294.0, 209.0};  ///< full lengths of the principal axes, m
  double bulk_density = 1900.0;    ///< kg/m^3 (Itokawa, sec:slope)
  double spin_period = 12.132 * 3600.0;  ///< s
  double surface_gravity = 8.5e-5;  ///< g at the patch, m/s^2 (sec:slope)

  /// Volume of the ellipsoid, m^3.
  double ellipsoid_volume() const;
  void validate() const;
};

/// The impactor: a sphere of diameter D.
struct Impactor {
  double diameter = 0.1;     ///< m
  double density = 3200.0;   ///< kg/m^3 (chondritic)
  double velocity = 1.0e4;   ///< m/s

  double mass() const;
  double kinetic_energy() const;
  /// Seismic energy E_i = eta E_k, eq. 2.10, in J.
  double seismic_energy(double efficiency) const;
  void validate() const;
};

}  // namespace rubblequake
