#pragma once
// Options shared by `signal` (closed-form cuboid) and `signal --model fem`: the diffusion
// parameters of eq. 2.1 and the impactor / shaking options of eqs. 2.5, 2.6, 2.10, each declared
// and validated once.
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "cli.h"
#include "rubblequake/core/properties.h"
#include "rubblequake/diffusion/cuboid_signal.h"
#include "rubblequake/diffusion/metrics.h"
#include "rubblequake/diffusion/shaking.h"

namespace rubblequake::app {

/// --curved-axes A,B,C (FULL lengths, the convention of every --axes) and its deprecated older
/// form --curved-ellipsoid a,b,c (SEMI-axes, kept for existing scripts): declares both.
void declare_curved_options(Options& o);
/// The full axis lengths of FemOptions::curved_axes from either option (none if neither):
/// --curved-axes as given, --curved-ellipsoid doubled, after one line on `warnings` that it is
/// deprecated.  InputError if both are given or a length is not positive.
std::optional<Vec3> read_curved_options(const Options& o, std::ostream& warnings);

/// --diffusivity, --frequency, --quality (and --source-width with the given help and default).
void declare_diffusion_options(Options& o, const std::string& width_help, const std::string& width_default);
/// Reads and checks them; sigma must be > 0 if width_positive, else >= 0.
diffusion::DiffusionParameters read_diffusion_options(const Options& o, bool width_positive);

/// --impactor-diameter, --impactor-density, --impact-velocity, --efficiency, --surface-density,
/// --surface-gravity.
void declare_impactor_options(Options& o);

struct ImpactorShaking {
  Impactor impactor;
  SeismicProperties props;
  diffusion::ShakingModel model;
};
/// The impactor and shaking model if --impactor-diameter is given (volume and frequency set by
/// the caller: each body's own V, the signal's f).
std::optional<ImpactorShaking> read_impactor_options(const Options& o, double volume, double frequency);
/// Adds times, values, peak_time, peak_value, fall_off_time and integral to the JSON object (the
/// keys both models print).
void add_signal(nlohmann::ordered_json& j, const std::vector<double>& times, const std::vector<double>& values,
                const diffusion::SignalMetrics& m);
/// Adds impactor_diameter, seismic_energy, peak_energy_density, peak_specific_energy, a_max,
/// gamma, amplitude (and the normalisation) to the JSON object; returns the shaking.
diffusion::Shaking add_shaking(nlohmann::ordered_json& j, const ImpactorShaking& s, double peak_value, diffusion::EnergyNormalisation norm);
/// The human-readable lines for the same.
void print_shaking(std::ostream& out, const diffusion::Shaking& sh, const std::string& normalisation);

}  // namespace rubblequake::app
