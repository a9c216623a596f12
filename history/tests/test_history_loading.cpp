// Loads at a patch: metrics through the PatchSignal interface, the duration models, totals,
// d_I, and ensembles that do not depend on the thread count.
#include <gtest/gtest.h>

#include <cmath>

#include "rubblequake/core/errors.h"
#include "rubblequake/diffusion/metrics.h"
#include "rubblequake/diffusion/shaking.h"
#include "rubblequake/history/history.h"

using namespace rubblequake;
using namespace rubblequake::history;

namespace {

// A loading model with a closed-form signal, independent of the cuboid: eps(t) = (1 + 9 e^{-t/tau})
// e^{-lambda t} for every site (peak 10 at t = 0; the transient excess 9 e^{-(1/tau + lambda) t}).
class ToySignal final : public diffusion::ImpactSignal {
 public:
  ToySignal(double tau, double lambda) : tau_(tau), lambda_(lambda) {}
  double epsilon(double t) const override { return (1 + 9 * std::exp(-t / tau_)) * std::exp(-lambda_ * t); }
  double rate(double t) const override {
    return (-9 / tau_ * std::exp(-t / tau_)) * std::exp(-lambda_ * t) - lambda_ * epsilon(t);
  }
  diffusion::SignalMetrics metrics(const diffusion::MetricOptions& o) const override {
    diffusion::SignalMetrics m;
    m.peak_time = 0;
    m.peak_value = 10;
    // fall-off: eps = 1e-3 long after the transient, e^{-lambda t} = fraction * 10
    m.fall_off_time = -std::log(o.fall_off_fraction * 10) / lambda_;
    m.integral = (1 - std::exp(-lambda_ * m.fall_off_time)) / lambda_ +
                 9 * (1 - std::exp(-(1 / tau_ + lambda_) * m.fall_off_time)) / (1 / tau_ + lambda_);
    return m;
  }

 private:
  double tau_, lambda_;
};
class ToyPatch final : public diffusion::PatchSignal {
 public:
  std::string model_name() const override { return "toy"; }
  Vec3 patch() const override { return {0, 147, 0}; }
  double volume() const override { return 1.7e7; }
  double damping_rate() const override { return 1e-4; }
  std::unique_ptr<diffusion::ImpactSignal> at(const Vec3&) const override {
    return std::make_unique<ToySignal>(5.0, 1e-4);
  }
};

}  // namespace

TEST(Loading, CuboidLoadEqualsDirectMetricsAndShaking) {
  HistoryConfig c;
  const auto loading = make_loading(c);
  const ShakingSetup s = shaking_setup(c, *loading);
  const Ellipsoid body = Ellipsoid::from_full_axes(c.body.axes);
  Impact im;
  im.site = body.radial_projection({0.3, 1.0, 0.2});
  im.diameter = 0.5;
  im.bin = 2;
  LoadingOptions o;
  o.duration = DurationModel::Eq316;
  const auto loads = load_history({im}, *loading, body, s, c.gravity, o);
  // independent path: the cuboid signal in the cuboid frame, eq. 2.4 metrics and shaking.h
  const diffusion::Cuboid box = diffusion::cuboid_for(c.body, diffusion::CuboidChoice::BoundingBox);
  diffusion::DiffusionParameters dp;
  const diffusion::CuboidSignal sig(box, dp, diffusion::ellipsoid_to_cuboid(im.site, c.body.axes, box),
                                    diffusion::ellipsoid_to_cuboid({0, 147, 0}, c.body.axes, box));
  const diffusion::SignalMetrics m = diffusion::compute_metrics(sig);
  diffusion::ShakingModel sm;
  sm.volume = box.volume();
  Impactor imp;
  imp.diameter = 0.5;
  const diffusion::Shaking sh = diffusion::shaking_from_peak(m.peak_value, imp.seismic_energy(1e-7), sm);
  EXPECT_DOUBLE_EQ(loads[0].peak_eps, m.peak_value);
  EXPECT_DOUBLE_EQ(loads[0].fall_off_time, m.fall_off_time);
  EXPECT_DOUBLE_EQ(loads[0].duration, m.fall_off_time);
  EXPECT_NEAR(loads[0].gamma / sh.gamma, 1.0, 1e-12);
  EXPECT_NEAR(loads[0].amplitude / sh.amplitude, 1.0, 1e-12);
  EXPECT_NEAR(loads[0].energy_literal / (sh.specific_energy / m.peak_value * m.integral), 1.0, 1e-12);
  EXPECT_NEAR(loads[0].energy_dissipated / loads[0].energy_literal, dp.damping_rate(), 1e-15);
  EXPECT_NEAR(loads[0].chord, distance(im.site, {0, 147, 0}), 1e-12);
  EXPECT_GE(loads[0].surface_distance, loads[0].chord);
}

