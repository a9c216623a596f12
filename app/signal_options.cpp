#include "signal_options.h"

#include <ostream>

#include "parameters.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/core/physical_ranges.h"

namespace rubblequake::app {

void declare_diffusion_options(Options& o, const std::string& width_help, const std::string& width_default) {
  // Help and defaults from the parameter-file declarations (one place for both).
  option_from_parameter(o, "diffusivity", "K", "Seismic properties/Diffusivity");
  option_from_parameter(o, "frequency", "f", "Seismic properties/Seismic frequency");
  option_from_parameter(o, "quality", "Q", "Seismic properties/Quality factor");
  o.value("source-width", "sigma", width_help, width_default);
}

diffusion::DiffusionParameters read_diffusion_options(const Options& o, bool width_positive) {
  diffusion::DiffusionParameters p;
  p.diffusivity = o.number("diffusivity");
  p.frequency = o.number("frequency");
  p.quality = o.number("quality");
  p.source_width = o.number("source-width");
  require_positive("--diffusivity", p.diffusivity, "m^2/s");
  require_positive("--frequency", p.frequency, "Hz");
  if (!(p.quality > 0)) throw InputError("--quality", "got " + format_number(p.quality), "> 0, or inf");
  if (width_positive) require_positive("--source-width", p.source_width, "m");
  else require_non_negative("--source-width", p.source_width, "m");
  return p;
}

void declare_impactor_options(Options& o) {
  o.value("impactor-diameter", "D", "impactor diameter, m (enables energy, gamma, amplitude)");
  option_from_parameter(o, "impactor-density", "rho", "Impactor/Density");
  option_from_parameter(o, "impact-velocity", "v", "Seismic properties/Impact velocity");
  option_from_parameter(o, "efficiency", "eta", "Seismic properties/Seismic efficiency");
  option_from_parameter(o, "surface-density", "rho_a", "Source/Surface density");
  option_from_parameter(o, "surface-gravity", "g", "Body/Surface gravity");
}

std::optional<ImpactorShaking> read_impactor_options(const Options& o, double volume, double frequency) {
  if (!o.given("impactor-diameter")) return std::nullopt;
  ImpactorShaking s;
  s.impactor.diameter = o.number("impactor-diameter");
  s.impactor.density = o.number("impactor-density");
  s.impactor.velocity = o.number("impact-velocity");
  physical::require("--impactor-diameter", s.impactor.diameter, physical::impactor_diameter);
  require_positive("--impactor-density", s.impactor.density, "kg/m^3");
  require_positive("--impact-velocity", s.impactor.velocity, "m/s");
  s.props.efficiency = o.number("efficiency");
  require_in_range("--efficiency", s.props.efficiency, 1e-300, 1.0, "");
  s.model.volume = volume;
  s.model.surface_density = o.number("surface-density");
  s.model.surface_gravity = o.number("surface-gravity");
  s.model.frequency = frequency;
  require_positive("--surface-density", s.model.surface_density, "kg/m^3");
  require_positive("--surface-gravity", s.model.surface_gravity, "m/s^2");
  return s;
}

void add_signal(nlohmann::ordered_json& j, const std::vector<double>& times, const std::vector<double>& values,
                const diffusion::SignalMetrics& m) {
  j["times"] = times;
  j["values"] = values;
  j["peak_time"] = m.peak_time;
  j["peak_value"] = m.peak_value;
  j["fall_off_time"] = m.fall_off_time;
  j["integral"] = m.integral;
}

diffusion::Shaking add_shaking(nlohmann::ordered_json& j, const ImpactorShaking& s, double peak_value, diffusion::EnergyNormalisation norm) {
  const diffusion::Shaking sh =
      diffusion::shaking_from_peak(peak_value, s.impactor.seismic_energy(s.props.efficiency), s.model);
  j["impactor_diameter"] = s.impactor.diameter;
  j["normalisation"] = diffusion::to_string(norm);
  j["normalisation_factor"] = s.model.normalisation_factor;
  j["seismic_energy"] = sh.seismic_energy;
  j["peak_energy_density"] = sh.energy_density;
  j["peak_specific_energy"] = sh.specific_energy;
  j["a_max"] = sh.acceleration;
  j["gamma"] = sh.gamma;
  j["amplitude"] = sh.amplitude;
  return sh;
}

void print_shaking(std::ostream& out, const diffusion::Shaking& sh, const std::string& normalisation) {
  out << "seismic energy E_i = " << format_number(sh.seismic_energy) << " J\n"
      << "peak specific energy " << format_number(sh.specific_energy) << " J/kg (" << normalisation << ")\n"
      << "Gamma = " << format_number(sh.gamma) << ", a_max = " << format_number(sh.acceleration) << " m/s^2, A = "
      << format_number(sh.amplitude) << " m\n";
}

void declare_curved_options(Options& o) {
  o.value("curved-axes", "A,B,C",
          "FULL lengths of the principal axes of the meshed ellipsoid (centred at the origin), as every --axes: "
          "curved P2 boundary")
      .value("curved-ellipsoid", "a,b,c", "the same by its SEMI-axes (a = A/2; deprecated, use --curved-axes)");
}

std::optional<Vec3> read_curved_options(const Options& o, std::ostream& warnings) {
  if (o.given("curved-axes") && o.given("curved-ellipsoid"))
    throw InputError("--curved-axes", "given together with --curved-ellipsoid", "one of them (full or semi-axes)");
  if (o.given("curved-ellipsoid")) {
    const Vec3 semi = o.vec3("curved-ellipsoid");
    for (double a : semi) require_positive("--curved-ellipsoid", a, "m");
    warnings << "rubblequake: warning: --curved-ellipsoid takes semi-axes and is deprecated; use --curved-axes with "
                "full lengths\n";
    return Vec3{2 * semi[0], 2 * semi[1], 2 * semi[2]};  // FemOptions::curved_axes are full lengths
  }
  if (!o.given("curved-axes")) return std::nullopt;
  const Vec3 full = o.vec3("curved-axes");
  for (double a : full) require_positive("--curved-axes", a, "m (full lengths)");
  return full;
}

}  // namespace rubblequake::app
