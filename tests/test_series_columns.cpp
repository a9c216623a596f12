// rubblequake::dem's tables of its outputs: the columns of metrics.csv (series_columns.h), from
// which the CSV and the figure scripts take their column numbers, and the keys of a shake's result
// as shake --json, run's result.json and member.json show them (result_json.h).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "rubblequake/core/errors.h"
#include "rubblequake/dem/result_json.h"
#include "rubblequake/dem/series_columns.h"

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using namespace rubblequake::dem;

namespace {
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
  return out;
}
std::vector<std::string> keys_of(const ordered_json& j) {
  std::vector<std::string> k;
  for (const auto& kv : j.items()) k.push_back(kv.key());
  return k;
}

Metrics sample(double t) {
  Metrics m;
  m.time = t;
  m.run_time = t + 0.5;
  m.surface = 1.25;
  m.bottom = 0.0;
  m.depth = 1.25;
  m.medium_upper = 3;
  m.large_upper = 1;
  m.zcom_medium = 0.4 + t / 100;
  m.zcom_large = 0.7;
  m.kinetic = 2.5e-3;
  m.zmax = 1.5;
  m.energy_fraction = t / 10;
  return m;
}

// A result whose every field the JSON shows has its own value.
ShakeResult known_result() {
  ShakeResult r;
  r.series = {sample(0.0), sample(2.0)};
  Tap t;
  t.event = 1;
  t.gamma = 37.25;
  t.time = 5.125;
  t.settle_limit = 40.0;
  t.up_speed = 0.0625;
  t.at_rest = true;
  t.escaped[0] = 2;
  t.escaped[2] = 1;
  t.aloft = 4;
  t.quenched = true;
  t.quenched_energy = 0.0625;
  t.quench_settle = 312.5;
  t.quench_settled = true;
  t.metrics = sample(5.0);
  r.taps = {t};
  r.taps_not_at_rest = 1;
  r.medium_total = 4;
  r.large_total = 1;
  r.energy_total = 8.0;
  r.energy_elided = 2.0;
  r.events_elided = 3;
  r.gamma_elided_max = 0.75;
  r.speed_elided_max = 2.5e-4;
  r.energy_fraction = 0.5;
  r.shaken_time = 9.5;
  r.run_time = 12.25;
  r.events_done = 2;
  r.events_total = 5;
  r.escaped[0] = 6;
  r.escaped[1] = 1;
  r.escaped_energy = 0.125;
  r.quenched_energy = 0.0625;
  r.escape_speed = 0.02;
  r.max_overlap_over_d = 0.015;
  r.stop_reason = "budget time";
  r.steps = 4738;
  r.cloud_steps = 1200;
  r.cloud_time = 300.5;
  return r;
}
}  // namespace

TEST(SeriesColumns, NamesAreTheCsvHeaderInOrder) {
  const fs::path f = fs::temp_directory_path() / ("rq_series_columns_" + std::to_string(::getpid()) + ".csv");
  ShakeResult r;
  r.series = {sample(0.0), sample(2.0)};
  write_series_csv(r, f.string());
  std::ifstream in(f);
  std::string comment, header, row;
  std::getline(in, comment);
  std::getline(in, header);
  std::getline(in, row);
  fs::remove(f);
  EXPECT_EQ(comment.rfind("# ", 0), 0u) << comment;
  // the header users have: the table must not change it
  EXPECT_EQ(header,
            "time_s,run_time_s,surface_m,depth_m,medium_upper,large_upper,zcom_medium_normalized,zcom_large_normalized,"
            "kinetic_energy_J,zmax_m,energy_fraction");
  EXPECT_EQ(header, series_header());
  const std::vector<std::string> fields = split(header), values = split(row);
  ASSERT_EQ(fields.size(), series_columns().size());
  ASSERT_EQ(values.size(), fields.size());
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const SeriesColumn& c = series_columns()[i];
    EXPECT_EQ(fields[i], c.name);
    EXPECT_EQ(series_column(fields[i]), static_cast<int>(i) + 1) << fields[i];
    // the row holds the column's value of the first sample, counts as integers
    EXPECT_NEAR(std::stod(values[i]), c.value(r.series[0]), 1e-9 * (1 + std::abs(c.value(r.series[0])))) << fields[i];
    if (c.count) {
      EXPECT_EQ(values[i].find_first_not_of("0123456789-"), std::string::npos) << fields[i] << " " << values[i];
    }
  }
  // the columns the figure scripts plot
  EXPECT_EQ(series_column("time_s"), 1);
  EXPECT_EQ(series_column("medium_upper"), 5);
  EXPECT_EQ(series_column("large_upper"), 6);
  EXPECT_EQ(series_column("zcom_medium_normalized"), 7);
  EXPECT_EQ(series_column("zcom_large_normalized"), 8);
}

