// Parameter files: what a run writes reads back to the same values, the printed listing is a
// valid file of the defaults, and every stage's declarer is in the registry.
#include <gtest/gtest.h>

#include "support.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <deal.II/base/parameter_handler.h>

#include "parameters.h"
#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/core/parameters.h"
#include "rubblequake/dem/parameters.h"
#include "rubblequake/gravity/parameters.h"
#include "rubblequake/history/parameters.h"
#include "rubblequake/pipeline/stage_parameters.h"

using namespace rubblequake;
using namespace rubblequake::app;

namespace {
RunParameters read_text(const std::string& text) {
  const std::string f = rq_test::temp_path("x.prm");
  { std::ofstream(f) << text; }
  RunParameters p = read_parameters(f);
  std::filesystem::remove(f);
  return p;
}
void expect_same(const RunParameters& a, const RunParameters& b) {
  for (int i = 0; i < 3; ++i) EXPECT_EQ(a.body.axes[i], b.body.axes[i]);
  EXPECT_EQ(a.body.bulk_density, b.body.bulk_density);
  EXPECT_EQ(a.body.surface_gravity, b.body.surface_gravity);
  EXPECT_EQ(a.seismic.impact_velocity, b.seismic.impact_velocity);
  EXPECT_EQ(a.seismic.quality, b.seismic.quality);
  EXPECT_EQ(a.seismic.diffusivity, b.seismic.diffusivity);
  EXPECT_EQ(a.seismic.efficiency, b.seismic.efficiency);
  EXPECT_EQ(a.seismic.p_wave_speed, b.seismic.p_wave_speed);
  EXPECT_EQ(a.seismic.frequency, b.seismic.frequency);
  EXPECT_EQ(a.impactor.diameter, b.impactor.diameter);
  EXPECT_EQ(a.impactor.density, b.impactor.density);
  EXPECT_EQ(a.impactor.velocity, b.impactor.velocity);
  EXPECT_EQ(a.cuboid_choice, b.cuboid_choice);
  EXPECT_EQ(a.source_width, b.source_width);
  EXPECT_EQ(a.normalisation, b.normalisation);
  EXPECT_EQ(a.surface_density, b.surface_density);
  EXPECT_EQ(a.fall_off_fraction, b.fall_off_fraction);
  EXPECT_EQ(a.receiver, b.receiver);
  EXPECT_EQ(a.impact_offset, b.impact_offset);
  EXPECT_EQ(a.frequency_choice, b.frequency_choice);
  EXPECT_EQ(a.poisson, b.poisson);
  EXPECT_EQ(a.output_directory, b.output_directory);
  EXPECT_EQ(a.figures, b.figures);
}
}  // namespace

// Every value differs from its default (and some need all 17 digits): the written file must read
// back bit for bit, through the same handler that declares the entries.
TEST(Parameters, WrittenFileReadsBackToTheSameValues) {
  RunParameters p;
  p.body.axes = {500.5, 300.25, 100.0 / 3.0};
  p.body.bulk_density = 2100.0;
  p.body.surface_gravity = 9.1e-5;
  p.seismic.impact_velocity = 5000.0;
  p.seismic.quality = INFINITY;
  p.seismic.diffusivity = 1234.5678901234567;
  p.seismic.efficiency = 3e-6;
  p.seismic.p_wave_speed = 7.5;
  p.seismic.frequency = 0.1 + 0.2;  // 0.30000000000000004
  p.impactor.diameter = 0.25;
  p.impactor.density = 2500.0;
  p.impactor.velocity = p.seismic.impact_velocity;
  p.cuboid_choice = diffusion::CuboidChoice::EqualVolume;
  p.source_width = 0.6;
  p.normalisation = diffusion::EnergyNormalisation::PaperImplied;
  p.surface_density = 1500.0;
  p.fall_off_fraction = 1e-3;
  p.receiver = "10, 20, 30";
  p.impact_offset = 25.0;
  p.poisson = 0.3;
  p.output_directory = "runs/elsewhere";
  p.figures = false;
  std::ostringstream out;
  write_parameters(p, out);
  expect_same(read_text(out.str()), p);
}

