// The bin's contact model in LAMMPS: restitution and contact time of two-body collisions for
// every grain class (binary and against the wall), the Hertz mapping of the paper's k_n, and the
// tsuji calibration of this LAMMPS version.
#include <gtest/gtest.h>

#include "support.h"

#include <cctype>
#include <algorithm>
#include <cmath>
#include <string>
#include <unistd.h>

#include <filesystem>

#include "rubblequake/core/errors.h"
#include "rubblequake/dem/calibration.h"
#include "../validation/dem_study.h"
#include "rubblequake/dem/bin.h"
#include "rubblequake/dem/options.h"

using namespace rubblequake;
using namespace rubblequake::dem;

namespace {
std::string work() {
  static const std::string d = rq_test::fresh_dir("work").string();
  return d;
}
constexpr double kRho = 3200.0;
}  // namespace

TEST(DemContact, HertzMappingStoresTheLinearSpringsEnergyAtTheSameOverlap) {
  // equal-overlap: (2/5) K sqrt(R) delta^(5/2) = (1/2) k delta^2 at delta = v sqrt(m/k) for one
  // mean fine against the wall -- checked here from the definition, to rounding.
  ContactSpec c;
  const double m = M_PI / 6 * 0.25 * 0.25 * 0.25 * kRho, R = 0.125;
  const double delta = c.reference_velocity * std::sqrt(m / c.kn_linear);
  const double hertz_energy = 0.4 * c.hertz_k() * std::sqrt(R) * std::pow(delta, 2.5);
  EXPECT_NEAR(hertz_energy / (0.5 * c.kn_linear * delta * delta), 1.0, 1e-12);
  EXPECT_NEAR(c.hertz_k(), 4.417e6, 0.01e6);  // the number quoted in docs/dem.md
  c.hertz_mapping = "literal";
  EXPECT_DOUBLE_EQ(c.hertz_k(), 5e4);
  EXPECT_NEAR(c.kt(), 2.0 / 7.0 * 5e4, 1e-9);
  EXPECT_NEAR(c.friction(), std::tan(35 * M_PI / 180), 1e-12);
}

TEST(DemContact, TsujiInputOfThisVersionMatchesTheMeasuredCorrespondence) {
  // Measured with plain lmp (two 0.25 m grains, Hertz): passing 0.367 gives e = 0.500; the
  // computed correspondence 0.3 -> 0.158, 0.7 -> 0.601, 0.9 -> 0.862 (to the 3 digits quoted).
  EXPECT_NEAR(ContactSpec::tsuji_input(0.5), 0.367, 0.002);
  EXPECT_NEAR(ContactSpec::tsuji_input(0.3), 0.158, 0.002);
  EXPECT_NEAR(ContactSpec::tsuji_input(0.7), 0.601, 0.002);
  EXPECT_NEAR(ContactSpec::tsuji_input(0.9), 0.862, 0.002);
  EXPECT_THROW(ContactSpec::tsuji_input(0.1), InputError);
}

TEST(DemContact, ElasticContactTimeMatchesHertzClosedForm) {
  // Independent reference: Hertz's t_c = 2.868 (m^2/(R E*^2 v))^(1/5).  Tolerance 1 %: the
  // overlap is sampled every 2 of ~400 steps per contact (0.5 %).
  ContactSpec c;
  const Collision col = measure_collision(c, kRho, 0.25, 0.25, 0.1, work(), true);
  const double m = M_PI / 6 * 0.25 * 0.25 * 0.25 * kRho;
  const double tc = hertz_contact_time(0.5 * m, 0.0625, c.hertz_k(), 0.1);
  EXPECT_NEAR(col.contact_time / tc, 1.0, 0.01);
  EXPECT_NEAR(col.restitution, 1.0, 0.005);
}

struct Case {
  const char* name;
  double d1, d2, v;
};

class DemRestitution : public ::testing::TestWithParam<Case> {};

