// The parts of Bin::shake that need no LAMMPS (shake_state.h): the checkpointed state, the
// checkpoint directory, the energy ledger and the at-rest verdict after an event.
#include <gtest/gtest.h>

#include "support.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>

#include "rubblequake/core/errors.h"
#include "rubblequake/dem/options.h"
#include "rubblequake/dem/shake_state.h"

using namespace rubblequake;
using namespace rubblequake::dem;
namespace fs = std::filesystem;

namespace {
Metrics some_metrics(double s) {
  Metrics m;
  m.time = s / 3.0;
  m.run_time = s * M_PI;
  m.surface = 1.0 + s / 7.0;
  m.medium_upper = static_cast<long>(s) % 5;
  m.large_upper = 1;
  m.zcom_medium = std::nextafter(0.5, 1.0) + s * 1e-17;
  m.zcom_large = 0.1 * s;
  m.kinetic = 1e-300 * s;
  m.zmax = 12.0 + s;
  m.energy_fraction = s / 11.0;
  m.bottom = -0.3;
  m.depth = 1.2345678901234567;
  return m;
}
void expect_same(const Metrics& a, const Metrics& b) {
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.run_time, b.run_time);
  EXPECT_EQ(a.surface, b.surface);
  EXPECT_EQ(a.medium_upper, b.medium_upper);
  EXPECT_EQ(a.large_upper, b.large_upper);
  EXPECT_EQ(a.zcom_medium, b.zcom_medium);
  EXPECT_EQ(a.zcom_large, b.zcom_large);
  EXPECT_EQ(a.kinetic, b.kinetic);
  EXPECT_EQ(a.zmax, b.zmax);
  EXPECT_EQ(a.energy_fraction, b.energy_fraction);
  EXPECT_EQ(a.bottom, b.bottom);
  EXPECT_EQ(a.depth, b.depth);
}
std::string read(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
}  // namespace

