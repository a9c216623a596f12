#pragma once
// The paper's reference configurations, mapped into the cuboid frame [0,L]x[0,W]x[0,H].
//
// The paper's body is the ellipsoid with full axes 535 x 294 x 209 m spinning about its short
// (z) axis; its patch centres are X1 = (267.5, 0, 0), X2 = (0, 147, 0), X3 = (0, 0, 104.5) m
// from the centre (sec:location).  In the cuboid these are the centres of the faces x = L,
// y = W and z = H.  "An impact 50 m east along the equator" of X (fig:signature) is taken as
// the point 50 m from X along +x on the same face (the equator of the cuboid is z = H/2).
#include <string>

#include "rubblequake/core/properties.h"
#include "rubblequake/diffusion/cuboid_signal.h"

namespace rubblequake::diffusion {

/// How the cuboid approximating the ellipsoid is chosen.
enum class CuboidChoice {
  BoundingBox,  ///< L x W x H = the ellipsoid's full axes (535 x 294 x 209 m)
  EqualVolume   ///< same aspect ratios, volume of the ellipsoid: axes * (pi/6)^(1/3)
};
CuboidChoice parse_cuboid_choice(const std::string& name);
std::string to_string(CuboidChoice c);
Cuboid cuboid_for(const Body& body, CuboidChoice choice);

/// Patch centre X1, X2 or X3 (index 1..3) on the cuboid's faces.
Vec3 patch_point(const Cuboid& box, int index);
/// Parses "X1" | "X2" | "X3" | "x,y,z"; InputError(parameter) otherwise.
Vec3 parse_point(const std::string& parameter, const std::string& text, const Cuboid& box);

/// Maps a point of the ellipsoid centred at the origin with full axes `axes` (a point on its
/// surface or inside it) into the cuboid frame: the point is scaled to the unit ball,
/// (x/a, y/b, z/c), pushed radially onto the cube [-1,1]^3 (surface points to the cube's
/// surface), and the cube is stretched onto [0,L]x[0,W]x[0,H].  The ends of the axes go to the
/// centres of the faces (X1, X2, X3), the equator z = 0 to the cuboid's equator z = H/2.
Vec3 ellipsoid_to_cuboid(const Vec3& point, const Vec3& axes, const Cuboid& box);

/// The fig:signature configuration: receiver at X2, source 50 m east of it along +x.
struct SignatureCase {
  Vec3 receiver;
  Vec3 source;
  /// P-wave travel time over 50 m in basalt (3 km/s), the paper's time unit tau = t / t_unit.
  static constexpr double time_unit = 50.0 / 3000.0;
};
SignatureCase signature_case(const Cuboid& box, double offset = 50.0);

}  // namespace rubblequake::diffusion
