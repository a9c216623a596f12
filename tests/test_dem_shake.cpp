// Shaking a small prepared bed by a schedule: schedule order and energy fraction, budget and
// plateau stops, background superposition, the energy bookkeeping, faults (grains beyond the
// box top, bad schedules) and an interrupted run resumed from its checkpoint.
#include <gtest/gtest.h>

#include "support.h"
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <tuple>

#include "rubblequake/core/errors.h"
#include "rubblequake/dem/bin.h"
#include "rubblequake/dem/lammps.h"

using namespace rubblequake;
using namespace rubblequake::dem;
namespace fs = std::filesystem;

namespace {

// 150 fines and 2 M in 1.6 m x 1.6 m.
DemParameters small_bed() { return rq_test::small_bed(150, 2, 0, 1.6); }

const fs::path& prepared() {
  static fs::path dir;
  if (dir.empty()) {
    dir = rq_test::fresh_dir("prepared");
    Bin bin(small_bed(), dir.string());
    Hooks h;
    h.log = [](const std::string& l) { std::printf("  %s\n", l.c_str()); };
    bin.prepare(h);
  }
  return dir;
}

// A schedule written by hand in the CSV format of docs/schedule-format.md: two events at
// g_A, f = 0.2 Hz (so a test shakes a few cycles in seconds), Gamma = A (2 pi f)^2 / g.
std::string write_schedule(const fs::path& dir) {
  const fs::path f = dir / "two_events.csv";
  std::ofstream out(f);
  out << "# rubblequake shaking schedule, format 1 (docs/schedule-format.md)\n"
         "# kind = manual\n"
         "# gravity_m_per_s2 = 8.5e-05\n"
         "start_s,duration_s,frequency_hz,amplitude_m,gamma,bin,impact_index,energy_J_per_kg,background\n"
         "0,5,0.2,0.002,37.16,2,0,1.0,0\n"
         "1000,5,0.2,0.004,74.31,2,1,4.0,0\n";
  return f.string();
}
// A hand-written schedule at g_A (docs/schedule-format.md): the header, then `rows` (CSV lines,
// each ending in a newline), written as DIR/name; returns its path.
std::string manual_schedule(const std::string& dir, const std::string& name, const std::string& rows) {
  const std::string f = (rq_test::fresh_dir(dir) / name).string();
  std::ofstream(f) << "# rubblequake shaking schedule, format 1 (docs/schedule-format.md)\n# kind = manual\n"
                      "# gravity_m_per_s2 = 8.5e-05\n"
                      "start_s,duration_s,frequency_hz,amplitude_m,gamma,bin,impact_index,energy_J_per_kg,background\n"
                   << rows;
  return f;
}
}  // namespace

TEST(DemShake, PlaysTheScheduleInOrderAndDeliversAllItsEnergy) {
  DemParameters p = small_bed();
  Bin bin(p, rq_test::fresh_dir("full").string());
  bin.load_bed(prepared().string());
  const ShakingSchedule s = read_schedule_file(write_schedule(rq_test::fresh_dir("sched1")));
  std::vector<std::string> log;
  Hooks hooks;
  hooks.log = [&](const std::string& l) { log.push_back(l); };
  const ShakeResult r = bin.shake(s, hooks);
  EXPECT_EQ(r.stop_reason, "schedule complete");
  EXPECT_EQ(r.events_done, 2);
  // 5 s at 0.2 Hz is two whole half periods ... (rounded to whole half periods: 5 s exactly).
  EXPECT_NEAR(r.shaken_time, 10.0, r.timestep * 2);
  EXPECT_NEAR(r.energy_fraction, 1.0, 1e-3);
  EXPECT_EQ(r.natoms, 152);
  EXPECT_EQ(r.medium_total, 2);
  // One log line per event (and the final line).
  int event_lines = 0;
  for (const auto& l : log) event_lines += l.rfind("event ", 0) == 0;
  EXPECT_EQ(event_lines, 2);
  // The wall peaks at 2 pi 0.2 0.004 = 5.0e-3 m/s: (2.5 x that)^2 / (2 g_A) = 0.93 m < 12 m, no warning.
  for (const auto& l : log) EXPECT_EQ(l.find("warning"), std::string::npos) << l;
  // Metrics are a time series from t = 0 to the end, non-decreasing in time.
  ASSERT_GE(r.series.size(), 3u);
  EXPECT_DOUBLE_EQ(r.series.front().time, 0.0);
  for (size_t i = 1; i < r.series.size(); ++i) EXPECT_GE(r.series[i].time, r.series[i - 1].time);
  // Energy bookkeeping: the wall's work goes into kinetic, potential, elastic (contact springs)
  // and dissipated energy; the dissipated part (the balance) is positive -- beyond the balance's
  // error, below 1e-3 of W (test_dem_energy, lossless bed) -- and at most the work.
  std::printf("wall work %.6g J, kinetic change %.6g J, potential change %.6g J, elastic change %.6g J, dissipated %.6g J"
              " (tangential springs <= %.3g J)\n",
              r.wall_work, r.kinetic_change, r.potential_change, r.elastic_change, r.dissipated(), r.tangential_bound);
  EXPECT_GT(r.wall_work, 0.0);
  EXPECT_GT(r.dissipated(), 1e-3 * r.wall_work);
  EXPECT_LE(r.dissipated(), r.wall_work * 1.02);
  // The largest overlap at the samples: positive (the bed rests on its contacts) and within the
  // warning bound for these working contacts (measured: printed here).
  std::printf("largest overlap at the samples: %.3g d_S\n", r.max_overlap_over_d);
  EXPECT_GT(r.max_overlap_over_d, 0.0);
  EXPECT_LT(r.max_overlap_over_d, kOverlapWarning);
}

TEST(DemShake, BudgetStopsHalfwayAndRecordsTheFractionDelivered) {
  DemParameters p = small_bed();
  p.shake.budget_time = 2.5;  // half of the first event's 5 s
  Bin bin(p, rq_test::fresh_dir("budget").string());
  bin.load_bed(prepared().string());
  const ShakeResult r = bin.shake(read_schedule_file(write_schedule(rq_test::fresh_dir("sched2"))));
  EXPECT_EQ(r.stop_reason, "budget time");
  EXPECT_NEAR(r.shaken_time, 2.5, r.timestep);
  // Event energies 1 and 4 J/kg: half of the first is 0.5 of 5 -> 0.1, to one time step.
  EXPECT_NEAR(r.energy_fraction, 0.1, 1e-3);
  EXPECT_NEAR(r.series.back().energy_fraction, r.energy_fraction, 1e-12);
}

// Shaking/Timestep speed: the automatic step resolves a contact at the schedule's largest wall
// speed, at least this speed (0: Reference velocity).  Hertz's contact time is
// 2.868 (m^2 / (R E*^2 v))^(1/5), so the step scales as v^(-1/5) exactly: the two-event schedule's
// wall peaks at 2 pi 0.2 Hz 0.004 m = 5.03e-3 m/s, so a speed of 1e-3 m/s gives the step at the
// wall's speed, (0.07 / 5.03e-3)^(1/5) = 1.69 times the default, and 0.02 m/s gives (0.07 / 0.02)^(1/5).
TEST(DemShake, TimestepSpeedResolvesContactsAtTheSchedulesOwnSpeed) {
  const ShakingSchedule s = read_schedule_file(write_schedule(rq_test::fresh_dir("sched-dt")));
  auto step = [&](double speed) {
    DemParameters p = small_bed();
    p.shake.timestep_speed = speed;
    p.shake.budget_time = 0.5;  // a few hundred steps: only the step is asked for
    Bin bin(p, rq_test::fresh_dir("dt-speed").string());
    bin.load_bed(prepared().string());
    return bin.shake(s).timestep;
  };
  const double v_ref = small_bed().contact.reference_velocity, v_wall = 2 * M_PI * 0.2 * 0.004;
  const double dt0 = step(0.0);
  EXPECT_NEAR(step(1e-3) / dt0, std::pow(v_ref / v_wall, 0.2), 1e-12);
  EXPECT_NEAR(step(0.02) / dt0, std::pow(v_ref / 0.02, 0.2), 1e-12);
  EXPECT_DOUBLE_EQ(step(v_ref), dt0);
  // Shaking only: the prepared bed's cache key does not see it.
  DemParameters q = small_bed();
  q.shake.timestep_speed = 1e-3;
  EXPECT_EQ(preparation_inputs(q), preparation_inputs(small_bed()));
  q.shake.timestep_speed = -1;
  try {
    q.validate();
    ADD_FAILURE() << "a negative Timestep speed was accepted";
  } catch (const rubblequake::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("timestep speed"), std::string::npos) << e.what();
  }
}

TEST(DemShake, InvalidAndEmptySchedulesAreInputErrors) {
  Bin bin(small_bed(), rq_test::fresh_dir("bad").string());
  bin.load_bed(prepared().string());
  ShakingSchedule empty;
  EXPECT_THROW(bin.shake(empty), InputError);
  ShakingSchedule neg;
  ShakingEvent e;
  e.duration = -1;
  e.frequency = 1;
  neg.events.push_back(e);
  EXPECT_THROW(bin.shake(neg), InputError);
  const fs::path d = rq_test::fresh_dir("sched3");
  std::ofstream(d / "bad.csv") << "start_s,duration_s\n0,1\n";
  EXPECT_THROW(read_schedule_file((d / "bad.csv").string()), InputError);
  EXPECT_THROW(read_schedule_file((d / "missing.csv").string()), InputError);
  // An amplitude that would take the wall below the bottom of the box.
  ShakingSchedule big;
  e.duration = 1;
  e.amplitude = 10;
  big.events.push_back(e);
  EXPECT_THROW(bin.shake(big), InputError);
}

TEST(DemShake, GrainsLaunchedBeyondTheBoxTopAreARunError) {
  // Gamma ~ 1e4 at g_A: grains leave the base at ~1.3 m/s and pass the 12 m top within 10 s.
  Bin bin(small_bed(), rq_test::fresh_dir("launch").string());
  bin.load_bed(prepared().string());
  ShakingSchedule s;
  ShakingEvent e;
  e.duration = 30;
  e.frequency = 1.0;
  e.amplitude = 0.2;
  s.events.push_back(e);
  std::vector<std::string> log;
  Hooks hooks;
  hooks.log = [&](const std::string& l) { log.push_back(l); };
  try {
    bin.shake(s, hooks);
    FAIL() << "no error";
  } catch (const RunError& err) {
    EXPECT_NE(std::string(err.what()).find("beyond the box top"), std::string::npos) << err.what();
  }
  // The run was announced: the wall peaks at 2 pi f A = 1.26 m/s, and (2.5 x that)^2 / (2 g_A)
  // is 5.8e4 m, far above the 12 m box.
  ASSERT_FALSE(log.empty());
  EXPECT_NE(log.front().find("warning: the strongest event"), std::string::npos) << log.front();
}