// The --print-parameters listing is a valid parameter file that gives the built-in defaults,
// and those are the value types' own defaults (one place for each number).
TEST(Parameters, PrintedListingIsAFileOfTheDefaults) {
  std::ostringstream out;
  print_parameters(out);
  EXPECT_NE(out.str().find("set Diffusivity = 2000"), std::string::npos);
  EXPECT_NE(out.str().find("allowed:"), std::string::npos);
  const RunParameters d = read_text(out.str());
  expect_same(d, RunParameters{});
  EXPECT_EQ(d.seismic.frequency, SeismicProperties{}.frequency);
  EXPECT_EQ(d.body.bulk_density, Body{}.bulk_density);
  EXPECT_EQ(d.surface_density, Body{}.bulk_density);
  EXPECT_EQ(diffusion::DiffusionParameters{}.frequency, SeismicProperties{}.frequency);
  EXPECT_EQ(diffusion::ShakingModel{}.surface_gravity, Body{}.surface_gravity);
}

// The registry holds the stages in pipeline order; an unknown entry or a bad value is an
// InputError naming it; removed entries (nothing in the run used them) are unknown now.
TEST(Parameters, RegistryAndErrors) {
  const auto stages = stage_parameters();
  ASSERT_GE(stages.size(), 3u);
  EXPECT_EQ(stages.front().stage, "core");
  for (std::size_t i = 1; i < stages.size(); ++i) EXPECT_LT(stages[i - 1].order, stages[i].order);
  EXPECT_THROW(read_text("subsection Body\n  set Spin period = 1\nend\n"), InputError);
  EXPECT_THROW(read_text("subsection Seismic properties\n  set Diffusivity = -1\nend\n"), InputError);
  try {
    read_text("subsection Source\n  set Surface density = 0\nend\n");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "Source/Surface density");
  }
}

// Reading a file does not resolve the frequency choice; resolve_frequency does, as its own step,
// and the parameters written after it repeat the run (choice paper, the resolved f).
TEST(Parameters, FrequencyResolutionIsAnExplicitStep) {
  RunParameters p = read_text("subsection Seismic properties\n  set Frequency choice = lamb-equal-volume\nend\n");
  EXPECT_EQ(p.seismic.frequency, SeismicProperties{}.frequency);
  std::ostringstream log;
  resolve_frequency(p, log);
  const double r_eq = std::cbrt(535.0 * 294.0 * 209.0 / 8.0);  // Lamb, nu = 1/4: 0.407983 v_p / R
  EXPECT_NEAR(p.seismic.frequency, 0.407983 * 8.0 / r_eq, 1e-6);
  EXPECT_EQ(p.frequency_choice, "paper");
  std::ostringstream out;
  write_parameters(p, out);
  EXPECT_NE(out.str().find("resolved from Frequency choice = lamb-equal-volume"), std::string::npos);
  EXPECT_EQ(read_text(out.str()).seismic.frequency, p.seismic.frequency);
}

