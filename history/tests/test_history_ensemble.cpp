// member_schedule: the shaking schedule of history k of an ensemble, which `rubblequake run`
// shakes a bin with for every member (docs/pipeline.md, ensembles).
#include <gtest/gtest.h>

#include <cmath>

#include "rubblequake/core/errors.h"
#include "rubblequake/history/history.h"

using namespace rubblequake;
using namespace rubblequake::history;

namespace {
// The default Itokawa case over 2e4 years instead of 10 Myr: a few hundred impacts per history.
HistoryConfig small_ensemble(ScheduleKind kind) {
  HistoryConfig c;
  c.lifetime = 2e4 * 365.25 * 86400.0;
  c.histories = 3;
  c.threads = 2;
  c.seed = 7;
  c.schedule = kind;
  return c;
}
}  // namespace

TEST(MemberSchedule, EachMembersEeScheduleCarriesThatHistorysDissipatedEnergy) {
  const HistoryConfig c = small_ensemble(ScheduleKind::EE);
  const HistoryResult r = run_history(c);
  ASSERT_FALSE(r.no_impacts);
  ASSERT_EQ(r.ensemble.size(), 3u);
  double previous = -1.0;
  for (int k = 0; k < 3; ++k) {
    const ShakingSchedule s = member_schedule(c, r, k);
    // EE is one event holding the whole history's energy (eq. 4.22, Dissipated reading): it
    // equals the sum over history k's impacts that the ensemble's totals computed independently
    // (other thread, no envelopes).  Same terms, possibly summed in another order: 1e-12.
    const auto& t = r.ensemble[k].totals;
    const double expected = t.energy_dissipated[0] + t.energy_dissipated[1];
    ASSERT_GT(expected, 0.0);
    EXPECT_NEAR(s.total_energy(), expected, 1e-12 * expected) << "history " << k;
    EXPECT_EQ(s.attributes.at("history_seed"), std::to_string(r.ensemble[k].seed));
    // one Gamma_eq for the whole ensemble
    EXPECT_NEAR(s.events.at(0).gamma, r.gamma_eq, 1e-12 * r.gamma_eq);
    EXPECT_NE(s.total_energy(), previous) << "histories " << k - 1 << " and " << k << " gave the same energy";
    previous = s.total_energy();
  }
  EXPECT_THROW(member_schedule(c, r, 3), RunError);
}

TEST(MemberSchedule, HistoryZeroIsTheRunsScheduleAndOthersAreReproducible) {
  const HistoryConfig c = small_ensemble(ScheduleKind::SEE);
  const HistoryResult r = run_history(c);
  const ShakingSchedule s0 = member_schedule(c, r, 0);
  ASSERT_EQ(s0.events.size(), r.schedule.events.size());
  EXPECT_EQ(s0.total_energy(), r.schedule.total_energy());
  // history 2 built twice (its seed only): the same events, bit for bit
  const ShakingSchedule a = member_schedule(c, r, 2), b = member_schedule(c, r, 2);
  ASSERT_EQ(a.events.size(), b.events.size());
  for (std::size_t i = 0; i < a.events.size(); ++i) {
    EXPECT_EQ(a.events[i].start, b.events[i].start);
    EXPECT_EQ(a.events[i].amplitude, b.events[i].amplitude);
  }
  EXPECT_NE(a.events.size() == s0.events.size() && a.total_energy() == s0.total_energy(), true);
}