// A checkpoint's state reads back to the last bit (a resumed run continues exactly), and a file
// that is not one is refused by name.
TEST(ShakeParts, CheckpointStateReadsBackBitForBit) {
  ShakeState st;
  st.event = 7;
  st.tau = 1.0 / 3.0;
  st.settling = true;
  st.settle_time = 123.456789012345678;
  st.settle_limit = 1638.0 + 1e-9;
  st.up_speed = 0.1571;
  st.rest_surface = 1.2234;
  st.taps_not_at_rest = 2;
  st.shaken = 50.7614;
  st.background_tau = std::sqrt(2.0);
  st.run_time = 5589.000000001;
  st.delivered = 7.87e4 / 3.0;
  st.wall_work = 2078.5;
  st.ke0 = 1e-12;
  st.pe0 = 467.2;
  st.el0 = -0.030;
  st.tb0 = 1e-5;
  st.steps = 2690000;
  st.chunks = 4321;
  st.next_checkpoint = 600.0;
  st.next_dump = 0.0;
  st.dumps = 3;
  st.rest_depth = 1.2345678901234567;
  st.landed_at = 123.0 / 7.0;
  st.rest_wall_contacts = 77;
  st.series = {some_metrics(1), some_metrics(2)};
  st.event_shaken = {50.7614, 0.0, 1.0 / 7.0};
  for (int k = 0; k < 2; ++k) {
    Tap t;
    t.event = k;
    t.gamma = 101.35 / (k + 1);
    t.time = 5000.0 + k / 3.0;
    t.settle_limit = 3600.5;
    t.up_speed = 0.07 * (k + 1);
    t.at_rest = k == 0;
    t.escaped[0] = 3 * k;
    t.escaped[2] = k;
    t.aloft = 5 - k;
    t.landed = k == 1;
    t.fast_forwarded = 7 * k;
    t.quenched = k == 1;
    t.quenched_energy = 1e-4 * k / 7.0;
    t.quench_settle = 100.0 * k / 3.0;
    t.quench_settled = k == 1;
    t.metrics = some_metrics(3 + k);
    st.taps.push_back(t);
  }
  st.escaped[0] = 3;
  st.escaped[1] = 1;
  st.tap_escaped[0] = 2;
  st.tap_fast_forwarded = 3;
  st.escaped_energy = 1e-3 / 3.0;
  st.quenched_energy = 1e-4 / 7.0;
  st.max_overlap = 0.024 * 0.25;

  const std::string text = shake_state_text(st);
  const ShakeState b = read_shake_state(text, "state.json");
  EXPECT_EQ(shake_state_text(b), text);
  EXPECT_EQ(b.event, st.event);
  EXPECT_EQ(b.tau, st.tau);
  EXPECT_EQ(b.settling, st.settling);
  EXPECT_EQ(b.settle_time, st.settle_time);
  EXPECT_EQ(b.settle_limit, st.settle_limit);
  EXPECT_EQ(b.up_speed, st.up_speed);
  EXPECT_EQ(b.rest_surface, st.rest_surface);
  EXPECT_EQ(b.background_tau, st.background_tau);
  EXPECT_EQ(b.run_time, st.run_time);
  EXPECT_EQ(b.delivered, st.delivered);
  EXPECT_EQ(b.el0, st.el0);
  EXPECT_EQ(b.steps, st.steps);
  EXPECT_EQ(b.event_shaken, st.event_shaken);
  ASSERT_EQ(b.series.size(), 2u);
  expect_same(b.series[1], st.series[1]);
  ASSERT_EQ(b.taps.size(), 2u);
  EXPECT_EQ(b.taps[1].gamma, st.taps[1].gamma);
  EXPECT_EQ(b.taps[1].aloft, 4);
  EXPECT_EQ(b.taps[1].escaped[2], 1);
  EXPECT_EQ(b.taps[0].at_rest, true);
  EXPECT_EQ(b.taps[1].landed, true);
  EXPECT_EQ(b.taps[0].landed, false);
  EXPECT_EQ(b.rest_depth, st.rest_depth);
  EXPECT_EQ(b.landed_at, st.landed_at);
  EXPECT_EQ(b.rest_wall_contacts, 77);
  EXPECT_EQ(b.taps[1].fast_forwarded, 7);
  EXPECT_EQ(b.tap_fast_forwarded, 3);
  expect_same(b.taps[1].metrics, st.taps[1].metrics);
  EXPECT_EQ(b.escaped[1], 1);
  EXPECT_EQ(b.tap_escaped[0], 2);
  EXPECT_EQ(b.escaped_energy, st.escaped_energy);
  EXPECT_EQ(b.quenched_energy, st.quenched_energy);
  EXPECT_EQ(b.taps[1].quenched, true);
  EXPECT_EQ(b.taps[0].quenched, false);
  EXPECT_EQ(b.taps[1].quenched_energy, st.taps[1].quenched_energy);
  EXPECT_EQ(b.taps[1].quench_settle, st.taps[1].quench_settle);  // bit for bit
  EXPECT_TRUE(b.taps[1].quench_settled);
  EXPECT_FALSE(b.taps[0].quench_settled);
  EXPECT_EQ(b.max_overlap, st.max_overlap);

  EXPECT_THROW(read_shake_state(R"({"format": "rubblequake-shake-state-1"})", "s.json"), InputError);
  EXPECT_THROW(read_shake_state(text.substr(0, text.size() / 2), "s.json"), InputError);  // cut short
  try {
    read_shake_state("not json", "DIR/current/state.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("DIR/current/state.json"), std::string::npos) << e.what();
  }
}

// Periodic actions fire once per interval however far a chunk oversteps them, and never at 0.
TEST(ShakeParts, PeriodicActionsFireOncePerIntervalReached) {
  double next = 10.0;
  EXPECT_FALSE(periodic_due(10.0, next, 9.99));
  EXPECT_TRUE(periodic_due(10.0, next, 10.0));
  EXPECT_DOUBLE_EQ(next, 20.0);
  EXPECT_FALSE(periodic_due(10.0, next, 10.5));
  EXPECT_TRUE(periodic_due(10.0, next, 47.0));  // a long chunk: one action, the next after it
  EXPECT_DOUBLE_EQ(next, 50.0);
  double off = 0.0;
  EXPECT_FALSE(periodic_due(0.0, off, 1e9));  // interval 0: never
}

// A checkpoint is committed whole or not at all: a failing write keeps the previous one, and a
// run killed between the two renames of a commit resumes from the checkpoint moved aside.
TEST(ShakeParts, CheckpointCommitKeepsTheLastWholeCheckpoint) {
  const fs::path root = rq_test::fresh_dir("checkpoint");
  EXPECT_EQ(checkpoint_to_resume(root.string()), "");
  auto writer = [](const std::string& tag) {
    return [tag](const std::string& dir) {
      write(fs::path(dir) / "bin.restart", "restart " + tag);
      write(fs::path(dir) / "state.json", "state " + tag);
    };
  };
  commit_checkpoint(root.string(), writer("1"), true);
  EXPECT_EQ(read(root / "current" / "state.json"), "state 1");
  commit_checkpoint(root.string(), writer("2"), true);
  EXPECT_EQ(read(root / "current" / "state.json"), "state 2");
  EXPECT_EQ(read(root / "current" / "bin.restart"), "restart 2");
  EXPECT_FALSE(fs::exists(root / "next"));
  EXPECT_FALSE(fs::exists(root / "old"));

  // The write fails halfway (a full disk, a LAMMPS error): checkpoint 2 stays, nothing half-written is left.
  auto failing = [](const std::string& dir) {
    write(fs::path(dir) / "bin.restart", "restart 3");
    throw std::runtime_error("disk full");
  };
  EXPECT_THROW(commit_checkpoint(root.string(), failing, true), std::runtime_error);
  EXPECT_EQ(read(root / "current" / "state.json"), "state 2");
  EXPECT_FALSE(fs::exists(root / "next"));
  EXPECT_EQ(checkpoint_to_resume(root.string()), (root / "current").string());

  // Killed after current was moved aside and before next took its place.
  fs::rename(root / "current", root / "old");
  EXPECT_EQ(checkpoint_to_resume(root.string()), (root / "old").string());
  commit_checkpoint(root.string(), writer("4"), true);  // the next commit cleans up
  EXPECT_EQ(read(root / "current" / "state.json"), "state 4");
  EXPECT_FALSE(fs::exists(root / "old"));

  // Another rank writes its part only; the directories are rank 0's.
  const fs::path other = rq_test::fresh_dir("checkpoint-rank1");
  bool called = false;
  commit_checkpoint(other.string(), [&](const std::string&) { called = true; }, false);
  EXPECT_TRUE(called);
  EXPECT_FALSE(fs::exists(other / "current"));
}

// The energy delivered: each event in proportion to the time played, never more than its energy.
TEST(ShakeParts, EnergyDeliveredGrowsWithTheTimePlayedUpToEachEventsEnergy) {
  ShakingSchedule s;
  ShakingEvent a, b;
  a.energy = 10.0;
  a.duration = 100.0;
  b.energy = 1.0;
  b.duration = 5.0;
  s.events = {a, b};
  EXPECT_DOUBLE_EQ(delivered_energy(s, {0.0, 0.0}), 0.0);
  EXPECT_DOUBLE_EQ(delivered_energy(s, {25.0, 0.0}), 2.5);
  EXPECT_DOUBLE_EQ(delivered_energy(s, {100.0, 2.5}), 10.5);
  EXPECT_DOUBLE_EQ(delivered_energy(s, {150.0, 7.5}), 11.0);  // shaken to whole half periods beyond the duration
}

// The wall's work of a chunk, from the trapezoid-weighted running mean LAMMPS keeps, is the
// trapezoidal integral of the power: exact for a linear power, second order for a smooth one.
TEST(ShakeParts, WallWorkOfAChunkIsTheTrapezoidalIntegralOfThePower) {
  auto work_of = [](auto power, double t_end, long n) {
    const double dt = t_end / n;
    double mean = 0.0;  // fix ave/time ... ave running over the n + 1 samples of v_rqpw
    for (long k = 0; k <= n; ++k) mean += trapezoid_weight(k, n) * power(k * dt);
    mean /= static_cast<double>(n + 1);
    return chunk_work(mean, n, dt);
  };
  auto linear = [](double t) { return 3.0 + 2.0 * t; };
  EXPECT_NEAR(work_of(linear, 4.0, 8), 3.0 * 4.0 + 16.0, 1e-12);
  // F v of a sinusoidal wall pushing a constant load: P = A w cos(w t); its integral A sin(w T).
  const double A = 0.5623, w = 2 * M_PI * 0.0197, T = 12.0;
  auto power = [&](double t) { return A * w * std::cos(w * t); };
  const double exact = A * std::sin(w * T);
  const double e1 = std::abs(work_of(power, T, 50) - exact), e2 = std::abs(work_of(power, T, 100) - exact);
  EXPECT_GT(e1, 0.0);
  EXPECT_NEAR(e1 / e2, 4.0, 0.05);  // halving dt quarters the error
  EXPECT_LT(e2 / std::abs(exact), 1e-4);
}

// The landed hold, along a bed's settling.  Landed: on the wall with at least half its grains
// touching it at rest (a compact bed in flight touches it with none), and its depth back within
// 10 % of its depth at rest.  The hold counts from the first of an unbroken run of landed samples:
// a bounce (off the wall again) restarts it.
TEST(ShakeParts, LandedHoldCountsFromTheBedBackOnTheWallAndRestartsAtABounce) {
  const double rest = 1.23;
  const long touching = 40;
  EXPECT_FALSE(bed_landed(0, touching, 47.0, rest));           // a cloud
  EXPECT_FALSE(bed_landed(0, touching, 1.0 * rest, rest));     // a compact bed a few cm up
  EXPECT_FALSE(bed_landed(19, touching, 1.0 * rest, rest));    // touching down with fewer than half
  EXPECT_FALSE(bed_landed(40, touching, 1.12 * rest, rest));   // down, but still 12 % deep
  EXPECT_TRUE(bed_landed(20, touching, 1.05 * rest, rest));
  EXPECT_TRUE(bed_landed(40, touching, 0.95 * rest, rest));    // compacted by the tap
  EXPECT_FALSE(bed_landed(40, touching, 0.46 * rest, rest));   // a landing cloud's surface measured low
  EXPECT_FALSE(bed_landed(40, touching, -1.7 * rest, rest));   // ... or below the wall
  EXPECT_FALSE(bed_landed(40, -1, rest, rest));                 // nothing at rest to compare with
  EXPECT_FALSE(bed_landed(40, touching, rest, -1.0));
  const double hold = 900.0;
  double at = -1.0;
  EXPECT_FALSE(landed_hold_over(at, 100.0, false, hold));
  EXPECT_EQ(at, -1.0);
  EXPECT_FALSE(landed_hold_over(at, 400.0, true, hold));  // landed
  EXPECT_EQ(at, 400.0);
  EXPECT_FALSE(landed_hold_over(at, 1000.0, true, hold));
  EXPECT_EQ(at, 400.0);                                    // later landed samples do not move it
  EXPECT_FALSE(landed_hold_over(at, 1200.0, false, hold));  // a bounce: the hold starts again
  EXPECT_EQ(at, -1.0);
  EXPECT_FALSE(landed_hold_over(at, 1250.0, true, hold));
  EXPECT_FALSE(landed_hold_over(at, 2149.0, true, hold));
  EXPECT_TRUE(landed_hold_over(at, 2150.0, true, hold));   // 900 s of landed samples
  double off = -1.0;
  EXPECT_FALSE(landed_hold_over(off, 5000.0, true, 0.0));  // off
}

// The at-rest verdict after an event, case by case.
TEST(ShakeParts, AtRestVerdictNeedsEveryGrainDownOrOnlyAFewFinesAloft) {
  const double thr = 1e-4;
  LandingCounts l;
  l.natoms = 605;
  l.ratio_all = 5e-5;
  l.ratio = 5e-5;
  SettleVerdict v = settle_verdict(l, thr, 0.0);
  EXPECT_TRUE(v.settled);
  EXPECT_EQ(v.aloft, 0);
  EXPECT_EQ(v.ratio, 5e-5);
  // A lone fine at its apex: the bed's kinetic energy is tiny, but the grain is 10 m up. Not at rest.
  l.aloft = 1;
  l.ratio = 4e-5;
  EXPECT_FALSE(settle_verdict(l, thr, 0.0).settled);
  // With Landed fraction 0.01 (6 of 605) the bed has landed and the fine flies into the next event.
  v = settle_verdict(l, thr, 0.01);
  EXPECT_TRUE(v.settled);
  EXPECT_EQ(v.aloft, 1);
  EXPECT_EQ(v.ratio, 4e-5);  // the ratio of the grains below
  l.aloft = 7;  // more than 1 % of 605 aloft
  EXPECT_FALSE(settle_verdict(l, thr, 0.01).settled);
  l.aloft = 1;
  l.aloft_boulders = 1;  // a boulder aloft: never landed
  EXPECT_FALSE(settle_verdict(l, thr, 0.1).settled);
  l.aloft_boulders = 0;
  l.ratio = 2e-4;  // the grains below still move
  v = settle_verdict(l, thr, 0.1);
  EXPECT_FALSE(v.settled);
  EXPECT_EQ(v.ratio, l.ratio_all);  // the whole bed's ratio reported
  l.aloft = 0;
  l.ratio_all = 2e-4;  // every grain down, still moving
  EXPECT_FALSE(settle_verdict(l, thr, 0.1).settled);
}

// The settling limit: the flight 2 v / g, the bounces' geometric series 1 / (1 - e), the margin.
TEST(ShakeParts, SettlingLimitIsTheEventsFlightWithItsBounces) {
  const double g = 8.5e-5, v = 0.0696;
  EXPECT_NEAR(settle_limit(v, g, 0.0, 0.5, 100.0), 2 * v / g / 0.5 + 100.0, 1e-9);  // 3,375 s
  EXPECT_NEAR(settle_limit(v, g, 0.0, 0.95, 0.0), 2 * v / g / 0.1, 1e-9);           // e capped at 0.9
  EXPECT_GT(settle_limit(v, g, 144.5, 0.5, 0.0), settle_limit(v, g, 0.0, 0.5, 0.0));  // weaker g aloft: longer
  EXPECT_NEAR(settle_limit(0.0, g, 0.0, 0.5, 60.0), 60.0, 1e-12);                    // nothing thrown: the margin
}

namespace {
// Every pair once, every periodic image within one period, and the wall: the definition of the
// sums, by brute force (O(n^2)).
ContactEnergy contact_sums_brute(const std::vector<double>& x, const std::vector<double>& r, double Lx, double Ly,
                                 double wall_z, double K, double kt, double mu) {
  ContactEnergy e;
  auto add = [&](double reff, double delta, double& sum) {
    e.max_overlap = std::max(e.max_overlap, delta);
    const double f = K * std::sqrt(reff) * std::pow(delta, 1.5);
    sum += 0.4 * f * delta;
    if (kt > 0) e.tangential_bound += mu * mu * f * f / (2.0 * kt);
  };
  const size_t n = r.size();
  for (size_t i = 0; i < n; ++i) {
    const double dw = r[i] - (x[3 * i + 2] - wall_z);
    if (dw > 0) {
      add(r[i], dw, e.wall);
      ++e.wall_contacts;
    }
    for (size_t j = i + 1; j < n; ++j) {
      const double rr = r[i] + r[j];
      double dx = x[3 * j] - x[3 * i], dy = x[3 * j + 1] - x[3 * i + 1];
      dx -= Lx * std::round(dx / Lx);
      dy -= Ly * std::round(dy / Ly);
      const double dz = x[3 * j + 2] - x[3 * i + 2];
      for (int ix = -1; ix <= 1; ++ix)
        for (int iy = -1; iy <= 1; ++iy) {
          const double ex = dx + ix * Lx, ey = dy + iy * Ly, d2 = ex * ex + ey * ey + dz * dz;
          if (d2 >= rr * rr) continue;
          add(r[i] * r[j] / rr, rr - std::sqrt(d2), e.pairs);
          ++e.pair_contacts;
        }
    }
  }
  return e;
}

// A dense polydisperse bed of the bin's three classes (S 0.25 m +-10 %, M 0.75 m, L 1.5 m
// diameters), placed at random with overlaps of up to a few per cent of d_S (and far more where
// random placement puts two grains together), in a box of Lx x Ly, every eighth grain on the wall
// and some across the periodic sides.
void random_bed(unsigned seed, double Lx, double Ly, size_t n_fines, std::vector<double>& x, std::vector<double>& r) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  x.clear();
  r.clear();
  auto put = [&](double radius, double depth) {
    r.push_back(radius);
    x.push_back(Lx * u(rng));
    x.push_back(Ly * u(rng));
    x.push_back(r.size() % 8 == 1 ? 0.98 * radius : radius + depth * u(rng));  // every eighth on the wall
  };
  put(0.75, 1.0);
  for (int k = 0; k < 4; ++k) put(0.375, 1.5);
  for (size_t k = 0; k < n_fines; ++k) put(0.125 * (0.9 + 0.2 * u(rng)), 2.0);
}
}  // namespace