// Every stage's subsection is in the one listing, "Regolith bin" included, so that a run's file
// reads through any command (history, signature) and a bad bin value is refused by name there too.
// The run's parameters.prm holds the bin's subsection once, with the values used and the preset's
// defaults; it reads back bit for bit (a 17-digit time step).
TEST(Parameters, TheBinsSubsectionIsAStageOfTheRegistryAndReadsBackFromTheRunsFile) {
  bool bin = false;
  for (const auto& s : stage_parameters()) bin = bin || s.stage == "regolith bin";
  EXPECT_TRUE(bin);
  std::ostringstream listing;
  print_parameters(listing);
  for (const char* s : {"subsection Body", "subsection History", "subsection Regolith bin", "  subsection Shaking",
                        "subsection Run"})
    EXPECT_NE(listing.str().find(s), std::string::npos) << s;
  EXPECT_NE(listing.str().find("set Quiet gamma"), std::string::npos);
  const RunParameters withbin = read_text("subsection Regolith bin\n subsection Bed\n  set Fines S count = 150\n end\nend\n");
  expect_same(withbin, RunParameters{});
  try {
    read_text("subsection Regolith bin\n subsection Bed\n  set Fines S count = -5\n end\nend\n");
    FAIL() << "a negative count read";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "Regolith bin/Bed/Fines S count");
  }

  const dem::DemParameters defaults = dem::preset("ci");
  dem::DemParameters used = defaults;
  used.bed.classes[0].count = 150;
  used.shake.timestep = 0.002110505310268888;
  used.shake.quiet_gamma = 0.1;
  std::ostringstream out;
  write_parameters(RunParameters{}, out, [&](dealii::ParameterHandler& h) {
    dem::declare_parameters(h, defaults);
    dem::store_parameters(h, used);
  });
  const std::string text = out.str();
  EXPECT_EQ(text.find("subsection Regolith bin"), text.rfind("subsection Regolith bin"));  // once
  EXPECT_NE(text.find("set Fines S count = 150"), std::string::npos);
  EXPECT_NE(text.find("#   default: " + std::to_string(defaults.bed.classes[0].count)), std::string::npos);
  const std::string f = rq_test::temp_path("used.prm");
  { std::ofstream(f) << text; }
  dem::DemParameters back;
  read_parameters(
      f, [&](dealii::ParameterHandler& h) { dem::declare_parameters(h, defaults); },
      [&](dealii::ParameterHandler& h) { back = dem::parse_parameters(h, defaults); });
  std::filesystem::remove(f);
  EXPECT_EQ(back.bed.classes[0].count, 150);
  EXPECT_EQ(back.shake.timestep, used.shake.timestep);
  EXPECT_EQ(back.shake.quiet_gamma, 0.1);
  EXPECT_EQ(back.bed.classes[1].count, defaults.bed.classes[1].count);
}

