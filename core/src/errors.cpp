#include "rubblequake/core/errors.h"
#include "rubblequake/core/physical_ranges.h"

#include <cmath>
#include <cstdio>

namespace rubblequake {

InputError::InputError(std::string parameter, const std::string& problem, std::string allowed)
    : std::runtime_error(parameter + ": " + problem + " (allowed: " + allowed + ")"),
      parameter_(std::move(parameter)),
      problem_(problem),
      allowed_(std::move(allowed)) {}

std::string format_number(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void require_positive(const std::string& parameter, double value, const std::string& unit) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw InputError(parameter, "got " + format_number(value), "> 0" + (unit.empty() ? "" : " " + unit));
}

void require_non_negative(const std::string& parameter, double value, const std::string& unit) {
  if (!(value >= 0.0) || !std::isfinite(value))
    throw InputError(parameter, "got " + format_number(value), ">= 0" + (unit.empty() ? "" : " " + unit));
}

void require_in_range(const std::string& parameter, double value, double lo, double hi,
                      const std::string& unit) {
  if (!(value >= lo && value <= hi))
    throw InputError(parameter, "got " + format_number(value),
                     "[" + format_number(lo) + ", " + format_number(hi) + "]" +
                         (unit.empty() ? "" : " " + unit));
}

}  // namespace rubblequake

namespace rubblequake::physical {

std::string describe(const Range& r) {
  return "[" + format_number(r.lo) + ", " + format_number(r.hi) + "] " + r.unit + " (" + r.reason + ")";
}

void require(const std::string& parameter, double value, const Range& r) {
  if (!(value >= r.lo && value <= r.hi)) throw InputError(parameter, "got " + format_number(value), describe(r));
}

}  // namespace rubblequake::physical
