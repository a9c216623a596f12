#include "rubblequake/dem/options.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/properties.h"

namespace rubblequake::dem {
namespace {
constexpr double kPiOptions = 3.14159265358979323846;
}

namespace {
constexpr double kPi = 3.14159265358979323846;
double sphere_volume(double d) { return kPi / 6.0 * d * d * d; }
// Tsuji et al. (1992) polynomial alpha(e) for the Hertz damping prefactor (as LAMMPS uses it).
double tsuji_alpha(double e) {
  return 1.2728 - 4.2783 * e + 11.087 * e * e - 22.348 * std::pow(e, 3) + 27.467 * std::pow(e, 4) -
         18.022 * std::pow(e, 5) + 4.8218 * std::pow(e, 6);
}
}  // namespace

double BedSpec::solid_volume() const {
  // <d^3> of a uniform distribution on [d(1-s), d(1+s)] = d^3 (1 + s^2).
  double v = 0.0;
  for (const auto& c : classes) v += c.count * sphere_volume(c.diameter) * (1.0 + size_spread * size_spread);
  return v;
}

double BedSpec::max_diameter() const {
  double d = 0.0;
  for (const auto& c : classes)
    if (c.count > 0) d = std::max(d, c.diameter);
  return d * (1.0 + size_spread);
}

long BedSpec::total_count() const {
  long n = 0;
  for (const auto& c : classes) n += c.count;
  return n;
}

void BedSpec::validate() const {
  if (classes.size() != 3 || classes[0].name != "S" || classes[1].name != "M" || classes[2].name != "L")
    throw InputError("grain classes", "must be S, M, L in this order", "three classes S, M, L");
  for (const auto& c : classes) {
    require_positive(c.name + " diameter", c.diameter, "m");
    if (c.count < 0) throw InputError(c.name + " count", "is " + std::to_string(c.count), ">= 0");
  }
  if (classes[0].count < 1) throw InputError("S count", "is 0", ">= 1 fine grain");
  require_in_range("size spread", size_spread, 0.0, 0.5, "");
  require_positive("density", density, "kg/m^3");
  require_positive("box x", box_x, "m");
  require_positive("box y", box_y, "m");
  require_positive("box height", box_height, "m");
  require_in_range("insertion packing", insertion_packing, 0.01, 0.4, "");
  const double dmax = max_diameter();
  if (box_x < 1.2 * dmax || box_y < 1.2 * dmax)
    throw InputError("box x/y", "is smaller than 1.2 times the largest grain (" + format_number(dmax) + " m)",
                     ">= " + format_number(1.2 * dmax) + " m");
  // The insertion column must fit: its height is the solid volume over (A * insertion packing).
  const double column = solid_volume() / (box_x * box_y * insertion_packing) + dmax;
  if (column > 0.8 * box_height)
    throw InputError("box height", format_number(box_height) + " m is below the bed's insertion column of " +
                         format_number(column) + " m (the bed would be higher than the box)",
                     ">= " + format_number(column / 0.8) + " m, or fewer grains / a larger box");
}

double ContactSpec::hertz_k() const {
  double k = kn_linear;
  if (hertz_mapping == "equal-overlap") {
    // Reference collision: one mean fine (d = 0.25 m, rho = 3200: m = 26.2 kg) against the wall.
    const double d = 0.25, rho = 3200.0;
    const double m = kPi / 6.0 * d * d * d * rho;
    const double r = 0.5 * d;
    const double delta = reference_velocity * std::sqrt(m / kn_linear);
    k = 1.25 * kn_linear / std::sqrt(r * delta);
  }
  return k * stiffness_scale;
}

double ContactSpec::kt() const { return kt_ratio * kn_linear * stiffness_scale; }
double ContactSpec::friction() const { return std::tan(friction_angle * kPi / 180.0); }

double ContactSpec::tsuji_input(double e) {
  // alpha is decreasing on [0, 1]; find x with alpha(x) = sqrt(2) alpha(e) by bisection.
  const double target = std::sqrt(2.0) * tsuji_alpha(e);
  if (target > tsuji_alpha(0.0))
    throw InputError("restitution", format_number(e) + " is below what damping tsuji reaches in this LAMMPS",
                     ">= 0.16");
  double lo = 0.0, hi = e;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (tsuji_alpha(mid) > target)
      lo = mid;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

std::string ContactSpec::lammps_arguments(double kscale) const {
  char b[512];
  if (restitution >= 1.0) {
    // Elastic contacts: no normal or tangential damping (eta_n0 = 0 with damping mass_velocity;
    // the tangential damping is x_gamma,t eta_n = 0).  With friction angle 0 there is no
    // tangential force at all: a lossless bed (the energy bookkeeping's test).
    std::snprintf(b, sizeof b, "hertz %.17g 0 damping mass_velocity tangential linear_history %.17g %.17g %.17g",
                  hertz_k() * kscale, kt() * kscale, damping_t_ratio, friction());
    return b;
  }
  std::snprintf(b, sizeof b, "hertz %.17g %.17g damping tsuji tangential linear_history %.17g %.17g %.17g",
                hertz_k() * kscale, tsuji_input(restitution), kt() * kscale, damping_t_ratio, friction());
  return b;
}

void ContactSpec::validate() const {
  require_positive("normal stiffness", kn_linear, "N/m");
  if (hertz_mapping != "equal-overlap" && hertz_mapping != "literal")
    throw InputError("hertz mapping", "'" + hertz_mapping + "'", "equal-overlap | literal");
  require_positive("reference velocity", reference_velocity, "m/s");
  // Up to 0.99 through the tsuji calibration; exactly 1: elastic contacts (no damping).
  if (!(restitution >= 0.16 && (restitution <= 0.99 || restitution == 1.0)))
    throw InputError("restitution", format_number(restitution), "0.16 ... 0.99 (tsuji damping), or 1 (no damping)");
  require_in_range("tangential stiffness ratio", kt_ratio, 0.0, 10.0, "");
  require_in_range("tangential damping ratio", damping_t_ratio, 0.0, 10.0, "");
  require_in_range("friction angle", friction_angle, 0.0, 89.0, "degrees");
  require_in_range("stiffness scale", stiffness_scale, 1e-6, 1e6, "");
}

void PreparationSpec::validate() const {
  require_positive("preparation gravity", gravity, "m/s^2");
  require_in_range("preparation stiffness factor", stiffness_factor, 1e-3, 1e6, "");
  require_positive("settle ke threshold", ke_threshold, "");
  require_positive("settle max time", max_time, "s");
  require_positive("gravity", final_gravity, "m/s^2");
  require_non_negative("final relax time", final_relax_time, "s");
  require_non_negative("switch gravity", switch_gravity, "m/s^2");
  if (switch_gravity > 0 && (switch_gravity > gravity || switch_gravity < final_gravity))
    throw InputError("switch gravity", format_number(switch_gravity) + " m/s^2",
                     "0 (at the preparation gravity), or from the final gravity " + format_number(final_gravity) +
                         " to the preparation gravity " + format_number(gravity) + " m/s^2");
}

void ShakeSpec::validate() const {
  require_positive("gravity", gravity, "m/s^2");
  require_in_range("amplitude cap", amplitude_cap, 0.0, max_wall_amplitude, "m");
  require_in_range("quiet gamma", quiet_gamma, 0.0, 1e3, "");
  require_in_range("quiet speed", quiet_speed, 0.0, 10.0, "m/s");
  require_in_range("landed fraction", landed_fraction, 0.0, 0.1, "");
  require_in_range("landed hold", landed_hold, 0.0, 1e7, "s");
  require_in_range("cloud step factor", cloud_step_factor, 1.0, 4.0, "");
  if (quench_held_taps && !(landed_hold > 0))
    throw InputError("quench held taps", "true with Landed hold 0 (no tap is held)", "false, or Landed hold > 0 s");
  require_in_range("quench settle time", quench_settle, 0.0, 1e5, "s");
  if (quench_settle > 0 && !quench_held_taps)
    throw InputError("quench settle time", format_number(quench_settle) + " s with Quench held taps false",
                     "0, or Quench held taps true");
  if (between_events != "settle" && between_events != "immediate")
    throw InputError("between events", "'" + between_events + "'", "settle | immediate");
  if (duration_rounding != "half periods" && duration_rounding != "exact" && duration_rounding != "energy")
    throw InputError("duration rounding", "'" + duration_rounding + "'", "half periods | exact | energy");
  require_in_range("neighbor skin", neighbor_skin, 0.01, 2.0, "d_S");
  require_positive("shake settle ke threshold", settle_ke_threshold, "");
  if (!std::isfinite(gravity_radius) || gravity_radius > 1e7 || (gravity_radius > 0 && gravity_radius <= max_wall_amplitude))
    throw InputError("gravity radius", format_number(gravity_radius) + " m",
                     "< 0 (auto), 0 (uniform gravity) or a radius above " + format_number(max_wall_amplitude) + " m (the wall's reach) up to 1e7 m");
  if (!(height_gravity_fraction > 0) || !std::isfinite(height_gravity_fraction))
    throw InputError("height gravity fraction", format_number(height_gravity_fraction), "> 0");
  if (!std::isfinite(escape_speed) || escape_speed > 1e4)
    throw InputError("escape speed", format_number(escape_speed) + " m/s", "< 0 (auto), 0 (none) or a speed up to 1e4 m/s");
  require_non_negative("shake settle margin", settle_margin, "s");
  if (plateau_taps < 0 || plateau_taps == 1)
    throw InputError("plateau taps", "got " + std::to_string(plateau_taps), "0 (off) or >= 2");
  if (budget_taps < 0) throw InputError("budget taps", "got " + std::to_string(budget_taps), ">= 0 (0: none)");
  require_non_negative("budget time", budget_time, "s");
  require_non_negative("budget wall", budget_wall, "s");
  require_non_negative("plateau window", plateau_window, "s");
  require_positive("plateau tolerance", plateau_tolerance, "");
  require_positive("upper layer", upper_layer, "m");
  require_non_negative("output interval", output_interval, "s");
  require_non_negative("checkpoint interval", checkpoint_interval, "s");
  require_non_negative("dump interval", dump_interval, "s");
  require_non_negative("timestep", timestep, "s");
  require_in_range("steps per contact", steps_per_contact, 5.0, 1e4, "");
  require_in_range("timestep speed", timestep_speed, 0.0, 1e3, "m/s");
}

void DemParameters::validate() const {
  bed.validate();
  contact.validate();
  prep.validate();
  shake.validate();
}

DemParameters preset(const std::string& name) {
  DemParameters p;
  p.preset = name;
  if (name == "paper") {  // tab-gs and sec:simbox as they are
    p.shake.checkpoint_interval = 200.0;
    return p;
  }
  if (name == "laptop") {
    // Keeps sizes, size ratios and volume fractions of tab-gs (1 L : 10 M : 10000 S is the
    // smallest integer bed with them) and its depth (9 m x 9 m at the same solid per area as
    // 20 m x 20 m holds 5 times the grains: 400 / 5 = 80 m^2 ~ 9 x 9).
    p.bed.classes = {{"S", 0.25, 10000}, {"M", 0.75, 10}, {"L", 1.5, 1}};
    p.bed.box_x = p.bed.box_y = 9.0;  // box height: the BedSpec default (the Gamma_3 flight)
    // The main job's bin (docs/dem.md sections 4 and 6): a schedule runs to its end (no budget), each
    // played event followed to rest (Between events = settle, the default), the events below
    // Gamma = 0.3 at the wall elided (the largest Gamma the quarter-area box of this bed cannot
    // tell from an unshaken control by its largest displacement, contacts broken and z-COM(M),
    // section 4), contacts softened tenfold (the softest scale that kept the Gamma_3 outcome,
    // section 9), the events whose wall moves slower than 2e-4 m/s elided too (the speed of
    // Gamma = 0.29 at 0.0197 Hz: at the paper's f it elides nothing Gamma = 0.3 keeps, and at a
    // stiff interior's 2.5 Hz, where Gamma grows with f at the same speed, the bed shaken at it
    // cannot be told from an unshaken one; section 4, "Quiet at any frequency") and the step resolving contacts at the schedule's own largest wall speed
    // (section 4, "The step at the schedule's own speed").  Measured: the complete `all` schedule
    // of the default history in 13.6 min of shaking on 2 ranks.
    p.contact.stiffness_scale = 0.1;
    p.shake.quiet_gamma = 0.3;
    p.shake.quiet_speed = 2e-4;
    p.shake.timestep_speed = 0.001;
    p.shake.checkpoint_interval = 50.0;
    return p;
  }
  if (name == "ci") {
    p.bed.classes = {{"S", 0.25, 600}, {"M", 0.75, 4}, {"L", 1.5, 1}};
    p.bed.box_x = p.bed.box_y = 3.0;
    p.bed.box_height = 30.0;
    p.prep.ke_threshold = 1e-5;
    p.prep.final_relax_time = 300.0;  // the bed is at rest after 41 s (seed 12345)
    p.shake.budget_time = 10.0;
    p.shake.between_events = "immediate";
    // The ci bed is 1.24 m deep (M centres from 0.375 m up): 0.75 m would hold the upper half
    // of it; 0.3 m (a little over one fine diameter) holds only boulders at the very top.
    p.shake.upper_layer = 0.3;
    return p;
  }
  throw InputError("--preset", "unknown preset '" + name + "'", "ci | laptop | paper");
}

namespace {
// The equal-volume radius of the default Body (the paper's Itokawa, full axes 535 x 294 x 209 m):
// 160.2 m, the R of the bin's "auto" escape speed and gravity radius outside a run.
double default_body_radius() {
  const Body body;
  return std::cbrt(body.axes[0] * body.axes[1] * body.axes[2] / 8.0);
}
}  // namespace

double ShakeSpec::resolved_escape_speed() const {
  return escape_speed >= 0 ? escape_speed : std::sqrt(2.0 * gravity * default_body_radius());
}

double ShakeSpec::removal_speed(double gravity_radius) const {
  const double v = resolved_escape_speed();
  if (!(v > 0) || !(gravity_radius > 0)) return v;
  return std::min(v, std::sqrt(2.0 * gravity * gravity_radius));
}

double ShakeSpec::resolved_gravity_radius(double apex) const {
  if (gravity_radius >= 0) return gravity_radius;
  const double r = auto_gravity_radius > 0 ? auto_gravity_radius : default_body_radius();
  return apex > height_gravity_fraction * r ? r : 0.0;
}

double ballistic_apex(double v, double g, double radius) {
  if (!(radius > 0)) return v * v / (2.0 * g);
  const double d = 2.0 * g * radius - v * v;
  return d > 0 ? v * v * radius / d : INFINITY;
}

double ballistic_flight_time(double v, double g, double radius) {
  return v > 0 ? descent_time(0.0, v, 0.0, g, radius) : 0.0;
}

double descent_time(double z0, double vz0, double z1, double g, double radius) {
  if (!(radius > 0)) {
    const double disc = vz0 * vz0 + 2.0 * g * (z0 - z1);
    return disc < 0 ? INFINITY : (vz0 + std::sqrt(disc)) / g;
  }
  const double two_pi = 2.0 * kPiOptions;
  const double gm = g * radius * radius, r0 = radius + z0, r1 = radius + z1;
  const double energy = 0.5 * vz0 * vz0 - gm / r0;
  if (!(energy < 0)) return INFINITY;  // unbound: it does not come down
  const double a = -gm / (2.0 * energy);  // the apex is at r = 2a
  if (r1 > 2.0 * a) return INFINITY;
  auto eta = [&](double r) { return std::acos(std::clamp(1.0 - r / a, -1.0, 1.0)); };
  const double psi0 = vz0 >= 0 ? eta(r0) : two_pi - eta(r0), psi1 = two_pi - eta(r1);
  if (psi1 < psi0) return INFINITY;  // on its way down already, below z1
  return std::sqrt(a * a * a / gm) * ((psi1 - std::sin(psi1)) - (psi0 - std::sin(psi0)));
}

double specific_potential(double z, double g, double radius) {
  return radius > 0 ? g * radius * z / (radius + z) : g * z;
}

double launch_speed(double vz, double z, double surface, double g, double radius) {
  return std::sqrt(std::max(0.0, vz * vz + 2.0 * (specific_potential(z, g, radius) - specific_potential(surface, g, radius))));
}

DemParameters reference_shaking(DemParameters p) {
  p.contact.stiffness_scale = 1.0;
  p.shake.quiet_gamma = 0.0;
  p.shake.quiet_speed = 0.0;
  p.shake.timestep_speed = 0.0;
  return p;
}

std::string preparation_inputs(const DemParameters& p) {
  std::ostringstream o;
  o.precision(17);
  o << "preset=" << p.preset << " | bed:";
  for (const GrainClass& c : p.bed.classes) o << " " << c.name << "=" << c.diameter << "x" << c.count;
  o << " spread=" << p.bed.size_spread << " density=" << p.bed.density << " box=" << p.bed.box_x << "," << p.bed.box_y
    << "," << p.bed.box_height << " insertion=" << p.bed.insertion_packing << " seed=" << p.bed.seed
    << " boulders_at_bottom=" << p.bed.boulders_at_bottom;
  const ContactSpec& k = p.contact;
  o << " | contact: kn=" << k.kn_linear << " mapping=" << k.hertz_mapping << " vref=" << k.reference_velocity
    << " e=" << k.restitution << " kt_ratio=" << k.kt_ratio << " gt_ratio=" << k.damping_t_ratio
    << " friction=" << k.friction_angle << " scale=" << k.stiffness_scale;
  const PreparationSpec& q = p.prep;
  o << " | prep: g=" << q.gravity << " kfactor=" << q.stiffness_factor << " ke=" << q.ke_threshold
    << " max_time=" << q.max_time << " rotate=" << q.rotate << " g_final=" << q.final_gravity
    << " relax=" << q.final_relax_time;
  if (q.switch_gravity > 0) o << " switch_g=" << q.switch_gravity;  // absent at 0: earlier beds keep their keys
  o << " | shake: dt=" << p.shake.timestep << " steps_per_contact=" << p.shake.steps_per_contact
    << " settle_ke=" << p.shake.settle_ke_threshold;
  return o.str();
}

double hertz_contact_time(double m_eff, double r_eff, double hertz_k, double v) {
  const double estar = 0.75 * hertz_k;
  return 2.868 * std::pow(m_eff * m_eff / (r_eff * estar * estar * v), 0.2);
}

}  // namespace rubblequake::dem
