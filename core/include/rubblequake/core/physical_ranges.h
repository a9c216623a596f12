#pragma once
// The physical ranges of the quantities a user gives (parameter files, command-line options,
// value types built by a research code).  A value outside its range is an input error, refused
// where it enters with the parameter's name and the range, before any computation can turn it
// into an overflow (Body/Axes = 1e300 used to pass and fail two stages later as "amplitude = nan").
//
// The ranges are wide on purpose: they bound what any small-body study could mean, not what the
// paper uses (docs/parameters.md lists them with their reasons).
#include <string>

namespace rubblequake::physical {

struct Range {
  double lo, hi;       ///< inclusive bounds, in `unit`
  const char* unit;    ///< SI unit, as the user writes it
  const char* reason;  ///< one phrase: what the bounds are
};

/// Axes of a body, collision radius: a 1 m boulder to a 1000 km dwarf planet (Ceres: 940 km).
inline constexpr Range body_length{1.0, 1.0e6, "m", "a 1 m boulder to a 1000 km dwarf planet"};
/// Edges of a model domain (the cuboid of eq. 2.4, which tests shrink to a 1 m laboratory box).
inline constexpr Range domain_length{1.0e-3, 1.0e6, "m", "1 mm to 1000 km"};
/// Bulk, grain and impactor densities: from a fluffy comet (~100) to above osmium (22,590).
inline constexpr Range density{50.0, 2.5e4, "kg/m^3", "a porous comet to above osmium"};
/// Gravity at a surface: a 1 m body (~1e-7) to above Jupiter's cloud tops (24.8).
inline constexpr Range gravity{1.0e-9, 30.0, "m/s^2", "a metre-sized body to above Jupiter"};
/// Impact speed: 0.1 m/s to 100 km/s (solar-system impacts stay below ~72 km/s).
inline constexpr Range impact_speed{0.1, 1.0e5, "m/s", "0.1 m/s to 100 km/s"};
/// Any other speed (contact reference speeds, wall speeds).
inline constexpr Range speed{1.0e-6, 1.0e5, "m/s", "1 micrometre/s to 100 km/s"};
/// Seismic wave speed (P-wave): regolith at mm/s to rock at 20 km/s.
inline constexpr Range wave_speed{1.0e-3, 2.0e4, "m/s", "1 mm/s to 20 km/s"};
/// Seismic diffusivity K_s.
inline constexpr Range diffusivity{1.0e-6, 1.0e9, "m^2/s", "1e-6 to 1e9 m^2/s"};
/// Seismic frequency: one cycle per 3 years to 10 kHz.
inline constexpr Range frequency{1.0e-8, 1.0e4, "Hz", "one cycle in 3 years to 10 kHz"};
/// Young's modulus: loose regolith (Pa) to diamond (~1e12).
inline constexpr Range young_modulus{1.0, 1.0e13, "Pa", "loose regolith to above diamond"};
/// Impactor diameters and size limits D_min, D_c, D_max: a micrometeoroid to a 1000 km body.
inline constexpr Range impactor_diameter{1.0e-6, 1.0e6, "m", "a micrometeoroid to a 1000 km body"};
/// Width of the Gaussian source, and any other length that may be 0.
inline constexpr Range source_width{0.0, 1.0e6, "m", "0 (a point) to 1000 km"};
/// Lifetime of a body, in years: a thousandth of a year to the age of the Solar System.
inline constexpr Range lifetime_years{1.0e-3, 4.6e9, "yr", "1e-3 yr to the age of the Solar System"};
/// Grain diameters of the bin.
inline constexpr Range grain_diameter{1.0e-6, 100.0, "m", "1 micrometre to 100 m"};
/// Lengths of the bin's box (x, y, height) and of its layers.
inline constexpr Range bin_length{1.0e-5, 1.0e5, "m", "10 micrometres to 100 km"};
/// Durations and intervals that may be 0 (settling caps, budgets, outputs): up to 10 Myr.
inline constexpr Range duration{0.0, 3.2e14, "s", "0 to 10 Myr"};
/// Volume of a body: a 1 mm cube to a 1000 km ellipsoid.
inline constexpr Range body_volume{1.0e-9, 1.0e18, "m^3", "1 mm^3 to a 1000 km body"};
/// Spin period: 1 minute (faster than any rubble pile, which stays above ~2.2 h) to 1e10 s.
inline constexpr Range spin_period{60.0, 1.0e10, "s", "1 minute to 300 years"};
/// Gravity of the bin (preparation at Earth's g, shaking at g_A); 0 is refused.
inline constexpr Range bin_gravity{1.0e-9, 100.0, "m/s^2", "a metre-sized body to 10 Earth g"};

/// Throws InputError(parameter, "got V", "[lo, hi] unit (reason)") unless lo <= value <= hi.
void require(const std::string& parameter, double value, const Range& range);

/// The range in words, as InputError's "allowed" part: "[1, 1e+06] m (a 1 m boulder to ...)".
std::string describe(const Range& range);

}  // namespace rubblequake::physical
