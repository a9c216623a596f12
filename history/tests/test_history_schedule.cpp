// EE / SEE / LI schedules and the energy equivalence of eq. 4.22.
#include <gtest/gtest.h>

#include <cmath>

#include "rubblequake/core/errors.h"
#include "rubblequake/history/schedules.h"

using namespace rubblequake;
using namespace rubblequake::history;

TEST(EquivalentShaking, AmplitudesOfMeanimpactFollowFromGammaEq) {
  // meanimpact: A_E/d = 0.09, 7.32, 2.25 for Gamma_eq = 4.20, 330.02, 101.35 (d = 0.25 m,
  // g = 8.5e-5 m/s^2, f = 0.0197 Hz); the paper rounds to 2 decimals.
  const double d = 0.25;
  EXPECT_NEAR(equivalent_shaking(4.20, 1.0, 0.0197, 8.5e-5).amplitude / d, 0.09, 0.005);
  EXPECT_NEAR(equivalent_shaking(330.02, 1.0, 0.0197, 8.5e-5).amplitude / d, 7.32, 0.005);
  EXPECT_NEAR(equivalent_shaking(101.35, 1.0, 0.0197, 8.5e-5).amplitude / d, 2.25, 0.005);
}

TEST(EquivalentShaking, PowerIsEq422aAndDurationDeliversTheEnergy) {
  const EquivalentShaking e = equivalent_shaking(101.35, 7.87e4, 0.0197, 8.5e-5);
  const double pi = 3.14159265358979323846;
  EXPECT_NEAR(e.power, 4 * pi * pi * e.amplitude * e.amplitude * std::pow(0.0197, 3), 1e-18);
  EXPECT_NEAR(e.power * e.duration, 7.87e4, 1e-8);
  // the paper's Gamma_3 row: Delta t_E = 26.15 yr needs zeta_E Delta t_E ~ 7.9e4 (J/kg under the
  // dissipated reading); zeta_E itself is 9.5e-5 W/kg
  EXPECT_NEAR(e.duration / (26.15 * 365.25 * 86400), 1.0, 0.01);
  // at fixed energy Delta t_E ~ Gamma_eq^-2
  EXPECT_NEAR(equivalent_shaking(50, 1, 0.0197, 8.5e-5).duration / equivalent_shaking(100, 1, 0.0197, 8.5e-5).duration,
              4.0, 1e-12);
  EXPECT_THROW(equivalent_shaking(0.0, 1, 0.0197, 8.5e-5), InputError);
}

namespace {
void toy(std::vector<Impact>& im, std::vector<ImpactLoad>& l) {
  im.resize(5);
  l.resize(5);
  for (int i = 0; i < 5; ++i) {
    im[i].time = 100.0 * (i + 1);
    im[i].bin = (i % 2) ? 2 : 1;
    im[i].diameter = 0.1;
    l[i].duration = (i == 3) ? 0.0 : 30.0;  // impact 3 (bin 2) never lifts off
    l[i].amplitude = 0.1 * (i + 1);
    l[i].gamma = 2.0 * (i + 1);
    l[i].energy_literal = 10.0 * (i + 1);
    l[i].energy_dissipated = 1.0 * (i + 1);
  }
}
}  // namespace

TEST(Schedule, EeSeeLiDeliverTheHistorysEnergy) {
  std::vector<Impact> im;
  std::vector<ImpactLoad> l;
  toy(im, l);
  ScheduleOptions o;
  o.gamma_eq = 5.0;
  o.kind = ScheduleKind::EE;
  const ShakingSchedule ee = build_schedule(im, l, o);
  ASSERT_EQ(ee.events.size(), 1u);
  EXPECT_DOUBLE_EQ(ee.total_energy(), 1 + 2 + 3 + 4 + 5);
  EXPECT_NEAR(ee.events[0].gamma, 5.0, 1e-12);
  EXPECT_EQ(ee.events[0].impact_index, -1);

  o.kind = ScheduleKind::SEE;
  const ShakingSchedule see = build_schedule(im, l, o);
  ASSERT_EQ(see.events.size(), 2u);  // background + impact 1 (impact 3 has no shaking)
  EXPECT_TRUE(see.events[0].background);
  EXPECT_DOUBLE_EQ(see.events[0].energy, 1 + 3 + 5);  // bin 1
  EXPECT_EQ(see.events[1].impact_index, 1);
  EXPECT_DOUBLE_EQ(see.events[1].start, 200.0);
  EXPECT_DOUBLE_EQ(see.events[1].amplitude, 0.2);
  EXPECT_EQ(see.attributes.at("impacts_without_shaking"), "1");

  o.kind = ScheduleKind::LI;
  o.reading = EnergyReading::Literal;
  const ShakingSchedule li = build_schedule(im, l, o);
  ASSERT_EQ(li.events.size(), 1u);
  EXPECT_DOUBLE_EQ(li.events[0].energy, 20.0);
  EXPECT_EQ(li.attributes.at("energy_units"), "J s/kg");
  // nothing to shake: a run error, not an empty schedule
  for (auto& x : l) x.duration = 0.0;
  EXPECT_THROW(build_schedule(im, l, o), RunError);
}

// `all`: every impact of both bins that shakes is its own event, at its time, with its own Gamma,
// amplitude, duration and energy; nothing is averaged, so the schedule's energy is the history's
// (less the impacts that never lift off) and no event is a background.
TEST(Schedule, AllPlaysEveryImpactAsItsOwnEvent) {
  std::vector<Impact> im;
  std::vector<ImpactLoad> l;
  toy(im, l);
  l[0].envelope = {{0.0, 1.0}, {30.0, 0.1}};  // a bin-1 impact's envelope travels with it
  ScheduleOptions o;
  o.gamma_eq = 5.0;
  o.kind = ScheduleKind::ALL;
  const ShakingSchedule all = build_schedule(im, l, o);
  ASSERT_EQ(all.events.size(), 4u);  // impacts 0, 1, 2, 4 (impact 3 never lifts off)
  EXPECT_EQ(all.kind, "all");
  const long expected_index[4] = {0, 1, 2, 4};
  for (std::size_t k = 0; k < 4; ++k) {
    const ShakingEvent& e = all.events[k];
    const long i = expected_index[k];
    EXPECT_EQ(e.impact_index, i);
    EXPECT_EQ(e.bin, im[i].bin);
    EXPECT_FALSE(e.background);
    EXPECT_DOUBLE_EQ(e.start, im[i].time);
    EXPECT_DOUBLE_EQ(e.gamma, l[i].gamma);
    EXPECT_DOUBLE_EQ(e.amplitude, l[i].amplitude);
    EXPECT_DOUBLE_EQ(e.duration, l[i].duration);
  }
  EXPECT_EQ(all.events[0].envelope.size(), 2u);
  EXPECT_DOUBLE_EQ(all.total_energy(), 1 + 2 + 3 + 5);
  EXPECT_EQ(all.attributes.at("impacts_without_shaking"), "1");
  EXPECT_EQ(parse_schedule_kind("all"), ScheduleKind::ALL);
  EXPECT_EQ(to_string(ScheduleKind::ALL), "all");
}
