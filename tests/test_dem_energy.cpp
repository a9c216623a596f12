// The bin's energy bookkeeping (docs/dem.md, "Energy bookkeeping"): the wall's work W against the
// changes of the kinetic (incl. rotation), potential and elastic (contact spring) energy.
// Independent checks: (1) the elastic energy of a grain resting on the wall against Hertz's
// static solution; (2) a lossless bed (no damping, no friction) shaken at Gamma = 3, where nothing
// is dissipated, so W - dKE - dPE - dE_el is the measurement's error alone and must fall like the
// integrator's order (2) when the time step is halved; (3) one grain struck by the moving wall,
// where the dissipated energy is (1 - e^2) m v^2 / 2 of the calibrated restitution.
#include <gtest/gtest.h>

#include "support.h"
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "rubblequake/dem/bin.h"
#include "rubblequake/dem/lammps.h"

using namespace rubblequake;
using namespace rubblequake::dem;
namespace fs = std::filesystem;

namespace {
constexpr double kPi = 3.14159265358979323846;


Hooks quiet() { return {}; }

// One grain of exactly 0.25 m on the wall at g_A (the preparation of the presets, one grain).
DemParameters one_grain() {
  DemParameters p = rq_test::small_bed(1, 0, 0, 1.0);
  p.prep.ke_threshold = preset("ci").prep.ke_threshold;
  p.bed.size_spread = 0.0;
  p.prep.rotate = false;
  return p;
}

// A bed of 80 fines and one M at Earth gravity, contacts 100 times stiffer than the working ones
// (so that grains struck at A omega = 2.3 m/s overlap by < 5 % of a radius), prepared with the
// default damping and friction.  The lossless variant has e = 1 and no friction.
DemParameters earth_bed(bool lossless) {
  DemParameters p = rq_test::small_bed(80, 1, 0, 1.4);
  p.contact.stiffness_scale = 100.0;
  p.prep.stiffness_factor = 1.0;
  p.prep.rotate = false;
  p.prep.final_gravity = 9.81;
  p.shake.gravity = 9.81;
  if (lossless) {
    p.contact.restitution = 1.0;
    p.contact.friction_angle = 0.0;
  }
  return p;
}

const fs::path& earth_bed_dir() {
  static fs::path dir;
  if (dir.empty()) {
    dir = rq_test::fresh_dir("earth_bed");
    Bin bin(earth_bed(false), dir.string());
    bin.prepare(quiet());
  }
  return dir;
}

// Gamma = A omega^2 / g = 3 at Earth gravity and f = 2 Hz: A = 0.186 m (A/d = 0.75), 3 cycles.
ShakingSchedule gamma3(double g) {
  ShakingSchedule s;
  ShakingEvent e;
  e.frequency = 2.0;
  e.amplitude = 3.0 * g / std::pow(2 * kPi * e.frequency, 2);
  e.duration = 1.5;
  e.energy = 1.0;
  s.events.push_back(e);
  return s;
}

ShakeResult shake_lossless(double dt, const std::string& name) {
  DemParameters p = earth_bed(true);
  p.shake.timestep = dt;
  Bin bin(p, rq_test::fresh_dir(name).string());
  bin.load_bed(earth_bed_dir().string());
  return bin.shake(gamma3(p.shake.gravity));
}
}  // namespace

TEST(DemEnergy, ElasticEnergyOfAGrainOnTheWallIsHertzsStaticSolution) {
  // At rest, K sqrt(R) delta^(3/2) = m g: delta = (m g / (K sqrt R))^(2/3), E = (2/5) m g delta.
  // The measured overlap (r - z) agrees with delta to 1 %, and so does the energy.
  const DemParameters p = one_grain();
  Bin bin(p, rq_test::fresh_dir("one_grain_static").string());
  bin.prepare(quiet());
  // The preparation stops at a KE ratio of 1e-4 (an oscillation of the overlap larger than the
  // static overlap itself at g_A); 40 s more (60 periods of the contact's oscillation, damped
  // by e = 0.5 each) brings it to rest.
  bin.lammps().command("run " + std::to_string(std::lround(40.0 / bin.timestep())));
  const auto x = bin.lammps().gather("x", 3), r = bin.lammps().gather("radius", 1), m = bin.lammps().gather("rmass", 1);
  const double g = p.shake.gravity, K = p.contact.hertz_k();
  const double delta = std::pow(m[0] * g / (K * std::sqrt(r[0])), 2.0 / 3.0);
  EXPECT_NEAR((r[0] - x[2]) / delta, 1.0, 0.01);
  const ContactEnergy e = bin.contact_energy();
  EXPECT_EQ(e.wall_contacts, 1);
  EXPECT_EQ(e.pair_contacts, 0);
  EXPECT_NEAR(e.max_overlap, r[0] - x[2], 1e-15);  // the largest overlap is this one, r - z
  EXPECT_NEAR(e.wall / (0.4 * m[0] * g * delta), 1.0, 0.025);  // delta^(5/2): 2.5 x the 1 %
  // Tangential bound (mu F_n)^2 / (2 k_t) with F_n = m g.
  const double mu = p.contact.friction();
  EXPECT_NEAR(e.tangential_bound / (mu * mu * m[0] * m[0] * g * g / (2 * p.contact.kt())), 1.0, 0.02);
}

