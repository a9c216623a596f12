// What cuboid_vs_ellipsoid_segregation relies on beyond the loading tests: one transfer table
// serves every seismic frequency (diffusion::with_damping_rate), and the per-impact comparison
// arithmetic (history::ratio_summary, quantile, relative_change).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "rubblequake/core/errors.h"
#include "rubblequake/diffusion/table_damping.h"
#include "rubblequake/diffusion/transfer_table.h"
#include "rubblequake/history/comparison.h"
#include "rubblequake/history/history.h"
#include "synthetic_table.h"

using namespace rubblequake;
using namespace rubblequake::history;

namespace {
diffusion::DiffusionParameters at_frequency(double f) {
  diffusion::DiffusionParameters dp;
  dp.frequency = f;
  return dp;
}
}  // namespace

TEST(TableDamping, RescaledTableEqualsTheTableMadeAtTheOtherFrequency) {
  // The closed form's damping factor is exact, so the table made at f' and the one made at f and
  // carried to 2 pi f'/Q agree sample by sample up to round-off of exp and the products (1e-12
  // relative, and 1e-250 absolute for the subnormal values before the first arrival; the largest
  // lambda t is 2000 s * 2 pi 0.05 / 1500 = 0.42).  Rates too: without the
  // -d eps' term of the rescaling they would differ by lambda' - lambda = 1.27e-4 /s relative.
  const Vec3 x{0, 147, 0};
  const auto t0 = rq_test::synthetic_table(x, 9, at_frequency(0.0197));
  const auto t1 = rq_test::synthetic_table(x, 9, at_frequency(0.05));
  const auto r = diffusion::with_damping_rate(t0, t1.damping_rate);
  EXPECT_EQ(r.damping_rate, t1.damping_rate);
  ASSERT_EQ(r.values.size(), t1.values.size());
  for (std::size_t i = 0; i < r.values.size(); ++i)
    for (std::size_t k = 1; k < r.times.size(); ++k) {
      EXPECT_NEAR(r.values[i][k], t1.values[i][k], 1e-12 * std::fabs(t1.values[i][k]) + 1e-250) << i << " " << k;
      EXPECT_NEAR(r.rates[i][k], t1.rates[i][k], 1e-11 * std::fabs(t1.rates[i][k]) + 1e-12 * t1.damping_rate * std::fabs(t1.values[i][k]) + 1e-250)
          << i << " " << k;
    }
  // and back again
  const auto back = diffusion::with_damping_rate(r, t0.damping_rate);
  EXPECT_NEAR(back.values[5].back(), t0.values[5].back(), 1e-12 * t0.values[5].back());
  EXPECT_THROW(diffusion::with_damping_rate(t0, -1e-5), InputError);
  EXPECT_THROW(diffusion::with_damping_rate(t0, NAN), InputError);
}

TEST(TableDamping, HistoryThroughARescaledTableIsTheHistoryAtThatFrequency) {
  // The whole history stage at f' = 0.05 Hz through the table made at the paper's f and carried
  // to f', against the table made at f': every Gamma_i, every duration and the schedule's energy
  // equal to 1e-9 relative (both tables hold the same numbers to ~1e-13; the peak and fall-off
  // searches then see the same data).
  const Vec3 x{0, 147, 0};
  const std::string a = "test_history_damping_rescaled.h5", b = "test_history_damping_direct.h5";
  const auto t1 = rq_test::synthetic_table(x, 25, at_frequency(0.05));
  diffusion::save_transfer_table(diffusion::with_damping_rate(rq_test::synthetic_table(x, 25, at_frequency(0.0197)), t1.damping_rate), a);
  diffusion::save_transfer_table(t1, b);
  HistoryConfig c;
  c.bins.d_min = 0.05;  // ~4,000 impacts
  c.load.surface_distance = false;
  c.seismic.frequency = 0.05;
  c.loading = "table:" + a;
  const HistoryResult ra = run_history(c);
  c.loading = "table:" + b;
  const HistoryResult rb = run_history(c);
  ASSERT_EQ(ra.loads.size(), rb.loads.size());
  ASSERT_GT(ra.loads.size(), 1000u);
  const RatioSummary g = ratio_summary([&] { std::vector<double> v; for (auto& l : ra.loads) v.push_back(l.gamma); return v; }(),
                                       [&] { std::vector<double> v; for (auto& l : rb.loads) v.push_back(l.gamma); return v; }());
  EXPECT_EQ(g.count, ra.loads.size());
  EXPECT_LT(g.max_abs_change, 1e-9);
  for (std::size_t i = 0; i < ra.loads.size(); ++i) EXPECT_NEAR(ra.loads[i].duration, rb.loads[i].duration, 1e-9 * rb.loads[i].duration + 1e-9);
  EXPECT_NEAR(ra.schedule.total_energy(), rb.schedule.total_energy(), 1e-9 * rb.schedule.total_energy());
  EXPECT_NEAR(ra.gamma_eq, rb.gamma_eq, 1e-9 * rb.gamma_eq);
  // The table at the paper's f is refused at f' (the model checks the damping rate): the
  // rescaling is needed, not optional.
  diffusion::save_transfer_table(rq_test::synthetic_table(x, 9, at_frequency(0.0197)), a);
  c.loading = "table:" + a;
  EXPECT_THROW(run_history(c), InputError);
  std::remove(a.c_str());
  std::remove(b.c_str());
}

TEST(Comparison, RatioSummaryQuantilesAndSkippedPairs) {
  // ratios 1, 1.01, 0.98, 1.1 (the 0 / 0 and the inf pair skipped): sorted 0.98, 1, 1.01, 1.1;
  // type-7 median = (1 + 1.01)/2, p05 at position 0.15 = 0.98 + 0.15 * 0.02, max |r - 1| = 0.1.
  const std::vector<double> a{2.0, 1.01, 0.0, 0.98, 1.1, INFINITY};
  const std::vector<double> b{2.0, 1.0, 0.0, 1.0, 1.0, 1.0};
  const RatioSummary s = ratio_summary(a, b);
  EXPECT_EQ(s.count, 4u);
  EXPECT_EQ(s.skipped, 2u);
  EXPECT_NEAR(s.median, 1.005, 1e-15);
  EXPECT_NEAR(s.p05, 0.983, 1e-15);
  EXPECT_NEAR(s.p95, 1.01 + 0.85 * 0.09, 1e-15);
  EXPECT_DOUBLE_EQ(s.min, 0.98);
  EXPECT_DOUBLE_EQ(s.max, 1.1);
  EXPECT_NEAR(s.max_abs_change, 0.1, 1e-15);
  // |r - 1| sorted 0, 0.01, 0.02, 0.1: the 99th percentile at position 2.97
  EXPECT_NEAR(s.p99_abs_change, 0.02 + 0.97 * 0.08, 1e-15);
  EXPECT_THROW(ratio_summary({1.0}, {1.0, 2.0}), InputError);
  EXPECT_EQ(ratio_summary({0.0}, {0.0}).count, 0u);
  EXPECT_NEAR(relative_change(1.01, 1.0), 0.01, 1e-15);
  EXPECT_EQ(relative_change(0.0, 0.0), 0.0);
  EXPECT_TRUE(std::isinf(relative_change(1.0, 0.0)));
  EXPECT_THROW(quantile({}, 0.5), InputError);
}