TEST(Loading, DurationModelsOnAClosedFormSignal) {
  // ToySignal: transient excess 9 e^{-(1/tau + lambda) t} = 1e-4 * 10 at t = ln(9000)/(1/tau + lambda);
  // lift-off with Gamma_p = 10, Gamma_min = 1: eps(t) = 10/100 = 0.1 (below the plateau value 1,
  // reached on the damped plateau at ~ln(10)/lambda); fixed returns the given value.
  const ToyPatch toy;
  const auto sig = toy.at({});
  const diffusion::SignalMetrics m = sig->metrics({});
  LoadingOptions o;
  o.duration = DurationModel::Transient;
  const double expect_tr = std::log(9000.0) / (1 / 5.0 + 1e-4);
  EXPECT_NEAR(shaking_duration(*sig, m, 10.0, 1e-4, o) / expect_tr, 1.0, 1e-5);  // bisection to 1e-6
  o.duration = DurationModel::LiftOff;
  const double t_lift = shaking_duration(*sig, m, 10.0, 1e-4, o);
  EXPECT_NEAR(sig->epsilon(t_lift) / 0.1, 1.0, 1e-5);
  EXPECT_GT(sig->epsilon(0.99 * t_lift), 0.1);
  EXPECT_EQ(shaking_duration(*sig, m, 0.5, 1e-4, o), 0.0);  // never lifts off
  o.duration = DurationModel::Fixed;
  o.fixed_duration = 77;
  EXPECT_EQ(shaking_duration(*sig, m, 10.0, 1e-4, o), 77.0);
  o.duration = DurationModel::Eq316;
  EXPECT_EQ(shaking_duration(*sig, m, 10.0, 1e-4, o), m.fall_off_time);
}

TEST(Loading, TransientDurationsOnTheCuboidAreTensOfSeconds) {
  // Impacts on the face of X2 at 25 ... 200 m: the excess over the equilibrated level falls to
  // 1e-4 of the peak within 10-100 s, while the literal eq. 3.16 takes 1e4-1e5 s.
  HistoryConfig c;
  const auto loading = make_loading(c);
  const Ellipsoid body = Ellipsoid::from_full_axes(c.body.axes);
  LoadingOptions o;
  for (double dx : {25.0, 50.0, 100.0, 200.0}) {
    const Vec3 site = body.radial_projection({dx, 147.0 * std::sqrt(std::max(0.0, 1 - dx * dx / (267.5 * 267.5))), 0});
    const auto sig = loading->at(site);
    const diffusion::SignalMetrics m = sig->metrics({});
    const double t = shaking_duration(*sig, m, 10.0, loading->damping_rate(), o);
    EXPECT_GT(t, 10.0) << dx;
    EXPECT_LT(t, 100.0) << dx;
    EXPECT_GT(m.fall_off_time, 1e3) << dx;
    // at the end of the transient the excess is the fraction of the peak
    EXPECT_NEAR(std::fabs(sig->epsilon(t) - std::exp(-loading->damping_rate() * t)) / (1e-4 * m.peak_value), 1.0, 1e-3);
  }
}

TEST(Totals, GammaChoicesAndWeightedDistance) {
  std::vector<Impact> im(4);
  std::vector<ImpactLoad> l(4);
  const double g[4] = {1.0, 2.0, 2.1, 50.0};
  for (int i = 0; i < 4; ++i) {
    im[i].bin = i < 2 ? 1 : 2;
    im[i].diameter = 0.1 * (i + 1);
    l[i].gamma = g[i];
    l[i].chord = 100.0 * (i + 1);
    l[i].energy_literal = 1.0 + i;
  }
  const HistoryTotals t = history_totals(im, l, 10);
  EXPECT_DOUBLE_EQ(t.gamma_mean, (1 + 2 + 2.1 + 50) / 4);
  EXPECT_DOUBLE_EQ(t.gamma_mid, (50 + 1) / 2.0);
  // two of four Gammas share the log10 bin [0.3, 0.4): the mode is its centre 10^0.35
  EXPECT_NEAR(t.gamma_mode, std::pow(10.0, 0.35), 1e-12);
  // d_I over bin 2: (300*0.3 + 400*0.4) / 0.7
  EXPECT_NEAR(t.d_i, (300 * 0.3 + 400 * 0.4) / 0.7, 1e-12);
  EXPECT_DOUBLE_EQ(t.energy_literal[0], 3.0);
  EXPECT_DOUBLE_EQ(t.energy_literal[1], 7.0);
}

