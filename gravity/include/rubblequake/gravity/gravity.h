#pragma once
// rubblequake::gravity — the gravity at a surface point of the body: the attraction of a
// homogeneous ellipsoid (closed form) or of a shape model (polyhedron, Werner & Scheeres 1996),
// the centrifugal acceleration of the spin about the body's short (z) axis, the effective
// gravity and the local slope.  Pure C++ (no deal.II, no LAMMPS).  docs/gravity.md.
//
// Frame: the BODY frame of the other stages — centred at the body's centre, axes along the
// principal axes, spin about +z.  Units SI.  Body::axes (core/properties.h) are FULL lengths;
// this library converts to semi-axes where it builds an ellipsoid.
#include <memory>
#include <string>
#include <vector>

#include "rubblequake/core/properties.h"
#include "rubblequake/core/vec3.h"
#include "rubblequake/gravity/ellipsoid.h"
#include "rubblequake/gravity/polyhedron.h"

namespace rubblequake::gravity {

/// The attraction of a body: an ellipsoid or a polyhedron, behind one interface.
class GravityField {
 public:
  virtual ~GravityField() = default;
  virtual FieldSample field(const Vec3& x) const = 0;
  virtual std::vector<FieldSample> field(const std::vector<Vec3>& points, unsigned threads = 2) const;
  virtual double density() const = 0;
  virtual double volume() const = 0;
};

std::unique_ptr<GravityField> make_ellipsoid_field(const Vec3& semi_axes, double density);
std::unique_ptr<GravityField> make_polyhedron_field(const TriangleSurface& surface, double density);

/// Spin rate 2 pi / period, rad/s.  InputError("spin-period") unless period > 0 (inf: no spin).
double spin_rate(double spin_period);
/// Centrifugal acceleration omega^2 (x, y, 0) of a spin about z through the origin, m/s^2.
Vec3 centrifugal_acceleration(const Vec3& x, double spin_period);

/// Everything at one surface point.
struct SurfaceGravity {
  Vec3 point{0, 0, 0};
  Vec3 normal{0, 0, 1};         ///< outward unit normal
  Vec3 g{0, 0, 0};              ///< attraction, m/s^2
  Vec3 g_centrifugal{0, 0, 0};  ///< m/s^2
  Vec3 g_effective{0, 0, 0};    ///< g + g_centrifugal, m/s^2
  double potential = 0.0;       ///< U, m^2/s^2
  double g_magnitude() const;
  double g_centrifugal_magnitude() const;
  double g_effective_magnitude() const;
  double g_normal() const;  ///< -g_effective . n: the component pressing into the surface, m/s^2
  double slope_deg = 0.0;   ///< angle between -g_effective and the outward normal, degrees
};

/// Slope in degrees: the angle between -g_eff and the outward normal n (0 = level ground).
double slope_deg(const Vec3& g_effective, const Vec3& outward_normal);

SurfaceGravity surface_gravity(const GravityField& field, const Vec3& point, const Vec3& normal,
                               double spin_period);

/// At many surface points (with their outward normals) on `threads` threads.
std::vector<SurfaceGravity> surface_gravity(const GravityField& field, const std::vector<Vec3>& points,
                                            const std::vector<Vec3>& normals, double spin_period,
                                            unsigned threads = 2);

/// The built-in ellipsoid of `body` (Body::axes FULL lengths, Body::bulk_density, spin_period):
/// everything at `point`, which must lie on the surface (|sum x_i^2/a_i^2 - 1| <= 1e-6, else
/// InputError("point")).
SurfaceGravity ellipsoid_surface_gravity(const Body& body, const Vec3& body_frame_point);
/// |g_eff| at a surface point of the built-in ellipsoid of `body` (convenience for the history
/// and dem stages), m/s^2.
double effective_gravity_magnitude(const Body& body, const Vec3& body_frame_point);

/// Named receivers of the paper (sec:location): X1 (a/2,0,0), X2 (0,b/2,0), X3 (0,0,c/2) for full
/// axes (a,b,c).  InputError("point") for other names.
Vec3 named_point(const Body& body, const std::string& name);

// ---- the gravity the other stages use -------------------------------------------------------

/// Gravity at surface points of a body: the built-in ellipsoid of a Body, or a checked shape
/// model (polyhedron).  `at(point)` gives g, g_c, g_eff and the slope at a surface point (the
/// nearest facet's point within 1e-6 of the mean radius for a shape model; InputError("point")
/// farther away).  Copyable; thread-safe for concurrent `at` calls.
class SurfaceGravityModel {
 public:
  static SurfaceGravityModel ellipsoid(const Body& body);
  /// `surface` must pass check_surface; density kg/m^3; spin_period s (inf: none).
  static SurfaceGravityModel shape_model(const TriangleSurface& surface, double density, double spin_period);
  SurfaceGravity at(const Vec3& body_frame_point) const;