TEST(ShakeParts, ContactSumsFindEveryContactOfAPolydisperseBedOnce) {
  // The cell-list sums against the brute force over every pair and image: the same contacts
  // (counts exact), the same largest overlap (a max: exact), the energies to rounding (1e-12:
  // the sums run in another order).  Boxes: 4 x 3 m (many cells), 1.2 x 1.0 m (narrower than
  // the L grain's reach, the cells wrap onto themselves, and an L grain touches its own
  // neighbour's images), and every cell size from one tenth of a fine to the box.
  const double K = 2.0e6, kt = 1.5e6, mu = 0.6;
  struct Case {
    unsigned seed;
    double Lx, Ly;
    size_t fines;
  };
  for (const Case c : {Case{1, 4.0, 3.0, 900}, Case{2, 1.2, 1.0, 60}, Case{3, 2.0, 2.0, 300}}) {
    std::vector<double> x, r;
    random_bed(c.seed, c.Lx, c.Ly, c.fines, x, r);
    const ContactEnergy ref = contact_sums_brute(x, r, c.Lx, c.Ly, 0.0, K, kt, mu);
    ASSERT_GT(ref.pair_contacts, static_cast<long>(c.fines / 10)) << "a bed without contacts tests nothing";
    ASSERT_GT(ref.wall_contacts, 0);
    for (double cell : {0.0, 0.025, 0.25, 0.3, 1.6, 5.0}) {
      const ContactEnergy e = contact_sums(x, r, c.Lx, c.Ly, 0.0, K, kt, mu, cell);
      EXPECT_EQ(e.pair_contacts, ref.pair_contacts) << c.seed << " cell " << cell;
      EXPECT_EQ(e.wall_contacts, ref.wall_contacts) << c.seed << " cell " << cell;
      EXPECT_EQ(e.max_overlap, ref.max_overlap) << c.seed << " cell " << cell;
      EXPECT_NEAR(e.pairs / ref.pairs, 1.0, 1e-12) << c.seed << " cell " << cell;
      EXPECT_NEAR(e.wall / ref.wall, 1.0, 1e-12) << c.seed << " cell " << cell;
      EXPECT_NEAR(e.tangential_bound / ref.tangential_bound, 1.0, 1e-12) << c.seed << " cell " << cell;
    }
  }
  // No grains, and grains that touch nothing: zero, not a division by zero.
  const ContactEnergy none = contact_sums({}, {}, 1.0, 1.0, 0.0, K, kt, mu);
  EXPECT_EQ(none.pair_contacts + none.wall_contacts, 0);
  const ContactEnergy apart = contact_sums({0.5, 0.5, 1.0, 0.5, 0.5, 2.0}, {0.1, 0.1}, 1.0, 1.0, 0.0, K, kt, mu);
  EXPECT_EQ(apart.pair_contacts + apart.wall_contacts, 0);
  EXPECT_EQ(apart.max_overlap, 0.0);
}

