// fig:difficA across runs (rubblequake/output/zcom_compare.h): the spread of the final metrics,
// the files written, reading finished shake directories, and no empty PNG from a failed gnuplot.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "rubblequake/core/errors.h"
#include "rubblequake/output/output.h"
#include "rubblequake/output/zcom_compare.h"

using namespace rubblequake;
using namespace rubblequake::output;
namespace fs = std::filesystem;

namespace {
fs::path tmp(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("rq_zcom_compare_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

ZcomRun run(const std::string& label, double z_end, int m, int l, int n = 5) {
  ZcomRun r;
  r.label = label;
  for (int i = 0; i < n; ++i) {
    r.time.push_back(10.0 * i);
    r.zcom_m.push_back(0.4 + (z_end - 0.4) * i / std::max(1, n - 1));
  }
  r.m_upper = m;
  r.l_upper = l;
  r.m_total = 10;
  r.l_total = 1;
  return r;
}

// A finished shake directory as `rubblequake shake` writes it (the columns of metrics.csv as
// dem::write_series_csv writes them, boulders_total in result.json).
fs::path fake_shake_dir(const std::string& name, const std::vector<double>& z, int m_last, int l_last) {
  const fs::path d = tmp(name);
  std::ofstream c(d / "metrics.csv");
  c << "# rubblequake shake: segregation metrics (docs/dem.md)\n"
       "time_s,run_time_s,surface_m,depth_m,medium_upper,large_upper,zcom_medium_normalized,zcom_large_normalized,"
       "kinetic_energy_J,zmax_m,energy_fraction\n";
  for (size_t i = 0; i < z.size(); ++i)
    c << 2.5 * i << "," << 2.5 * i << ",1.7,1.7," << (i + 1 == z.size() ? m_last : 0) << ","
      << (i + 1 == z.size() ? l_last : 0) << "," << z[i] << ",0.5,1e-3,1.9," << 0.1 * i << "\n";
  std::ofstream(d / "result.json") << "{\"boulders_total\": {\"M\": 10, \"L\": 1}, \"preset\": \"laptop\"}\n";
  std::ofstream(d / "summary.md") << "# rubblequake shake\n";
  return d;
}
}  // namespace

TEST(ZcomCompare, SpreadIsTheMeanAndSampleStandardDeviationOfTheFinalValues) {
  // Final z-COM 0.5, 0.6, 0.7: mean 0.6, sample sd 0.1 exactly (to rounding); counts 1, 2, 6:
  // mean 3, sd sqrt(((-2)^2 + (-1)^2 + 3^2) / 2) = sqrt(7).
  const auto s = zcom_spread({run("a", 0.5, 1, 0), run("b", 0.6, 2, 1), run("c", 0.7, 6, 1)});
  EXPECT_EQ(s.runs, 3u);
  EXPECT_NEAR(s.zcom_final_mean, 0.6, 1e-14);
  EXPECT_NEAR(s.zcom_final_sd, 0.1, 1e-14);
  EXPECT_NEAR(s.m_upper_mean, 3.0, 1e-14);
  EXPECT_NEAR(s.m_upper_sd, std::sqrt(7.0), 1e-14);
  EXPECT_NEAR(s.l_upper_mean, 2.0 / 3.0, 1e-14);
  // One run: no spread.
  const auto one = zcom_spread({run("a", 0.5, 1, 0)});
  EXPECT_EQ(one.zcom_final_sd, 0.0);
  EXPECT_THROW(zcom_spread({}), InputError);
  ZcomRun bad = run("bad", 0.5, 0, 0);
  bad.zcom_m.pop_back();
  EXPECT_THROW(zcom_spread({bad}), InputError);
}

TEST(ZcomCompare, WritesTheSeriesTheSpreadAndOneFigure) {
  const fs::path d = tmp("write");
  const std::string note = write_zcom_comparison(d, {run("seed 1", 0.5, 1, 0), run("seed,2", 0.7, 3, 1)});
  // The long-format series: a header and 2 x 5 rows; the label's comma is replaced.
  std::ifstream in(d / "zcom_runs.csv");
  std::string line;
  int rows = 0;
  bool seen_label = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("run,", 0) == 0) continue;
    ++rows;
    seen_label = seen_label || line.find(",seed_2,") != std::string::npos;
  }
  EXPECT_EQ(rows, 10);
  EXPECT_TRUE(seen_label);
  // The spread: two run rows, mean and sd rows with mean 0.6 and sd 0.1414 of the final z-COM.
  std::ifstream sp(d / "zcom_spread.csv");
  std::stringstream all;
  all << sp.rdbuf();
  EXPECT_NE(all.str().find("\nmean,0.6,2,0.5,10,1\n"), std::string::npos) << all.str();
  EXPECT_NE(all.str().find("\nsd,0.141421356237,"), std::string::npos) << all.str();
  if (have_gnuplot()) {
    ASSERT_TRUE(fs::exists(d / "fig_zcom_compare.png")) << note;
    EXPECT_GT(fs::file_size(d / "fig_zcom_compare.png"), 1000u);
    EXPECT_NE(note.find("2 runs drawn"), std::string::npos) << note;
  }
  EXPECT_THROW(write_zcom_comparison(d / "missing", {run("a", 0.5, 1, 0)}), InputError);
}