 private:
  SurfaceGravityModel() = default;
  Body body_;
  std::shared_ptr<const TriangleSurface> surface_;
  std::shared_ptr<const GravityField> field_;
  double spin_period_ = 0.0;
};

enum class GravityModel {
  Constant,  ///< one value everywhere (the paper: 8.5e-5 m/s^2 at every patch, sec:slope)
  Local      ///< |g_eff| of the body's ellipsoid at the surface point (this library)
};

/// The named gravity choice: "constant" (the paper's 8.5e-5 m/s^2), "constant:VALUE" (VALUE in
/// m/s^2) or "local".  History (Gamma = a/g, D_min) and the bin stage (g_A) both call
/// GravityChoice::at(body, point) so that they use the same value.
struct GravityChoice {
  GravityModel model = GravityModel::Constant;
  double constant_value = 8.5e-5;  ///< m/s^2, used by Constant
  bool include_spin = true;        ///< Local: |g + g_centrifugal| (true) or |g| alone

  /// The gravity magnitude at the body-frame surface point, m/s^2.  Constant ignores the point;
  /// Local requires it on the ellipsoid surface (InputError("point") otherwise).
  double at(const Body& body, const Vec3& body_frame_point) const;
  std::string name() const;  ///< the string parse_gravity_choice reads back
  void validate() const;     ///< InputError("gravity") for a non-positive constant
};

/// The local escape speed at a body-frame surface point, m/s: the launch speed (relative to the
/// surface) above which a grain leaves the body.  Local: sqrt(2 |Phi_eff|), Phi_eff = -U -
/// omega^2 (x^2 + y^2) / 2 the effective potential of the body's ellipsoid with its spin (Jacobi's
/// integral in the rotating frame; local:no-spin leaves the spin out); Constant: sqrt(2 g R) of the
/// sphere of the body's volume, g the constant.  Itokawa's ellipsoid at X2: 0.162 m/s (local),
/// 0.165 m/s (constant 8.5e-5 m/s^2, R = 160 m).  InputError("point") off the surface under Local.
double escape_speed(const Body& body, const Vec3& body_frame_point, const GravityChoice& choice);

/// The radius R of the inverse-square fall-off g(h) = g (R / (R + h))^2 that matches the gravity
/// above a body-frame surface point to first order in the height h along the outward normal:
/// R = -2 g_n / (dg_n/dh) at h = 0, g_n the effective gravity's component into the surface.
/// Local: from the ellipsoid's field with its spin (local:no-spin without it), the derivative by a
/// second-order one-sided difference over 1 m; Constant: the equal-volume radius (abc/8)^(1/3).
/// The sphere's R under Local (test GravityRadius.*).  Itokawa's ellipsoid at X2: 144.5 m (local),
/// 160.2 m (constant).
double gravity_radius(const Body& body, const Vec3& body_frame_point, const GravityChoice& choice);

/// Parses "constant", "constant:VALUE", "local" or "local:no-spin".  InputError(parameter, ...).
GravityChoice parse_gravity_choice(const std::string& text, const std::string& parameter = "gravity");

}  // namespace rubblequake::gravity
