// `rubblequake modes`: JSON keys for both methods, the FEM breathing mode against Lamb on the
// coarse sphere through the command line, and one-line InputErrors (exit 2) naming the option.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "support.h"

namespace fs = std::filesystem;

namespace {
using rq_test::Result;
Result run(const std::string& args) { return rq_test::run_rubblequake("modes " + args); }

// The number after "key": in a flat JSON text.
double json_number(const std::string& json, const std::string& key) {
  const auto p = json.find("\"" + key + "\":");
  if (p == std::string::npos) return std::nan("");
  return std::strtod(json.c_str() + p + key.size() + 3, nullptr);
}

void expect_input_error(const std::string& args, const std::string& option) {
  const Result r = run(args);
  EXPECT_EQ(r.status, 2) << args;
  EXPECT_EQ(r.err.rfind("rubblequake: error: " + option, 0), 0u) << args << " -> " << r.err;
  EXPECT_NE(r.err.find("allowed"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}
}  // namespace

// Lamb, nu = 1/4: f0 = 0.40798 v_p / R (docs/paper-reproduction.md, checked item 2); 5 digits in the reference.
TEST(ModesCli, LambJsonHasBreathingFrequency) {
  const Result r = run("--shape sphere --radius 162 --vp 8 --poisson 0.25 --method lamb --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NEAR(json_number(r.out, "breathing_frequency_hz"), 0.40798 * 8 / 162, 5e-6 * 8 / 162);
  EXPECT_EQ(nlohmann::json::parse(r.out)["method"], "lamb") << r.out;
  EXPECT_LT(json_number(r.out, "lowest_frequency_hz"), json_number(r.out, "breathing_frequency_hz"));
}

// FEM on the once-refined Q2 ball (~2 s): within 0.5 % of Lamb (measured 0.07 %, see
// test_modal_fem.cpp), and the keys the pipeline reads.
TEST(ModesCli, FemJsonMatchesLambOnCoarseSphere) {
  const Result r = run("--shape sphere --radius 162 --vp 8 --poisson 0.25 --method fem --refinements 1 --degree 2 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const double f = json_number(r.out, "breathing_frequency_hz");
  const double lamb = json_number(r.out, "lamb_equal_volume_breathing_hz");
  EXPECT_NEAR(f, lamb, 5e-3 * lamb);
  EXPECT_GT(json_number(r.out, "lowest_frequency_hz"), 0.0);
  EXPECT_EQ(json_number(r.out, "rigid_modes_skipped"), 6.0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* key : {"frequencies_hz", "modes"}) EXPECT_TRUE(j.contains(key)) << key;
  ASSERT_FALSE(j["modes"].empty());
  EXPECT_TRUE(j["modes"][0].contains("volumetric_participation")) << j["modes"][0];
  EXPECT_EQ(j["method"], "fem");
}

TEST(ModesCli, BadInputIsOneLineNamingTheOption) {
  expect_input_error("--shape sphere --radius 162 --vp 8 --poisson 0.5", "--poisson");
  expect_input_error("--shape sphere --radius 162 --vp 8 --poisson -1", "--poisson");
  expect_input_error("--shape sphere --radius 162 --vp 0 --poisson 0.25", "--vp");
  expect_input_error("--shape sphere --radius -5 --vp 8 --poisson 0.25", "--radius");
  expect_input_error("--shape ellipsoid --axes 535,294 --vp 8 --poisson 0.25", "--axes");
  expect_input_error("--shape cube --radius 1 --vp 8 --poisson 0.25", "--shape");
  expect_input_error("--shape sphere --radius 162 --vp 8 --poisson 0.25 --method fem --refinements 7", "--refinements");
  expect_input_error("--shape sphere --radius 162 --vp 8 --poisson 0.25 --method lamb --refinements 1", "--refinements");
  // --size picks the refinements, at most 5 (finest cells: the coarse ball's largest cell /
  // 32, some 10 m for R = 162 m): 1 m would need 9 and is refused before any FEM work.
  expect_input_error("--shape sphere --radius 162 --vp 8 --poisson 0.25 --method fem --size 1", "--size");
}