TEST(DemEnergy, LosslessBedBalancesToTheIntegratorsOrder) {
  // No damping, no friction: W = dKE + dPE + dE_el exactly, and the residual is the error of the
  // velocity-Verlet trajectory and of the trapezoidal work integral, both O(dt^2).  The bed is
  // fluidised (Gamma = 3) and chaotic: each time step follows another trajectory, so the residual
  // of one run scatters by up to a factor 10 about its trend (measured: 163, 2.3, 21, 0.46 J at
  // dt = 8, 4, 2, 1 x 1e-4 s).  The order is therefore the least-squares slope of log|residual|
  // against log dt over a factor 8 in dt (measured 2.2); accept >= 1.5.  Tolerance: at dt <= 2e-4
  // s (the automatic step is t_c / 25 = 1.7e-4 s) the residual is below 1e-3 of W (measured
  // 3.3e-4 at most).  The former work integral (rectangle rule, O(dt)) fails it: 8.2e-3, 3.5e-3,
  // 1.1e-3, 8.4e-5 of W at the same four steps.
  std::vector<double> lx, ly;
  for (double dt : {8e-4, 4e-4, 2e-4, 1e-4}) {
    const ShakeResult r = shake_lossless(dt, "lossless");
    const double res = r.wall_work - r.kinetic_change - r.potential_change - r.elastic_change;
    std::printf("dt = %.3g s: W = %.6g J, dKE = %.6g J, dPE = %.6g J, dE_el = %.6g J, residual = %.4g J (%.3g of W)\n",
                dt, r.wall_work, r.kinetic_change, r.potential_change, r.elastic_change, res, res / r.wall_work);
    ASSERT_GT(r.wall_work, 0.0);
    EXPECT_GT(r.kinetic_change, 0.0);  // the bed takes up energy: W is not a vanishing quantity
    if (dt <= 2e-4) {
      EXPECT_LT(std::abs(res) / r.wall_work, 1e-3) << dt;
    }
    lx.push_back(std::log(dt));
    ly.push_back(std::log(std::abs(res)));
  }
  double mx = 0, my = 0;
  for (size_t i = 0; i < lx.size(); ++i) {
    mx += lx[i] / lx.size();
    my += ly[i] / ly.size();
  }
  double sxy = 0, sxx = 0;
  for (size_t i = 0; i < lx.size(); ++i) {
    sxy += (lx[i] - mx) * (ly[i] - my);
    sxx += (lx[i] - mx) * (lx[i] - mx);
  }
  const double order = sxy / sxx;
  std::printf("order of the residual in dt: %.2f\n", order);
  EXPECT_GT(order, 1.5);
}