namespace {
// A simple cubic lattice of fines (diameter d) on the wall at z = 0: nx x nx grains a layer,
// `layers` layers, centres at d/2 + k d.  Types 1 (S) except the grains listed as M (type 2).
void lattice(int nx, int layers, double d, std::vector<double>& x, std::vector<double>& r, std::vector<int>& type) {
  for (int k = 0; k < layers; ++k)
    for (int j = 0; j < nx; ++j)
      for (int i = 0; i < nx; ++i) {
        x.insert(x.end(), {(i + 0.5) * d, (j + 0.5) * d, (k + 0.5) * d});
        r.push_back(0.5 * d);
        type.push_back(1);
      }
}
}  // namespace

TEST(ShakeParts, BedMeasureFindsALatticesSurfaceAndStaysInsideALandingCloud) {
  // A lattice of 10 layers of 0.25 m fines, slices of d/2 from z_low = -5 m (aligned with the
  // layers): every slice holds half a sphere per d^2, solid fraction pi/6, and the surface's
  // interpolation puts it at the lattice's top, 2.5 m, exactly (to rounding).  Two grains made M,
  // one in the top layer (within the 0.75 m upper layer) and one in the bottom layer.
  const double d = 0.25, L = 10 * d;
  std::vector<double> x, r;
  std::vector<int> type;
  lattice(10, 10, d, x, r, type);
  type[0] = 2;               // bottom layer, centre d/2
  type[type.size() - 1] = 2;  // top layer, centre 9.5 d
  BedProfile b = measure_bed(x, r, type, L, L, d, 0.75, 0.0, -5.0);
  EXPECT_NEAR(b.metrics.surface, 10 * d, 1e-9);
  EXPECT_EQ(b.metrics.bottom, 0.0);
  EXPECT_NEAR(b.metrics.depth, 10 * d, 1e-9);
  EXPECT_NEAR(b.core_packing, M_PI / 6, 1e-9);
  EXPECT_NEAR(b.bulk_packing, M_PI / 6, 1e-9);
  EXPECT_EQ(b.metrics.medium_upper, 1);
  EXPECT_NEAR(b.metrics.zcom_medium, 0.5 * (0.5 + 9.5) * d / (10 * d), 1e-12);
  EXPECT_NEAR(b.metrics.zmax, 10 * d, 1e-12);

  // A bed of 4 such layers landing under a cloud whose density falls off with height: layers of
  // fines above it holding 16, 14, 13, ... grains (0.92 times the layer below, truncated).  The
  // dense part (the 25 %-75 % quantiles of the solid) then ends inside the cloud, at a slice whose
  // solid fraction is already below half the core's, and the next slice holds a little less: the
  // interpolation between the two extrapolated the crossing 19 slices down, to z = -0.94 m, below
  // the wall (a landing Gamma_3 cloud did the same on a laptop bed).  With the weight clamped the
  // surface lies between the dense part and the highest grain.
  std::vector<double> cx, cr;
  std::vector<int> ct;
  lattice(10, 4, d, cx, cr, ct);
  ct[0] = 2;
  double count = 16.0;
  for (int k = 4; count >= 1.0; ++k, count *= 0.92) {
    const int n = static_cast<int>(count);
    for (int q = 0; q < n; ++q) {
      cx.insert(cx.end(), {((q % 10) + 0.5) * d, ((q / 10) + 0.5) * d, (k + 0.5) * d});
      cr.push_back(0.5 * d);
      ct.push_back(1);
    }
  }
  b = measure_bed(cx, cr, ct, L, L, d, 0.75, 0.0, -5.0);
  EXPECT_GE(b.metrics.surface, 4 * d);  // the bed's top, at least
  EXPECT_LE(b.metrics.surface, b.metrics.zmax);
  EXPECT_EQ(b.metrics.bottom, 0.0);
  EXPECT_GT(b.metrics.depth, 0.0);
  EXPECT_GE(b.metrics.zcom_medium, 0.0);
  EXPECT_LE(b.metrics.zcom_medium, b.metrics.zmax / b.metrics.depth);
}