namespace {

// Every entry of every converted subsection (all but Regolith bin: DemParameters' own test)
// differs from its default, and the doubles need all 17 digits where their range allows.
RunParameters every_entry_changed() {
  RunParameters p;
  p.body.axes = {500.5, 300.25, 100.0 / 3.0};
  p.body.bulk_density = 2100.0000000000005;
  p.body.surface_gravity = 9.1e-5;
  p.seismic.impact_velocity = 5000.0 / 3.0;
  p.seismic.quality = 123.45678901234567;
  p.seismic.diffusivity = 1234.5678901234567;
  p.seismic.efficiency = 3e-6;
  p.seismic.p_wave_speed = 7.5;
  p.seismic.frequency = 0.1 + 0.2;  // 0.30000000000000004
  p.impactor.diameter = 0.25;
  p.impactor.density = 2500.0;
  p.impactor.velocity = p.seismic.impact_velocity;
  p.cuboid_choice = diffusion::CuboidChoice::EqualVolume;
  p.source_width = 0.6000000000000001;
  p.normalisation = diffusion::EnergyNormalisation::PaperImplied;
  p.surface_density = 1500.0;
  p.fall_off_fraction = 1e-3 / 3.0;
  p.receiver = "10, 20, 30";
  p.impact_offset = 25.000000000000004;
  p.frequency_choice = "lamb-equal-volume";
  p.poisson = 0.3;
  p.output_directory = "runs/elsewhere";
  p.figures = false;
  p.beds = 3;
  p.gravity.model = gravity::GravityModel::Local;
  p.gravity.include_spin = false;
  p.gravity.constant_value = p.body.surface_gravity;
  history::HistoryConfig& h = p.history;
  h.patch = "X1";
  h.loading = "cuboid:equal-volume";
  h.lifetime = 1234567.891 * constants::seconds_per_year;
  h.collision_radius = 100.0 / 3.0;
  h.population.c_d = 1.2345678901234567e6;
  h.population.slope = 2.5;
  h.population.intrinsic_probability = 3.1e-18 / 3.0;
  h.limits = history::LimitsChoice::Computed;
  h.bins.d_min = 0.02;
  h.bins.d_cut = 0.2 / 3.0;
  h.bins.d_max = 2.0;
  h.qstar.law = history::QStarVelocityLaw::PowerLaw;
  h.qstar.fraction = 0.002;
  h.paper_d_min = 0.016;
  h.normalisation_factor = 1.5e3;
  h.sizes.distribution = history::SizeDistribution::TruncatedPowerLaw;
  h.sizes.exponential_rate = 0.1 + 0.2;
  h.sites.distribution = history::SiteDistribution::GridVertices;
  h.sites.grid_latitudes = 32;
  h.fixed_counts = true;
  h.histories = 4;
  h.gamma3_histories = 7;
  h.seed = 2147483647;  // the largest the Integer pattern allows
  h.threads = 2;
  h.load.duration = history::DurationModel::Fixed;
  h.load.gamma_min = 0.5;
  h.load.fixed_duration = 60.000000000000007;
  h.schedule = history::ScheduleKind::LI;
  h.gamma_eq = history::GammaEq::Gamma2;
  h.reading = history::EnergyReading::Literal;
  h.gamma_bins_per_decade = 20;
  return p;
}

void expect_same_history(const history::HistoryConfig& a, const history::HistoryConfig& b) {
  EXPECT_EQ(a.patch, b.patch);
  EXPECT_EQ(a.loading, b.loading);
  EXPECT_EQ(a.lifetime, b.lifetime);
  EXPECT_EQ(a.collision_radius, b.collision_radius);
  EXPECT_EQ(a.population.c_d, b.population.c_d);
  EXPECT_EQ(a.population.slope, b.population.slope);
  EXPECT_EQ(a.population.intrinsic_probability, b.population.intrinsic_probability);
  EXPECT_EQ(a.limits, b.limits);
  EXPECT_EQ(a.bins.d_min, b.bins.d_min);
  EXPECT_EQ(a.bins.d_cut, b.bins.d_cut);
  EXPECT_EQ(a.bins.d_max, b.bins.d_max);
  EXPECT_EQ(a.qstar.law, b.qstar.law);
  EXPECT_EQ(a.qstar.fraction, b.qstar.fraction);
  EXPECT_EQ(a.paper_d_min, b.paper_d_min);
  EXPECT_EQ(a.normalisation_factor, b.normalisation_factor);
  EXPECT_EQ(a.sizes.distribution, b.sizes.distribution);
  EXPECT_EQ(a.sizes.exponential_rate, b.sizes.exponential_rate);
  EXPECT_EQ(a.sites.distribution, b.sites.distribution);
  EXPECT_EQ(a.sites.grid_latitudes, b.sites.grid_latitudes);
  EXPECT_EQ(a.fixed_counts, b.fixed_counts);
  EXPECT_EQ(a.histories, b.histories);
  EXPECT_EQ(a.gamma3_histories, b.gamma3_histories);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.threads, b.threads);
  EXPECT_EQ(a.load.duration, b.load.duration);
  EXPECT_EQ(a.load.gamma_min, b.load.gamma_min);
  EXPECT_EQ(a.load.fixed_duration, b.load.fixed_duration);
  EXPECT_EQ(a.schedule, b.schedule);
  EXPECT_EQ(a.gamma_eq, b.gamma_eq);
  EXPECT_EQ(a.reading, b.reading);
  EXPECT_EQ(a.gamma_bins_per_decade, b.gamma_bins_per_decade);
}

