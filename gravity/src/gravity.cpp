#include "rubblequake/gravity/gravity.h"

#include <cmath>
#include <limits>

#include "parallel.h"
#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"

namespace rubblequake::gravity {

namespace {
double norm(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

class EllipsoidField final : public GravityField {
 public:
  EllipsoidField(const Vec3& semi, double rho) : e_(semi, rho) {}
  FieldSample field(const Vec3& x) const override { return e_.field(x); }
  double density() const override { return e_.density(); }
  double volume() const override { return e_.mass() / e_.density(); }

 private:
  HomogeneousEllipsoid e_;
};

class PolyhedronField final : public GravityField {
 public:
  PolyhedronField(const TriangleSurface& s, double rho) : p_(s, rho) {}
  FieldSample field(const Vec3& x) const override { return p_.field(x); }
  std::vector<FieldSample> field(const std::vector<Vec3>& pts, unsigned threads) const override {
    return p_.field(pts, threads);
  }
  double density() const override { return p_.density(); }
  double volume() const override { return p_.volume(); }

 private:
  Polyhedron p_;
};
}  // namespace

std::vector<FieldSample> GravityField::field(const std::vector<Vec3>& points, unsigned threads) const {
  std::vector<FieldSample> out(points.size());
  detail::parallel_for(points.size(), threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) out[i] = field(points[i]);
  });
  return out;
}

std::unique_ptr<GravityField> make_ellipsoid_field(const Vec3& semi_axes, double density) {
  return std::make_unique<EllipsoidField>(semi_axes, density);
}
std::unique_ptr<GravityField> make_polyhedron_field(const TriangleSurface& surface, double density) {
  return std::make_unique<PolyhedronField>(surface, density);
}

double spin_rate(double spin_period) {
  if (!(spin_period > 0.0))
    throw InputError("spin-period", "got " + format_number(spin_period) + " s", "> 0 s (inf: no spin)");
  if (std::isinf(spin_period)) return 0.0;
  return constants::two_pi / spin_period;
}

Vec3 centrifugal_acceleration(const Vec3& x, double spin_period) {
  const double w = spin_rate(spin_period);
  return {w * w * x[0], w * w * x[1], 0.0};
}

double SurfaceGravity::g_magnitude() const { return norm(g); }
double SurfaceGravity::g_centrifugal_magnitude() const { return norm(g_centrifugal); }
double SurfaceGravity::g_effective_magnitude() const { return norm(g_effective); }
double SurfaceGravity::g_normal() const {
  return -(g_effective[0] * normal[0] + g_effective[1] * normal[1] + g_effective[2] * normal[2]);
}