TEST(DemShake, BackgroundIsSuperimposedAndCountsItsEnergy) {
  DemParameters p = small_bed();
  Bin bin(p, rq_test::fresh_dir("see").string());
  bin.load_bed(prepared().string());
  ShakingSchedule s = read_schedule_file(write_schedule(rq_test::fresh_dir("sched4")));
  ShakingEvent bg;
  bg.start = 0;
  bg.duration = 20;  // covers both events' 10 s of shaking: half of it delivered
  bg.frequency = 0.3;
  bg.amplitude = 0.001;
  bg.energy = 5.0;
  bg.background = true;
  s.events.insert(s.events.begin(), bg);
  const ShakeResult r = bin.shake(s);
  EXPECT_EQ(r.events_done, 2);
  // (1 + 4 + 5 * 10/20) / 10 = 0.75.
  EXPECT_NEAR(r.energy_fraction, 0.75, 2e-3);
}

// Shaking/Amplitude cap: cap_amplitudes lowers each foreground event to cap minus the SEE
// background, scaling its Gamma by the same factor and its energy by its square, and leaves the
// rest; a cap the background alone fills is refused.  In the bin, a capped run is the run of the
// schedule capped by hand, to the last digit (LAMMPS is deterministic on one rank), and its
// energy fraction is against the schedule as given.
TEST(DemShake, AmplitudeCapPlaysTheScheduleCappedAndCountsTheEnergyRemoved) {
  ShakeSpec cap;
  cap.amplitude_cap = 0.004;
  // {start, duration, frequency, amplitude, gamma, energy, background}: one SEE background event
  // and two foreground events of Gamma = 1e4 A and energy 1e6 A^2.
  auto event = [](double start, double duration, double f, double a, double gamma, double energy, bool background) {
    ShakingEvent e;
    e.start = start;
    e.duration = duration;
    e.frequency = f;
    e.amplitude = a;
    e.gamma = gamma;
    e.energy = energy;
    e.background = background;
    return e;
  };
  ShakingSchedule s;
  s.events = {event(0, 100, 0.3, 0.001, 0.4, 5.0, true), event(2, 5, 0.2, 0.002, 20, 4, false),
              event(10, 5, 0.2, 0.01, 100, 100, false)};
  long n = -1;
  const ShakingSchedule c = cap_amplitudes(s, cap, n);
  EXPECT_EQ(n, 1);
  EXPECT_DOUBLE_EQ(c.events[0].amplitude, 0.001);  // background untouched
  EXPECT_DOUBLE_EQ(c.events[1].amplitude, 0.002);  // below the room of 0.003 m
  EXPECT_DOUBLE_EQ(c.events[2].amplitude, 0.003);
  EXPECT_NEAR(c.events[2].gamma, 100.0 * 0.3, 1e-12);
  EXPECT_NEAR(c.events[2].energy, 100.0 * 0.09, 1e-12);
  EXPECT_DOUBLE_EQ(c.events[2].frequency, 0.2);
  EXPECT_DOUBLE_EQ(c.events[2].duration, 5.0);
  ShakeSpec none;
  EXPECT_EQ(cap_amplitudes(s, none, n).events[2].amplitude, 0.01);
  EXPECT_EQ(n, 0);
  ShakeSpec tight;
  tight.amplitude_cap = 0.001;  // the background alone
  try {
    cap_amplitudes(s, tight, n);
    ADD_FAILURE() << "a cap filled by the background was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "amplitude cap");
  }

  // The bin: the two-event schedule (A = 2 and 4 mm, energies 1 and 4 J/kg) capped at 3 mm.
  DemParameters p = small_bed();
  p.shake.amplitude_cap = 0.003;
  const ShakingSchedule given = read_schedule_file(write_schedule(rq_test::fresh_dir("sched-cap")));
  Bin capped_bin(p, rq_test::fresh_dir("cap").string());
  capped_bin.load_bed(prepared().string());
  std::vector<std::string> log;
  Hooks hooks;
  hooks.log = [&](const std::string& l) { log.push_back(l); };
  const ShakeResult r = capped_bin.shake(given, hooks);
  EXPECT_EQ(r.events_capped, 1);
  EXPECT_NEAR(r.energy_total, 5.0, 1e-12);
  EXPECT_NEAR(r.energy_capped, 1.0 + 4.0 * 0.75 * 0.75, 1e-12);
  EXPECT_NEAR(r.energy_fraction, 3.25 / 5.0, 1e-3);  // both events played whole
  bool logged = false;
  for (const auto& l : log) logged = logged || l.find("amplitude cap 0.003 m: 1 of 2 events capped") != std::string::npos;
  EXPECT_TRUE(logged);
  ShakingSchedule by_hand = given;
  by_hand.events[1].amplitude = 0.003;
  by_hand.events[1].gamma *= 0.75;
  by_hand.events[1].energy *= 0.75 * 0.75;
  DemParameters q = small_bed();
  Bin hand_bin(q, rq_test::fresh_dir("cap-by-hand").string());
  hand_bin.load_bed(prepared().string());
  const ShakeResult h = hand_bin.shake(by_hand);
  EXPECT_EQ(h.events_capped, 0);
  ASSERT_EQ(r.series.size(), h.series.size());
  EXPECT_EQ(r.series.back().zcom_medium, h.series.back().zcom_medium);
  EXPECT_EQ(r.series.back().kinetic, h.series.back().kinetic);
  EXPECT_EQ(r.wall_work, h.wall_work);
  EXPECT_NEAR(h.energy_fraction, 1.0, 1e-3);
  // The schedule the bin refuses uncapped (A = 10 m) passes the box check once capped.
  ShakingSchedule big;
  big.events = {event(0, 1, 1, 10, 4e5, 1e8, false)};
  EXPECT_EQ(cap_amplitudes(big, p.shake, n).events[0].amplitude, 0.003);
}

TEST(DemShake, InterruptedRunResumedFromItsCheckpointEndsInTheSameState) {
  DemParameters p = small_bed();
  p.shake.checkpoint_interval = 2.0;
  const std::string sched = write_schedule(rq_test::fresh_dir("sched5"));
  std::vector<double> final_a;
  ShakeResult ra;
  {
    Bin bin(p, rq_test::fresh_dir("a").string());
    bin.load_bed(prepared().string());
    ra = bin.shake(read_schedule_file(sched), {}, rq_test::fresh_dir("a_ckpt").string());
    final_a = bin.lammps().gather("x", 3);
  }
  const fs::path ck = rq_test::fresh_dir("b_ckpt");
  {
    // Interrupt the run (an exception from the progress hook) after 6 s of shaking.
    Bin bin(p, rq_test::fresh_dir("b1").string());
    bin.load_bed(prepared().string());
    Hooks h;
    h.progress = [](const ShakeProgress& pr) {
      if (pr.schedule_time > 6.0) throw std::runtime_error("killed");
    };
    EXPECT_THROW(bin.shake(read_schedule_file(sched), h, ck.string()), std::runtime_error);
  }
  ASSERT_TRUE(fs::exists(ck / "current" / "state.json"));
  Bin bin(p, rq_test::fresh_dir("b2").string());
  bin.load_bed(prepared().string());
  const ShakeResult rb = bin.shake(read_schedule_file(sched), {}, ck.string(), true);
  const auto final_b = bin.lammps().gather("x", 3);
  ASSERT_EQ(final_a.size(), final_b.size());
  double diff = 0;
  for (size_t i = 0; i < final_a.size(); ++i) diff = std::max(diff, std::abs(final_a[i] - final_b[i]));
  // Same restart, same operations, same rank count: identical to the last bit.
  EXPECT_EQ(diff, 0.0);
  EXPECT_EQ(ra.series.size(), rb.series.size());
  EXPECT_DOUBLE_EQ(ra.series.back().zcom_medium, rb.series.back().zcom_medium);
  EXPECT_DOUBLE_EQ(ra.energy_fraction, rb.energy_fraction);
  EXPECT_EQ(ra.steps, rb.steps);
}

TEST(DemShake, EnvelopeOptionScalesTheWallMotion) {
  // An event whose envelope is 0 throughout: with Follow envelope the wall stays at rest (no
  // work, to rounding), without it the event shakes at its full amplitude.
  ShakingSchedule s;
  ShakingEvent e;
  e.duration = 5;
  e.frequency = 0.2;
  e.amplitude = 0.004;
  e.energy = 1;
  e.envelope = {{0.0, 0.0}, {5.0, 0.0}};
  s.events.push_back(e);
  DemParameters p = small_bed();
  p.shake.follow_envelope = true;
  double work_on = 0, work_off = 0;
  {
    Bin bin(p, rq_test::fresh_dir("env_on").string());
    bin.load_bed(prepared().string());
    work_on = bin.shake(s).wall_work;
  }
  p.shake.follow_envelope = false;
  {
    Bin bin(p, rq_test::fresh_dir("env_off").string());
    bin.load_bed(prepared().string());
    work_off = bin.shake(s).wall_work;
  }
  EXPECT_GT(work_off, 1e-3);
  EXPECT_LT(std::abs(work_on), 1e-6 * work_off + 1e-12);
}

TEST(DemShake, PlateauStopsARunWhoseMetricsNoLongerChange) {
  // Gamma = 0.19 at g_A: the bed does not leave the base, z-COM(M) stays put, and the run stops
  // once it changed by less than 0.01 over 4 s -- after 4 to 5 s of the 100 s event, recording
  // the fraction delivered (about 0.045, to the output interval of 0.625 s).
  DemParameters p = small_bed();
  p.shake.plateau_window = 4.0;
  p.shake.plateau_tolerance = 0.01;
  Bin bin(p, rq_test::fresh_dir("plateau").string());
  bin.load_bed(prepared().string());
  ShakingSchedule s;
  ShakingEvent e;
  e.duration = 100;
  e.frequency = 0.2;
  e.amplitude = 1e-5;
  e.energy = 1;
  s.events.push_back(e);
  const ShakeResult r = bin.shake(s);
  EXPECT_EQ(r.stop_reason, "plateau");
  EXPECT_GE(r.shaken_time, 4.0);
  EXPECT_LE(r.shaken_time, 4.0 + 0.7);
  EXPECT_NEAR(r.energy_fraction, r.shaken_time / 100.0, 1e-9);
}

