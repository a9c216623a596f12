// The bin's "Regolith bin" parameter subsection: defaults from the preset, overrides read,
// unknown entries and out-of-range values refused.
#include <gtest/gtest.h>

#include "support.h"
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "rubblequake/core/errors.h"
#include "rubblequake/dem/parameters.h"

using namespace rubblequake;
using namespace rubblequake::dem;

namespace {
std::string write(const std::string& name, const std::string& text) {
  const std::string p = rq_test::temp_path(name);
  std::ofstream(p) << text;
  return p;
}
}  // namespace

TEST(DemParameters, PrintedDefaultsReadBackAsThePreset) {
  const DemParameters ci = preset("ci");
  std::ostringstream out;
  print_parameters(out, ci);
  const DemParameters back = read_parameters_file(write("a.prm", out.str()), preset("paper"));
  EXPECT_EQ(back.bed.classes[0].count, 600);
  EXPECT_DOUBLE_EQ(back.bed.box_x, 3.0);
  EXPECT_EQ(back.shake.between_events, "immediate");
  EXPECT_DOUBLE_EQ(back.contact.restitution, 0.5);
}

TEST(DemParameters, OverridesAreRead) {
  const DemParameters p = read_parameters_file(
      write("b.prm", "subsection Regolith bin\n subsection Contacts\n  set Stiffness scale = 0.1\n end\n"
                     " subsection Shaking\n  set Upper layer = 0.5\n  set Between events = immediate\n end\nend\n"),
      preset("laptop"));
  EXPECT_DOUBLE_EQ(p.contact.stiffness_scale, 0.1);
  EXPECT_DOUBLE_EQ(p.shake.upper_layer, 0.5);
  EXPECT_EQ(p.bed.classes[0].count, 10000);  // the preset's value where the file is silent
}

TEST(DemParameters, UnknownEntriesAndBadValuesAreInputErrors) {
  EXPECT_THROW(read_parameters_file(write("c.prm", "subsection Regolith bin\n set Nonsense = 1\nend\n"), preset("ci")),
               InputError);
  EXPECT_THROW(read_parameters_file(
                   write("d.prm", "subsection Regolith bin\n subsection Contacts\n  set Restitution = 1.5\n end\nend\n"),
                   preset("ci")),
               InputError);
  EXPECT_THROW(read_parameters_file("/nonexistent/x.prm", preset("ci")), InputError);
  // A box too low for the bed passes the patterns but not the bin's own check.
  EXPECT_THROW(read_parameters_file(
                   write("e.prm", "subsection Regolith bin\n subsection Bed\n  set Box height = 1\n end\nend\n"),
                   preset("ci")),
               InputError);
}