// The other reading of Gamma_3: the mode over the bin-2 impacts only. Many quiet bin-1 impacts
// set the all-impact mode; the few loud bin-2 ones set theirs (ties: the lower bin).
TEST(Totals, BinTwoModeIgnoresTheQuietBinOneImpacts) {
  std::vector<Impact> im;
  std::vector<ImpactLoad> l;
  auto add = [&](int bin, double gamma) {
    Impact i;
    i.bin = bin;
    i.diameter = bin == 1 ? 0.02 : 0.5;
    im.push_back(i);
    ImpactLoad x;
    x.gamma = gamma;
    l.push_back(x);
  };
  for (int k = 0; k < 50; ++k) add(1, 0.0015);  // log10 = -2.82: bin [-2.9, -2.8)
  for (double g : {20.0, 21.0, 22.0, 80.0}) add(2, g);  // three in [1.3, 1.4), one in [1.9, 2.0)
  const HistoryTotals t = history_totals(im, l, 10);
  EXPECT_NEAR(t.gamma_mode, std::pow(10.0, -2.85), 1e-12);
  EXPECT_NEAR(t.gamma_mode_bin2, std::pow(10.0, 1.35), 1e-12);
  // With 2 bins per decade the bin-2 impacts fall in [1.0, 1.5) and [1.5, 2.0): 3 against 1.
  EXPECT_NEAR(history_totals(im, l, 2).gamma_mode_bin2, std::pow(10.0, 1.25), 1e-12);
  // No bin-2 impact: no bin-2 mode.
  const std::vector<Impact> quiet(im.begin(), im.begin() + 50);
  const std::vector<ImpactLoad> quiet_l(l.begin(), l.begin() + 50);
  EXPECT_EQ(history_totals(quiet, quiet_l, 10).gamma_mode_bin2, 0.0);
  EXPECT_EQ(parse_gamma_eq("gamma3-bin2"), GammaEq::Gamma3Bin2);
  EXPECT_EQ(to_string(GammaEq::Gamma3Bin2), "gamma3-bin2");
}

TEST(Ensemble, OutputIsIdenticalWhateverTheThreadCount) {
  HistoryConfig c;
  c.bins.d_min = 0.05;  // a small history (about 4,000 impacts) to keep the test short
  c.histories = 5;
  c.seed = 11;
  c.load.surface_distance = false;
  c.threads = 1;
  const HistoryResult a = run_history(c);
  c.threads = 3;
  const HistoryResult b = run_history(c);
  ASSERT_EQ(a.ensemble.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(a.ensemble[k].seed, b.ensemble[k].seed);
    EXPECT_EQ(a.ensemble[k].totals.impacts, b.ensemble[k].totals.impacts);
    EXPECT_EQ(a.ensemble[k].totals.energy_literal, b.ensemble[k].totals.energy_literal);
    EXPECT_EQ(a.ensemble[k].totals.gamma_mode, b.ensemble[k].totals.gamma_mode);
  }
  EXPECT_EQ(a.gamma3, b.gamma3);
  EXPECT_EQ(a.schedule.events.size(), b.schedule.events.size());
  // the sampled counts scatter around the Poisson means (4 sigma over five histories)
  for (int bin = 0; bin < 2; ++bin) {
    double mean = 0;
    for (const auto& m : a.ensemble) mean += m.totals.impacts[bin];
    mean /= 5;
    EXPECT_NEAR(mean, a.populations.expected[bin], 4 * std::sqrt(a.populations.expected[bin] / 5));
  }
}

// Gamma_3 over more histories than the ensemble's members: the extra histories are those a
// larger ensemble would have (seeds derived alike), so Gamma_3 of 1 member over 4 histories is
// that of a 4-member ensemble, to the last digit, while the members stay one.
TEST(Ensemble, GammaThreeOverMoreHistoriesThanMembers) {
  HistoryConfig c;
  c.bins.d_min = 0.05;  // about 4,000 impacts a history
  c.seed = 11;
  c.load.surface_distance = false;
  c.histories = 4;
  const HistoryResult four = run_history(c);
  c.histories = 1;
  c.gamma3_histories = 4;
  const HistoryResult one = run_history(c);
  ASSERT_EQ(one.ensemble.size(), 1u);
  EXPECT_EQ(one.gamma3, four.gamma3);
  EXPECT_EQ(one.gamma3_bin2, four.gamma3_bin2);
  EXPECT_EQ(one.gamma1, four.gamma1);  // history 0 in both
  EXPECT_EQ(one.schedule.events.size(), four.schedule.events.size());
  c.gamma3_histories = 0;  // the members alone
  const HistoryResult alone = run_history(c);
  EXPECT_EQ(alone.gamma3, alone.ensemble[0].totals.gamma_mode);
  c.gamma3_histories = -1;
  EXPECT_THROW(run_history(c), InputError);
}