TEST(ZcomCompare, ATimeSeriesOfOnePointIsNotDrawn) {
  // Prepare-only runs have one sample: the CSVs are written, the figure is not.
  const fs::path d = tmp("one_point");
  const std::string note = write_zcom_comparison(d, {run("a", 0.5, 1, 0, 1), run("b", 0.6, 1, 0, 1)});
  EXPECT_TRUE(fs::exists(d / "zcom_spread.csv"));
  EXPECT_FALSE(fs::exists(d / "fig_zcom_compare.png"));
  EXPECT_NE(note.find("fewer than 2"), std::string::npos) << note;
}

TEST(ZcomCompare, ReadsFinishedShakeDirectoriesAndRejectsOthers) {
  const fs::path a = fake_shake_dir("run_a", {0.40, 0.45, 0.52}, 3, 1);
  const ZcomRun r = read_zcom_run(a);
  EXPECT_EQ(r.label, "run_a");
  ASSERT_EQ(r.time.size(), 3u);
  EXPECT_DOUBLE_EQ(r.time[2], 5.0);
  EXPECT_DOUBLE_EQ(r.zcom_m[2], 0.52);
  EXPECT_EQ(r.m_upper, 3);
  EXPECT_EQ(r.l_upper, 1);
  EXPECT_EQ(r.m_total, 10);
  EXPECT_EQ(r.l_total, 1);
  EXPECT_EQ(read_zcom_run(a, "mine").label, "mine");
  // Missing directory, missing result.json, a CSV without the columns: InputError naming the option.
  try {
    read_zcom_run(tmp("x") / "nope");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--compare"), std::string::npos) << e.what();
  }
  const fs::path b = fake_shake_dir("run_b", {0.4}, 0, 0);
  fs::remove(b / "result.json");
  EXPECT_THROW(read_zcom_run(b), InputError);
  const fs::path c = tmp("run_c");
  std::ofstream(c / "metrics.csv") << "a,b\n1,2\n";
  std::ofstream(c / "result.json") << "{}";
  EXPECT_THROW(read_zcom_run(c), InputError);
}

TEST(RunGnuplot, AFailedScriptLeavesNoPng) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot not installed";
  const fs::path d = tmp("gp_fail");
  // pngcairo opens the output at "set output"; the plot of a missing file then fails, which
  // would leave a 0-byte PNG behind.
  std::ofstream(d / "bad.gp") << "set terminal pngcairo\nset output 'bad.png'\nplot 'no_such_file.csv' using 1:2\n";
  EXPECT_FALSE(run_gnuplot((d / "bad.gp").string()));
  EXPECT_FALSE(fs::exists(d / "bad.png"));
  std::ofstream(d / "good.gp") << "set terminal pngcairo\nset output 'good.png'\nplot x\n";
  EXPECT_TRUE(run_gnuplot((d / "good.gp").string()));
  EXPECT_GT(fs::file_size(d / "good.png"), 0u);
}