// Quiet elision: events whose Gamma at the wall (the background's added, at the bin's g) is below
// Quiet gamma are not simulated but counted; the run equals the run of the schedule without them,
// to the last digit.
TEST(DemShake, QuietEventsAreElidedCountedAndTheRestPlayedAsIfAlone) {
  auto event = [](double start, double f, double a, double energy, bool background) {
    ShakingEvent e;
    e.start = start;
    e.duration = 5.0;
    e.frequency = f;
    e.amplitude = a;
    e.gamma = a * std::pow(2 * M_PI * f, 2) / 8.5e-5;
    e.energy = energy;
    e.background = background;
    return e;
  };
  ShakeSpec quiet;
  quiet.gravity = 8.5e-5;
  quiet.quiet_gamma = 1.0;
  // Gamma at 0.2 Hz and g_A: 1.858e4 per metre of amplitude.  Background 1e-6 m (0.019), events
  // of 2e-5 m (0.37 + 0.019: elided), 5e-5 m (0.93 + 0.019 = 0.95: elided), 1e-4 m (1.88: kept).
  ShakingSchedule s;
  s.events = {event(0, 0.2, 1e-6, 7.0, true), event(1, 0.2, 2e-5, 1.0, false), event(2, 0.2, 5e-5, 2.0, false),
              event(3, 0.2, 1e-4, 3.0, false)};
  Elision e;
  const ShakingSchedule kept = elide_quiet(s, quiet, e);
  EXPECT_EQ(e.events, 2);
  EXPECT_DOUBLE_EQ(e.energy, 3.0);
  const double per_m = std::pow(2 * M_PI * 0.2, 2) / 8.5e-5;
  EXPECT_NEAR(e.gamma_max, (5e-5 + 1e-6) * per_m, 1e-9);
  ASSERT_EQ(kept.events.size(), 2u);  // the background and the loud event
  EXPECT_TRUE(kept.events[0].background);
  EXPECT_DOUBLE_EQ(kept.events[1].amplitude, 1e-4);
  // Everything quiet: the background goes too, and nothing is left to play.
  quiet.quiet_gamma = 10.0;
  EXPECT_TRUE(elide_quiet(s, quiet, e).events.empty());
  EXPECT_EQ(e.events, 4);
  // 0 elides nothing.
  quiet.quiet_gamma = 0.0;
  EXPECT_EQ(elide_quiet(s, quiet, e).events.size(), 4u);
  EXPECT_EQ(e.events, 0);

  // The bin: the two-event schedule (Gamma 37 and 74 at g_A) with Quiet gamma = 50.
  DemParameters p = small_bed();
  p.shake.quiet_gamma = 50.0;
  const ShakingSchedule given = read_schedule_file(write_schedule(rq_test::fresh_dir("sched-quiet")));
  Bin quiet_bin(p, rq_test::fresh_dir("quiet").string());
  quiet_bin.load_bed(prepared().string());
  std::vector<std::string> log;
  Hooks hooks;
  hooks.log = [&](const std::string& l) { log.push_back(l); };
  const ShakeResult r = quiet_bin.shake(given, hooks);
  EXPECT_EQ(r.events_elided, 1);
  EXPECT_EQ(r.events_total, 2);
  EXPECT_EQ(r.events_done, 1);
  EXPECT_DOUBLE_EQ(r.energy_elided, 1.0);
  EXPECT_NEAR(r.gamma_elided_max, 0.002 * std::pow(2 * M_PI * 0.2, 2) / p.shake.gravity, 1e-9);
  EXPECT_NEAR(r.energy_fraction, 4.0 / 5.0, 1e-3);  // the loud event delivered whole, the quiet one not
  bool logged = false;
  for (const auto& l : log) logged = logged || l.find("quiet events: 1 of 2") != std::string::npos;
  EXPECT_TRUE(logged);
  ShakingSchedule by_hand = given;
  by_hand.events.erase(by_hand.events.begin());
  Bin hand_bin(small_bed(), rq_test::fresh_dir("quiet-by-hand").string());
  hand_bin.load_bed(prepared().string());
  const ShakeResult h = hand_bin.shake(by_hand);
  ASSERT_EQ(r.series.size(), h.series.size());
  EXPECT_EQ(r.series.back().zcom_medium, h.series.back().zcom_medium);
  EXPECT_EQ(r.series.back().kinetic, h.series.back().kinetic);
  EXPECT_EQ(r.wall_work, h.wall_work);
}

// Quiet speed: an event is quiet where its peak wall speed, A 2 pi f with the background's added,
// is below Quiet speed, whatever its Gamma; with Quiet gamma set too, where either rule says so.
// Under energy conservation an impact drives the wall at one speed whatever f, so the same impact
// at a stiff interior's 2.5 Hz has Gamma 129 times its Gamma at 0.0197 Hz (docs/dem.md section 4).
TEST(DemShake, QuietSpeedElidesSlowEventsWhateverTheirGamma) {
  const double g = 8.5e-5;
  auto event = [&](double start, double f, double speed, bool background) {
    ShakingEvent e;
    e.start = start;
    e.duration = 1.0;
    e.frequency = f;
    e.amplitude = speed / (2 * M_PI * f);
    e.gamma = speed * 2 * M_PI * f / g;
    e.energy = 1.0 + start;
    e.background = background;
    return e;
  };
  // At 2.547 Hz a wall speed of 2e-4 m/s is Gamma 37.7 (the bed leaves the wall every cycle); at
  // 0.0197 Hz 5e-4 m/s is Gamma 0.73 and 3e-3 m/s Gamma 4.4.  The background adds 1e-5 m/s.
  ShakingSchedule s;
  s.events = {event(0, 0.0197, 1e-5, true), event(1, 2.547, 2e-4, false), event(2, 0.0197, 5e-4, false),
              event(3, 0.0197, 3e-3, false), event(4, 2.547, 4e-4, false)};
  ShakeSpec spec;
  spec.gravity = g;
  spec.quiet_speed = 3e-4;
  Elision e;
  ShakingSchedule kept = elide_quiet(s, spec, e);
  // The slow loud one goes (Gamma 39.6 with the background); the rest stay, whatever their Gamma.
  EXPECT_EQ(e.events, 1);
  EXPECT_DOUBLE_EQ(e.energy, 2.0);
  EXPECT_NEAR(e.speed_max, 2e-4 + 1e-5, 1e-15);
  EXPECT_NEAR(e.gamma_max, 2e-4 * 2 * M_PI * 2.547 / g + 1e-5 * 2 * M_PI * 0.0197 / g, 1e-9);
  ASSERT_EQ(kept.events.size(), 4u);
  EXPECT_TRUE(kept.events[0].background);
  EXPECT_EQ(kept.attributes.at("quiet_speed"), "0.0003");
  // Either rule: Quiet gamma 1 also takes the event of Gamma 0.73, which the speed test keeps.
  spec.quiet_gamma = 1.0;
  kept = elide_quiet(s, spec, e);
  EXPECT_EQ(e.events, 2);
  ASSERT_EQ(kept.events.size(), 3u);
  EXPECT_DOUBLE_EQ(kept.events[1].start, 3.0);
  EXPECT_DOUBLE_EQ(kept.events[2].start, 4.0);
  EXPECT_EQ(quiet_rule(spec), "Gamma at the wall below 1 or peak wall speed below 0.0003 m/s");
  // Every foreground event slow: the background, slow alone, goes too.
  spec.quiet_gamma = 0.0;
  spec.quiet_speed = 1e-2;
  EXPECT_TRUE(elide_quiet(s, spec, e).events.empty());
  EXPECT_EQ(e.events, 5);
  EXPECT_EQ(quiet_rule(spec), "peak wall speed below 0.01 m/s");
  spec.quiet_speed = 0.0;
  EXPECT_EQ(elide_quiet(s, spec, e).events.size(), 5u);
  EXPECT_EQ(quiet_rule(spec), "");
}

// The landed hold: a tap is taken once the bed has been landed (back on the wall with at least half
// its resting wall contacts, its depth within 10 % of its depth at rest) for Landed hold s, before
// the KE threshold is met.  The two thrown events of the
// taps test (Gamma 37 and 74 at 0.2 Hz), followed to rest and with a hold of 10 s.  The run is
// deterministic, so both follow one trajectory until the held tap: the held tap is taken earlier,
// at least the hold after the event, with no grain aloft and the bed no deeper than the
// tolerance, and its outcome is the KE-only run's at the same time.  Not counted as a tap not at
// rest.
TEST(DemShake, ALandedHoldTakesTheTapBeforeTheBedIsQuiteAtRest) {
  DemParameters p = small_bed();
  p.shake.between_events = "settle";
  p.shake.settle_margin = 300.0;
  const ShakingSchedule given = read_schedule_file(write_schedule(rq_test::fresh_dir("sched-hold")));
  auto run = [&](double hold, const std::string& name) {
    p.shake.landed_hold = hold;
    Bin bin(p, rq_test::fresh_dir(name).string());
    bin.load_bed(prepared().string());
    return bin.shake(given);
  };
  const ShakeResult rest = run(0.0, "hold-off");
  const double hold = 10.0;
  const ShakeResult held = run(hold, "hold-on");
  ASSERT_EQ(rest.taps.size(), 2u);
  ASSERT_EQ(held.taps.size(), 2u);
  const Tap& a = rest.taps[0];
  const Tap& b = held.taps[0];
  std::printf("  tap 1 at rest after %.1f s (z-COM(M)/depth %.4f, depth %.3f m); held: %.1f s (%.4f, %.3f m, landed %d)\n",
              a.time, a.metrics.zcom_medium, a.metrics.depth, b.time, b.metrics.zcom_medium, b.metrics.depth, b.landed);
  EXPECT_TRUE(a.at_rest);
  EXPECT_FALSE(a.landed);
  ASSERT_TRUE(b.landed);
  EXPECT_FALSE(b.at_rest);
  EXPECT_LT(b.time, a.time);                                   // the hold ends the tap sooner
  EXPECT_GE(b.time, given.events[0].duration + hold);           // landed for the hold, after the event
  EXPECT_EQ(b.aloft, 0);                                        // Landed fraction 0: no grain aloft
  const double rest_depth = rest.series.front().depth;
  EXPECT_LE(b.metrics.depth, (1 + kLandedDepthTolerance) * rest_depth + 1e-12);
  // One trajectory until the held tap: the KE-only run's sample at that time is the held tap.
  bool found = false;
  for (const Metrics& m : rest.series)
    if (std::abs(m.run_time - b.time) < 1e-9) {
      found = true;
      EXPECT_EQ(m.zcom_medium, b.metrics.zcom_medium);
    }
  EXPECT_TRUE(found);
  EXPECT_EQ(held.taps_not_at_rest, 0);
  EXPECT_NE(taps_json(held.taps).find("\"landed\":true"), std::string::npos);
  EXPECT_NE(outcome_sentence(held, given, p.shake).find("at least 10 s after the bed landed"), std::string::npos)
      << outcome_sentence(held, given, p.shake);
}