namespace {
// z'' = -g (R / (R + z))^2 (R = 0: -g) by RK4 for time T in n steps: (z, vz) at the end.
std::pair<double, double> rk4_flight(double z, double u, double T, double g, double R, long n) {
  auto acc = [&](double zz) { return R > 0 ? -g * std::pow(R / (R + zz), 2) : -g; };
  const double h = T / static_cast<double>(n);
  for (long k = 0; k < n; ++k) {
    const double k1z = u, k1u = acc(z), k2z = u + 0.5 * h * k1u, k2u = acc(z + 0.5 * h * k1z);
    const double k3z = u + 0.5 * h * k2u, k3u = acc(z + 0.5 * h * k2z), k4z = u + h * k3u, k4u = acc(z + h * k3z);
    z += h / 6 * (k1z + 2 * k2z + 2 * k3z + k4z);
    u += h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u);
  }
  return {z, u};
}

// The obstacles of the fast-forward tests in a 9 m x 6 m box: a layer of grains of radius 0.3
// centred at z = 0.3 on a 1 m grid, and one large grain (radius 0.6) at (0.4, 3.0, 1.2) on it.
void layer_and_large_grain(std::vector<double>& xs, std::vector<double>& rs) {
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 6; ++j) {
      xs.insert(xs.end(), {0.5 + i, 0.5 + j, 0.3});
      rs.push_back(0.3);
    }
  xs.insert(xs.end(), {0.4, 3.0, 1.2});
  rs.push_back(0.6);
}
}  // namespace

