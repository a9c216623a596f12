#include "rubblequake/core/properties.h"

#include <cmath>
#include <limits>

#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/core/physical_ranges.h"

namespace rubblequake {

double SeismicProperties::damping_rate() const {
  if (std::isinf(quality)) return 0.0;
  return constants::two_pi * frequency / quality;
}

void SeismicProperties::validate() const {
  physical::require("impact-velocity", impact_velocity, physical::impact_speed);
  if (!(quality > 0.0)) throw InputError("quality", "got " + format_number(quality), "> 0, or inf for no damping");
  physical::require("diffusivity", diffusivity, physical::diffusivity);
  require_in_range("efficiency", efficiency, std::numeric_limits<double>::min(), 1.0, "");
  physical::require("p-wave-speed", p_wave_speed, physical::wave_speed);
  physical::require("frequency", frequency, physical::frequency);
  physical::require("young-modulus", young_modulus, physical::young_modulus);
  physical::require("grain-density", grain_density, physical::density);
}

double Body::ellipsoid_volume() const {
  return constants::pi / 6.0 * axes[0] * axes[1] * axes[2];
}

void Body::validate() const {
  for (int i = 0; i < 3; ++i) physical::require("axes", axes[i], physical::body_length);
  physical::require("bulk-density", bulk_density, physical::density);
  require_positive("spin-period", spin_period, "s");
  physical::require("surface-gravity", surface_gravity, physical::gravity);
}

double Impactor::mass() const {
  return density * constants::pi / 6.0 * diameter * diameter * diameter;
}

double Impactor::kinetic_energy() const { return 0.5 * mass() * velocity * velocity; }

double Impactor::seismic_energy(double efficiency) const { return efficiency * kinetic_energy(); }

void Impactor::validate() const {
  physical::require("impactor-diameter", diameter, physical::impactor_diameter);
  physical::require("impactor-density", density, physical::density);
  physical::require("impact-velocity", velocity, physical::impact_speed);
}

}  // namespace rubblequake