// Quench held taps: a tap the landed hold takes still has grains bouncing (the KE threshold not
// met); impacts come years apart, so the bed the next one finds is at rest.  The quench stops every
// grain below `top` that touches another or the wall, every contact time, so that the bed is held
// where it is while a grain in free flight lands, and is stopped there.  The two thrown events of
// the hold test, followed to rest, held 10 s, and held and quenched: one trajectory until the held
// tap.  The quenched taps are at rest (the KE ratio far below the threshold: every grain stopped
// where it touches), no grain still flies, within tens of seconds where the bed followed to rest
// takes hundreds, and the quench leaves the boulders where they were held (what the bed would do in
// the 270 s it still takes to come to rest is the hold's question, section 9 of docs/dem.md): the
// stopped bed cannot move, and only the grains in a bounce, here fines, land meanwhile.  A fourth
// run adds Quench settle time: the quenched bed is then followed freely until it meets the at-rest
// rule, on one trajectory with the quench alone until then.
TEST(DemShake, AQuenchedHeldTapIsAtRestAndMeasuresTheHeldBedAsItIs) {
  DemParameters p = small_bed();
  p.shake.between_events = "settle";
  p.shake.settle_margin = 300.0;
  const ShakingSchedule given = read_schedule_file(write_schedule(rq_test::fresh_dir("sched-quench")));
  std::vector<std::string> log;
  double end_ratio = -1.0;
  auto run = [&](double hold, bool quench, const std::string& name, double settle = 0.0) {
    p.shake.landed_hold = hold;
    p.shake.quench_held_taps = quench;
    p.shake.quench_settle = settle;
    p.validate();
    Bin bin(p, rq_test::fresh_dir(name).string());
    bin.load_bed(prepared().string());
    Hooks h;
    h.log = [&](const std::string& l) { log.push_back(l); };
    const ShakeResult r = bin.shake(given, h);
    end_ratio = bin.ke_ratio(p.shake.gravity);
    return r;
  };
  const ShakeResult rest = run(0.0, false, "quench-rest");
  const ShakeResult held = run(10.0, false, "quench-held");
  log.clear();
  const ShakeResult q = run(10.0, true, "quench-on");
  ASSERT_EQ(rest.taps.size(), 2u);
  ASSERT_EQ(held.taps.size(), 2u);
  ASSERT_EQ(q.taps.size(), 2u);
  const double z0 = rest.series.front().zcom_medium;
  for (int k = 0; k < 2; ++k)
    std::printf("  tap %d: at rest after %.1f s z-COM(M)/depth %.4f; held %.1f s %.4f (KE %.3g J); quenched %.1f s %.4f "
                "(KE %.3g J, %.3g J removed)\n",
                k + 1, rest.taps[k].time, rest.taps[k].metrics.zcom_medium, held.taps[k].time, held.taps[k].metrics.zcom_medium,
                held.taps[k].metrics.kinetic, q.taps[k].time, q.taps[k].metrics.zcom_medium, q.taps[k].metrics.kinetic,
                q.taps[k].quenched_energy);
  for (const std::string& l : log)
    if (l.find("Quench held taps") != std::string::npos) std::printf("  %s\n", l.c_str());
  // Both taps held and brought to rest; the run ends at its last tap, at rest far below the
  // threshold (1e-4: every grain stopped where it touches, none in flight).
  for (const Tap& t : q.taps) {
    EXPECT_TRUE(t.landed);
    EXPECT_TRUE(t.quenched);
    EXPECT_FALSE(t.at_rest);  // at rest by the quench, not by dissipation
    EXPECT_EQ(t.aloft, 0);
  }
  EXPECT_LT(end_ratio, 0.01 * p.shake.settle_ke_threshold);
  EXPECT_FALSE(held.taps[0].quenched);
  EXPECT_EQ(held.quenched_energy, 0.0);
  // One trajectory until the held tap; the quench takes its tens of seconds after it, far less than
  // the bed followed to rest takes (269 s), and removes about the held bed's kinetic energy (the
  // grains in flight fall meanwhile, the stopped contacts release a little).
  EXPECT_GT(q.taps[0].time, held.taps[0].time);
  EXPECT_LT(q.taps[0].time - held.taps[0].time, 0.5 * (rest.taps[0].time - held.taps[0].time));
  EXPECT_NEAR(q.taps[0].quenched_energy, held.taps[0].metrics.kinetic, 0.1 * held.taps[0].metrics.kinetic);
  EXPECT_NEAR(q.quenched_energy, q.taps[0].quenched_energy + q.taps[1].quenched_energy, 1e-12 * q.quenched_energy);
  // The wall's work over the two events is the same; what the quench removed is not dissipated.
  EXPECT_GT(q.dissipated(), 0.0);
  // The outcome: tap 1 is the held bed's, to a tenth of what the tap moved the boulders (the
  // stopped bed cannot creep; the landing fines shift the measured surface by a few mm).
  const double moved = rest.taps[0].metrics.zcom_medium - z0;
  ASSERT_GT(std::abs(moved), 0.01) << "the tap must move the boulders for this test";
  EXPECT_LT(std::abs(q.taps[0].metrics.zcom_medium - held.taps[0].metrics.zcom_medium), 0.1 * std::abs(moved));
  EXPECT_LT(std::abs(q.taps[0].metrics.depth - held.taps[0].metrics.depth), 0.01 * held.taps[0].metrics.depth);
  EXPECT_NE(taps_json(q.taps).find("\"quenched\":true"), std::string::npos);
  EXPECT_NE(outcome_sentence(q, given, p.shake).find("after the bed landed and brought to rest"), std::string::npos)
      << outcome_sentence(q, given, p.shake);
  EXPECT_NE(tap_endings_note(q, p.shake).find("2 of them taken once the bed had been landed for at least 10 s (Landed hold), "
                                             "before the KE threshold and brought to rest"),
            std::string::npos)
      << tap_endings_note(q, p.shake);
  bool logged = false;
  for (const std::string& l : log) logged = logged || l.find("the held bed brought to rest (Quench held taps)") != std::string::npos;
  EXPECT_TRUE(logged);
  // Quench settle time: the quenched bed then followed freely until it meets the at-rest rule (the
  // fines stopped where they first touched roll off).  One trajectory with the quench alone until
  // the first quench ends (the same energy removed, to the last bit); every tap settles to the rule
  // within the limit, and the run ends below the KE threshold.
  log.clear();
  const double settle = 300.0;
  const ShakeResult qs = run(10.0, true, "quench-settle", settle);
  ASSERT_EQ(qs.taps.size(), 2u);
  EXPECT_EQ(qs.taps[0].quenched_energy, q.taps[0].quenched_energy);
  int settled_logs = 0;
  for (const std::string& l : log) {
    if (l.find("(Quench settle time): at rest") != std::string::npos) ++settled_logs;
    if (l.find("Quench settle time") != std::string::npos) std::printf("  %s\n", l.c_str());
  }
  for (int k = 0; k < 2; ++k) {
    std::printf("  tap %d quenched and settled %.1f s: z-COM(M)/depth %.4f (quenched alone %.4f), KE %.3g J\n", k + 1,
                qs.taps[k].quench_settle, qs.taps[k].metrics.zcom_medium, q.taps[k].metrics.zcom_medium, qs.taps[k].metrics.kinetic);
    EXPECT_TRUE(qs.taps[k].quenched);
    EXPECT_GT(qs.taps[k].quench_settle, 0.0);
    EXPECT_LT(qs.taps[k].quench_settle, settle);  // at rest before the limit (the log's "at rest")
    EXPECT_TRUE(qs.taps[k].quench_settled);
    EXPECT_FALSE(q.taps[k].quench_settled);
    EXPECT_EQ(q.taps[k].quench_settle, 0.0);
  }
  EXPECT_EQ(settled_logs, 2);
  EXPECT_NEAR(qs.taps[0].time, q.taps[0].time + qs.taps[0].quench_settle, 1e-6 * qs.taps[0].time);
  EXPECT_LT(end_ratio, p.shake.settle_ke_threshold);
  EXPECT_GT(qs.dissipated(), 0.0);
  EXPECT_NE(taps_json(qs.taps).find("\"quench_settled\":true"), std::string::npos);
  EXPECT_NE(tap_endings_note(qs, p.shake).find("then followed freely (Quench settle time): 2 of 2 at rest within 300 s"),
            std::string::npos)
      << tap_endings_note(qs, p.shake);
  // Refused without the quench, and below 0, naming the entry.
  for (double bad : {300.0, -1.0}) {
    p.shake.quench_held_taps = bad < 0;
    p.shake.quench_settle = bad;
    try {
      p.validate();
      ADD_FAILURE() << "Quench settle time " << bad << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("quench settle time"), std::string::npos) << e.what();
    }
  }
  p.shake.quench_settle = 0.0;
  // Only with a hold: a quench without one is refused, naming the entry.
  p.shake.landed_hold = 0.0;
  p.shake.quench_held_taps = true;
  try {
    p.validate();
    ADD_FAILURE() << "Quench held taps without a hold was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("quench held taps"), std::string::npos) << e.what();
  }
}

