#include "rubblequake/diffusion/paper_cases.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"

namespace rubblequake::diffusion {

CuboidChoice parse_cuboid_choice(const std::string& name) {
  if (name == "bounding-box") return CuboidChoice::BoundingBox;
  if (name == "equal-volume") return CuboidChoice::EqualVolume;
  throw InputError("cuboid", "unknown choice '" + name + "'", "bounding-box | equal-volume");
}

std::string to_string(CuboidChoice c) {
  return c == CuboidChoice::BoundingBox ? "bounding-box" : "equal-volume";
}

Cuboid cuboid_for(const Body& body, CuboidChoice choice) {
  body.validate();
  const double s = choice == CuboidChoice::BoundingBox ? 1.0 : std::cbrt(constants::pi / 6.0);
  return Cuboid{body.axes[0] * s, body.axes[1] * s, body.axes[2] * s};
}

Vec3 patch_point(const Cuboid& b, int index) {
  switch (index) {
    case 1: return {b.length, b.width / 2, b.height / 2};
    case 2: return {b.length / 2, b.width, b.height / 2};
    case 3: return {b.length / 2, b.width / 2, b.height};
    default: throw InputError("patch", "X" + std::to_string(index) + " does not exist", "X1, X2 or X3");
  }
}

Vec3 parse_point(const std::string& parameter, const std::string& text, const Cuboid& box) {
  if (text == "X1" || text == "X2" || text == "X3") return patch_point(box, text[1] - '0');
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t pos = 0;
      v.push_back(std::stod(item, &pos));
      if (pos != item.size()) throw std::invalid_argument("x");
    } catch (const std::exception&) {
      throw InputError(parameter, "'" + text + "' is not a point", "X1 | X2 | X3 | x,y,z in m");
    }
  }
  if (v.size() != 3) throw InputError(parameter, "'" + text + "' is not a point", "X1 | X2 | X3 | x,y,z in m");
  return {v[0], v[1], v[2]};
}

Vec3 ellipsoid_to_cuboid(const Vec3& p, const Vec3& axes, const Cuboid& box) {
  Vec3 q{2.0 * p[0] / axes[0], 2.0 * p[1] / axes[1], 2.0 * p[2] / axes[2]};
  const double r = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
  if (r > 1.0 + 1e-6)  // mesh vertices lie on the surface up to rounding
    throw InputError("point", "(" + format_number(p[0]) + ", " + format_number(p[1]) + ", " + format_number(p[2]) +
                                  ") m lies outside the ellipsoid",
                     "x^2/a^2 + y^2/b^2 + z^2/c^2 <= 1 with semi-axes " + format_number(axes[0] / 2) + ", " +
                         format_number(axes[1] / 2) + ", " + format_number(axes[2] / 2) + " m");
  const double m = std::max({std::fabs(q[0]), std::fabs(q[1]), std::fabs(q[2])});
  if (m > 0.0)
    for (double& c : q) c *= r / m;  // same direction, same relative depth, on the cube
  Vec3 out;
  for (int k = 0; k < 3; ++k) out[k] = std::clamp(0.5 * (1.0 + q[k]) * box.extent(k), 0.0, box.extent(k));
  return out;
}

SignatureCase signature_case(const Cuboid& box, double offset) {
  SignatureCase c;
  c.receiver = patch_point(box, 2);
  c.source = {c.receiver[0] + offset, c.receiver[1], c.receiver[2]};
  box.require_inside("impact offset", c.source);
  return c;
}

}  // namespace rubblequake::diffusion
