#include "rubblequake/modal/material.h"

#include <cmath>

#include "rubblequake/core/errors.h"

namespace rubblequake::modal {
namespace {
void require_poisson(double nu) {
  if (!(nu > -1.0 && nu < 0.5))
    throw InputError("poisson", "got " + format_number(nu), "-1 < nu < 0.5");
}
}  // namespace

Lame lame_from_p_wave_speed(double p_wave_speed, double nu, double density) {
  require_positive("vp", p_wave_speed, "m/s");
  require_poisson(nu);
  require_positive("density", density, "kg/m^3");
  const double M = density * p_wave_speed * p_wave_speed;
  return {M * nu / (1.0 - nu), M * (1.0 - 2.0 * nu) / (2.0 * (1.0 - nu))};
}

double p_wave_modulus_from_young(double young, double nu) {
  require_positive("young-modulus", young, "Pa");
  require_poisson(nu);
  return young * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu));
}

double young_from_p_wave_modulus(double p_wave_modulus, double nu) {
  require_positive("p-wave-modulus", p_wave_modulus, "Pa");
  require_poisson(nu);
  return p_wave_modulus * (1.0 + nu) * (1.0 - 2.0 * nu) / (1.0 - nu);
}

double bulk_modulus(const Lame& l) { return l.lambda + 2.0 * l.mu / 3.0; }

double young_from_bar_velocity(double bar_velocity, double density) {
  require_positive("vp", bar_velocity, "m/s");
  require_positive("density", density, "kg/m^3");
  return density * bar_velocity * bar_velocity;
}

double p_wave_speed_from_bar_velocity(double bar_velocity, double nu) {
  require_positive("vp", bar_velocity, "m/s");
  require_poisson(nu);
  return bar_velocity * std::sqrt((1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu)));
}

double p_wave_speed(double quoted_speed, double nu, SpeedConvention convention) {
  if (convention == SpeedConvention::Bar) return p_wave_speed_from_bar_velocity(quoted_speed, nu);
  require_positive("vp", quoted_speed, "m/s");
  require_poisson(nu);
  return quoted_speed;
}

double confining_pressure(double density, double gravity, double depth) {
  require_positive("density", density, "kg/m^3");
  require_positive("gravity", gravity, "m/s^2");
  require_non_negative("depth", depth, "m");
  return density * gravity * depth;
}

double hardin_richart_modulus(double coefficient_B, double e_c, double void_ratio, double pressure) {
  require_positive("hardin-richart-B", coefficient_B, "Pa^(1/2)");
  require_non_negative("void-ratio", void_ratio, "");
  if (!(e_c > void_ratio))
    throw InputError("hardin-richart-e_c", "got " + format_number(e_c), "> void ratio " + format_number(void_ratio));
  require_non_negative("pressure", pressure, "Pa");
  const double d = e_c - void_ratio;
  return coefficient_B * d * d / (1.0 + void_ratio) * std::sqrt(pressure);
}

double hardin_richart_p_wave_speed(double coefficient_B, double e_c, double void_ratio, double pressure,
                                   double density) {
  require_positive("density", density, "kg/m^3");
  return std::sqrt(hardin_richart_modulus(coefficient_B, e_c, void_ratio, pressure) / density);
}

double extrapolate_p_wave_speed(double v_ref, double p_ref, double pressure) {
  require_positive("reference vp", v_ref, "m/s");
  require_positive("reference pressure", p_ref, "Pa");
  require_non_negative("pressure", pressure, "Pa");
  return v_ref * std::pow(pressure / p_ref, 0.25);
}

double void_ratio_from_porosity(double porosity) {
  if (!(porosity >= 0.0 && porosity < 1.0))
    throw InputError("porosity", "got " + format_number(porosity), "0 <= porosity < 1");
  return porosity / (1.0 - porosity);
}

double seismic_diffusivity(double p_wave_speed, double mean_free_path) {
  require_positive("vp", p_wave_speed, "m/s");
  require_positive("mean-free-path", mean_free_path, "m");
  return p_wave_speed * mean_free_path / 3.0;
}

double p_wave_speed_from_diffusivity(double diffusivity, double mean_free_path) {
  require_positive("diffusivity", diffusivity, "m^2/s");
  require_positive("mean-free-path", mean_free_path, "m");
  return 3.0 * diffusivity / mean_free_path;
}

}  // namespace rubblequake::modal