// Cloud step factor: after a throw the bed is a dilute cloud for most of its flight.  Run there
// at twice the step, the flight covers the same time in fewer steps, the wall's work (one
// trajectory until the event's end) is dissipated as before but for the bed's own small change of
// height (the cloud's collisions at the larger step neither gain energy nor lose more), and a run
// killed in the cloud resumes to the same end, bit for bit.
TEST(DemShake, ADiluteCloudFliesAtTheLargerStepAndLandsAsAtTheSmaller) {
  // 80 fines and one M: a layer ~0.5 m deep, which a throw turns into a cloud several times as
  // deep (the bed of the tests above, 1.04 m deep with its two M, reaches 2.65 m at this Gamma).
  DemParameters p = rq_test::small_bed(80, 1, 0, 1.6, 30.0);
  p.shake.between_events = "settle";
  p.shake.settle_margin = 600.0;
  p.shake.checkpoint_interval = 40.0;
  // One period at 0.2 Hz, A = 16.2 mm: Gamma = A (2 pi f)^2 / g = 301; the wall's peak speed is
  // 0.020 m/s, so the bed's bottom rises ~2.4 m and its fastest fines ~10 m over a 1,000 s flight.
  const ShakingSchedule given =
      read_schedule_file(manual_schedule("sched-cloud", "cloud.csv", "0,5,0.2,0.0162,300.97,2,0,1.0,0\n"));
  const fs::path bed = rq_test::fresh_dir("cloud-bed");
  {
    Bin prep(p, bed.string());
    prep.prepare();
  }
  auto run = [&](double factor, const std::string& name, const Hooks& h = {}, bool resume = false) {
    p.shake.cloud_step_factor = factor;
    const fs::path work = rq_test::fresh_dir(name + (resume ? "-resumed" : ""));
    const fs::path ck = work.parent_path() / (name + "-ckpt");  // kept for the resumed run
    if (!resume) fs::remove_all(ck);
    Bin bin(p, work.string());
    bin.load_bed(bed.string());
    const ShakeResult r = bin.shake(given, h, ck.string(), resume);
    return std::make_pair(r, bin.lammps().gather("x", 3));
  };
  std::vector<std::string> log;
  Hooks logged;
  logged.log = [&](const std::string& l) { log.push_back(l); };
  const auto [one, x_one] = run(1.0, "cloud-1");
  const auto [two, x_two] = run(2.0, "cloud-2", logged);
  double deepest = 0.0;
  for (const Metrics& m : one.series) deepest = std::max(deepest, m.depth);
  for (const auto& l : log)
    if (l.find("settle after") != std::string::npos || l.find("shake: stopped") != std::string::npos) std::printf("  %s\n", l.c_str());
  std::printf("  depth at rest %.3f m, deepest sample %.3f m; steps %ld (factor 1), %ld of which %ld in the cloud (2)\n",
              one.series.front().depth, deepest, one.steps, two.steps, two.cloud_steps);
  ASSERT_GT(deepest, kCloudDepthFactor * one.series.front().depth) << "the bed must become a cloud for this test";
  ASSERT_EQ(one.taps.size(), 1u);
  ASSERT_EQ(two.taps.size(), 1u);
  EXPECT_TRUE(one.taps[0].at_rest);
  EXPECT_TRUE(two.taps[0].at_rest);
  EXPECT_EQ(one.cloud_steps, 0);
  ASSERT_GT(two.cloud_steps, 0);
  EXPECT_EQ(two.timestep, one.timestep);  // the event's step; the cloud's is twice it
  EXPECT_NEAR(two.cloud_time, 2 * two.timestep * static_cast<double>(two.cloud_steps), 1e-9 * two.cloud_time);
  // The same simulated time in fewer steps: each cloud step covers two of the event's.
  EXPECT_NEAR(static_cast<double>(two.steps + two.cloud_steps) * two.timestep, two.run_time, 1e-9 * two.run_time);
  EXPECT_GT(two.run_time / static_cast<double>(two.steps), one.run_time / static_cast<double>(one.steps));
  // The flights: the bed back on the wall (depth within 10 % of rest) after about as long (the
  // bed's own flight is ballistic, 2 v / g; the cloud's collisions move when its last fines land).
  auto landed_at = [](const ShakeResult& r) {
    const double rest = r.series.front().depth;
    bool flew = false;
    for (const Metrics& m : r.series) {
      if (m.depth > kCloudDepthFactor * rest) flew = true;
      if (flew && m.depth < (1 + kLandedDepthTolerance) * rest) return m.run_time;
    }
    return -1.0;
  };
  std::printf("  landed after %.1f s (factor 1) and %.1f s (2); at rest after %.1f s and %.1f s, depth %.4f m and %.4f m\n",
              landed_at(one), landed_at(two), one.taps[0].time, two.taps[0].time, one.taps[0].metrics.depth,
              two.taps[0].metrics.depth);
  ASSERT_GT(landed_at(one), 0.0);
  ASSERT_GT(landed_at(two), 0.0);
  // Measured: 1,104 s and 1,007 s; the time at rest differs more (1,461 s, 1,672 s): the last
  // bounces of a small bed under the KE threshold are its chance, not the step's.
  EXPECT_NEAR(landed_at(two) / landed_at(one), 1.0, 0.2);
  // The energy: the wall did the same work; at rest it is dissipated but for the change of the
  // bed's potential energy (millimetres of a different packing against metres of flight).
  EXPECT_EQ(two.wall_work, one.wall_work);
  EXPECT_GT(two.dissipated(), 0.0);
  EXPECT_NEAR(two.dissipated() / one.dissipated(), 1.0, 0.02);
  EXPECT_LT(two.max_overlap_over_d, kOverlapWarning);
  EXPECT_NE(std::find_if(log.begin(), log.end(),
                         [](const std::string& l) { return l.find("a dilute cloud at 2 times the step") != std::string::npos; }),
            log.end());
  // Killed in the cloud and resumed: the same end as the run that was not killed.
  const double flight = two.taps[0].time - 5.0;
  Hooks kill;
  kill.progress = [&](const ShakeProgress& pr) {
    if (pr.settling && pr.settle_time > 0.4 * flight) throw std::runtime_error("killed");
  };
  EXPECT_THROW(run(2.0, "cloud-3", kill), std::runtime_error);
  const auto [resumed, x_resumed] = run(2.0, "cloud-3", {}, true);
  ASSERT_EQ(x_resumed.size(), x_two.size());
  double diff = 0.0;
  for (std::size_t i = 0; i < x_two.size(); ++i) diff = std::max(diff, std::abs(x_two[i] - x_resumed[i]));
  EXPECT_EQ(diff, 0.0);
  EXPECT_EQ(resumed.steps, two.steps);
  EXPECT_EQ(resumed.cloud_steps, two.cloud_steps);
}

// Taps: in "settle" mode each event is followed until the bed is at rest, at most the event's
// flight (2 v_up / g) / (1 - e) plus the margin; the bed is measured then, once per event.
TEST(DemShake, EachEventIsFollowedToRestWithinItsFlightAndMeasuredAsATap) {
  DemParameters p = small_bed();
  p.shake.between_events = "settle";
  p.shake.settle_margin = 300.0;
  const ShakingSchedule given = read_schedule_file(write_schedule(rq_test::fresh_dir("sched-taps")));
  Bin bin(p, rq_test::fresh_dir("taps").string());
  bin.load_bed(prepared().string());
  std::vector<std::string> log;
  Hooks hooks;
  hooks.log = [&](const std::string& l) { log.push_back(l); };
  const ShakeResult r = bin.shake(given, hooks);
  for (const auto& l : log)
    if (l.find("settle after") != std::string::npos) std::printf("  %s\n", l.c_str());
  EXPECT_EQ(r.stop_reason, "schedule complete");
  ASSERT_EQ(r.taps.size(), 2u);
  const double e = std::min(0.9, p.contact.restitution);
  for (std::size_t k = 0; k < 2; ++k) {
    const Tap& t = r.taps[k];
    EXPECT_EQ(t.event, static_cast<long>(k));
    // Gamma = A (2 pi f)^2 / g of the two events (2 and 4 mm at 0.2 Hz): 37.2 and 74.3.
    EXPECT_NEAR(t.gamma, given.events[k].amplitude * std::pow(2 * M_PI * 0.2, 2) / p.shake.gravity, 1e-9);
    EXPECT_GT(t.up_speed, 0.0);  // thrown: Gamma >> 1
    // The wall moves at most A omega; grains leave at up to a few times that.
    EXPECT_LT(t.up_speed, 10 * given.events[k].amplitude * 2 * M_PI * 0.2);
    EXPECT_NEAR(t.settle_limit, 2 * t.up_speed / p.shake.gravity / (1 - e) + 300.0, 1e-9);
    EXPECT_EQ(t.at_rest, true) << "tap " << k;
    EXPECT_GT(t.metrics.depth, 0.0);
  }
  EXPECT_EQ(r.taps_not_at_rest, 0);
  EXPECT_GT(r.taps[1].time, r.taps[0].time);
  EXPECT_NEAR(r.taps.back().metrics.zcom_medium, r.series.back().zcom_medium, 1e-12);  // the run ends at rest
  // A stop in taps: one played event.
  p.shake.budget_taps = 1;
  Bin one(p, rq_test::fresh_dir("taps-one").string());
  one.load_bed(prepared().string());
  const ShakeResult r1 = one.shake(given);
  EXPECT_EQ(r1.stop_reason, "budget taps");
  ASSERT_EQ(r1.taps.size(), 1u);
  EXPECT_EQ(r1.taps[0].metrics.zcom_medium, r.taps[0].metrics.zcom_medium);  // the same first tap
}

// Shaking/Duration rounding on the bed: an event of 1 s at 0.2 Hz (half period 2.5 s) is played
// for 2.5 s at its amplitude (half periods), for 1 s (exact, the paper's reading), or for 2.5 s at
// A sqrt(1 / 2.5) (energy); each delivers the whole event, and the tap's Gamma is the wall's.
TEST(DemShake, DurationRoundingPlaysAShortEventForItsDurationOrItsEnergy) {
  ShakingSchedule s;
  s.kind = "manual";
  ShakingEvent e;
  e.frequency = 0.2;
  e.amplitude = 1.6e-4;  // Gamma 2.97 at g_A
  e.gamma = e.amplitude * std::pow(2 * M_PI * 0.2, 2) / 8.5e-5;
  e.duration = 1.0;
  e.energy = 1.0;
  s.events = {e};
  struct Case {
    const char* rounding;
    double shaken, amplitude;
  };
  double work[3] = {0, 0, 0};
  int k = 0;
  for (const Case& c : {Case{"half periods", 2.5, 1.6e-4}, Case{"exact", 1.0, 1.6e-4},
                        Case{"energy", 2.5, 1.6e-4 * std::sqrt(1.0 / 2.5)}}) {
    DemParameters p = small_bed();
    p.shake.duration_rounding = c.rounding;
    Bin bin(p, rq_test::fresh_dir(std::string("rounding-") + std::to_string(k)).string());
    bin.load_bed(prepared().string());
    const ShakeResult r = bin.shake(s);
    EXPECT_EQ(r.stop_reason, "schedule complete") << c.rounding;
    EXPECT_NEAR(r.shaken_time, c.shaken, r.timestep * 2) << c.rounding;
    EXPECT_NEAR(r.energy_fraction, 1.0, 1e-3) << c.rounding;
    ASSERT_EQ(r.taps.size(), 1u);
    EXPECT_NEAR(r.taps[0].gamma, c.amplitude * std::pow(2 * M_PI * 0.2, 2) / p.shake.gravity, 1e-9) << c.rounding;
    work[k++] = r.wall_work;
    std::printf("%s: %.4g s shaken, wall work %.4g J\n", c.rounding, r.shaken_time, r.wall_work);
  }
  // The wall's work is done mostly by its start, which kicks the bed up at A omega (measured:
  // 4.6e-4 J for 2.5 s and for 1 s at A alike), so it goes as A^2: under "energy" A^2 is 0.4
  // times the others' (measured 0.51 times the work).
  EXPECT_LT(work[2], 0.8 * work[0]);
  EXPECT_LT(work[2], 0.8 * work[1]);
}

