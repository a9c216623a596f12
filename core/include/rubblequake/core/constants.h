#pragma once
// Physical constants and unit conversions.  rubblequake works in SI units everywhere
// (m, s, kg, J, m^2/s); the paper quotes km^2/s for the diffusivity and years for times,
// and these helpers convert at the edges.
namespace rubblequake::constants {

inline constexpr double pi = 3.14159265358979323846;
inline constexpr double two_pi = 2.0 * pi;
/// Julian year in seconds (365.25 d).
inline constexpr double seconds_per_year = 365.25 * 86400.0;
/// 1 km^2/s in m^2/s.
inline constexpr double km2_per_s = 1.0e6;
/// Standard gravity of the Earth, m/s^2.
inline constexpr double g_earth = 9.80665;

}  // namespace rubblequake::constants
