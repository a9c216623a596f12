#include "rubblequake/core/properties.h"

#include <cmath>
#include <limits>

#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"

namespace rubblequake {

double SeismicProperties::damping_rate() const {
  if (std::isinf(quality)) return 0.0;
  return constants::two_pi * frequency / quality;
}

void SeismicProperties::validate() const {
  require_positive("impact-velocity", impact_velocity, "m/s");
  if (!(quality > 0.0)) throw InputError("quality", "got " + format_number(quality), "> 0, or inf for no damping");
  require_positive("diffusivity", diffusivity, "m^2/s");
  require_in_range("efficiency", efficiency, std::numeric_limits<double>::min(), 1.0, "");
  require_positive("p-wave-speed", p_wave_speed, "m/s");
  require_positive("frequency", frequency, "Hz");
  require_positive("young-modulus", young_modulus, "Pa");
  require_positive("grain-density", grain_density, "kg/m^3");
}

double Body::ellipsoid_volume() const {
  return constants::pi / 6.0 * axes[0] * axes[1] * axes[2];
}

void Body::validate() const {
  for (int i = 0; i < 3; ++i) require_positive("axes", axes[i], "m");
  require_positive("bulk-density", bulk_density, "kg/m^3");
  require_positive("spin-period", spin_period, "s");
  require_positive("surface-gravity", surface_gravity, "m/s^2");
}

double Impactor::mass() const {
  return density * constants::pi / 6.0 * diameter * diameter * diameter;
}

double Impactor::kinetic_energy() const { return 0.5 * mass() * velocity * velocity; }

double Impactor::seismic_energy(double efficiency) const { return efficiency * kinetic_energy(); }

void Impactor::validate() const {
  require_positive("impactor-diameter", diameter, "m");
  require_positive("impactor-density", density, "kg/m^3");
  require_positive("impact-velocity", velocity, "m/s");
}

}  // namespace rubblequake
