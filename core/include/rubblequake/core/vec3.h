#pragma once
#include <array>
#include <cmath>
#include <string>

namespace rubblequake {

/// A point or vector in metres.
using Vec3 = std::array<double, 3>;

inline double distance(const Vec3& a, const Vec3& b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace rubblequake
