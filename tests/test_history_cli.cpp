// rubblequake history on the command line: the documented JSON keys, reproducibility by seed
// and thread count, the files it writes, and bad input (exit 2, one line, nothing written).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support.h"
#include "rubblequake/core/schedule_hdf5.h"

namespace fs = std::filesystem;
using rq_test::run_rubblequake;

namespace {
// D_min = 0.05 m keeps the history small (about 4,000 impacts) and the test short.
const std::string kSmall = "history --d-min 0.05 --d-cut 0.1 --d-max 1.43 ";

bool one_line(const std::string& s) { return !s.empty() && s.find('\n') == s.size() - 1; }
}  // namespace

TEST(HistoryCli, JsonHasTheDocumentedKeysAndPoissonCounts) {
  const auto r = run_rubblequake(kSmall + "--seed 3 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"expected_impacts", "sampled_impacts", "d_min", "d_cut", "d_max", "gamma_eq", "energy_received", "d_I"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : {"gamma1", "gamma2", "gamma3"}) EXPECT_TRUE(j["gamma_eq"].contains(k)) << k;
  ASSERT_EQ(j["expected_impacts"].size(), 2u);
  EXPECT_DOUBLE_EQ(j["d_min"].get<double>(), 0.05);
  for (int b = 0; b < 2; ++b) {  // a Poisson draw within 5 sigma of its mean
    const double mu = j["expected_impacts"][b], n = j["sampled_impacts"][b];
    EXPECT_NEAR(n, mu, 5 * std::sqrt(mu));
  }
  // bin 2 (940.6 expected) with the paper's tab-2 populations: N_h independent of D_min
  EXPECT_NEAR(j["expected_impacts"][1].get<double>(), 940.6, 0.5);
  EXPECT_GT(j["d_I"].get<double>(), 100.0);
}

TEST(HistoryCli, SameSeedSameOutputWhateverTheThreads) {
  const auto a = run_rubblequake(kSmall + "--seed 5 --histories 3 --threads 1 --json");
  const auto b = run_rubblequake(kSmall + "--seed 5 --histories 3 --threads 2 --json");
  const auto c = run_rubblequake(kSmall + "--seed 6 --histories 3 --json");
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_NE(a.out, c.out);
}

TEST(HistoryCli, WritesScheduleAndImpactsFiles) {
  const fs::path dir = fs::temp_directory_path() / ("rq_hist_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string h5 = (dir / "s.h5").string(), csv = (dir / "impacts.csv").string();
  const auto r = run_rubblequake(kSmall + "--seed 2 --schedule li --duration lift-off --out " + h5 + " --impacts-csv " + csv + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const rubblequake::ShakingSchedule s = rubblequake::read_schedule(h5);
  EXPECT_EQ(s.kind, "li");
  EXPECT_EQ(static_cast<double>(s.events.size()), j["schedule_events"].get<double>());
  EXPECT_EQ(rubblequake::read_schedule((dir / "s.csv").string()).events.size(), s.events.size());
  for (const auto& e : s.events) EXPECT_EQ(e.bin, 2);
  EXPECT_EQ(s.attributes.at("duration_model"), "lift-off");
  std::ifstream in(csv);
  std::string line, header;
  long rows = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header.empty()) {
      header = line;
      continue;
    }
    ++rows;
  }
  for (const char* col : {"time_s", "site_x_m", "site_y_m", "site_z_m", "diameter_m", "bin", "distance_m", "gamma",
                          "amplitude_m", "duration_s", "integral_s"})
    EXPECT_NE(header.find(col), std::string::npos) << col;
  EXPECT_EQ(rows, j["sampled_impacts"][0].get<long>() + j["sampled_impacts"][1].get<long>());
  fs::remove_all(dir);
}

TEST(HistoryCli, BadInputExitsWith2OneLineAndWritesNothing) {
  const fs::path dir = fs::temp_directory_path() / ("rq_hist_bad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string out = (dir / "s.h5").string();
  struct Case {
    std::string args, names;
  };
  const Case cases[] = {
      {"history --d-min 0.2 --out " + out, "--d-cut"},
      {"history --d-cut 2 --out " + out, "--d-max"},
      {"history --lifetime 0 --out " + out, "--lifetime"},
      {"history --histories 0 --out " + out, "--histories"},
      {"history --patch 0,140,0 --out " + out, "--patch"},
      {"history --patch X7 --out " + out, "--patch"},
      {"history --duration forever --out " + out, "duration"},
      {"history --loading nosuchmodel --out " + out, "loading"},
      {"history --out " + (dir / "missing" / "s.h5").string(), "--out"},
      {"history --out " + (dir / "s.txt").string(), "--out"},
  };
  for (const auto& c : cases) {
    const auto r = run_rubblequake(c.args);
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.err;
    EXPECT_TRUE(one_line(r.err)) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  // an unknown entry in the History subsection of a parameter file
  const std::string prm = (dir / "bad.prm").string();
  std::ofstream(prm) << "subsection History\n  set No such entry = 3\nend\n";
  const auto r = run_rubblequake("history --parameters " + prm + " --out " + out);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST(HistoryCli, PrintParametersListsTheHistorySubsection) {
  const auto r = run_rubblequake("--print-parameters");
  ASSERT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("subsection History"), std::string::npos);
  EXPECT_NE(r.out.find("set Duration = transient"), std::string::npos);
  const auto h = run_rubblequake("history --help");
  EXPECT_EQ(h.status, 0);
  EXPECT_NE(h.out.find("--gamma-eq"), std::string::npos);
}

#include "synthetic_table.h"

TEST(HistoryCli, TransferTableLoadingAndATableOfAnotherPatch) {
  const fs::path dir = fs::temp_directory_path() / ("rq_hist_table_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string table = (dir / "x2.h5").string();
  rubblequake::diffusion::save_transfer_table(rq_test::synthetic_table({0, 147, 0}), table);
  const auto r = run_rubblequake(kSmall + "--duration eq-3.16 --loading table:" + table + " --compare cuboid --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["loading"].get<std::string>(), "table:" + table);
  // the table was made from the closed form: the median Gamma ratio is 1 to a few per cent
  EXPECT_NEAR(j["comparison"]["gamma_ratio_median"].get<double>(), 1.0, 0.05);
  const auto bad = run_rubblequake(kSmall + "--patch X3 --loading table:" + table + " --out " + (dir / "s.h5").string());
  EXPECT_EQ(bad.status, 2) << bad.err;
  EXPECT_TRUE(one_line(bad.err)) << bad.err;
  EXPECT_NE(bad.err.find("loading"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "s.h5"));
  fs::remove_all(dir);
}

// One gravity choice (subsection Gravity, or --gravity) for Gamma, A and D_min at the patch.
// Independent reference: the gravity stage's closed form gives |g_eff| = 6.1866e-5 m/s^2 at X1
// of the paper's Itokawa ellipsoid (535 x 294 x 209 m, 1900 kg/m^3, 12.132 h; docs/gravity.md,
// 5 digits), against the paper's constant 8.5e-5.  With the limits given, the same seed samples
// the same impacts, so every Gamma (and Gamma_1, their mean) scales by g_paper / g_local =
// 1.3739, and D_min (Gamma = 1 at X for an impact at the farthest point, Gamma ~ D^1.5 / g)
// by (g_local / g_paper)^(2/3).  Tolerance 1e-4 relative: the 5 digits of the reference.
TEST(HistoryCli, LocalGravityScalesGammaAndDminAtX1) {
  const std::string base = kSmall + "--patch X1 --seed 3 --json";
  const auto c = run_rubblequake(base);
  const auto l = run_rubblequake(base + " --gravity local");
  ASSERT_EQ(c.status, 0) << c.err;
  ASSERT_EQ(l.status, 0) << l.err;
  const auto jc = nlohmann::json::parse(c.out), jl = nlohmann::json::parse(l.out);
  const double g_paper = 8.5e-5, g_local = 6.1866e-5;
  EXPECT_EQ(jc["gravity"], "constant");
  EXPECT_EQ(jl["gravity"], "local");
  EXPECT_DOUBLE_EQ(jc["gravity_at_patch"].get<double>(), g_paper);
  EXPECT_NEAR(jl["gravity_at_patch"].get<double>() / g_local, 1.0, 1e-4);
  EXPECT_NEAR(jl["gamma_eq"]["gamma1"].get<double>() / jc["gamma_eq"]["gamma1"].get<double>(), g_paper / g_local,
              1e-4 * g_paper / g_local);
  EXPECT_NEAR(jl["limits_computed"]["d_min"].get<double>() / jc["limits_computed"]["d_min"].get<double>(),
              std::pow(g_local / g_paper, 2.0 / 3.0), 1e-4);
  EXPECT_EQ(jl["sampled_impacts"], jc["sampled_impacts"]);  // same impacts: only g changed

  // the same choice from a parameter file (subsection Gravity), and local:no-spin (|g| alone,
  // 6.7402e-5 at X1, docs/gravity.md)
  const fs::path prm = fs::temp_directory_path() / ("rq_hist_grav_" + std::to_string(::getpid()) + ".prm");
  std::ofstream(prm) << "subsection Gravity\n  set Model = local\nend\n";
  const auto f = run_rubblequake(base + " --parameters " + prm.string());
  ASSERT_EQ(f.status, 0) << f.err;
  EXPECT_EQ(nlohmann::json::parse(f.out)["gamma_eq"], jl["gamma_eq"]);
  std::ofstream(prm) << "subsection Gravity\n  set Model = local\n  set Include spin = false\nend\n";
  const auto ns = run_rubblequake(base + " --parameters " + prm.string());
  ASSERT_EQ(ns.status, 0) << ns.err;
  EXPECT_NEAR(nlohmann::json::parse(ns.out)["gravity_at_patch"].get<double>() / 6.7402e-5, 1.0, 1e-4);
  fs::remove(prm);

  // constant:VALUE: Gamma ~ 1/g exactly
  const auto k = run_rubblequake(base + " --gravity constant:1e-4");
  ASSERT_EQ(k.status, 0) << k.err;
  EXPECT_NEAR(nlohmann::json::parse(k.out)["gamma_eq"]["gamma1"].get<double>() / jc["gamma_eq"]["gamma1"].get<double>(),
              0.85, 1e-12);
  const auto bad = run_rubblequake(base + " --gravity uniform");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--gravity"), std::string::npos) << bad.err;
}

// The impact-by-impact events of an LI schedule carry their amplitude envelope
// sqrt(eps(t)/eps_p) (a few dozen log-spaced samples from the peak on), through the HDF5 file
// unchanged; under lift-off each ends at Gamma_min / Gamma_i (Gamma_min = 1; 1e-4, the lift-off
// bisection's precision).
TEST(HistoryCli, EventEnvelopesStartAtOneFallAndSurviveTheHdf5File) {
  const fs::path dir = fs::temp_directory_path() / ("rq_hist_env_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string h5 = (dir / "s.h5").string();
  const auto r = run_rubblequake(kSmall + "--seed 2 --schedule li --duration lift-off --out " + h5 + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const rubblequake::ShakingSchedule s = rubblequake::read_schedule(h5);
  ASSERT_FALSE(s.events.empty());
  long with_env = 0;
  for (const auto& ev : s.events) {
    if (ev.envelope.empty()) continue;
    ++with_env;
    EXPECT_EQ(ev.envelope.size(), 32u);
    EXPECT_NEAR(ev.envelope.front().second, 1.0, 1e-6);
    EXPECT_NEAR(ev.envelope.back().first, ev.duration, 1e-9 * ev.duration);
    EXPECT_NEAR(ev.envelope.back().second, 1.0 / ev.gamma, 1e-4);
    for (std::size_t k = 1; k < ev.envelope.size(); ++k) EXPECT_LE(ev.envelope[k].second, ev.envelope[k - 1].second + 1e-12);
    // the schedule's own interpolation: full amplitude at the start, Gamma_min / Gamma_i near the end
    EXPECT_NEAR(ev.envelope_at(0.0), 1.0, 1e-6);
    EXPECT_NEAR(ev.envelope_at(ev.duration * (1 - 1e-12)), 1.0 / ev.gamma, 1e-4);
  }
  // every LI event is one impact's; only those lifted off for less than their peak time (Gamma_i
  // a hair above Gamma_min) have none
  EXPECT_GT(with_env, static_cast<long>(s.events.size()) / 2);
  // HDF5 round trip: written again and read back, every envelope sample is the same double
  const std::string h5b = (dir / "t.h5").string();
  rubblequake::write_schedule_hdf5(s, h5b);
  const rubblequake::ShakingSchedule t = rubblequake::read_schedule(h5b);
  ASSERT_EQ(t.events.size(), s.events.size());
  for (std::size_t i = 0; i < s.events.size(); ++i) EXPECT_EQ(t.events[i].envelope, s.events[i].envelope) << i;
  fs::remove_all(dir);
}

// The report's figures: a history without an impact in its first 1000 years (seed 3 of the small
// history) has no fig:ehistory to draw; the script leaves that figure out and still draws the
// others (gnuplot stops a whole script at a plot without valid points), and summary.md lists only
// the figures drawn.
TEST(HistoryCli, ReportLeavesOutAFigureWithNothingToDrawAndDrawsTheRest) {
  const fs::path dir = fs::temp_directory_path() / ("rq_hist_report_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const auto r = run_rubblequake(kSmall + "--seed 3 --report " + dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream eh(dir / "ehistory.csv");
  long rows = 0;
  for (std::string line; std::getline(eh, line);)
    if (!line.empty() && line[0] != '#' && line.rfind("index,", 0) != 0) ++rows;
  ASSERT_EQ(rows, 0) << "seed 3 was chosen for an empty first millennium";
  std::ifstream gp_in(dir / "figures.gp");
  const std::string gp((std::istreambuf_iterator<char>(gp_in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(gp.find("fig_ehistory.png"), std::string::npos);
  EXPECT_NE(gp.find("fig_peakgamma.png"), std::string::npos);
  std::ifstream md_in(dir / "summary.md");
  const std::string md((std::istreambuf_iterator<char>(md_in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(md.find("fig_ehistory.png"), std::string::npos);
  if (md.find("fig_exptdist.png") != std::string::npos)  // gnuplot drew the figures
    for (const char* f : {"fig_exptdist.png", "fig_peakgamma.png", "fig_falloff.png", "fig_grancompetentB.png"})
      EXPECT_TRUE(fs::exists(dir / f)) << f;
  fs::remove_all(dir);
}
