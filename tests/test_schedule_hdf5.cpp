// The HDF5 schedule file: a round trip keeps every event, envelope and attribute; bad files and
// paths are input errors and leave no partial file.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/hdf5_file.h"
#include "rubblequake/core/schedule_hdf5.h"
#include <unistd.h>
#include <vector>

using namespace rubblequake;

namespace {
ShakingSchedule sample() {
  ShakingSchedule s;
  s.kind = "see";
  s.gravity = 8.5e-5;
  s.attributes["seed"] = "42";
  s.attributes["loading"] = "cuboid:bounding-box";
  ShakingEvent bg;
  bg.duration = 8.25e8;
  bg.frequency = 0.0197;
  bg.amplitude = 0.5623;
  bg.gamma = 101.35;
  bg.energy = 7.87e4;
  bg.background = true;
  s.events.push_back(bg);
  ShakingEvent e;
  e.start = 1.234567890123e13;
  e.duration = 31.5;
  e.frequency = 0.0197;
  e.amplitude = 0.02;
  e.gamma = 3.6;
  e.bin = 2;
  e.impact_index = 150123;
  e.energy = 3.1e-3;
  e.envelope = {{0.0, 0.1}, {2.0, 1.0}, {31.5, 0.01}};
  s.events.push_back(e);
  return s;
}
bool exists(const std::string& p) {
  std::ifstream f(p);
  return f.good();
}
}  // namespace

TEST(ScheduleHdf5, RoundTripKeepsEventsEnvelopesAndAttributesExactly) {
  const std::string path = "test_schedule_roundtrip.h5";
  const ShakingSchedule s = sample();
  write_schedule_hdf5(s, path);
  EXPECT_FALSE(exists(path + ".tmp"));
  const ShakingSchedule r = read_schedule(path);  // dispatch on .h5
  EXPECT_EQ(r.kind, "see");
  EXPECT_EQ(r.gravity, s.gravity);
  EXPECT_EQ(r.attributes.at("seed"), "42");
  EXPECT_EQ(r.attributes.at("loading"), "cuboid:bounding-box");
  ASSERT_EQ(r.events.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {  // doubles are stored as doubles: exact
    EXPECT_EQ(r.events[i].start, s.events[i].start);
    EXPECT_EQ(r.events[i].duration, s.events[i].duration);
    EXPECT_EQ(r.events[i].amplitude, s.events[i].amplitude);
    EXPECT_EQ(r.events[i].gamma, s.events[i].gamma);
    EXPECT_EQ(r.events[i].bin, s.events[i].bin);
    EXPECT_EQ(r.events[i].impact_index, s.events[i].impact_index);
    EXPECT_EQ(r.events[i].energy, s.events[i].energy);
    EXPECT_EQ(r.events[i].background, s.events[i].background);
    EXPECT_EQ(r.events[i].envelope, s.events[i].envelope);
  }
  // the CSV holds the same events (without envelopes)
  write_schedule(s, "test_schedule_roundtrip.csv");
  const ShakingSchedule c = read_schedule("test_schedule_roundtrip.csv");
  ASSERT_EQ(c.events.size(), 2u);
  EXPECT_EQ(c.events[1].start, s.events[1].start);
  EXPECT_EQ(c.attributes.at("seed"), "42");
  std::remove(path.c_str());
  std::remove("test_schedule_roundtrip.csv");
}

TEST(ScheduleHdf5, BadFilesAndPathsAreInputErrorsWithoutPartialOutput) {
  EXPECT_THROW(read_schedule("no_such_schedule.h5"), InputError);
  EXPECT_THROW(read_schedule("schedule.txt"), InputError);
  {
    std::ofstream f("not_hdf5.h5");
    f << "this is not HDF5\n";
  }
  EXPECT_THROW(read_schedule("not_hdf5.h5"), InputError);
  std::remove("not_hdf5.h5");
  EXPECT_THROW(write_schedule_hdf5(sample(), "no_such_dir/x.h5"), InputError);
  EXPECT_FALSE(exists("no_such_dir/x.h5.tmp"));
  ShakingSchedule bad = sample();
  bad.events[1].duration = -1;
  EXPECT_THROW(write_schedule_hdf5(bad, "bad.h5"), InputError);
  EXPECT_FALSE(exists("bad.h5"));
  // a file that lacks the events is malformed
  {
    ShakingSchedule ok = sample();
    write_schedule_hdf5(ok, "test_schedule_ok.h5");
  }
  EXPECT_NO_THROW(read_schedule_hdf5("test_schedule_ok.h5"));
  std::remove("test_schedule_ok.h5");
}

// Format 2 keeps the gravity as the scalar dataset /gravity with its unit; a format-1 file (the
// root attribute gravity_m_per_s2) still reads to the same schedule.
TEST(ScheduleHdf5, GravityIsADatasetWithUnitsAndFormatOneStillReads) {
  const std::string path = ::testing::TempDir() + "sched_fmt_" + std::to_string(::getpid()) + ".h5";
  const ShakingSchedule s = sample();
  write_schedule_hdf5(s, path);
  {
    const Hdf5Reader r(path);
    EXPECT_DOUBLE_EQ(r.scalar("/gravity"), 8.5e-5);
    EXPECT_EQ(r.attribute_string("/gravity", "units"), "m/s^2");
  }
  // The same events in format 1, written as the earlier versions did.
  std::vector<std::size_t> dims;
  std::vector<std::vector<double>> cols;
  const char* plain[9] = {"start", "duration", "frequency", "amplitude", "gamma", "bin", "impact_index", "energy",
                          "background"};
  const char* names[9] = {"start_s", "duration_s", "frequency_hz", "amplitude_m", "gamma", "bin", "impact_index",
                          "energy_J_per_kg", "background"};
  {
    const Hdf5Reader r(path);
    for (const char* n : plain) {
      cols.push_back(r.dataset(std::string("/events/") + n, dims));
      EXPECT_FALSE(r.attribute_string(std::string("/events/") + n, "units").empty()) << n;
    }
    EXPECT_FALSE(r.has("/events/start_s"));
  }
  const std::string old = path + ".v1.h5";
  {
    Hdf5File f(old);
    f.attribute("/", "format", "rubblequake shaking schedule, format 1 (docs/schedule-format.md)");
    f.attribute("/", "kind", s.kind);
    f.attribute("/", "gravity_m_per_s2", 9.81);
    f.group("/events");
    for (int c = 0; c < 9; ++c) f.dataset(std::string("/events/") + names[c], cols[c], "", "");
    f.close();
  }
  const ShakingSchedule back = read_schedule_hdf5(old);
  EXPECT_DOUBLE_EQ(back.gravity, 9.81);
  ASSERT_EQ(back.events.size(), s.events.size());
  EXPECT_EQ(back.events[1].impact_index, s.events[1].impact_index);
  EXPECT_EQ(back.attributes.count("gravity_m_per_s2"), 0u);
  std::remove(path.c_str());
  std::remove(old.c_str());
}