TEST_P(DemRestitution, NormalRestitutionIsTheCalibratedHalf) {
  // Target e = 0.5 for every class, binary and against the wall, at the shaking speed of the
  // Gamma_3 case (0.07 m/s) and ten times it: Hertz + tsuji damping makes e independent of
  // mass, radius and speed.  Tolerance 0.01 (the measured spread is below 0.002, the sampling
  // of the separation adds 0.005).
  const Case k = GetParam();
  ContactSpec c;
  const Collision col = measure_collision(c, kRho, k.d1, k.d2, k.v, work());
  EXPECT_NEAR(col.restitution, 0.5, 0.01) << k.name;
  // The damped contact lasts longer than the elastic one, and not by more than 30 %.
  const double m1 = M_PI / 6 * std::pow(k.d1, 3) * kRho, m2 = M_PI / 6 * std::pow(k.d2, 3) * kRho;
  const double meff = k.d2 == 0 ? m1 : m1 * m2 / (m1 + m2);
  const double reff = k.d2 == 0 ? 0.5 * k.d1 : 0.5 * k.d1 * 0.5 * k.d2 / (0.5 * k.d1 + 0.5 * k.d2);
  const double tc = hertz_contact_time(meff, reff, c.hertz_k(), k.v);
  EXPECT_GT(col.contact_time, tc) << k.name;
  EXPECT_LT(col.contact_time, 1.3 * tc) << k.name;
  std::printf("%-10s v = %.2f m/s: e = %.4f, contact time = %.4g s (elastic Hertz %.4g s), max overlap %.3g m\n",
              k.name, k.v, col.restitution, col.contact_time, tc, col.max_overlap);
}

