#include "rubblequake/history/population.h"

#include <cmath>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/physical_ranges.h"

namespace rubblequake::history {

void PopulationModel::validate() const {
  require_positive("population C_d", c_d, "objects (d > 1 km)");
  require_positive("population slope", slope, "");
  require_positive("intrinsic collision probability", intrinsic_probability, "km^-2 yr^-1");
}

double PopulationModel::cumulative(double d) const { return c_d * std::pow(d * 1e-3, -slope); }

double PopulationModel::objects_between(double lo, double hi) const { return cumulative(lo) - cumulative(hi); }

double PopulationModel::expected_impacts(double lo, double hi, double radius, double lifetime) const {
  const double r_km = radius * 1e-3;
  const double t_yr = lifetime / (365.25 * 86400.0);
  return intrinsic_probability * r_km * r_km * t_yr * objects_between(lo, hi);
}

void BinEdges::validate() const {
  physical::require("d-min", d_min, physical::impactor_diameter);
  physical::require("d-cut", d_cut, physical::impactor_diameter);
  physical::require("d-max", d_max, physical::impactor_diameter);
  if (!(d_cut > d_min) || !std::isfinite(d_cut))
    throw InputError("d-cut", "got " + format_number(d_cut) + " m", "> d-min = " + format_number(d_min) + " m");
  if (!(d_max > d_cut) || !std::isfinite(d_max))
    throw InputError("d-max", "got " + format_number(d_max) + " m", "> d-cut = " + format_number(d_cut) + " m");
}

Populations populations(const PopulationModel& m, const BinEdges& b, double radius, double lifetime) {
  m.validate();
  b.validate();
  physical::require("collision radius", radius, physical::body_length);
  require_positive("lifetime", lifetime, "s");
  Populations p;
  for (int bin = 1; bin <= 2; ++bin) {
    p.objects[bin - 1] = m.objects_between(b.lo(bin), b.hi(bin));
    p.expected[bin - 1] = m.expected_impacts(b.lo(bin), b.hi(bin), radius, lifetime);
  }
  return p;
}

}  // namespace rubblequake::history