TEST(Loading, AnyPatchSignalServesAsLoadingModel) {
  // The interface alone (a transfer table implements the same): the toy model's loads.
  const ToyPatch toy;
  const Ellipsoid body{{267.5, 147, 104.5}};
  ShakingSetup s;
  GravityModel g;
  Impact im;
  im.site = {267.5, 0, 0};
  im.diameter = 0.2;
  im.bin = 2;
  const auto l = load_history({im}, toy, body, s, g, LoadingOptions{});
  EXPECT_DOUBLE_EQ(l[0].peak_eps, 10.0);
  EXPECT_NEAR(l[0].duration / (std::log(9000.0) / (1 / 5.0 + 1e-4)), 1.0, 1e-5);
  EXPECT_NEAR(l[0].gamma, s.gamma(0.2, 10.0, 1.7e7, 8.5e-5), 1e-12 * l[0].gamma);
}

#include <cstdio>

#include "rubblequake/diffusion/transfer_table.h"
#include "synthetic_table.h"

TEST(TableLoading, HistoryThroughATransferTableMatchesTheClosedFormItWasMadeFrom) {
  // The table holds the cuboid's own eps at its vertices, so the two loading models may differ
  // only by the table's interpolation (linear on ~20 m triangles, cubic in time): per-impact
  // Gamma within 25 % for impacts farther than 60 m from X, and the median ratio within 3 %.
  const std::string file = "test_history_table_X2.h5";
  diffusion::save_transfer_table(rq_test::synthetic_table({0, 147, 0}), file);
  HistoryConfig c;
  c.bins.d_min = 0.05;  // ~4,000 impacts
  c.load.surface_distance = false;
  c.load.duration = DurationModel::Eq316;
  const HistoryResult cub = run_history(c);
  c.loading = "table:" + file;
  const HistoryResult tab = run_history(c);
  ASSERT_EQ(cub.impacts.size(), tab.impacts.size());  // same seed, same history
  std::vector<double> ratio;
  for (std::size_t i = 0; i < cub.impacts.size(); ++i) {
    EXPECT_EQ(cub.impacts[i].site, tab.impacts[i].site);
    if (cub.loads[i].chord < 60) continue;
    const double q = tab.loads[i].gamma / cub.loads[i].gamma;
    EXPECT_NEAR(q, 1.0, 0.25) << "impact " << i << " at " << cub.loads[i].chord << " m";
    ratio.push_back(q);
  }
  std::sort(ratio.begin(), ratio.end());
  EXPECT_NEAR(ratio[ratio.size() / 2], 1.0, 0.03);
  // the integral to the fall-off is the damped plateau in both: 1/lambda to 1 %
  EXPECT_NEAR(tab.ensemble[0].totals.energy_literal[1] / cub.ensemble[0].totals.energy_literal[1], 1.0, 0.02);
  // a table made for another patch is refused
  c.patch = "X3";
  EXPECT_THROW(run_history(c), InputError);
  std::remove(file.c_str());
}