// The time a free flight takes down to a height, in both fields: against RK4 integrations of the
// flight for the time it gives (they end at that height, on the way down: 1e-7 m measured with 2e5
// steps), starting up or down, above or below the target height; it never comes down to a
// height above its apex, nor under gravity falling off with height when it is unbound.
TEST(ShakeParts, DescentTimeIsTheFlightsOwnInBothFields) {
  const double g = 8.5e-5, R = 160.0;
  struct Case {
    double z0, vz0, z1;
  };
  for (double radius : {0.0, R})
    for (const Case c : {Case{2.0, 0.15, 1.8}, Case{30.0, -0.05, 1.8}, Case{1.0, 0.12, 40.0}, Case{60.0, 0.0, 1.5}}) {
      const double t = descent_time(c.z0, c.vz0, c.z1, g, radius);
      ASSERT_TRUE(std::isfinite(t)) << radius << " " << c.z0;
      const auto [z, u] = rk4_flight(c.z0, c.vz0, t, g, radius, 200000);
      EXPECT_NEAR(z, c.z1, 1e-5) << radius << " " << c.z0 << " " << c.z1;
      EXPECT_LT(u, 0.0);  // on the way down
    }
  EXPECT_DOUBLE_EQ(descent_time(0.0, 0.02, 0.0, g, 0.0), 2 * 0.02 / g);
  {  // from the wall back to it: the whole radial orbit's closed form, 2 sqrt(a^3/GM) (pi - eta0 + sin eta0)
    const double v = 0.1, gm = g * R * R, a = 1.0 / (2.0 / R - v * v / gm), eta0 = std::acos(1.0 - R / a);
    const double whole = 2.0 * std::sqrt(a * a * a / gm) * (std::acos(-1.0) - eta0 + std::sin(eta0));
    EXPECT_NEAR(descent_time(0.0, v, 0.0, g, R) / whole, 1.0, 1e-12);
  }
  // a very large R is uniform gravity again
  EXPECT_NEAR(descent_time(5.0, 0.1, 1.0, g, 1e9) / descent_time(5.0, 0.1, 1.0, g, 0.0), 1.0, 1e-6);
  EXPECT_TRUE(std::isinf(descent_time(1.0, 0.01, 10.0, g, 0.0)));                      // apex 1.59 m
  EXPECT_TRUE(std::isinf(descent_time(1.0, 1.001 * std::sqrt(2 * g * R), 0.5, g, R)));  // unbound
  EXPECT_TRUE(std::isinf(descent_time(1.0, -0.1, 2.0, g, R)));                          // below it, falling
}