// Dump interval: a trajectory dump every so many seconds of simulated time, numbered in order,
// each with every grain (OVITO's LAMMPS reader needs the ITEM: ATOMS header and one line a grain).
TEST(DemShake, DumpIntervalWritesTrajectoryDumpsInOrder) {
  DemParameters p = small_bed();
  p.shake.dump_interval = 2.0;
  const ShakingSchedule given = read_schedule_file(write_schedule(rq_test::fresh_dir("sched-dumps")));
  const fs::path work = rq_test::fresh_dir("dumps-work");
  Bin bin(p, work.string());
  bin.load_bed(prepared().string());
  const ShakeResult r = bin.shake(given);
  // 10 s shaken (two events of 5 s) at t = 0, 2, 4, ..., 10: six dumps (the last at the end,
  // within a chunk of it).
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(work / "dumps")) files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 5u);
  ASSERT_LE(files.size(), 6u);
  EXPECT_EQ(files.front(), "dump-000000.dump");
  std::ifstream in(work / "dumps" / files.back());
  std::string line;
  long atoms = -1, rows = 0;
  bool in_atoms = false;
  while (std::getline(in, line)) {
    if (line.rfind("ITEM: NUMBER OF ATOMS", 0) == 0) {
      std::getline(in, line);
      atoms = std::stol(line);
    } else if (line.rfind("ITEM: ATOMS id type diameter x y z vx vy vz", 0) == 0) {
      in_atoms = true;
    } else if (in_atoms && !line.empty()) {
      ++rows;
    }
  }
  EXPECT_EQ(atoms, r.natoms);
  EXPECT_EQ(rows, r.natoms);
  // Without it, none.
  const fs::path quiet = rq_test::fresh_dir("no-dumps-work");
  Bin plain(small_bed(), quiet.string());
  plain.load_bed(prepared().string());
  plain.shake(given);
  EXPECT_FALSE(fs::exists(quiet / "dumps"));
}

// Plateau taps: the run stops once the at-rest z-COM(M) of the last N taps spans less than the
// tolerance; a tolerance no span can meet lets the schedule complete.
TEST(DemShake, PlateauOfTheTapsStopsOnTheAtRestOutcome) {
  // Four quiet events (Gamma 0.37 at g_A): the bed stays on the wall and the taps barely differ.
  const fs::path dir = rq_test::fresh_dir("sched-plateau-taps");
  const std::string f = (dir / "four.csv").string();
  std::ofstream(f) << "# kind = manual\n"
                      "start_s,duration_s,frequency_hz,amplitude_m,gamma,bin,impact_index,energy_J_per_kg,background\n"
                      "0,5,0.2,2e-5,0.37,2,0,1,0\n10,5,0.2,2e-5,0.37,2,1,1,0\n20,5,0.2,2e-5,0.37,2,2,1,0\n"
                      "30,5,0.2,2e-5,0.37,2,3,1,0\n";
  const ShakingSchedule given = read_schedule_file(f);
  DemParameters p = small_bed();
  p.shake.plateau_taps = 2;
  p.shake.plateau_tolerance = 0.05;
  Bin bin(p, rq_test::fresh_dir("plateau-taps").string());
  bin.load_bed(prepared().string());
  const ShakeResult r = bin.shake(given);
  EXPECT_EQ(r.stop_reason, "plateau of the taps");
  ASSERT_EQ(r.taps.size(), 2u);
  EXPECT_LT(std::abs(r.taps[1].metrics.zcom_medium - r.taps[0].metrics.zcom_medium), 0.05);
  p.shake.plateau_tolerance = 1e-300;  // no span of distinct taps is below it
  Bin all(p, rq_test::fresh_dir("plateau-taps-none").string());
  all.load_bed(prepared().string());
  const ShakeResult a = all.shake(given);
  EXPECT_EQ(a.stop_reason, "schedule complete");
  EXPECT_EQ(a.taps.size(), 4u);
  p.shake.plateau_taps = 1;
  EXPECT_THROW(p.validate(), InputError);
}

// The summary's first sentence says whether the schedule was complete, whether the wall ever
// out-accelerated gravity, and what the boulders did.
TEST(DemShake, OutcomeSentenceSaysWhatHappenedAndWhy) {
  ShakingSchedule s;
  s.kind = "see";
  ShakingEvent e;
  e.duration = 100;
  e.frequency = 0.0197;
  e.amplitude = 1e-3;  // Gamma = 1e-3 (2 pi 0.0197)^2 / 8.5e-5 = 0.18
  e.energy = 1;
  s.events = {e};
  ShakeSpec spec;
  ShakeResult r;
  r.stop_reason = "budget time";
  r.shaken_time = 20;
  r.events_total = 1;
  r.energy_fraction = 0.2;
  Metrics a, z;
  a.zcom_medium = 0.5167;
  z.zcom_medium = 0.5168;
  a.medium_upper = z.medium_upper = 5;
  r.series = {a, z};
  const std::string quiet = outcome_sentence(r, s, spec);
  EXPECT_NE(quiet.find("stopped at its budget time after 20 s of a 100 s see schedule"), std::string::npos) << quiet;
  EXPECT_NE(quiet.find("never accelerates faster than gravity"), std::string::npos) << quiet;
  EXPECT_NE(quiet.find("no boulder moved measurably"), std::string::npos) << quiet;
  // Complete, thrown, and a boulder up at rest.
  r.stop_reason = "schedule complete";
  r.events_done = 1;
  Tap t;
  t.gamma = 9.5;
  t.at_rest = true;
  t.metrics = z;
  t.metrics.medium_upper = 6;
  t.metrics.zcom_medium = 0.59;
  t.metrics.depth = 1.23;
  // Measured at the event's end on the ci bed (docs/dem.md section 2, tap_threw_bed): the Gamma =
  // 9.5 impact played for half a period leaves a grain moving up at 1.26e-2 m/s, which rises
  // 0.93 m at g_A, 76 % of the bed's depth: thrown.
  t.settle_limit = 900;
  t.up_speed = 1.26e-2;
  r.taps = {t};
  const std::string loud = outcome_sentence(r, s, spec);
  EXPECT_NE(loud.find("The whole see schedule was played (1 event)"), std::string::npos) << loud;
  EXPECT_NE(loud.find("the loudest event (Gamma = 9.5 at the wall) threw the bed off it"), std::string::npos) << loud;
  EXPECT_NE(loud.find("boulders rose into the upper layer (M 5 -> 6"), std::string::npos) << loud;
  // The same impact played for its own 0.11 s (K_s = 0.5 km^2/s, Duration rounding = exact):
  // 3.5e-5 m/s at its end, a rise of 7e-6 m, below 1 % of the depth: Gamma >= 1 did not throw it.
  r.taps[0].up_speed = 3.5e-5;
  const std::string brief = outcome_sentence(r, s, spec);
  EXPECT_NE(brief.find("the loudest event reached Gamma = 9.5 at the wall but did not throw the bed (its fastest "
                       "grain moved up at 3.5e-05 m/s at the event's end)"),
            std::string::npos) << brief;
  EXPECT_EQ(brief.find("threw"), std::string::npos) << brief;
  // The 1 % bound, either side: v^2 / (2 g) against 0.01 depth.
  const double v_edge = std::sqrt(2 * spec.gravity * kThrownRiseFraction * 1.23);
  r.taps[0].up_speed = 1.01 * v_edge;
  EXPECT_EQ(tap_threw_bed(r.taps[0], spec.gravity), 1);
  r.taps[0].up_speed = 0.99 * v_edge;
  EXPECT_EQ(tap_threw_bed(r.taps[0], spec.gravity), 0);
  // "immediate" takes no settling and no up_speed: the sentence claims only the acceleration.
  r.taps[0].settle_limit = 0;
  r.taps[0].up_speed = 0;
  EXPECT_EQ(tap_threw_bed(r.taps[0], spec.gravity), -1);
  const std::string unmeasured = outcome_sentence(r, s, spec);
  EXPECT_NE(unmeasured.find("the loudest event (Gamma = 9.5 at the wall) accelerated the wall faster than gravity"),
            std::string::npos) << unmeasured;
  // Every event elided (EE at Gamma_1 = 0.0069 under Quiet gamma 0.3): nothing shaken, and why.
  ShakeResult none;
  none.stop_reason = "schedule complete";
  none.events_total = 1;
  none.events_elided = 1;
  none.gamma_elided_max = 0.0068927;
  none.series = {a};
  spec.quiet_gamma = 0.3;
  const std::string elided = outcome_sentence(none, s, spec);
  EXPECT_EQ(elided, "No event of the see schedule was played: its 1 event reaches Gamma = 0.0068927 at the wall, "
                    "below Quiet gamma 0.3 (what cannot move a grain measurably, docs/dem.md section 4), so the bed "
                    "was not shaken (z-COM(M)/depth 0.5167, M 5, L 0 in the upper layer).");
  // With Quiet speed set, the sentence gives the wall speed too and both rules.
  none.speed_elided_max = 2.1e-4;
  spec.quiet_speed = 3e-4;
  const std::string slow = outcome_sentence(none, s, spec);
  EXPECT_EQ(slow, "No event of the see schedule was played: its 1 event reaches Gamma = 0.0068927 at the wall "
                  "and a peak wall speed of 0.00021 m/s, each below Quiet gamma 0.3 or Quiet speed 0.0003 m/s (what "
                  "cannot move a grain measurably, docs/dem.md section 4), so the bed was not shaken (z-COM(M)/depth "
                  "0.5167, M 5, L 0 in the upper layer).");
}

