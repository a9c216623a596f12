#include "rubblequake/diffusion/shaking.h"

#include <cmath>

#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/core/physical_ranges.h"
#include "rubblequake/diffusion/metrics.h"

namespace rubblequake::diffusion {

EnergyNormalisation parse_normalisation(const std::string& name) {
  if (name == "conserving") return EnergyNormalisation::Conserving;
  if (name == "paper-implied") return EnergyNormalisation::PaperImplied;
  throw InputError("normalisation", "unknown value '" + name + "'", "conserving | paper-implied");
}

std::string to_string(EnergyNormalisation n) {
  return n == EnergyNormalisation::Conserving ? "conserving" : "paper-implied";
}

void ShakingModel::validate() const {
  physical::require("volume", volume, physical::body_volume);
  physical::require("surface-density", surface_density, physical::density);
  physical::require("surface-gravity", surface_gravity, physical::gravity);
  physical::require("frequency", frequency, physical::frequency);
  require_positive("normalisation factor", normalisation_factor, "");
}

Shaking shaking_from_peak(double peak_epsilon, double seismic_energy, const ShakingModel& m) {
  m.validate();
  require_non_negative("peak eps", peak_epsilon, "(mean-normalised)");
  require_non_negative("seismic energy", seismic_energy, "J");
  const double omega = constants::two_pi * m.frequency;
  Shaking s;
  s.seismic_energy = seismic_energy;
  s.energy_density = m.normalisation_factor * seismic_energy / m.volume * peak_epsilon;
  s.specific_energy = s.energy_density / m.surface_density;
  s.amplitude = std::sqrt(2.0 * s.energy_density / m.surface_density) / omega;  // eq. 2.5
  s.acceleration = s.amplitude * omega * omega;
  s.gamma = s.acceleration / m.surface_gravity;  // eq. 2.6
  return s;
}

double paper_implied_factor(const Cuboid& box, const DiffusionParameters& params,
                            const SeismicProperties& props, const Impactor& impactor_template,
                            const ShakingModel& model, double d_min) {
  const Vec3 source{box.length / 2, box.width, box.height / 2};
  const Vec3 farthest{0.0, 0.0, 0.0};  // a corner of the opposite face
  const CuboidSignal signal(box, params, source, farthest);
  const SignalMetrics met = compute_metrics(signal);
  Impactor imp = impactor_template;
  imp.diameter = d_min;
  ShakingModel conserving = model;
  conserving.normalisation_factor = 1.0;
  const Shaking s = shaking_from_peak(met.peak_value, imp.seismic_energy(props.efficiency), conserving);
  // Gamma scales as sqrt(N): Gamma_N = sqrt(N) Gamma_1.
  return 1.0 / (s.gamma * s.gamma);
}

}  // namespace rubblequake::diffusion