// Gravity falling off with height, g (R / (R + z))^2 with R = 5 m over a bed 0.8 m deep (g at its
// surface 0.74 of the wall's): the lossless bed still balances, W = dKE + dPE + dE_el with the
// potential m g R z / (R + z), to the tolerance of the uniform case at dt = 2e-4 s (1e-3 of W) -
// the per-atom force, the wall's work (its force less the grains' weights, summed per step) and
// the potential are one field.  The uniform potential m g z would leave a residual far above it.
TEST(DemEnergy, LosslessBedBalancesUnderGravityFallingOffWithHeight) {
  DemParameters p = earth_bed(true);
  p.shake.timestep = 2e-4;
  p.shake.gravity_radius = 5.0;
  Bin bin(p, rq_test::fresh_dir("lossless_height").string());
  bin.load_bed(earth_bed_dir().string());
  const auto x0 = bin.lammps().gather("x", 3), m = bin.lammps().gather("rmass", 1);
  std::vector<std::string> log;
  Hooks h;
  h.log = [&](const std::string& l) { log.push_back(l); };
  const ShakeResult r = bin.shake(gamma3(p.shake.gravity), h);
  const double res = r.wall_work - r.kinetic_change - r.potential_change - r.elastic_change;
  // The same end state measured with the uniform potential: the change it would report.
  const auto x1 = bin.lammps().gather("x", 3);
  double uniform_change = 0.0;
  for (size_t i = 0; i < m.size(); ++i) uniform_change += m[i] * p.shake.gravity * (x1[3 * i + 2] - x0[3 * i + 2]);
  std::printf("R = 5 m: W = %.6g J, dKE = %.6g J, dPE = %.6g J (uniform reading %.6g J), dE_el = %.6g J, residual %.3g of W\n",
              r.wall_work, r.kinetic_change, r.potential_change, uniform_change, r.elastic_change, res / r.wall_work);
  ASSERT_GT(r.wall_work, 0.0);
  EXPECT_LT(std::abs(res) / r.wall_work, 1e-3);
  EXPECT_GT(std::abs(uniform_change - r.potential_change) / r.wall_work, 1e-2);
  bool said = false;
  for (const auto& l : log) said |= l.find("gravity falls off with height") != std::string::npos;
  EXPECT_TRUE(said);
  // "auto" leaves a schedule whose apex is far below the radius on uniform gravity.
  ShakeSpec s;
  EXPECT_EQ(s.resolved_gravity_radius(0.5), 0.0);
  EXPECT_NEAR(s.resolved_gravity_radius(10.0), std::cbrt(535.0 * 294 * 209 / 8), 1e-9);
}

TEST(DemEnergy, AGrainStruckByTheWallDissipatesTheRestitutionLoss) {
  // The wall starts at z = 0 with velocity A omega = 0.157 m/s (f = 0.1 Hz, A = 0.25 m, half a
  // period); the grain resting on it is struck at that speed, leaves at (1 + e) A omega and, at
  // g_A, never meets the decelerating wall again.  The dashpot dissipates (1 - e^2) m (A omega)^2
  // / 2.  Tolerance 3 %: e = 0.5 within 0.01 for S-wall collisions (test_dem_contact: 1.3 % in
  // 1 - e^2) and the wall slows by (omega t_c)^2 / 2 < 0.1 % during the 0.06 s contact.
  DemParameters p = one_grain();
  const fs::path dir = rq_test::fresh_dir("one_grain_struck");
  Bin bin(p, dir.string());
  bin.prepare(quiet());
  ShakingSchedule s;
  ShakingEvent e;
  e.frequency = 0.1;
  e.amplitude = 0.25;
  e.duration = 5.0;
  e.energy = 1.0;
  s.events.push_back(e);
  const ShakeResult r = bin.shake(s);
  const double m = bin.lammps().gather("rmass", 1)[0];
  const auto v = bin.lammps().gather("v", 3);
  const double vw = e.amplitude * 2 * kPi * e.frequency;
  const double expected = (1 - 0.25) * 0.5 * m * vw * vw;
  // The grain's speed just after the contact: the end velocity plus what g_A took in the flight.
  const double e_measured = (v[2] + p.shake.gravity * r.shaken_time) / vw - 1.0;
  std::printf("W = %.6g J, dKE = %.6g J, dPE = %.6g J, dE_el = %.3g J, D = %.6g J, expected %.6g J; e = %.4f\n",
              r.wall_work, r.kinetic_change, r.potential_change, r.elastic_change, r.dissipated(), expected, e_measured);
  EXPECT_NEAR(r.dissipated() / expected, 1.0, 0.03);
  EXPECT_NEAR(e_measured, 0.5, 0.01);
  // With the measured e the loss is (1 - e^2) m (A omega)^2 / 2 to the wall's slowing during the
  // contact (0.1 %).
  EXPECT_NEAR(r.dissipated() / ((1 - e_measured * e_measured) * 0.5 * m * vw * vw), 1.0, 0.005);
}
