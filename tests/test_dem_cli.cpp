// `rubblequake shake` end to end: the JSON keys of the issue, bad input as one line + exit 2
// with no output directory, run failures (lost grains, a LAMMPS error) as one line + exit 1
// with the checkpoints kept, and a run killed (SIGKILL) and resumed with --resume that ends in
// the same state as an uninterrupted one.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "support.h"

namespace fs = std::filesystem;
using rq_test::run_rubblequake;

namespace {
const fs::path& dir() {
  static fs::path d;
  if (d.empty()) d = rq_test::fresh_dir("work");
  return d;
}
std::string file(const std::string& name) { return (dir() / name).string(); }

// A bed of 150 fines and 2 M in 1.6 m x 1.6 m (seconds to prepare), a hand-written schedule
// (docs/schedule-format.md) of two short events at f = 0.2 Hz.
std::string small_prm() {
  const std::string f = file("small.prm");
  std::ofstream(f) << "subsection Regolith bin\n subsection Bed\n  set Fines S count = 150\n  set Medium M count = 2\n"
                      "  set Large L count = 0\n  set Box x = 1.6\n  set Box y = 1.6\n  set Box height = 12\n end\n"
                      " subsection Shaking\n  set Checkpoint interval = 2\n  set Budget time = 0\n end\nend\n";
  return f;
}
std::string schedule() {
  const std::string f = file("two.csv");
  std::ofstream(f) << "# rubblequake shaking schedule, format 1 (docs/schedule-format.md)\n# kind = manual\n"
                      "# gravity_m_per_s2 = 8.5e-05\n"
                      "start_s,duration_s,frequency_hz,amplitude_m,gamma,bin,impact_index,energy_J_per_kg,background\n"
                      "0,5,0.2,0.002,37.16,2,0,1.0,0\n1000,5,0.2,0.004,74.31,2,1,4.0,0\n";
  return f;
}
// The shared prepared bed.
const std::string& bed() {
  static std::string b;
  if (b.empty()) {
    b = file("bed");
    const auto r = run_rubblequake("shake --preset ci --parameters " + small_prm() + " --prepare-only --out " +
                                   file("prep") + " --save-bed " + b);
    EXPECT_EQ(r.status, 0) << r.err;
  }
  return b;
}
int count_lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }
std::string slurp(const std::string& f) {
  std::ifstream in(f);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
}  // namespace

TEST(DemCli, JsonCarriesTheIssuesKeys) {
  const auto r = run_rubblequake("shake --preset ci --parameters " + small_prm() + " --bed " + bed() +
                                 " --schedule " + schedule() + " --out " + file("run1") + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("boulders_total").at("M"), 2);
  EXPECT_EQ(j.at("boulders_total").at("L"), 0);
  EXPECT_LE(j.at("boulders_in_upper_layer").at("M").get<int>(), 2);
  EXPECT_GE(j.at("zcom_medium_normalized").size(), 3u);
  EXPECT_NEAR(j.at("energy_fraction_delivered").get<double>(), 1.0, 1e-3);  // both events played in full
  EXPECT_EQ(j.at("stop_reason"), "schedule complete");
  for (const char* f : {"metrics.csv", "metrics.h5", "final.dump", "in.lammps", "summary.md", "bed/bed.restart"})
    EXPECT_TRUE(fs::exists(fs::path(file("run1")) / f)) << f;
  EXPECT_FALSE(fs::exists(file("run1") + ".partial"));  // checkpoints removed when complete
  // One log line per event.
  int events = 0;
  std::istringstream in(r.err);
  for (std::string l; std::getline(in, l);) events += l.rfind("rubblequake: event ", 0) == 0;
  EXPECT_EQ(events, 2);
}