INSTANTIATE_TEST_SUITE_P(AllClasses, DemRestitution,
                         ::testing::Values(Case{"S-S", 0.25, 0.25, 0.07}, Case{"M-M", 0.75, 0.75, 0.07},
                                           Case{"L-L", 1.5, 1.5, 0.07}, Case{"S-L", 0.25, 1.5, 0.07},
                                           Case{"S-wall", 0.25, 0.0, 0.07}, Case{"M-wall", 0.75, 0.0, 0.07},
                                           Case{"L-wall", 1.5, 0.0, 0.07}, Case{"S-S fast", 0.25, 0.25, 0.7},
                                           Case{"L-wall fast", 1.5, 0.0, 0.7}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           std::string n = i.param.name;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

// The flight of a grain leaving the wall at v: uniform g (v^2/2g, 2v/g), and under g (R/(R+z))^2
// the radial Kepler orbit, checked against a direct RK4 integration of z'' = -g (R/(R+z))^2 (step
// 1e-3 of the local dynamical time; agreement to 1e-7 measured) for v from 0.1 to 0.99 of the escape speed
// sqrt(2 g R); at and above it the grain does not come back.
TEST(Ballistics, ApexAndFlightTimeAgreeWithADirectIntegration) {
  const double g = 8.5e-5, R = 160.0, vesc = std::sqrt(2 * g * R);
  EXPECT_DOUBLE_EQ(ballistic_apex(0.01, g, 0.0), 0.01 * 0.01 / (2 * g));
  EXPECT_DOUBLE_EQ(ballistic_flight_time(0.01, g, 0.0), 2 * 0.01 / g);
  for (double frac : {0.1, 0.5, 0.9, 0.99}) {
    const double v = frac * vesc, T = ballistic_flight_time(v, g, R), H = ballistic_apex(v, g, R);
    auto acc = [&](double z) { return -g * std::pow(R / (R + z), 2); };
    double z = 0, u = v, t = 0, zmax = 0;
    while (true) {
      // 1e-3 of the local dynamical time sqrt(r^3 / GM), at most 1e-3 of the flight: near escape
      // the launch and landing are fast against the long coast near the apex.
      const double h = std::min(1e-3 * T, 1e-3 * std::sqrt(std::pow(R + z, 3) / (g * R * R)));
      const double k1z = u, k1u = acc(z), k2z = u + 0.5 * h * k1u, k2u = acc(z + 0.5 * h * k1z);
      const double k3z = u + 0.5 * h * k2u, k3u = acc(z + 0.5 * h * k2z), k4z = u + h * k3u, k4u = acc(z + h * k3z);
      const double zn = z + h / 6 * (k1z + 2 * k2z + 2 * k3z + k4z), un = u + h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u);
      if (zn < 0) {  // landed within this step: interpolate linearly
        t += h * z / (z - zn);
        break;
      }
      z = zn;
      u = un;
      t += h;
      zmax = std::max(zmax, z);
    }
    EXPECT_NEAR(t / T, 1.0, 1e-5) << frac;
    EXPECT_NEAR(zmax / H, 1.0, 1e-5) << frac;
    EXPECT_GT(T, 2 * v / g);  // weaker gravity aloft: longer than the uniform flight
  }
  EXPECT_TRUE(std::isinf(ballistic_flight_time(vesc * 1.0001, g, R)));
  EXPECT_TRUE(std::isinf(ballistic_apex(vesc * 1.0001, g, R)));
}

// The wall program of Bin::shake: whole half periods (the wall ends at rest), a linear ramp over
// the last quarter period (at most a quarter of the shaking), the envelope when asked for.
TEST(ShakeParts, WallProgramRoundsToHalfPeriodsAndRampsToZero) {
  ShakingEvent e;
  e.frequency = 0.2;  // half period 2.5 s
  e.amplitude = 0.002;
  e.duration = 6.0;
  EXPECT_DOUBLE_EQ(shake_length(e), 5.0);  // round(6 / 2.5) = 2 half periods
  e.duration = 0.1;
  EXPECT_DOUBLE_EQ(shake_length(e), 2.5);  // at least one
  EXPECT_DOUBLE_EQ(taper_length(e), 0.625);  // a quarter of 2.5 s, less than a quarter period
  e.duration = 5.0;
  EXPECT_DOUBLE_EQ(taper_length(e), 1.25);   // a quarter period
  EXPECT_DOUBLE_EQ(wall_amplitude(e, 0.0, false), 0.002);
  EXPECT_DOUBLE_EQ(wall_amplitude(e, 3.75, false), 0.002);           // the ramp starts at 5 - 1.25 s
  EXPECT_NEAR(wall_amplitude(e, 4.375, false), 0.001, 1e-15);        // halfway down
  EXPECT_DOUBLE_EQ(wall_amplitude(e, 5.0, false), 0.0);              // at rest at the end
  e.envelope = {{0.0, 1.0}, {2.0, 0.5}, {5.0, 0.5}};
  EXPECT_NEAR(wall_amplitude(e, 1.0, true), 0.002 * e.envelope_at(1.0), 1e-15);
  EXPECT_DOUBLE_EQ(wall_amplitude(e, 1.0, false), 0.002);            // the envelope only when asked for
}

// Shaking/Duration rounding: the paper's reading ("exact": the event's own duration) and the
// energy-keeping one ("energy": whole half periods at A sqrt(D / D')) beside the default.
TEST(ShakeParts, DurationRoundingPlaysTheDurationOrKeepsTheEnergy) {
  ShakingEvent e;
  e.frequency = 0.2;  // half period 2.5 s
  e.amplitude = 0.002;
  e.gamma = 2.0;
  e.energy = 3.0;
  e.duration = 1.0;   // shorter than half a period, like the loud events at 0.0197 Hz
  EXPECT_DOUBLE_EQ(shake_length(e, "exact"), 1.0);
  EXPECT_DOUBLE_EQ(taper_length(e, "exact"), 0.25);  // a quarter of the shaking
  EXPECT_DOUBLE_EQ(wall_amplitude(e, 0.5, false, "exact"), 0.002);
  EXPECT_NEAR(wall_amplitude(e, 0.875, false, "exact"), 0.001, 1e-15);
  EXPECT_DOUBLE_EQ(wall_amplitude(e, 1.0, false, "exact"), 0.0);  // at rest at D itself
  ShakingSchedule s;
  s.kind = "all";
  s.events = {e};
  ShakingEvent bg = e;
  bg.background = true;
  bg.duration = 7.0;
  s.events.push_back(bg);
  ShakeSpec spec;
  // half periods: 2.5 s at A, 2.5 times the event's energy in the program.
  EXPECT_DOUBLE_EQ(program_energy_ratio(round_durations(s, spec), spec), 2.5);
  spec.duration_rounding = "exact";
  EXPECT_DOUBLE_EQ(program_energy_ratio(round_durations(s, spec), spec), 1.0);
  spec.duration_rounding = "energy";
  const ShakingSchedule r = round_durations(s, spec);
  EXPECT_DOUBLE_EQ(r.events[0].duration, 2.5);
  EXPECT_NEAR(r.events[0].amplitude, 0.002 * std::sqrt(1.0 / 2.5), 1e-18);
  EXPECT_NEAR(r.events[0].gamma, 2.0 * std::sqrt(1.0 / 2.5), 1e-15);
  EXPECT_DOUBLE_EQ(r.events[0].energy, 3.0);  // A^2 D kept
  EXPECT_NEAR(r.events[0].amplitude * r.events[0].amplitude * r.events[0].duration, 0.002 * 0.002 * 1.0, 1e-20);
  EXPECT_EQ(r.events[1].duration, 7.0);  // the background is not a wall program of its own
  EXPECT_EQ(r.events[1].amplitude, 0.002);
  EXPECT_NEAR(program_energy_ratio(r, spec), 1.0, 1e-15);
  // An event of 1.4 half periods: cut to one, so the amplitude goes up.
  s.events[0].duration = 3.5;
  EXPECT_NEAR(round_durations(s, spec).events[0].amplitude, 0.002 * std::sqrt(3.5 / 2.5), 1e-18);
  spec.duration_rounding = "half periods";
  EXPECT_NEAR(program_energy_ratio(round_durations(s, spec), spec), 2.5 / 3.5, 1e-15);
  spec.duration_rounding = "nearest";
  EXPECT_THROW(spec.validate(), InputError);
}

// The stop policy of Bin::shake, each stop on its own and in its order.
TEST(ShakeParts, StopPolicyNamesTheStopItReaches) {
  ShakeSpec s;
  s.budget_time = 0;
  std::vector<Tap> taps(3);
  for (int k = 0; k < 3; ++k) taps[k].metrics.zcom_medium = 0.5 + 0.001 * k;
  std::vector<Metrics> series(4);
  for (int k = 0; k < 4; ++k) {
    series[k].time = 10.0 * k;
    series[k].zcom_medium = 0.4 + 0.1 * k;
  }
  EXPECT_EQ(stop_reason(s, taps, series, 30.0, 1.0), "");
  s.budget_taps = 3;
  EXPECT_EQ(stop_reason(s, taps, series, 30.0, 1.0), "budget taps");
  s.budget_taps = 0;
  s.plateau_taps = 3;
  s.plateau_tolerance = 0.01;  // the taps span 0.002
  EXPECT_EQ(stop_reason(s, taps, series, 30.0, 1.0), "plateau of the taps");
  s.plateau_tolerance = 0.001;
  EXPECT_EQ(stop_reason(s, taps, series, 30.0, 1.0), "");
  s.plateau_taps = 0;
  s.budget_time = 30.0;
  EXPECT_EQ(stop_reason(s, taps, series, 30.0, 1.0), "budget time");
  EXPECT_EQ(stop_reason(s, taps, series, 29.0, 1.0), "");
  s.budget_time = 0;
  s.budget_wall = 1.0;
  EXPECT_EQ(stop_reason(s, taps, series, 30.0, 1.0), "budget wall");
  s.budget_wall = 0;
  s.plateau_window = 20.0;
  s.plateau_tolerance = 0.01;  // z-COM changed by 0.2 over the last 20 s: no plateau
  EXPECT_EQ(stop_reason(s, taps, series, 30.0, 1.0), "");
  for (auto& m : series) m.zcom_medium = 0.5;
  EXPECT_EQ(stop_reason(s, taps, series, 30.0, 1.0), "plateau");
}

// A grain faster than the field's own escape speed sqrt(2 g R) never lands in the simulated field
// g (R / (R + z))^2 (its flight is infinite), so the bin removes it even where the body's escape
// speed is higher (0.165 m/s at g_A, R = 160 m, against 0.157 m/s for the X2 fit R = 144.5 m).
TEST(Ballistics, GrainsUnboundInTheSimulatedFieldAreRemoved) {
  ShakeSpec s;
  s.gravity = 8.5e-5;
  s.escape_speed = 0.165;
  const double field = std::sqrt(2 * s.gravity * 144.5);
  EXPECT_NEAR(field, 0.1567, 1e-4);
  EXPECT_DOUBLE_EQ(s.removal_speed(144.5), field);
  EXPECT_TRUE(std::isinf(ballistic_flight_time(0.5 * (field + 0.165), s.gravity, 144.5)));
  EXPECT_DOUBLE_EQ(s.removal_speed(0.0), 0.165);      // uniform g: the body's escape speed
  EXPECT_DOUBLE_EQ(s.removal_speed(1e6), 0.165);      // a field weaker with height than the body's
  s.escape_speed = 0.0;
  EXPECT_DOUBLE_EQ(s.removal_speed(144.5), 0.0);      // removal off stays off
}

// The bin judges escape by the speed a grain left the bed with, not the speed it has slowed to
// when the bin looks: along a free flight integrated directly (RK4, as above), launch_speed stays
// the launch speed to 1e-9, under uniform g and under g (R / (R + z))^2, so a grain launched at
// 1.02 v_esc is taken at every look of its way up, long after its own speed has fallen below
// v_esc (the criterion on v_z alone missed it after the first 2 % of its rise), and one launched
// at 0.98 v_esc is never taken.  Under the field with the surface at 0, launch speed above
// sqrt(2 g R) is exactly "unbound": a grain that would coast out forever.
TEST(Ballistics, EscapeIsJudgedByTheLaunchSpeedNotTheSpeedWhenTheBinLooks) {
  const double g = 8.5e-5, surface = 1.2;
  for (double R : {0.0, 160.0}) {
    const double vesc = std::sqrt(2 * g * 160.0);
    auto acc = [&](double z) { return R > 0 ? -g * std::pow(R / (R + z), 2) : -g; };
    for (double frac : {1.02, 0.98}) {
      const double v0 = frac * vesc;
      double z = surface, u = v0;
      const double h = 0.05;  // s; 2e-5 of a uniform flight of 2 v_esc / g
      long looks = 0, taken = 0, slow = 0;
      double worst = 0.0;
      for (long n = 0; n < 200000 && u > 0; ++n) {
        const double k1z = u, k1u = acc(z), k2z = u + 0.5 * h * k1u, k2u = acc(z + 0.5 * h * k1z);
        const double k3z = u + 0.5 * h * k2u, k3u = acc(z + 0.5 * h * k2z), k4z = u + h * k3u, k4u = acc(z + h * k3z);
        z += h / 6 * (k1z + 2 * k2z + 2 * k3z + k4z);
        u += h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u);
        if (n % 100 != 99 || !(u > 0)) continue;  // the bin looks every 5 s
        ++looks;
        const double l = launch_speed(u, z, surface, g, R);
        worst = std::max(worst, std::abs(l / v0 - 1.0));
        if (l > vesc) ++taken;
        if (u < vesc) ++slow;
      }
      EXPECT_LT(worst, 1e-9) << R << " " << frac;
      EXPECT_GT(looks, 100) << R << " " << frac;
      EXPECT_EQ(taken, frac > 1 ? looks : 0) << R << " " << frac;
      if (frac > 1) {
        EXPECT_GT(slow, 0.95 * looks) << R;  // v_z alone would have let it go at nearly every look
      }
    }
  }
  // Under the field, from the wall's rest position: launch speed above sqrt(2 g R) = unbound.
  const double R = 144.5, vf = std::sqrt(2 * g * R);
  for (double zh : {0.0, 50.0, 500.0, 5000.0}) {
    const double unbound = std::sqrt(2 * g * R * R / (R + zh));  // the escape speed at height zh
    EXPECT_NEAR(launch_speed(unbound, zh, 0.0, g, R) / vf, 1.0, 1e-12) << zh;
    EXPECT_GT(launch_speed(unbound * 1.001, zh, 0.0, g, R), vf) << zh;
    EXPECT_LT(launch_speed(unbound * 0.999, zh, 0.0, g, R), vf) << zh;
  }
  EXPECT_DOUBLE_EQ(launch_speed(0.01, surface, surface, g, 0.0), 0.01);  // at the surface: its own speed
}