// taps.csv: one row per tap, numbered from 1, its columns from tap_columns() by name.
TEST(SeriesColumns, TapsCsvHasOneRowPerTapInTheTableOrder) {
  const fs::path f = fs::temp_directory_path() / ("rq_taps_columns_" + std::to_string(::getpid()) + ".csv");
  ShakeResult r;
  for (int k = 0; k < 2; ++k) {
    Tap t;
    t.event = 3 + 4 * k;
    t.gamma = 6.9 + k;
    t.time = 100.5 * (k + 1);
    t.at_rest = k == 0;
    t.metrics.zcom_medium = 0.5 + 0.1 * k;
    t.metrics.medium_upper = k;
    t.escaped[0] = 2 * k;
    t.quenched = k == 1;
    t.quench_settle = 12.5 * k;
    t.quench_settled = k == 1;
    r.taps.push_back(t);
  }
  write_taps_csv(r, f.string());
  std::ifstream in(f);
  std::string comment, header, row;
  std::getline(in, comment);
  std::getline(in, header);
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, row)) rows.push_back(split(row));
  fs::remove(f);
  EXPECT_EQ(comment.rfind("# ", 0), 0u) << comment;
  const std::vector<std::string> fields = split(header);
  ASSERT_EQ(fields.size(), tap_columns().size());
  for (std::size_t i = 0; i < fields.size(); ++i) EXPECT_EQ(tap_column(fields[i]), static_cast<int>(i) + 1);
  ASSERT_EQ(rows.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    ASSERT_EQ(rows[k].size(), fields.size());
    EXPECT_EQ(rows[k][0], std::to_string(k + 1));  // the tap's number
    auto at = [&](const char* name) { return rows[k][static_cast<std::size_t>(tap_column(name) - 1)]; };
    EXPECT_EQ(at("event"), std::to_string(r.taps[k].event));
    EXPECT_NEAR(std::stod(at("gamma")), r.taps[k].gamma, 1e-9);
    EXPECT_NEAR(std::stod(at("time_s")), r.taps[k].time, 1e-9);
    EXPECT_EQ(at("at_rest"), k == 0 ? "1" : "0");
    EXPECT_NEAR(std::stod(at("zcom_medium_normalized")), r.taps[k].metrics.zcom_medium, 1e-12);
    EXPECT_EQ(at("medium_upper"), std::to_string(k));
    EXPECT_EQ(at("escaped_S"), std::to_string(2 * k));
    EXPECT_EQ(at("quenched"), k == 1 ? "1" : "0");
    EXPECT_NEAR(std::stod(at("quench_settle_s")), 12.5 * k, 1e-12);
    EXPECT_EQ(at("quench_settled"), k == 1 ? "1" : "0");
  }
  EXPECT_THROW(tap_column("zcom"), std::invalid_argument);
}

TEST(SeriesColumns, AnUnknownNameThrows) {
  EXPECT_THROW(series_column("zcom_medium"), std::invalid_argument);
  EXPECT_THROW(series_column(""), std::invalid_argument);
  try {
    series_column("kinetic_energy");
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("kinetic_energy_J"), std::string::npos) << e.what();  // lists the columns
  }
}