// A value outside its entry's pattern is refused on one line naming the entry as the file has it,
// the value and the allowed values (deal.II's own text names neither: its value and name lines
// were dropped).
TEST(DemParameters, AValueOutsideItsRangeNamesTheEntryAndTheRange) {
  try {
    read_parameters_file(write("h.prm", "subsection Regolith bin\n  subsection Shaking\n    # a comment\n"
                                        "    set Cloud step factor = 9\n  end\nend\n"),
                         preset("laptop"));
    ADD_FAILURE() << "a cloud step factor of 9 was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "Regolith bin/Shaking/Cloud step factor") << e.what();
    EXPECT_NE(e.problem().find("9"), std::string::npos) << e.what();
    EXPECT_NE(e.problem().find("line 4"), std::string::npos) << e.what();
    EXPECT_NE(e.allowed().find("4"), std::string::npos) << e.what();  // [Double 1...4 ...]
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
  try {
    read_parameters_file(write("i.prm", "subsection Regolith bin\n set Nonsense = 1\nend\n"), preset("ci"));
    ADD_FAILURE() << "an unknown entry was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "--parameters");
    EXPECT_NE(std::string(e.what()).find("Nonsense"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
}

// The key of the bed cache: every input of the preparation changes it, the shaking does not.
TEST(DemParameters, PreparationInputsNameEveryInputOfThePreparationAndNoneOfTheShaking) {
  using rubblequake::dem::DemParameters;
  using rubblequake::dem::preparation_inputs;
  const DemParameters base = rubblequake::dem::preset("laptop");
  const std::string key = preparation_inputs(base);
  EXPECT_EQ(key, preparation_inputs(rubblequake::dem::preset("laptop")));
  std::vector<std::pair<std::string, DemParameters>> changed;
  auto with = [&](const std::string& name, auto&& f) {
    DemParameters p = base;
    f(p);
    changed.emplace_back(name, p);
  };
  with("preset", [](DemParameters& p) { p.preset = "paper"; });
  with("S diameter", [](DemParameters& p) { p.bed.classes[0].diameter = 0.26; });
  with("M count", [](DemParameters& p) { p.bed.classes[1].count = 11; });
  with("spread", [](DemParameters& p) { p.bed.size_spread = 0.05; });
  with("density", [](DemParameters& p) { p.bed.density = 3000; });
  with("box y", [](DemParameters& p) { p.bed.box_y = 9.5; });
  with("box height", [](DemParameters& p) { p.bed.box_height = 100; });
  with("insertion", [](DemParameters& p) { p.bed.insertion_packing = 0.25; });
  with("seed", [](DemParameters& p) { p.bed.seed = 1; });
  with("boulders at bottom", [](DemParameters& p) { p.bed.boulders_at_bottom = true; });
  with("kn", [](DemParameters& p) { p.contact.kn_linear = 4e4; });
  with("mapping", [](DemParameters& p) { p.contact.hertz_mapping = "literal"; });
  with("restitution", [](DemParameters& p) { p.contact.restitution = 0.6; });
  with("friction", [](DemParameters& p) { p.contact.friction_angle = 30; });
  with("stiffness scale", [](DemParameters& p) { p.contact.stiffness_scale = 0.2; });  // laptop: 0.1
  with("prep gravity", [](DemParameters& p) { p.prep.gravity = 9.0; });
  with("prep ke", [](DemParameters& p) { p.prep.ke_threshold = 2e-6; });
  with("rotate", [](DemParameters& p) { p.prep.rotate = false; });
  with("final gravity", [](DemParameters& p) { p.prep.final_gravity = 1e-4; });
  with("final relax", [](DemParameters& p) { p.prep.final_relax_time = 60; });
  with("timestep", [](DemParameters& p) { p.shake.timestep = 1e-3; });
  with("steps per contact", [](DemParameters& p) { p.shake.steps_per_contact = 30; });
  with("settle ke", [](DemParameters& p) { p.shake.settle_ke_threshold = 2e-4; });
  for (const auto& [name, p] : changed) EXPECT_NE(preparation_inputs(p), key) << name;
  DemParameters shaking = base;
  shaking.shake.budget_time = 1000;
  shaking.shake.upper_layer = 1.5;
  shaking.shake.between_events = "immediate";
  shaking.shake.gravity = 1e-4;
  shaking.shake.checkpoint_interval = 7;
  shaking.shake.amplitude_cap = 3;
  EXPECT_EQ(preparation_inputs(shaking), key);
}

// Shaking/Amplitude cap: read from the file; beyond the box's 4 m (or negative) it is refused,
// by the file's pattern and by validate(), naming the parameter.
TEST(DemParameters, AmplitudeCapIsReadAndBoundedByTheBox) {
  const DemParameters p = read_parameters_file(
      write("f.prm", "subsection Regolith bin\n subsection Shaking\n  set Amplitude cap = 2.5\n end\nend\n"), preset("ci"));
  EXPECT_DOUBLE_EQ(p.shake.amplitude_cap, 2.5);
  EXPECT_DOUBLE_EQ(preset("ci").shake.amplitude_cap, 0.0);  // off unless asked for
  EXPECT_THROW(read_parameters_file(
                   write("g.prm", "subsection Regolith bin\n subsection Shaking\n  set Amplitude cap = 5\n end\nend\n"),
                   preset("ci")),
               InputError);
  DemParameters q = preset("ci");
  q.shake.amplitude_cap = max_wall_amplitude * 1.01;
  try {
    q.validate();
    ADD_FAILURE() << "a cap beyond the box was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "amplitude cap");
  }
  q.shake.amplitude_cap = -1;
  EXPECT_THROW(q.validate(), InputError);
}

// Every entry is declared, read and printed from one list: values of every kind that differ from
// the defaults (17-digit doubles, a count, the seed, a selection, a flag) printed as a preset's
// file and read back against another preset's defaults give the same parameters to the last bit
// (preparation_inputs holds every input of the bed at 17 digits).
TEST(DemParameters, EveryEntryReadsBackBitForBitFromItsPrintedValue) {
  DemParameters p = preset("ci");
  p.bed.classes[0].count = 123;
  p.bed.classes[2].diameter = 1.4999999999999998;
  p.bed.seed = 4242;
  p.bed.size_spread = 0.1234567890123456;
  p.contact.stiffness_scale = 1.0 / 3.0;
  p.contact.hertz_mapping = "literal";
  p.prep.rotate = !p.prep.rotate;
  p.prep.final_relax_time = 123.45678901234567;
  p.shake.timestep = 0.002110505310268888;
  p.shake.between_events = "settle";
  p.shake.quiet_gamma = 0.1;
  p.shake.gravity_radius = 144.51234567890123;
  std::ostringstream out;
  print_parameters(out, p);
  DemParameters back = read_parameters_file(write("h.prm", out.str()), preset("laptop"));
  back.preset = p.preset;  // the preset's name is the caller's, not an entry of the file
  EXPECT_EQ(preparation_inputs(back), preparation_inputs(p));
  EXPECT_EQ(back.shake.timestep, p.shake.timestep);
  EXPECT_EQ(back.shake.between_events, "settle");
  EXPECT_EQ(back.shake.quiet_gamma, 0.1);
  EXPECT_EQ(back.shake.gravity_radius, p.shake.gravity_radius);
  EXPECT_EQ(back.prep.rotate, p.prep.rotate);
  EXPECT_EQ(back.bed.seed, 4242u);
}

// "auto" entries: the file says auto (or -1, as earlier versions wrote it), the library holds -1;
// a number in range is read as it is; any other negative number is refused by name, not read as auto.
TEST(DemParameters, AutoEntriesReadAutoOrANumberInRangeAndNothingElse) {
  const DemParameters d = preset("ci");
  std::ostringstream out;
  print_parameters(out, d);
  EXPECT_NE(out.str().find("set Escape speed"), std::string::npos);
  EXPECT_NE(out.str().find("= auto"), std::string::npos) << "the defaults print as auto";
  auto read_shaking = [](const std::string& name, const std::string& lines) {
    return read_parameters_file(
        write(name, "subsection Regolith bin\n subsection Shaking\n" + lines + " end\nend\n"), preset("ci"));
  };
  DemParameters p = read_shaking("auto1.prm", "  set Escape speed = auto\n  set Gravity radius = auto\n");
  EXPECT_EQ(p.shake.escape_speed, -1.0);
  EXPECT_EQ(p.shake.gravity_radius, -1.0);
  p = read_shaking("auto2.prm", "  set Escape speed = -1\n  set Gravity radius = 144.5\n");
  EXPECT_EQ(p.shake.escape_speed, -1.0);
  EXPECT_EQ(p.shake.gravity_radius, 144.5);
  p = read_shaking("auto3.prm", "  set Escape speed = 0\n");
  EXPECT_EQ(p.shake.escape_speed, 0.0);  // removal off, not auto
  for (const char* bad : {"-0.5", "fast", "2e4"}) {
    try {
      read_shaking("auto4.prm", std::string("  set Escape speed = ") + bad + "\n");
      FAIL() << bad << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("Escape speed"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("auto, or a number in [0, 10000]"), std::string::npos) << e.what();
    }
  }
}

// The studies' and benchmarks' reference (validation/dem_study.h, bench/bench_dem.cpp): the
// laptop preset with its main-job shortcuts undone and nothing else changed, read entry by
// entry from the printed subsections of both.
TEST(DemParameters, ReferenceShakingUndoesTheMainJobShortcutsAndNothingElse) {
  auto entries = [](const DemParameters& p) {
    std::ostringstream out;
    print_parameters(out, p);
    std::vector<std::string> lines;
    for (const auto& e : rq_test::listed_entries(out.str())) lines.push_back(e.path + " = " + e.value);
    return lines;
  };
  const DemParameters lap = preset("laptop");
  ASSERT_NE(lap.contact.stiffness_scale, 1.0);  // the shortcuts are there to undo
  ASSERT_NE(lap.shake.quiet_gamma, 0.0);
  ASSERT_NE(lap.shake.quiet_speed, 0.0);
  ASSERT_NE(lap.shake.timestep_speed, 0.0);
  const std::vector<std::string> a = entries(lap), b = entries(reference_shaking(lap));
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 30u);
  std::vector<std::string> changed;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i] != b[i]) changed.push_back(b[i]);
  EXPECT_EQ(changed, (std::vector<std::string>{"Regolith bin/Contacts/Stiffness scale = 1",
                                               "Regolith bin/Shaking/Quiet gamma = 0",
                                               "Regolith bin/Shaking/Quiet speed = 0",
                                               "Regolith bin/Shaking/Timestep speed = 0"}));
  // The ci preset has these defaults already: the reference is the preset itself.
  EXPECT_EQ(entries(reference_shaking(preset("ci"))), entries(preset("ci")));
}