// The validation studies' boxes (validation/dem_study.h) are the reference contacts K at the default
// step with nothing elided, whatever the presets default to: the laptop preset softens to K/10 and
// elides below Gamma = 0.3, which in the studies would make `--stiffness 0.1` mean K/100 and the
// quiet-threshold study's Gamma = 0.1-0.2 shakings no shaking at all.  The quarter-area box keeps the
// laptop bed's solid per area (so its depth) on a quarter of the area.
TEST(DemStudyBoxes, AreTheReferenceContactsWithNothingElidedWhateverThePresetDefaults) {
  ASSERT_LT(rubblequake::dem::preset("laptop").contact.stiffness_scale, 1.0);  // the case this guards
  ASSERT_GT(rubblequake::dem::preset("laptop").shake.quiet_gamma, 0.0);
  for (const std::string name : {"ci", "laptop", "quarter-laptop"}) {
    const rubblequake::dem::DemParameters p = rubblequake::dem::study::box(name, 12346);
    EXPECT_EQ(p.contact.stiffness_scale, 1.0) << name;
    EXPECT_EQ(p.shake.quiet_gamma, 0.0) << name;
    EXPECT_EQ(p.shake.timestep_speed, 0.0) << name;
    EXPECT_EQ(p.bed.seed, 12346u) << name;
    EXPECT_EQ(p.shake.budget_time, 0.0) << name;
  }
  const auto lap = rubblequake::dem::study::box("laptop", 1), quarter = rubblequake::dem::study::box("quarter-laptop", 1);
  EXPECT_DOUBLE_EQ(quarter.bed.box_x * quarter.bed.box_y * 4, lap.bed.box_x * lap.bed.box_y);
  for (std::size_t c = 0; c < lap.bed.classes.size(); ++c) {  // grains per area within one grain of the laptop bed's
    const double per_area = static_cast<double>(lap.bed.classes[c].count) / (lap.bed.box_x * lap.bed.box_y);
    EXPECT_NEAR(static_cast<double>(quarter.bed.classes[c].count), per_area * quarter.bed.box_x * quarter.bed.box_y, 1.0)
        << lap.bed.classes[c].name;
  }
  EXPECT_THROW(rubblequake::dem::study::box("paper-quarter", 1), rubblequake::InputError);
}
