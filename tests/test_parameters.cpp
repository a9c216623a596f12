// Parameter files: what a run writes reads back to the same values, the printed listing is a
// valid file of the defaults, and every stage's declarer is in the registry.
#include <gtest/gtest.h>

#include "support.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <deal.II/base/parameter_handler.h>

#include "parameters.h"
#include "rubblequake/dem/parameters.h"
#include "rubblequake/core/errors.h"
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