double slope_deg(const Vec3& ge, const Vec3& n) {
  const double m = norm(ge) * norm(n);
  if (!(m > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  double c = -(ge[0] * n[0] + ge[1] * n[1] + ge[2] * n[2]) / m;
  c = std::max(-1.0, std::min(1.0, c));
  // acos loses precision near 0; atan2 of |cross| and dot does not.
  const Vec3 mg{-ge[0], -ge[1], -ge[2]};
  const Vec3 cr{mg[1] * n[2] - mg[2] * n[1], mg[2] * n[0] - mg[0] * n[2], mg[0] * n[1] - mg[1] * n[0]};
  return std::atan2(norm(cr) / m, c) * 180.0 / constants::pi;
}

namespace {
SurfaceGravity assemble(const FieldSample& s, const Vec3& p, const Vec3& n, double spin_period) {
  SurfaceGravity out;
  out.point = p;
  const double m = norm(n);
  out.normal = {n[0] / m, n[1] / m, n[2] / m};
  out.g = s.acceleration;
  out.potential = s.potential;
  out.g_centrifugal = centrifugal_acceleration(p, spin_period);
  for (int i = 0; i < 3; ++i) out.g_effective[i] = out.g[i] + out.g_centrifugal[i];
  out.slope_deg = slope_deg(out.g_effective, out.normal);
  return out;
}
}  // namespace

SurfaceGravity surface_gravity(const GravityField& field, const Vec3& point, const Vec3& normal, double spin_period) {
  spin_rate(spin_period);  // validates
  if (!(norm(normal) > 0.0)) throw InputError("normal", "is zero", "a non-zero outward normal");
  return assemble(field.field(point), point, normal, spin_period);
}

std::vector<SurfaceGravity> surface_gravity(const GravityField& field, const std::vector<Vec3>& points,
                                            const std::vector<Vec3>& normals, double spin_period,
                                            unsigned threads) {
  spin_rate(spin_period);
  if (normals.size() != points.size())
    throw InputError("normals", "there are " + std::to_string(normals.size()) + " for " +
                                    std::to_string(points.size()) + " points", "one normal per point");
  const std::vector<FieldSample> s = field.field(points, threads);
  std::vector<SurfaceGravity> out(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) out[i] = assemble(s[i], points[i], normals[i], spin_period);
  return out;
}

SurfaceGravity ellipsoid_surface_gravity(const Body& body, const Vec3& p) {
  const Vec3 semi{0.5 * body.axes[0], 0.5 * body.axes[1], 0.5 * body.axes[2]};
  const HomogeneousEllipsoid e(semi, body.bulk_density);
  const double q = e.level(p);
  // 1e-6 in the level sum is 0.5e-6 of the radius: ~0.1 mm on a 300-m body.
  if (!(std::abs(q - 1.0) <= 1e-6))
    throw InputError("point", "(" + format_number(p[0]) + ", " + format_number(p[1]) + ", " + format_number(p[2]) +
                                  ") m is not on the ellipsoid's surface (x^2/a^2 + y^2/b^2 + z^2/c^2 = " +
                                  format_number(q) + ")",
                     "a surface point of the body (semi-axes " + format_number(semi[0]) + ", " +
                         format_number(semi[1]) + ", " + format_number(semi[2]) + " m)");
  return assemble(e.field(p), p, e.outward_normal(p), body.spin_period);
}

double effective_gravity_magnitude(const Body& body, const Vec3& p) {
  return ellipsoid_surface_gravity(body, p).g_effective_magnitude();
}

SurfaceGravityModel SurfaceGravityModel::ellipsoid(const Body& body) {
  body.validate();
  SurfaceGravityModel m;
  m.body_ = body;
  m.spin_period_ = body.spin_period;
  return m;
}

SurfaceGravityModel SurfaceGravityModel::shape_model(const TriangleSurface& surface, double density, double spin_period) {
  spin_rate(spin_period);
  SurfaceGravityModel m;
  m.surface_ = std::make_shared<const TriangleSurface>(surface);
  m.field_ = make_polyhedron_field(surface, density);
  m.spin_period_ = spin_period;
  return m;
}

SurfaceGravity SurfaceGravityModel::at(const Vec3& p) const {
  if (!surface_) return ellipsoid_surface_gravity(body_, p);
  const SurfacePoint sp = locate_on_surface(*surface_, p, 1e-6 * surface_->mean_radius());
  return surface_gravity(*field_, sp.point, sp.normal, spin_period_);
}

Vec3 named_point(const Body& body, const std::string& name) {
  if (name == "X1") return {0.5 * body.axes[0], 0.0, 0.0};
  if (name == "X2") return {0.0, 0.5 * body.axes[1], 0.0};
  if (name == "X3") return {0.0, 0.0, 0.5 * body.axes[2]};
  throw InputError("point", "unknown point '" + name + "'", "X1, X2, X3 or x,y,z in m");
}

double GravityChoice::at(const Body& body, const Vec3& p) const {
  validate();
  if (model == GravityModel::Constant) return constant_value;
  const SurfaceGravity s = ellipsoid_surface_gravity(body, p);
  return include_spin ? s.g_effective_magnitude() : s.g_magnitude();
}

double escape_speed(const Body& body, const Vec3& p, const GravityChoice& choice) {
  choice.validate();
  if (choice.model == GravityModel::Constant) {
    const double r = std::cbrt(body.axes[0] * body.axes[1] * body.axes[2] / 8.0);  // equal-volume sphere
    return std::sqrt(2.0 * choice.constant_value * r);
  }
  const SurfaceGravity s = ellipsoid_surface_gravity(body, p);
  double phi = s.potential;  // U > 0: the depth of the attraction's well
  if (choice.include_spin) {
    const double w = spin_rate(body.spin_period);
    phi -= 0.5 * w * w * (p[0] * p[0] + p[1] * p[1]);
  }
  return phi > 0 ? std::sqrt(2.0 * phi) : 0.0;  // phi <= 0: the spin alone throws a grain off
}

double gravity_radius(const Body& body, const Vec3& p, const GravityChoice& choice) {
  choice.validate();
  if (choice.model == GravityModel::Constant) return std::cbrt(body.axes[0] * body.axes[1] * body.axes[2] / 8.0);
  const SurfaceGravity at = ellipsoid_surface_gravity(body, p);  // checks that p is on the surface
  const HomogeneousEllipsoid e({0.5 * body.axes[0], 0.5 * body.axes[1], 0.5 * body.axes[2]}, body.bulk_density);
  const Vec3 n = at.normal;
  auto g_n = [&](double h) {
    const Vec3 x{p[0] + h * n[0], p[1] + h * n[1], p[2] + h * n[2]};
    Vec3 g = e.acceleration(x);
    if (choice.include_spin) {
      const Vec3 c = centrifugal_acceleration(x, body.spin_period);
      for (int i = 0; i < 3; ++i) g[i] += c[i];
    }
    return -(g[0] * n[0] + g[1] * n[1] + g[2] * n[2]);
  };
  const double d = 1.0, g0 = g_n(0.0);
  const double slope = (-3.0 * g0 + 4.0 * g_n(d) - g_n(2.0 * d)) / (2.0 * d);
  return slope < 0 ? -2.0 * g0 / slope : 0.0;  // 0: gravity not falling off (never on a real body)
}

std::string GravityChoice::name() const {
  if (model == GravityModel::Local) return include_spin ? "local" : "local:no-spin";
  if (constant_value == 8.5e-5) return "constant";
  return "constant:" + format_number(constant_value);
}

void GravityChoice::validate() const {
  if (model == GravityModel::Constant && !(constant_value > 0.0 && std::isfinite(constant_value)))
    throw InputError("gravity", "constant value " + format_number(constant_value) + " m/s^2", "> 0 m/s^2");
}

GravityChoice parse_gravity_choice(const std::string& text, const std::string& parameter) {
  GravityChoice c;
  const std::string allowed = "constant (8.5e-5 m/s^2, the paper), constant:VALUE (m/s^2), local or local:no-spin";
  if (text == "constant") return c;
  if (text == "local") {
    c.model = GravityModel::Local;
    return c;
  }
  if (text == "local:no-spin") {
    c.model = GravityModel::Local;
    c.include_spin = false;
    return c;
  }
  if (text.rfind("constant:", 0) == 0) {
    const std::string v = text.substr(9);
    std::size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(v, &used);
    } catch (...) {
      used = 0;
    }
    if (used == 0 || used != v.size()) throw InputError(parameter, "'" + text + "' is not a number after constant:", allowed);
    if (!(value > 0.0 && std::isfinite(value))) throw InputError(parameter, "constant value " + v + " m/s^2", "> 0 m/s^2");
    c.constant_value = value;
    return c;
  }
  throw InputError(parameter, "unknown gravity choice '" + text + "'", allowed);
}

}  // namespace rubblequake::gravity