TEST(Loading, EnvelopeIsOneAtThePeakAndFallsToGammaMinOverGammaPeakAtLiftOff) {
  // An impact 100 m from X2 on its face: under lift-off the shaking ends where
  // Gamma_p sqrt(eps/eps_p) = Gamma_min, so the envelope's last value is Gamma_min / Gamma_p;
  // its first is sqrt(eps(t_p)/eps_p) = 1.  Between them eps decays after its peak (diffusion
  // out of the source region, then the Q damping), so the envelope does not increase.
  // Tolerances: the peak is located to ~1e-6 relative in time (value 1 to ~1e-9); the lift-off
  // end is bisected to 1e-6 relative in time, the value to 1e-4.
  HistoryConfig c;
  const auto loading = make_loading(c);
  const Ellipsoid body = Ellipsoid::from_full_axes(c.body.axes);
  const Vec3 site = body.radial_projection({100.0, 147.0 * std::sqrt(1 - 100.0 * 100.0 / (267.5 * 267.5)), 0});
  const auto sig = loading->at(site);
  const diffusion::SignalMetrics m = sig->metrics({});
  LoadingOptions o;
  o.duration = DurationModel::LiftOff;
  const double gamma_peak = 20.0;
  const double t_end = shaking_duration(*sig, m, gamma_peak, loading->damping_rate(), o);
  const auto env = amplitude_envelope(*sig, m, t_end, 32);
  ASSERT_EQ(env.size(), 32u);
  EXPECT_DOUBLE_EQ(env.front().first, m.peak_time);
  EXPECT_NEAR(env.front().second, 1.0, 1e-6);
  EXPECT_DOUBLE_EQ(env.back().first, t_end);
  EXPECT_NEAR(env.back().second, o.gamma_min / gamma_peak, 1e-4);
  for (std::size_t k = 1; k < env.size(); ++k) {
    EXPECT_GT(env[k].first, env[k - 1].first);
    EXPECT_LE(env[k].second, env[k - 1].second + 1e-12) << k;
  }
  // log-spaced: equal ratios of successive times
  EXPECT_NEAR(env[2].first / env[1].first, env[11].first / env[10].first, 1e-9 * env[2].first / env[1].first);
  // no envelope when the shaking ends at the peak, or without samples
  EXPECT_TRUE(amplitude_envelope(*sig, m, m.peak_time, 32).empty());
  EXPECT_TRUE(amplitude_envelope(*sig, m, t_end, 0).empty());
}

TEST(Loading, ImpactPointRatioIsOneAtXFallsWithDistanceAndMatchesTheCuboidSelfSignal) {
  // fig:ehistory: eps_p at X over eps_p at the impact point.  Independent path for the
  // reference: the closed-form cuboid signal (eq. 2.4) with source and receiver both at the
  // impact site (cuboid frame), sigma = 5 m.  Same closed form, so 1e-9 relative (the peak
  // search's repeatability).  The impact at X itself gives exactly 1; farther impacts less.
  HistoryConfig c;
  c.source_width = 5.0;
  const auto loading = make_loading(c);
  const ShakingSetup s = shaking_setup(c, *loading);
  const Ellipsoid body = Ellipsoid::from_full_axes(c.body.axes);
  std::vector<Impact> im;
  for (double dx : {0.0, 25.0, 50.0, 100.0, 200.0}) {
    Impact i;
    i.site = dx == 0.0 ? loading->patch()
                       : body.radial_projection({dx, 147.0 * std::sqrt(1 - dx * dx / (267.5 * 267.5)), 0});
    i.diameter = 0.5;
    i.bin = 2;
    i.time = dx;  // s
    im.push_back(i);
  }
  LoadingOptions o;
  o.duration = DurationModel::Eq316;
  o.surface_distance = false;
  const auto loads = load_history(im, *loading, body, s, c.gravity, o);
  const ImpactPointRatios r = impact_point_ratios(c, im, loads, 1e9);
  EXPECT_EQ(r.reference, "impact-point");
  ASSERT_EQ(r.rows.size(), im.size());
  EXPECT_NEAR(r.rows[0].ratio, 1.0, 1e-9);
  const diffusion::Cuboid box = diffusion::cuboid_for(c.body, diffusion::CuboidChoice::BoundingBox);
  diffusion::DiffusionParameters dp;
  dp.source_width = 5.0;
  for (std::size_t k = 1; k < im.size(); ++k) {
    EXPECT_LT(r.rows[k].ratio, r.rows[k - 1].ratio) << k;
    const Vec3 p = diffusion::ellipsoid_to_cuboid(im[k].site, c.body.axes, box);
    const double self = diffusion::compute_metrics(diffusion::CuboidSignal(box, dp, p, p)).peak_value;
    EXPECT_NEAR(r.rows[k].eps_0 / self, 1.0, 1e-9) << k;
  }
  // the window: impacts at t >= until are left out
  EXPECT_EQ(impact_point_ratios(c, im, loads, 60.0).rows.size(), 3u);
  // sigma = 0: the impact point's peak is infinite, the ratio reported as 0
  c.source_width = 0.0;
  const ImpactPointRatios z = impact_point_ratios(c, im, loads, 1e9, 2);
  ASSERT_EQ(z.rows.size(), 2u);
  EXPECT_TRUE(std::isinf(z.rows[1].eps_0));
  EXPECT_EQ(z.rows[1].ratio, 0.0);
}