// Escape (docs/dem.md § 4): a grain above the bed's surface moving up faster than the escape speed
// leaves the bin, counted by class per tap and in total, its energy taken out of the ledger.  One
// cycle at Gamma = 149 (A = 8 mm at 0.2 Hz: the wall at up to 10 mm/s) throws fines off the bed,
// and a near-still minute after it lets them rise clear of the surface; an escape speed of 5 mm/s
// removes some, none go with removal off (grains moving with the wall inside the bed are never
// taken), the counts, the atoms left and the taps agree, and a run killed after a removal resumes
// to the same grains, bit for bit.
TEST(DemShake, GrainsFasterThanTheEscapeSpeedAboveTheBedLeaveAndAreCounted) {
  const std::string sched = manual_schedule("sched-esc", "throw.csv",
                                    "0,5,0.2,0.008,148.6,2,0,1.0,0\n5,60,0.2,0.00001,0.186,2,1,0.0,0\n");
  DemParameters p = small_bed();
  p.shake.escape_speed = 0.0;
  p.shake.gravity_radius = 0.0;  // uniform g, as the removal times below were measured
  long grains = 0;
  {
    Bin bin(p, rq_test::fresh_dir("esc0").string());
    const BedDescription b = bin.load_bed(prepared().string());
    grains = b.counts[0] + b.counts[1] + b.counts[2];
    const ShakeResult r = bin.shake(read_schedule_file(sched));
    EXPECT_EQ(r.escaped[0] + r.escaped[1] + r.escaped[2], 0);
    EXPECT_EQ(r.natoms, grains);
  }
  p.shake.escape_speed = 5e-3;
  p.shake.checkpoint_interval = 10.0;
  ShakeResult ra;
  std::vector<double> final_a;
  {
    Bin bin(p, rq_test::fresh_dir("esc-a").string());
    bin.load_bed(prepared().string());
    Hooks h;
    h.log = [](const std::string& l) {
      if (l.rfind("escape:", 0) == 0) std::printf("  %s\n", l.c_str());
    };
    ra = bin.shake(read_schedule_file(sched), h, rq_test::fresh_dir("esc-a-ckpt").string());
    final_a = bin.lammps().gather("x", 3);
  }
  const long escaped = ra.escaped[0] + ra.escaped[1] + ra.escaped[2];
  std::printf("  escaped: S %ld, M %ld, L %ld; %.3g J carried away\n", ra.escaped[0], ra.escaped[1], ra.escaped[2],
              ra.escaped_energy);
  EXPECT_GT(escaped, 0);
  EXPECT_EQ(ra.natoms, grains - escaped);
  EXPECT_EQ(ra.escape_speed, 5e-3);
  EXPECT_GT(ra.escaped_energy, 0.0);
  long in_taps[3] = {0, 0, 0};
  for (const Tap& t : ra.taps)
    for (int k = 0; k < 3; ++k) in_taps[k] += t.escaped[k];
  for (int k = 0; k < 3; ++k) EXPECT_EQ(in_taps[k], ra.escaped[k]) << k;
  const auto taps = nlohmann::json::parse(taps_json(ra.taps));
  EXPECT_EQ(taps.back()["escaped"]["S"].get<long>(), ra.taps.back().escaped[0]);

  // Killed after 45 s, then resumed from the checkpoint of 40 s: one removal (38.7 s) is in the
  // checkpoint, the other (59.3 s) happens after the resume.
  const fs::path ck = rq_test::fresh_dir("esc-b-ckpt");
  {
    Bin bin(p, rq_test::fresh_dir("esc-b1").string());
    bin.load_bed(prepared().string());
    Hooks h;
    h.progress = [](const ShakeProgress& pr) {
      if (pr.schedule_time > 45.0) throw std::runtime_error("killed");
    };
    EXPECT_THROW(bin.shake(read_schedule_file(sched), h, ck.string()), std::runtime_error);
  }
  Bin bin(p, rq_test::fresh_dir("esc-b2").string());
  bin.load_bed(prepared().string());
  const ShakeResult rb = bin.shake(read_schedule_file(sched), {}, ck.string(), true);
  const auto final_b = bin.lammps().gather("x", 3);
  ASSERT_EQ(final_a.size(), final_b.size());
  for (size_t i = 0; i < final_a.size(); ++i) ASSERT_EQ(final_a[i], final_b[i]) << i;
  for (int k = 0; k < 3; ++k) EXPECT_EQ(ra.escaped[k], rb.escaped[k]) << k;
  EXPECT_EQ(ra.escaped_energy, rb.escaped_energy);

  // "auto" outside a run: sqrt(2 g R) with R = 160 m, the paper's body's equal-volume radius.
  ShakeSpec s;
  EXPECT_NEAR(s.resolved_escape_speed(), std::sqrt(2 * 8.5e-5 * std::cbrt(535.0 * 294 * 209 / 8)), 1e-15);
}

// The wall-clock budget is a safety limit that holds while a tap settles as well: a 2 s budget
// ends the run during the settling after the first event (its first tap comes 380 s into the run,
// about 190,000 steps; the event itself is 2,500), with the reason "budget wall" and no tap
// recorded for the unfinished flight.
// Meanwhile the progress says the bed is settling after event 1, how long so far (growing, by
// the chunks the bin runs) and the most it may take (the event's flight + margin), so that a
// progress bar shows more than a schedule time standing still.
TEST(DemShake, WallBudgetHoldsWhileATapSettles) {
  DemParameters p = small_bed();
  p.shake.between_events = "settle";
  p.shake.settle_margin = 300.0;
  p.shake.budget_wall = 2.0;
  const ShakingSchedule given = read_schedule_file(write_schedule(rq_test::fresh_dir("sched-wall")));
  Bin bin(p, rq_test::fresh_dir("wall").string());
  bin.load_bed(prepared().string());
  std::vector<ShakeProgress> seen;
  Hooks h;
  h.progress = [&](const ShakeProgress& pr) { seen.push_back(pr); };
  const ShakeResult r = bin.shake(given, h);
  EXPECT_EQ(r.stop_reason, "budget wall");
  EXPECT_TRUE(r.taps.empty());
  EXPECT_GE(r.wall_seconds, 2.0);
  std::vector<ShakeProgress> settling;
  for (const auto& pr : seen)
    if (pr.settling) settling.push_back(pr);
  ASSERT_GE(settling.size(), 2u);
  EXPECT_FALSE(seen.front().settling);  // the event itself
  for (std::size_t i = 0; i < settling.size(); ++i) {
    EXPECT_EQ(settling[i].events_done, 0);
    EXPECT_GT(settling[i].settle_limit, p.shake.settle_margin);
    EXPECT_LE(settling[i].settle_time, settling[i].settle_limit);
    if (i > 0) {
      EXPECT_GT(settling[i].settle_time, settling[i - 1].settle_time);
    }
    EXPECT_EQ(settling[i].schedule_time, settling[0].schedule_time);  // the schedule time stands still
  }
  // Settling time is run time after the event: at most what the run spent after it.
  EXPECT_LE(settling.back().settle_time, r.run_time - settling[0].schedule_time + 1e-6);
  // Stopped within the first settling, wherever a machine's speed put it there.
  EXPECT_LT(r.run_time, settling[0].schedule_time + settling.back().settle_limit);
}

// The highest fine of a loaded bed leaves upward at v_up (gather orders by atom id, from 1): its
// index and its height then.
namespace {
std::pair<std::size_t, double> throw_highest_fine(Bin& bin, double v_up) {
  const auto x = bin.lammps().gather("x", 3);
  const auto type = bin.lammps().gather_type();
  std::size_t top = 0;
  for (std::size_t i = 0; i < type.size(); ++i)
    if (type[i] == 1 && x[3 * i + 2] > x[3 * top + 2]) top = i;
  bin.lammps().command("group rqfly id " + std::to_string(top + 1));
  bin.lammps().command("velocity rqfly set 0 0 " + std::to_string(v_up));
  bin.lammps().command("group rqfly delete");
  return {top, x[3 * top + 2]};
}
}  // namespace

// With a Landed fraction, a tap ends when the bed has landed (the grains near its surface at rest,
// at most that fraction of fines still in flight above) rather than when its last fine has.  The
// bed at rest gets one fine thrown up at 0.02 m/s (a flight of 2 v / g = 471 s at g_A) and a quiet
// event: waiting for every grain, the tap is taken after the flyer has landed (not at its apex,
// where the KE ratio alone would pass: v -> 0 there); with the fraction,
// as soon as the flyer is two diameters of the bed's largest grains (M here) above the surface and
// the bed below is at rest, with
// that one fine counted aloft.
TEST(DemShake, ATapEndsWhenTheBedHasLandedWhileAFineStillFlies) {
  const std::string sched = manual_schedule("sched-landed", "quiet.csv",
                                    "0,5,0.2,0.00001,0.186,2,0,1.0,0\n");
  DemParameters p = small_bed();
  p.shake.escape_speed = 0.0;
  p.shake.gravity_radius = 0.0;
  p.shake.between_events = "settle";
  const double v_up = 0.02, flight = 2 * v_up / p.shake.gravity;  // apex 2.4 m, 1.5 m (two M) up after 94 s
  auto run = [&](double landed, const std::string& name) {
    p.shake.landed_fraction = landed;
    Bin bin(p, rq_test::fresh_dir(name).string());
    bin.load_bed(prepared().string());
    throw_highest_fine(bin, v_up);
    return bin.shake(read_schedule_file(sched));
  };
  const ShakeResult all = run(0.0, "landed-all");
  const ShakeResult bed = run(0.1, "landed-bed");
  ASSERT_EQ(all.taps.size(), 1u);
  ASSERT_EQ(bed.taps.size(), 1u);
  std::printf("  every grain at rest after %.1f s; the bed landed after %.1f s with %ld of %ld fines aloft\n",
              all.taps[0].time, bed.taps[0].time, bed.taps[0].aloft, bed.natoms);
  EXPECT_TRUE(all.taps[0].at_rest);
  EXPECT_TRUE(bed.taps[0].at_rest);
  EXPECT_EQ(all.taps[0].aloft, 0);
  EXPECT_GT(all.taps[0].time, 0.9 * flight);  // waited for the flyer
  EXPECT_EQ(bed.taps[0].aloft, 1);             // the flyer, and only it
  EXPECT_LT(bed.taps[0].time, 0.4 * flight);   // about 100 s: not its landing
  EXPECT_NE(taps_json(bed.taps).find("\"aloft\":1"), std::string::npos) << taps_json(bed.taps);
}