TEST(ShakeResultJson, ShakeKeysAndValues) {
  const ShakeResult r = known_result();
  const ordered_json j = ordered_json::parse(shake_result_json(r, ResultJson::shake));
  const std::vector<std::string> expected = {
      "events_played", "events_elided",        "energy_elided_fraction", "gamma_elided_max",
      "speed_elided_max_m_per_s",
      "simulated_time_s", "taps",              "taps_not_at_rest",       "escape_speed_m_per_s",
      "grains_escaped", "escaped_energy_J",    "quenched_energy_J",      "max_overlap_over_d_s"};
  EXPECT_EQ(keys_of(j), expected);
  EXPECT_EQ(j["events_played"], 2);
  EXPECT_EQ(j["events_elided"], 3);
  EXPECT_EQ(j["energy_elided_fraction"].get<double>(), 0.25);
  EXPECT_EQ(j["gamma_elided_max"].get<double>(), 0.75);
  EXPECT_EQ(j["speed_elided_max_m_per_s"].get<double>(), 2.5e-4);
  EXPECT_EQ(j["simulated_time_s"].get<double>(), 12.25);
  EXPECT_EQ(j["taps_not_at_rest"], 1);
  EXPECT_EQ(j["escape_speed_m_per_s"].get<double>(), 0.02);
  EXPECT_EQ(j["grains_escaped"].dump(), R"({"S":6,"M":1,"L":0})");
  EXPECT_EQ(j["escaped_energy_J"].get<double>(), 0.125);
  EXPECT_EQ(j["quenched_energy_J"].get<double>(), 0.0625);
  EXPECT_EQ(j["max_overlap_over_d_s"].get<double>(), 0.015);
  // the taps as taps_json writes them (docs/dem.md § 5)
  EXPECT_EQ(j["taps"].dump(), ordered_json::parse(taps_json(r.taps)).dump());
  ASSERT_EQ(j["taps"].size(), 1u);
  const ordered_json& t = j["taps"][0];
  EXPECT_EQ(t["event"], 1);
  EXPECT_EQ(t["gamma"].get<double>(), 37.25);
  EXPECT_EQ(t["time_s"].get<double>(), 5.125);
  EXPECT_EQ(t["at_rest"], true);
  EXPECT_EQ(t["upper_layer"]["M"], 3);
  EXPECT_EQ(t["escaped"]["S"], 2);
  EXPECT_EQ(t["aloft"], 4);
  EXPECT_EQ(t["quenched"], true);
  EXPECT_EQ(t["quenched_energy_J"].get<double>(), 0.0625);
  EXPECT_EQ(t["quench_settle_s"].get<double>(), 312.5);
  EXPECT_EQ(t["quench_settled"], true);
}

TEST(ShakeResultJson, RunAndMemberShowTheirOwnKeys) {
  const ShakeResult r = known_result();
  const ordered_json shake = ordered_json::parse(shake_result_json(r, ResultJson::shake));
  const ordered_json run = ordered_json::parse(shake_result_json(r, ResultJson::run));
  // result.json: the shake's keys in the same order
  EXPECT_EQ(run.dump(), shake.dump());
  const ordered_json member = ordered_json::parse(shake_result_json(r, ResultJson::member));
  EXPECT_FALSE(member.contains("energy_elided_fraction"));
  EXPECT_EQ(member["energy_elided_J_per_kg"].get<double>(), 2.0);
  EXPECT_EQ(member["events_total"], 5);
  EXPECT_EQ(member["boulders_total"].dump(), R"({"M":4,"L":1})");
  EXPECT_EQ(member["energy_fraction_delivered"].get<double>(), 0.5);
  EXPECT_EQ(member["shaken_time_s"].get<double>(), 9.5);
  EXPECT_EQ(member["stop_reason"], "budget time");
  EXPECT_EQ(member["steps"], 4738);
  EXPECT_EQ(member["cloud_steps"], 1200);
  EXPECT_EQ(member["cloud_time_s"].get<double>(), 300.5);
  EXPECT_FALSE(shake.contains("cloud_steps"));  // shake --json writes its own, beside steps
  for (const char* k : {"events_played", "events_elided", "gamma_elided_max", "speed_elided_max_m_per_s", "simulated_time_s", "taps", "taps_not_at_rest",
                        "escape_speed_m_per_s", "grains_escaped", "escaped_energy_J", "quenched_energy_J", "max_overlap_over_d_s"})
    EXPECT_EQ(member[k], shake[k]) << k;
}