TEST(DemCli, BadInputIsOneLineExitTwoAndNoOutput) {
  const std::string out = file("bad");
  const std::string bad_csv = file("bad.csv");
  std::ofstream(bad_csv) << "start_s,duration_s,frequency_hz,amplitude_m,gamma,bin,impact_index,energy_J_per_kg,background\n";
  const std::string foreign = file("foreign");
  fs::create_directories(foreign);
  fs::copy_file(fs::path(bed()) / "bed.json", fs::path(foreign) / "bed.json", fs::copy_options::overwrite_existing);
  std::ofstream(fs::path(foreign) / "bed.restart") << "not a restart";
  for (const std::string& args :
       {std::string("shake --preset huge --out ") + out, "shake --preset ci --schedule " + bad_csv + " --out " + out,
        "shake --preset ci --schedule " + file("none.csv") + " --out " + out,
        "shake --preset ci --bed " + file("nobed") + " --out " + out,
        "shake --preset ci --parameters " + small_prm() + " --bed " + foreign + " --out " + out,
        "shake --preset ci --resume " + file("nothing") + " --out " + out, "shake --preset ci --budget-time -1 --out " + out,
        std::string("shake --preset ci")}) {
    const auto r = run_rubblequake(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("rubblequake: error: ", 0), 0u) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(DemCli, LostGrainsAreARunErrorAndLeaveTheCheckpointsToResume) {
  // A 0.2 s time step (the contact time of two fines is ~0.05 s): grains pass through each
  // other and the wall and are lost.
  const std::string prm = file("lost.prm");
  std::ofstream(prm) << slurp(small_prm()).substr(0, slurp(small_prm()).rfind("end")) << " subsection Shaking\n"
                     << "  set Timestep = 0.2\n end\nend\n";
  const auto r = run_rubblequake("shake --preset ci --parameters " + prm + " --bed " + bed() + " --schedule " +
                                 schedule() + " --out " + file("lost"));
  EXPECT_EQ(r.status, 1) << r.err;
  const auto at = r.err.rfind("rubblequake: error");
  ASSERT_NE(at, std::string::npos) << r.err;
  const std::string last = r.err.substr(at);
  EXPECT_NE(last.find("lost"), std::string::npos) << r.err;
  EXPECT_EQ(count_lines(last), 1);
  EXPECT_FALSE(fs::exists(file("lost")));
  EXPECT_TRUE(fs::exists(file("lost") + ".partial/bed/bed.json"));
}

TEST(DemCli, LammpsErrorBecomesOneLine) {
  // A restart with LAMMPS's magic string but nothing valid after it passes rubblequake's check
  // and fails inside LAMMPS: one line naming LAMMPS, exit 1, no output directory.
  const std::string b = file("corrupt");
  fs::create_directories(b);
  fs::copy_file(fs::path(bed()) / "bed.json", fs::path(b) / "bed.json", fs::copy_options::overwrite_existing);
  // The magic string with its NUL (as LAMMPS writes it), then garbage where the version should be.
  std::ofstream(fs::path(b) / "bed.restart", std::ios::binary) << std::string("LammpS RestartT", 16)
                                                                << std::string(64, '\x7f');
  const auto r = run_rubblequake("shake --preset ci --parameters " + small_prm() + " --bed " + b + " --out " +
                                 file("corrupt_out"));
  EXPECT_EQ(r.status, 1) << r.err;
  const std::string last = r.err.substr(r.err.rfind("rubblequake: error"));
  EXPECT_NE(last.find("LAMMPS"), std::string::npos) << r.err;
  EXPECT_EQ(count_lines(last), 1) << r.err;
  EXPECT_FALSE(fs::exists(file("corrupt_out")));
}

TEST(DemCli, KilledRunResumedEndsAsTheUninterruptedOne) {
  const std::string common = "shake --preset ci --parameters " + small_prm() + " --bed " + bed() + " --schedule " +
                             schedule() + " --json --out ";
  const auto a = run_rubblequake(common + file("whole"));
  ASSERT_EQ(a.status, 0) << a.err;
  // Start the same run in the background and SIGKILL it once a checkpoint exists.
  const std::string out = file("killed");
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string cmd = std::string(RQ_EXE) + " " + common + out + " >/dev/null 2>&1";
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const fs::path state = fs::path(out + ".partial") / "current" / "state.json";
  bool seen = false;
  for (int i = 0; i < 600 && !seen; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    seen = fs::exists(state);
  }
  // Let it run on past the checkpoint for a moment, then kill it.
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  kill(pid, SIGKILL);
  int st = 0;
  waitpid(pid, &st, 0);
  ASSERT_TRUE(seen) << "no checkpoint appeared";
  if (WIFEXITED(st) && WEXITSTATUS(st) == 0) GTEST_SKIP() << "the run finished before it could be killed";
  EXPECT_FALSE(fs::exists(out));
  const auto b = run_rubblequake("shake --preset ci --parameters " + small_prm() + " --bed " + bed() + " --schedule " +
                                 schedule() + " --json --out " + out + " --resume " + out + ".partial");
  ASSERT_EQ(b.status, 0) << b.err;
  // The metrics time series of both runs are identical (same restart, same operations).
  EXPECT_EQ(slurp(file("whole") + "/metrics.csv"), slurp(out + "/metrics.csv"));
  const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  EXPECT_EQ(ja.at("zcom_medium_normalized"), jb.at("zcom_medium_normalized"));
  EXPECT_EQ(ja.at("boulders_in_upper_layer"), jb.at("boulders_in_upper_layer"));
  EXPECT_EQ(slurp(file("whole") + "/final.dump").substr(200), slurp(out + "/final.dump").substr(200));
}

TEST(DemCli, TwoRanksUnderMpirunMatchSerial) {
  // The same run on 2 ranks (x split, processors * * 1): the same metrics; the domain
  // decomposition changes the order of force sums, so equality is to 1e-6 of the depth.
  const std::string args = "shake --preset ci --parameters " + small_prm() + " --bed " + bed() + " --schedule " +
                           schedule() + " --json --out ";
  const auto a = run_rubblequake(args + file("serial2"));
  ASSERT_EQ(a.status, 0) << a.err;
  const std::string o = file("mpi2.out");
  const std::string cmd = std::string("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1 ") +
                          RQ_MPIEXEC + " --oversubscribe -np 2 " + RQ_EXE + " " + args + file("mpi2") + " >" + o +
                          " 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(slurp(o));
  EXPECT_EQ(jb.at("ranks"), 2);
  const auto za = ja.at("zcom_medium_normalized"), zb = jb.at("zcom_medium_normalized");
  ASSERT_EQ(za.size(), zb.size());
  for (size_t i = 0; i < za.size(); ++i) EXPECT_NEAR(za[i].get<double>(), zb[i].get<double>(), 1e-6);
  EXPECT_EQ(ja.at("boulders_in_upper_layer"), jb.at("boulders_in_upper_layer"));
}

// The bin's g_A follows the same gravity choice as the history stage: under `local` at X1 it is
// the built-in ellipsoid's effective gravity there, 6.1866e-5 m/s^2 (the gravity stage's closed
// form with the 12.132 h spin; docs/gravity.md), not the paper's 8.5e-5.  Both the preparation's
// final g and the shaking g change; --patch without --gravity is an error.
TEST(DemCli, GravityChoiceSetsTheBinsGA) {
  auto value_of = [](const std::string& listing, const std::string& section, const std::string& key) {
    const auto s = listing.find("subsection " + section);
    const auto k = listing.find("set " + key, s);
    const auto eq = listing.find('=', k);
    return std::stod(listing.substr(eq + 1, listing.find('\n', eq) - eq - 1));
  };
  const auto constant = run_rubblequake("shake --preset ci --print-parameters");
  const auto local = run_rubblequake("shake --preset ci --gravity local --patch X1 --print-parameters");
  ASSERT_EQ(constant.status, 0) << constant.err;
  ASSERT_EQ(local.status, 0) << local.err;
  EXPECT_NEAR(value_of(constant.out, "Shaking", "Gravity"), 8.5e-5, 1e-12);
  // 5 significant digits of the gravity stage's value; the print keeps at least 6.
  EXPECT_NEAR(value_of(local.out, "Shaking", "Gravity"), 6.1866e-5, 1e-9);
  EXPECT_NEAR(value_of(local.out, "Preparation", "Final gravity"), 6.1866e-5, 1e-9);
  const auto bad = run_rubblequake("shake --preset ci --patch X1 --print-parameters");
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(count_lines(bad.err), 1) << bad.err;
}

TEST(DemCli, PrepareOnlyDrawsNoTimeSeriesAndNoEmptyFigure) {
  // A prepare-only run has one sample of z-COM: no fig_zcom.png (and no script for it), summary.md
  // says why, and no PNG in the directory is empty (a failed gnuplot leaves none).
  bed();
  const fs::path prep = file("prep");
  ASSERT_TRUE(fs::exists(prep / "summary.md"));
  EXPECT_FALSE(fs::exists(prep / "fig_zcom.png"));
  EXPECT_FALSE(fs::exists(prep / "fig_zcom.gp"));
  EXPECT_NE(slurp((prep / "summary.md").string()).find("fig_zcom.png not drawn"), std::string::npos);
  for (const auto& e : fs::directory_iterator(prep)) {
    if (e.path().extension() == ".png") {
      EXPECT_GT(fs::file_size(e.path()), 0u) << e.path();
    }
  }
}

TEST(DemCli, CompareOverlaysFinishedRunsAndRejectsBadDirectories) {
  const std::string run = file("cmp_run");
  if (!fs::exists(run)) {
    const auto r = run_rubblequake("shake --preset ci --parameters " + small_prm() + " --bed " + bed() + " --schedule " +
                                   schedule() + " --out " + run);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  // Bad input: a missing directory, no directory, a directory that is not a shake output, and the
  // output being one of the runs -- one line, exit 2, nothing written (the run left intact).
  const std::string out = file("cmp");
  const std::string not_a_run = file("not_a_run");
  fs::create_directories(not_a_run);
  for (const std::string& args : {"shake --compare " + file("nope") + " --out " + out, "shake --compare --out " + out,
                                  "shake --compare " + run + " " + not_a_run + " --out " + out,
                                  "shake --compare " + run + " --out " + run}) {
    const auto r = run_rubblequake(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
  ASSERT_TRUE(fs::exists(fs::path(run) / "metrics.csv"));
  // Two runs: the shaken one and the prepare-only one (one sample, not drawn but counted).
  const auto r = run_rubblequake("shake --compare " + run + " " + file("prep") + " --out " + out + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("runs"), 2);
  for (const char* f : {"zcom_runs.csv", "zcom_spread.csv", "summary.md", "result.json"})
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  // The mean of the two final z-COM values is their average (the spread file agrees with each run).
  const auto ja = nlohmann::json::parse(slurp(run + "/result.json"));
  const auto jb = nlohmann::json::parse(slurp(file("prep") + "/result.json"));
  const double za = ja.at("zcom_medium_normalized").back(), zb = jb.at("zcom_medium_normalized").back();
  EXPECT_NEAR(j.at("zcom_medium_final_mean").get<double>(), 0.5 * (za + zb), 1e-9);
  EXPECT_NEAR(j.at("zcom_medium_final_sd").get<double>(), std::abs(za - zb) / std::sqrt(2.0), 1e-9);
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    EXPECT_GT(fs::file_size(fs::path(out) / "fig_zcom_compare.png"), 1000u);
  }
}

// A schedule the bin will refuse (an amplitude beyond the box) is refused before the bed is
// prepared: one line, exit 2, neither OUT nor OUT.partial, and no time spent preparing (this used
// to prepare the bed first and leave OUT.partial behind).
TEST(DemCli, UnplayableScheduleIsRefusedBeforeTheBedIsPrepared) {
  const std::string f = file("too-big.csv");
  std::ofstream(f) << "# kind = manual\n"
                      "start_s,duration_s,frequency_hz,amplitude_m,gamma,bin,impact_index,energy_J_per_kg,background\n"
                      "0,5,0.2,10.0,1.9e5,2,0,1.0,0\n";
  const std::string out = file("too-big-out");
  const auto r = run_rubblequake("shake --preset ci --parameters " + small_prm() + " --schedule " + f + " --out " + out);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("schedule"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("box bottom"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".partial"));
  EXPECT_EQ(r.out.find("prepare"), std::string::npos) << r.out;  // no bed was prepared
  EXPECT_EQ(r.err.find("prepare"), std::string::npos) << r.err;
}