// The run's parameters.prm with every entry changed, the History subsection stored from its
// values (a run echoes the text it read; history::store_parameters writes the values).
std::string written_with_every_entry_changed(const RunParameters& p) {
  std::ostringstream out;
  write_parameters(p, out, [&](dealii::ParameterHandler& h) { history::store_parameters(h, p.history); });
  return out.str();
}
}  // namespace

// Each subsection is declared, read and stored from one list (rubblequake/core/prm_visit.h):
// values of every kind that differ from the defaults (17-digit doubles, an infinite-capable Q,
// Lifetime in years for a field in seconds, counts, a 64-bit seed, selections, flags) printed
// and read back give the same values to the last bit.
TEST(Parameters, EveryEntryOfEveryStageReadsBackBitForBitFromItsPrintedValue) {
  const RunParameters p = every_entry_changed();
  const RunParameters back = read_text(written_with_every_entry_changed(p));
  expect_same(back, p);
  EXPECT_EQ(back.beds, p.beds);
  EXPECT_EQ(back.gravity.model, p.gravity.model);
  EXPECT_EQ(back.gravity.include_spin, p.gravity.include_spin);
  EXPECT_EQ(back.gravity.constant_value, p.body.surface_gravity);
  expect_same_history(back.history, p.history);

  // Q = inf, and Lifetimes of awkward year counts (the file holds years, the field seconds).
  RunParameters q = p;
  q.seismic.quality = INFINITY;
  for (const double years : {1.0 / 3.0, 4.2e6, 0.0123, 4.5e9, 9876543.2109876}) {
    q.history.lifetime = years * constants::seconds_per_year;
    const RunParameters b = read_text(written_with_every_entry_changed(q));
    EXPECT_EQ(b.history.lifetime, q.history.lifetime) << years;
    EXPECT_EQ(b.seismic.quality, INFINITY);
  }
}

// Declared entries = stored entries = read entries: the one list of each stage.  With every
// value changed, every entry a subsection declares is set to a value other than its default by
// the stage's store walker (so it is visited), and the test above reads each back; the counts
// per subsection are those the value types above set (a new entry needs its line there).
TEST(Parameters, EverySubsectionDeclaresExactlyTheEntriesItsStagesStoreAndRead) {
  const std::vector<rq_test::Listed> entries = rq_test::listed_entries(written_with_every_entry_changed(every_entry_changed()));
  std::map<std::string, int> declared, visited;
  for (const auto& e : entries) {
    const std::string top = e.path.substr(0, e.path.find('/'));
    if (top == "Regolith bin") continue;  // DemParameters.EveryEntryReadsBackBitForBitFromItsPrintedValue
    ++declared[top];
    if (e.value != e.default_value) ++visited[top];
    EXPECT_NE(e.value, e.default_value) << e.path << " is not stored from its value";
  }
  const std::map<std::string, int> expected = {
      {"Body", 3},   {"Seismic properties", 8}, {"Impactor", 2}, {"Gravity", 2}, {"Cuboid", 1},
      {"Source", 3}, {"Signal", 3},             {"History", 31}, {"Output", 2},  {"Run", 1}};
  EXPECT_EQ(declared, expected);
  EXPECT_EQ(visited, declared);

  // The History subsection keeps its 12-digit form (10000000, not 1e+07) where 12 digits read
  // back, and the names entry_values lists are the declared ones, in order.
  dealii::ParameterHandler h;
  history::declare_parameters(h);
  const auto values = history::entry_values(h);
  ASSERT_EQ(values.size(), 31u);
  EXPECT_EQ(values[2].first, "Lifetime");
  EXPECT_EQ(values[2].second, "10000000");
  EXPECT_EQ(values[4].second, "2800000");  // Population C_d
  std::vector<std::string> listed;
  for (const auto& e : entries)
    if (e.path.rfind("History/", 0) == 0) listed.push_back(e.path.substr(8));
  ASSERT_EQ(listed.size(), values.size());
  for (std::size_t i = 0; i < values.size(); ++i) EXPECT_EQ(values[i].first, listed[i]);
}