TEST(ShakeResultJson, MemberRoundTrips) {
  const ShakeResult r = known_result();
  const std::string text = shake_result_json(r, ResultJson::member);
  ShakeResult back = shake_result_from_json(text);
  EXPECT_EQ(back.events_done, r.events_done);
  EXPECT_EQ(back.events_total, r.events_total);
  EXPECT_EQ(back.events_elided, r.events_elided);
  EXPECT_EQ(back.energy_elided, r.energy_elided);
  EXPECT_EQ(back.gamma_elided_max, r.gamma_elided_max);
  EXPECT_EQ(back.speed_elided_max, r.speed_elided_max);
  EXPECT_EQ(back.run_time, r.run_time);
  EXPECT_EQ(back.taps_not_at_rest, r.taps_not_at_rest);
  EXPECT_EQ(back.escape_speed, r.escape_speed);
  EXPECT_EQ(back.escaped_energy, r.escaped_energy);
  EXPECT_EQ(back.quenched_energy, r.quenched_energy);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(back.escaped[k], r.escaped[k]) << k;
  EXPECT_EQ(back.max_overlap_over_d, r.max_overlap_over_d);
  EXPECT_EQ(back.medium_total, r.medium_total);
  EXPECT_EQ(back.large_total, r.large_total);
  EXPECT_EQ(back.energy_fraction, r.energy_fraction);
  EXPECT_EQ(back.shaken_time, r.shaken_time);
  EXPECT_EQ(back.stop_reason, r.stop_reason);
  EXPECT_EQ(back.steps, r.steps);
  EXPECT_EQ(back.cloud_steps, r.cloud_steps);
  EXPECT_EQ(back.cloud_time, r.cloud_time);
  ASSERT_EQ(back.taps.size(), 1u);
  EXPECT_EQ(taps_json(back.taps), taps_json(r.taps));
  EXPECT_EQ(back.energy_total, 0.0);  // not a key: the run sets it from the schedule
  // written again, every output is the same text
  EXPECT_EQ(shake_result_json(back, ResultJson::member), text);
  back.energy_total = r.energy_total;
  EXPECT_EQ(shake_result_json(back, ResultJson::run), shake_result_json(r, ResultJson::run));
}

TEST(ShakeResultJson, NotFiniteIsNullAndReadsAsNaN) {
  ShakeResult r = known_result();
  r.gamma_elided_max = std::nan("");
  r.taps[0].gamma = std::nan("");
  const std::string text = shake_result_json(r, ResultJson::member);
  const ordered_json j = ordered_json::parse(text);
  EXPECT_TRUE(j["gamma_elided_max"].is_null());
  EXPECT_TRUE(j["taps"][0]["gamma"].is_null());
  const ShakeResult back = shake_result_from_json(text);
  EXPECT_TRUE(std::isnan(back.gamma_elided_max));
  EXPECT_TRUE(std::isnan(back.taps[0].gamma));
  EXPECT_EQ(shake_result_json(back, ResultJson::member), text);
}

TEST(ShakeResultJson, MissingKeysStayDefaultWrongTypesThrow) {
  const ShakeResult back = shake_result_from_json(R"({"events_played": 7, "member": 3})");
  EXPECT_EQ(back.events_done, 7);
  EXPECT_EQ(back.steps, 0);
  EXPECT_TRUE(back.taps.empty());
  EXPECT_THROW(shake_result_from_json(R"({"steps": "many"})"), rubblequake::RunError);
  EXPECT_THROW(shake_result_from_json("[1, 2]"), rubblequake::RunError);
  EXPECT_THROW(shake_result_from_json("{not json"), rubblequake::RunError);
}