// A fine fast-forwarded along its free flight stops just before it would first touch another
// grain: against the first contact of its exact parabola with one large grain (bisection on the
// distance along the flight), with a lateral speed that carries it through the periodic boundary;
// it is placed clear of every obstacle by the gap, within a hundredth of its radius of the
// contact point along its path, with the energy of its flight (1e-12) and after the flight's time.
// Under gravity falling off with height the placement is where an RK4 integration of the same
// flight is at that time.  Not placed: unbound, or among the obstacles' heights already.
TEST(ShakeParts, AFastForwardedFlightStopsJustBeforeItsFirstContact) {
  const double g = 8.5e-5, Lx = 9.0, Ly = 6.0, ri = 0.1125, gap = 0.02 * ri;
  // the bed: one large grain (radius 0.6) standing on a layer of small ones
  std::vector<double> xs, rs;
  layer_and_large_grain(xs, rs);
  std::vector<char> obstacle(rs.size(), 1);
  const size_t big = rs.size() - 1;
  // launched up at 0.1 m/s from 20 m, drifting -0.004 m/s in x (10 m, more than a box length):
  // about 2,500 s later it comes down over the large grain, 0.15 m off its centre.
  const double flight = (0.1 + std::sqrt(0.01 + 2 * g * (20.0 - 1.8))) / g;
  const double x0[3] = {0.4 + 0.004 * flight + 0.15 + 2 * Lx, 3.05, 20.0}, v0[3] = {-0.004, 0.0, 0.1};
  const FreeFlight f = fast_forward_flight(x0, v0, ri, xs, rs, obstacle, Lx, Ly, g, 0.0, gap);
  ASSERT_TRUE(f.placed);
  // the reference: the first time the exact parabola comes within reach of the large grain
  auto pos = [&](double t, double* p) {
    p[0] = x0[0] + v0[0] * t;
    p[1] = x0[1] + v0[1] * t;
    p[2] = x0[2] + v0[2] * t - 0.5 * g * t * t;
  };
  const double reach = ri + rs[big] + gap;
  auto clearance = [&](double t) {
    double p[3];
    pos(t, p);
    double dx = p[0] - xs[3 * big], dy = p[1] - xs[3 * big + 1], dz = p[2] - xs[3 * big + 2];
    dx -= Lx * std::round(dx / Lx);
    dy -= Ly * std::round(dy / Ly);
    return std::sqrt(dx * dx + dy * dy + dz * dz) - reach;
  };
  double lo = 0.0, hi = 0.0;
  for (double t = 0.0;; t += 0.01)
    if (clearance(t) < 0) {
      hi = t;
      lo = t - 0.01;
      break;
    }
  for (int k = 0; k < 100; ++k) (clearance(0.5 * (lo + hi)) < 0 ? hi : lo) = 0.5 * (lo + hi);
  double pc[3];
  pos(lo, pc);
  const double speed = std::hypot(v0[0], v0[2] - g * lo);
  EXPECT_LE(f.time, lo);
  EXPECT_GT(f.time, lo - 0.0101 * ri / speed * 1.01);
  EXPECT_NEAR(f.x[2], pc[2], 0.0101 * ri);
  EXPECT_NEAR(f.x[0], pc[0] - Lx * std::floor(pc[0] / Lx), 0.0101 * ri);
  EXPECT_GE(f.x[0], 0.0);
  EXPECT_LT(f.x[0], Lx);
  EXPECT_NEAR(f.x[1], 3.05, 1e-12);
  for (size_t j = 0; j < rs.size(); ++j) {
    double dx = f.x[0] - xs[3 * j], dy = f.x[1] - xs[3 * j + 1];
    dx -= Lx * std::round(dx / Lx);
    dy -= Ly * std::round(dy / Ly);
    EXPECT_GE(std::sqrt(dx * dx + dy * dy + std::pow(f.x[2] - xs[3 * j + 2], 2)), ri + rs[j] + gap - 1e-12) << j;
  }
  const double e0 = 0.5 * (v0[0] * v0[0] + v0[2] * v0[2]) + g * x0[2];
  const double e1 = 0.5 * (f.v[0] * f.v[0] + f.v[1] * f.v[1] + f.v[2] * f.v[2]) + g * f.x[2];
  EXPECT_NEAR(e1 / e0, 1.0, 1e-12);
  EXPECT_EQ(f.v[0], v0[0]);
  EXPECT_LT(f.v[2], 0.0);
  // the large grain taken away: it comes down onto the layer instead, lower and later
  std::vector<char> no_big = obstacle;
  no_big[big] = 0;
  const FreeFlight g2 = fast_forward_flight(x0, v0, ri, xs, rs, no_big, Lx, Ly, g, 0.0, gap);
  ASSERT_TRUE(g2.placed);
  EXPECT_LT(g2.x[2], f.x[2] - 0.5);
  EXPECT_GT(g2.time, f.time);

  // gravity falling off with height: the placement is on the RK4 flight of the same time
  const double R = 160.0;
  const double x1[3] = {4.5, 2.5, 40.0}, v1[3] = {0.0, 0.0, 0.12};
  const FreeFlight h = fast_forward_flight(x1, v1, ri, xs, rs, obstacle, Lx, Ly, g, R, gap);
  ASSERT_TRUE(h.placed);
  const auto [z, u] = rk4_flight(x1[2], v1[2], h.time, g, R, 400000);
  EXPECT_NEAR(h.x[2], z, 1e-4);
  EXPECT_NEAR(h.v[2], u, 1e-6);
  EXPECT_NEAR(h.x[2], 0.6 + ri + gap, 0.011 * ri);  // on the layer's top grain under it (at 4.5, 2.5)
  // not placed: unbound, or falling below the highest obstacle's top plus reach
  const double x2[3] = {4.5, 3.0, 40.0}, v2[3] = {0.0, 0.0, 1.001 * std::sqrt(2 * g * R)};
  EXPECT_FALSE(fast_forward_flight(x2, v2, ri, xs, rs, obstacle, Lx, Ly, g, R, gap).placed);
  const double x3[3] = {2.0, 2.0, 1.5}, v3[3] = {0.0, 0.0, -0.05};
  EXPECT_FALSE(fast_forward_flight(x3, v3, ri, xs, rs, obstacle, Lx, Ly, g, 0.0, gap).placed);
}