// Fast-forward flights: the bed of the test above, one fine thrown up at 0.02 m/s (back after
// 2 v / g = 471 s) and a quiet event, taps held 120 s after the bed landed (the flyer is then
// 1.7 m up, above two M diameters).  Without fast-forward the held tap waits for the flyer to come
// down below those two diameters (362 s; the at-rest rule lets a grain fall the last of them during
// the next event); with it, the flyer is moved along its flight to the bed and the tap is taken a
// chunk after the hold: its skipped flight ends where the flight ends (the run time at the
// fast-forward plus the time skipped is the landing time, within the time to fall half a fine's
// diameter at the landing speed: 467.5 s of 470.6 measured, as it comes down on the rim of its
// own hole), it is on the bed at the height it left from, or in a bounce off it, at the tap, and
// the bed's outcome is that of the run that waited.  (The bed below is at rest 18 s into the
// settling, with the flyer still rising below the at-rest height, clear of every grain: the
// fast-forward takes that chunk.)
TEST(DemShake, AFineFastForwardedAlongItsFlightLandsWhenItsFlightEnds) {
  const std::string sched = manual_schedule("sched-forward", "quiet.csv", "0,5,0.2,0.00001,0.186,2,0,1.0,0\n");
  DemParameters p = small_bed();
  p.shake.escape_speed = 0.0;
  p.shake.gravity_radius = 0.0;
  p.shake.between_events = "settle";
  p.shake.landed_hold = 120.0;
  double v_up = 0.02;
  const double flight = 2 * v_up / p.shake.gravity;
  std::size_t flyer = 0;
  std::vector<double> x_end, v_end;
  double forwarded_at = -1.0, skipped = -1.0, z_launch = 0.0;
  auto run = [&](bool forward, const std::string& name) {
    p.shake.fast_forward_flights = forward;
    Bin bin(p, rq_test::fresh_dir(name).string());
    bin.load_bed(prepared().string());
    std::tie(flyer, z_launch) = throw_highest_fine(bin, v_up);
    Hooks h;
    h.log = [&](const std::string& l) {
      const auto a = l.find("s of flight skipped");
      if (a == std::string::npos) return;
      std::printf("  %s\n", l.c_str());
      skipped = std::stod(l.substr(l.rfind("up to ", a) + 6));
      forwarded_at = 5.0 + std::stod(l.substr(l.rfind("after ") + 6));  // the event is 5 s
    };
    ShakeResult r = bin.shake(read_schedule_file(sched), h);
    x_end = bin.lammps().gather("x", 3);
    v_end = bin.lammps().gather("v", 3);
    return std::make_pair(r, x_end[3 * flyer + 2]);
  };
  const auto [wait, z_wait] = run(false, "forward-off");
  (void)z_wait;
  const auto [fwd, z_fwd] = run(true, "forward-on");
  ASSERT_EQ(wait.taps.size(), 1u);
  ASSERT_EQ(fwd.taps.size(), 1u);
  std::printf("  waiting: tap after %.1f s; fast-forward at %.1f s (%.1f s skipped: lands at %.1f s of %.1f), tap after %.1f s\n",
              wait.taps[0].time, forwarded_at, skipped, forwarded_at + skipped, flight, fwd.taps[0].time);
  EXPECT_EQ(wait.taps[0].fast_forwarded, 0);
  EXPECT_GT(wait.taps[0].time, 0.7 * flight);  // waited for the flyer
  EXPECT_EQ(fwd.taps[0].fast_forwarded, 1);
  EXPECT_EQ(fwd.taps[0].aloft, 0);
  EXPECT_TRUE(fwd.taps[0].landed);
  EXPECT_LT(fwd.taps[0].time, 0.4 * flight);  // 126 s: the hold, not the flight
  EXPECT_GT(fwd.taps[0].time, 120.0);
  EXPECT_NEAR(forwarded_at + skipped, flight, 0.5 * p.bed.classes[0].diameter / v_up);
  // On the bed where it left, or in a bounce off it (moved while it was still rising below the
  // at-rest height, it lands 23 s after the event and is in a bounce 0.44 m high at the tap; a
  // bounce from its landing speed v_up rises at most e^2 v_up^2 / 2g, 0.59 m at e = 0.5).
  const double bounce = std::pow(p.contact.restitution * v_up, 2) / (2 * p.shake.gravity);
  std::printf("  the flyer at the tap %.3f m above where it left (a bounce rises at most %.3f m)\n", z_fwd - z_launch, bounce);
  EXPECT_GT(z_fwd, z_launch - p.bed.classes[0].diameter);
  EXPECT_LT(z_fwd, z_launch + p.bed.classes[0].diameter + bounce);
  EXPECT_NEAR(fwd.taps[0].metrics.zcom_medium, wait.taps[0].metrics.zcom_medium, 0.01);
  EXPECT_EQ(fwd.taps[0].metrics.medium_upper, wait.taps[0].metrics.medium_upper);
  EXPECT_NE(taps_json(fwd.taps).find("\"fast_forwarded\":1"), std::string::npos) << taps_json(fwd.taps);
  EXPECT_NE(tap_endings_note(fwd, p.shake).find("1 fine in free flight"), std::string::npos);

  // Thrown at 0.06 m/s (apex 21 m): moved to the bed, it bounces off it high enough to pass two M
  // diameters again, and a grain rising that high counts as aloft: the tap waits for that flight
  // too (moved again) and starts the next event with no grain on its way up there.  (Without that
  // rule the tap was taken with the flyer rising below top, its apex above: checked.)
  v_up = 0.06;
  p.shake.landed_hold = 10.0;  // over when the flyer first bounces off the bed: only the rising rule holds the tap
  const auto [high, z_high] = run(true, "forward-high");
  (void)z_high;
  ASSERT_EQ(high.taps.size(), 1u);
  double largest = 0.0;
  for (const auto& c : p.bed.classes)
    if (c.count > 0) largest = std::max(largest, c.diameter * (1.0 + p.bed.size_spread));
  const double top = wait.taps[0].metrics.surface + 2 * largest;
  double apex = 0.0;
  for (std::size_t i = 2; i < x_end.size(); i += 3)
    apex = std::max(apex, x_end[i] + std::max(0.0, v_end[i]) * std::max(0.0, v_end[i]) / (2 * p.shake.gravity));
  std::printf("  thrown at 0.06 m/s: %ld fast-forwards, tap after %.1f s, the highest apex then %.3f m (top %.3f m)\n",
              high.taps[0].fast_forwarded, high.taps[0].time, apex, top);
  EXPECT_GE(high.taps[0].fast_forwarded, 1);
  EXPECT_LT(high.taps[0].time, 0.2 * 2 * v_up / p.shake.gravity);
  EXPECT_LE(apex, top);
  EXPECT_EQ(high.taps[0].aloft, 0);
}

// The progress counts the schedule as it is played: two quiet events of 0.5 s at 0.2 Hz are each
// shaken for half a period (2.5 s, Duration rounding = half periods), so the run's end is 5 s of
// shaking, not the 1 s the schedule gives, and the bar is at half after the first event and at
// 100 % only at the end (counting the given 1 s, it stood at 100 % from the first event on).
TEST(DemShake, ProgressCountsTheEventsAsPlayedNotAsGiven) {
  const std::string sched = manual_schedule("sched-progress", "short.csv",
                                    "0,0.5,0.2,0.00001,0.186,1,0,1.0,0\n"
                                    "100,0.5,0.2,0.00001,0.186,1,1,1.0,0\n");
  DemParameters p = small_bed();
  Bin bin(p, rq_test::fresh_dir("progress").string());
  bin.load_bed(prepared().string());
  std::vector<ShakeProgress> seen;
  Hooks h;
  h.progress = [&](const ShakeProgress& pr) { seen.push_back(pr); };
  const ShakeResult r = bin.shake(read_schedule_file(sched), h);
  EXPECT_EQ(r.stop_reason, "schedule complete");
  ASSERT_GE(seen.size(), 4u);
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i].fraction, seen[i - 1].fraction) << i;
  EXPECT_NEAR(seen.back().schedule_end, 5.0, 1e-9);
  EXPECT_NEAR(seen.back().fraction, 1.0, 1e-6);
  for (const auto& pr : seen)
    if (pr.events_done == 1 && !pr.settling) {  // the first report after event 1: 2.5 of 5 s
      EXPECT_NEAR(pr.fraction, 0.5, 0.15);
      break;
    }
  for (const auto& pr : seen)
    if (pr.events_done == 0) {
      EXPECT_LE(pr.fraction, 0.5 + 1e-6);
    }
}

// Between events the wall is LAMMPS's static plane (fix wall/gran zplane), while shaking the moving
// region (fix wall/gran/region).  A run interrupted in a flight and resumed from its checkpoint
// ends in the same state, bit for bit: the wall is chosen from the phase, which the checkpoint
// holds.  (That the plane wall leaves the trajectory unchanged, bit for bit, was checked on a
// Gamma_3 tap of a laptop bed: docs/dem.md section 9.)
TEST(DemShake, BetweenEventsTheWallIsTheStaticPlaneAndAResumedFlightEndsTheSame) {
  DemParameters p = small_bed();
  p.shake.between_events = "settle";
  p.shake.settle_margin = 300.0;
  p.shake.checkpoint_interval = 2.0;
  p.shake.landed_hold = 10.0;  // taps 10 s after landing: a third of the run to rest
  const ShakingSchedule given = read_schedule_file(write_schedule(rq_test::fresh_dir("sched-flight")));
  std::string deck;
  std::vector<double> final_a;
  ShakeResult ra;
  {
    Bin bin(p, rq_test::fresh_dir("flight-a").string());
    bin.load_bed(prepared().string());
    ra = bin.shake(given, {}, rq_test::fresh_dir("flight-a-ckpt").string());
    final_a = bin.lammps().gather("x", 3);
    deck = bin.lammps().deck();
  }
  double deepest = 0.0;
  for (const Metrics& m : ra.series) deepest = std::max(deepest, m.depth);
  std::printf("  depth at rest %.3f m, deepest sample %.3f m\n", ra.series.front().depth, deepest);
  ASSERT_GT(deepest, (1 + kLandedDepthTolerance) * ra.series.front().depth) << "the bed must fly for this test";
  // The deck: the region wall for the shaking, the plane wall for the flights after it.
  const size_t region = deck.find("wall/gran/region granular");
  ASSERT_NE(region, std::string::npos);
  const size_t plane = deck.find("all wall/gran granular", region);
  ASSERT_NE(plane, std::string::npos) << "no static wall after the event";
  EXPECT_NE(deck.find("zplane 0.0 NULL", plane), std::string::npos);
  EXPECT_NE(deck.find("wall/gran/region granular", plane), std::string::npos) << "no region wall for the second event";
  EXPECT_EQ(ra.stop_reason, "schedule complete");
  ASSERT_EQ(ra.taps.size(), 2u);

  const fs::path ck = rq_test::fresh_dir("flight-b-ckpt");
  {
    Bin bin(p, rq_test::fresh_dir("flight-b1").string());
    bin.load_bed(prepared().string());
    Hooks h;
    h.progress = [](const ShakeProgress& pr) {
      if (pr.settling && pr.settle_time > 5.0) throw std::runtime_error("killed");  // in the first flight
    };
    EXPECT_THROW(bin.shake(given, h, ck.string()), std::runtime_error);
  }
  Bin bin(p, rq_test::fresh_dir("flight-b2").string());
  bin.load_bed(prepared().string());
  const ShakeResult rb = bin.shake(given, {}, ck.string(), true);
  const auto final_b = bin.lammps().gather("x", 3);
  ASSERT_EQ(final_a.size(), final_b.size());
  double diff = 0;
  for (size_t i = 0; i < final_a.size(); ++i) diff = std::max(diff, std::abs(final_a[i] - final_b[i]));
  EXPECT_EQ(diff, 0.0);
  EXPECT_EQ(ra.steps, rb.steps);
  ASSERT_EQ(rb.taps.size(), 2u);
  EXPECT_EQ(ra.taps[1].metrics.zcom_medium, rb.taps[1].metrics.zcom_medium);
}