// A fine rising from among the grains' heights (a bounce off the bed) is moved when it is clear of
// every grain where it is and on its way up to above the highest one: straight up at 0.05 m/s
// from 1 cm above a layer grain, it comes back down onto that grain after its own flight time
// (to within one search step), its energy conserved.  Not moved: touching a grain (1 mm, inside
// the gap), something in its way up, falling, or its apex below the highest grain's top.
TEST(ShakeParts, AFineRisingFromTheBedIsMovedOnlyWhenItsWayUpIsClear) {
  const double g = 8.5e-5, Lx = 9.0, Ly = 6.0, ri = 0.1125, gap = 0.02 * ri;
  std::vector<double> xs, rs;
  layer_and_large_grain(xs, rs);  // the large grain's top, 1.8 m, is the highest
  const std::vector<char> obstacle(rs.size(), 1);
  const double z_land = 0.6 + ri + gap, z0 = 0.6 + ri + 0.01;
  const double x0[3] = {4.5, 2.5, z0}, v0[3] = {0.0, 0.0, 0.05};
  const FreeFlight f = fast_forward_flight(x0, v0, ri, xs, rs, obstacle, Lx, Ly, g, 0.0, gap);
  ASSERT_TRUE(f.placed);
  const double t_land = descent_time(z0, 0.05, z_land, g, 0.0);
  EXPECT_NEAR(f.x[2], z_land, 0.0101 * ri);
  EXPECT_LE(f.time, t_land + 1e-9);
  EXPECT_GT(f.time, t_land - 0.0101 * ri / std::sqrt(0.05 * 0.05 + 2 * g * (z0 - z_land)) * 1.01);
  EXPECT_NEAR(f.x[0], 4.5, 1e-12);
  EXPECT_NEAR(0.5 * f.v[2] * f.v[2] + g * f.x[2], 0.5 * 0.05 * 0.05 + g * z0, 1e-12);
  EXPECT_LT(f.v[2], 0.0);
  // touching the grain under it
  const double xt[3] = {4.5, 2.5, 0.6 + ri + 0.001};
  EXPECT_FALSE(fast_forward_flight(xt, v0, ri, xs, rs, obstacle, Lx, Ly, g, 0.0, gap).placed);
  // a grain in its way up, 0.7 m above it (its top at 1.7 m, below the large grain's)
  std::vector<double> xs2 = xs, rs2 = rs;
  xs2.insert(xs2.end(), {4.5, 2.5, 1.5});
  rs2.push_back(0.2);
  EXPECT_FALSE(fast_forward_flight(x0, v0, ri, xs2, rs2, std::vector<char>(rs2.size(), 1), Lx, Ly, g, 0.0, gap).placed);
  // falling, or rising to an apex below the large grain's top (0.005 m/s: 0.15 m up)
  const double vdown[3] = {0.0, 0.0, -0.05}, vslow[3] = {0.0, 0.0, 0.005};
  EXPECT_FALSE(fast_forward_flight(x0, vdown, ri, xs, rs, obstacle, Lx, Ly, g, 0.0, gap).placed);
  EXPECT_FALSE(fast_forward_flight(x0, vslow, ri, xs, rs, obstacle, Lx, Ly, g, 0.0, gap).placed);
}

// All the grains above the at-rest height moved at once: a grain that stays where it is (below
// the obstacles' heights, so not placed) is an obstacle for the grains placed before it too, and
// the moved grains are obstacles for each other.  Grain A falls straight down from 20 m onto the
// spot where S sits above `top`; S cannot be placed (a grain below `top` reaches higher), so A
// must stop on S, not on the layer under it (where the first version put it, 0.05 m from S's
// centre), and B, falling onto the same spot, on A.
TEST(ShakeParts, FinesMovedAtOnceAreClearOfEachOtherAndOfThoseThatStay) {
  const double g = 8.5e-5, L = 3.0, rf = 0.1125, gap = 0.02 * rf, top = 0.7;
  std::vector<double> x, v, r;
  auto add = [&](double px, double py, double pz, double vz, double rad) {
    x.insert(x.end(), {px, py, pz});
    v.insert(v.end(), {0.0, 0.0, vz});
    r.push_back(rad);
  };
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) add(0.5 + i, 0.5 + j, 0.3, 0.0, 0.3);  // the layer, tops at 0.6
  add(0.5, 1.0, 0.69, 0.0, rf);         // a fine at the apex of a bounce below top, between two layer grains: its top at 0.8025
  const size_t a = r.size();
  add(1.5, 1.5, 20.0, 0.05, rf);        // A
  const size_t st = r.size();
  add(1.5, 1.5, 0.7625, 0.0, rf);       // S: above top, below 0.8025 + rf + gap
  const size_t b = r.size();
  add(1.52, 1.5, 30.0, 0.0, rf);        // B
  const FastForwardPlan plan = fast_forward_all(x, v, r, top, L, L, g, 0.0, 0.02);
  ASSERT_EQ(plan.moved.size(), 2u);
  EXPECT_EQ(plan.left, 1);
  EXPECT_EQ(plan.moved[0], a);
  EXPECT_EQ(plan.moved[1], b);
  std::vector<double> xe = x;
  for (size_t k = 0; k < plan.moved.size(); ++k)
    for (int c = 0; c < 3; ++c) xe[3 * plan.moved[k] + c] = plan.flights[k].x[c];
  auto dist = [&](size_t i, size_t j) {
    double dx = xe[3 * i] - xe[3 * j], dy = xe[3 * i + 1] - xe[3 * j + 1];
    dx -= L * std::round(dx / L);
    dy -= L * std::round(dy / L);
    return std::sqrt(dx * dx + dy * dy + std::pow(xe[3 * i + 2] - xe[3 * j + 2], 2));
  };
  for (size_t m : plan.moved)
    for (size_t j = 0; j < r.size(); ++j) {
      if (j == m) continue;
      EXPECT_GE(dist(m, j), r[m] + r[j] + gap - 1e-12) << m << " " << j;
    }
  // A rests on S (within the 1 % search step), B on A; S is where it was
  EXPECT_NEAR(xe[3 * a + 2], 0.7625 + 2 * rf + gap, 0.0101 * rf);
  EXPECT_GT(xe[3 * b + 2], xe[3 * a + 2] + 1.9 * rf);
  EXPECT_EQ(xe[3 * st + 2], 0.7625);
  // the first version's obstacles (the grains below top and the moved ones, not S): A lands on the
  // layer, 0.048 m from S's centre
  std::vector<char> without_s(r.size(), 1);
  without_s[a] = without_s[st] = without_s[b] = 0;
  const FreeFlight f = fast_forward_flight(&x[3 * a], &v[3 * a], rf, x, r, without_s, L, L, g, 0.0, gap);
  ASSERT_TRUE(f.placed);
  EXPECT_LT(std::fabs(f.x[2] - 0.7625), 0.06);
}
