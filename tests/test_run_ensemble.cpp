// `rubblequake run` on an ensemble (docs/pipeline.md, "Ensembles"): every member (history, bed)
// shakes its own bin, in its own member-NN/ directory, with a member table and the spread; under
// mpirun -np 2 the members run in two groups of one rank and give bit-identical results to one
// rank; a run killed after a member leaves its temporary directory, which the --resume removes
// (one line), and ends with the result of an uninterrupted run.  The bin is the ci preset with a
// bed of 150 fines and 2 M and 2 s of shaking (seconds per member).
#include <gtest/gtest.h>

#include "support.h"
#include <sys/wait.h>

#include <csignal>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "rubblequake/output/output.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
const fs::path& dir() {
  static const fs::path d = rq_test::fresh_dir("work");
  return d;
}
struct Result {
  int status;
  std::string out, err;
};
// prefix: "" or the MPI launcher with its options; env: "VAR=value " or "".
Result run(const std::string& prefix, const std::string& args, const std::string& env = "") {
  static int call = 0;
  const fs::path o = dir() / ("out" + std::to_string(call)), e = dir() / ("err" + std::to_string(call++));
  const std::string cmd = env + prefix + std::string(RQ_EXE) + " " + args + " >" + o.string() + " 2>" + e.string();
  const int raw = std::system(cmd.c_str());
  auto slurp = [](const fs::path& f) {
    std::ifstream in(f);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : WIFSIGNALED(raw) ? 128 + WTERMSIG(raw) : -1, slurp(o), slurp(e)};
}
std::string prm(const std::string& name, int histories, int beds) {
  const std::string f = (dir() / (name + ".prm")).string();
  std::ofstream(f) << "subsection History\n set Schedule = see\n set Histories = " << histories << "\nend\n"  // see support.h
                   << "subsection Run\n set Beds = " << beds << "\nend\n"
                   << "subsection Regolith bin\n subsection Bed\n  set Fines S count = 150\n  set Medium M count = 2\n"
                      "  set Large L count = 0\n  set Box x = 1.6\n  set Box y = 1.6\n  set Box height = 12\n end\n"
                      " subsection Shaking\n  set Budget time = 2\n end\nend\n";
  return f;
}
std::string args(const std::string& prm_file, const std::string& out, bool figures = false) {
  return std::string("run --preset ci --no-bed-cache") + (figures ? "" : " --no-figures") + " --json --parameters " + prm_file +
         " --out " + out;
}
json parse(const Result& r) {
  EXPECT_EQ(r.status, 0) << r.err;
  return r.status == 0 ? json::parse(r.out) : json::object();
}
int temporaries_of(const fs::path& target) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(target.parent_path()))
    n += e.path().filename().string().rfind(target.filename().string() + ".tmp-", 0) == 0;
  return n;
}
// As the project's other mpirun tests (tests/CMakeLists.txt): root allowed (CI containers), two
// ranks even where fewer cores are seen, one thread each.
const std::string kMpi = std::string("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
                                     "OMPI_MCA_rmaps_base_oversubscribe=1 OMP_NUM_THREADS=1 ") +
                         RQ_MPIEXEC + " " + RQ_MPIEXEC_NUMPROC_FLAG + " 2 ";
}  // namespace

TEST(RunEnsemble, TwoBedsGiveTheSameMembersOnOneAndTwoRanks) {
  const std::string f = prm("beds", 1, 2);
  const json one = parse(run("", args(f, (dir() / "np1").string())));
  const json two = parse(run(kMpi, args(f, (dir() / "np2").string())));
  ASSERT_TRUE(one.contains("members") && two.contains("members"));
  ASSERT_EQ(one["members"].size(), 2u);
  ASSERT_EQ(two["members"].size(), 2u);
  EXPECT_EQ(one["groups"], 1);
  EXPECT_EQ(two["groups"], 2);  // two groups of one rank: one member each
  for (int m = 0; m < 2; ++m) {
    const json &a = one["members"][m], &b = two["members"][m];
    EXPECT_EQ(a["bed_seed"].get<long>(), one["members"][0]["bed_seed"].get<long>() + m);  // Bed/Seed + bed index
    EXPECT_EQ(a["bed_seed"], b["bed_seed"]);
    EXPECT_EQ(a["boulders_in_upper_layer"], b["boulders_in_upper_layer"]) << m;
    EXPECT_EQ(a["grains"], b["grains"]) << m;
    // Each member runs serial LAMMPS (one rank per member) from the same seeds on either layout:
    // the same operations in the same order, so the floats agree bit for bit (tolerance 0).
    for (const char* k : {"bed_depth_m", "zcom_medium_initial", "zcom_medium_final", "energy_fraction_delivered", "steps"})
      EXPECT_EQ(a[k].get<double>(), b[k].get<double>()) << "member " << m << " " << k;
    for (const auto& d : {dir() / "np1", dir() / "np2"}) {
      const fs::path md = d / ("member-0" + std::to_string(m));
      EXPECT_TRUE(fs::exists(md / "metrics.csv")) << md;
      EXPECT_TRUE(fs::exists(md / "schedule.h5")) << md;
      EXPECT_TRUE(fs::exists(md / "final.dump")) << md;
    }
  }
  // the two beds are different beds (seeds 1 and 2): their depths differ
  EXPECT_NE(one["members"][0]["bed_depth_m"].get<double>(), one["members"][1]["bed_depth_m"].get<double>());
  // the spread is that of the two members: mean of z-COM(M) at the end
  const double z0 = one["members"][0]["zcom_medium_final"].get<double>(), z1 = one["members"][1]["zcom_medium_final"].get<double>();
  EXPECT_NEAR(one["spread"]["zcom_m_end"]["mean"].get<double>(), 0.5 * (z0 + z1), 1e-12);
  EXPECT_NEAR(one["spread"]["zcom_m_end"]["std"].get<double>(), std::abs(z0 - z1) / std::sqrt(2.0), 1e-12);
  std::ifstream table(dir() / "np2" / "members.csv");
  std::string line;
  int rows = 0;
  while (std::getline(table, line)) rows += !line.empty() && line[0] != '#' && line.rfind("member", 0) != 0;
  EXPECT_EQ(rows, 2);
  std::ifstream summary(dir() / "np2" / "summary.md");
  const std::string md((std::istreambuf_iterator<char>(summary)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("## Members"), std::string::npos);
  EXPECT_NE(md.find("| member-01 |"), std::string::npos);
  EXPECT_NE(md.find("## Spread across the 2 members"), std::string::npos);
}

// A member of a beds ensemble is the single run of its seeds (History/Seed, Bed/Seed + b): the
// examples' run-bed-K.prm files are the members of run-beds-ensemble.prm.  The single run takes
// the member's bed from the cache the ensemble filled (one entry per bed seed), and agrees with
// the member to the last digit.
TEST(RunEnsemble, AMemberIsTheSingleRunOfItsSeeds) {
  const fs::path cache = dir() / "member_cache";
  const std::string f = prm("member_beds", 1, 2);
  const std::string single = (dir() / "member_single.prm").string();
  {
    std::ifstream in(prm("member_one", 1, 1));
    std::ofstream o(single);
    o << in.rdbuf() << "subsection Regolith bin\n subsection Bed\n  set Seed = 12346\n end\nend\n";
  }
  auto go = [&](const std::string& p, const std::string& out) {
    return parse(run("", "run --preset ci --no-figures --json --cache " + cache.string() + " --parameters " + p + " --out " +
                             (dir() / out).string()));
  };
  const json ens = go(f, "member_ens");
  ASSERT_EQ(ens["members"].size(), 2u);
  const json& m = ens["members"][1];
  ASSERT_EQ(m["bed_seed"].get<long>(), 12346);
  const json one = go(single, "member_one_run");
  EXPECT_NE(one["bed_cache"].get<std::string>().find("reused from the cache"), std::string::npos) << one["bed_cache"];
  EXPECT_EQ(one["boulders_in_upper_layer"], m["boulders_in_upper_layer"]);
  for (const char* k : {"bed_depth_m", "zcom_medium_initial", "zcom_medium_final", "energy_fraction_delivered", "steps"})
    EXPECT_EQ(one[k].get<double>(), m[k].get<double>()) << k;
}

TEST(RunEnsemble, KilledAfterAMemberLeavesATemporaryThatResumeRemovesAndEndsAlike) {
  const std::string f = prm("histories", 2, 1);
  const fs::path ref = dir() / "hist_ref", out = dir() / "hist_killed";
  const json whole = parse(run("", args(f, ref.string(), true)));
  ASSERT_EQ(whole["members"].size(), 2u);
  // the members' z-COM comparison (output/zcom_compare.h; its CSVs also without gnuplot): the
  // "mean" row is the mean of the two members' final z-COM(M)/depth
  {
    std::ifstream in(ref / "zcom_spread.csv");
    ASSERT_TRUE(in.good());
    std::string line, mean_row;
    while (std::getline(in, line))
      if (line.rfind("mean,", 0) == 0) mean_row = line;
    ASSERT_FALSE(mean_row.empty());
    const double z = std::stod(mean_row.substr(5, mean_row.find(',', 5) - 5));
    const double expected = 0.5 * (whole["members"][0]["zcom_medium_final"].get<double>() +
                                   whole["members"][1]["zcom_medium_final"].get<double>());
    EXPECT_NEAR(z, expected, 1e-10);  // the CSV prints 12 significant digits
  }
  // two histories: two different schedules
  EXPECT_NE(whole["members"][0]["history_seed"], whole["members"][1]["history_seed"]);
  EXPECT_NE(whole["members"][0]["impacts_per_bin"], whole["members"][1]["impacts_per_bin"]);

  // The test hook kills the process after member 0: no DIR, its temporary left behind, member 0
  // kept in DIR.partial.
  const Result killed = run("", args(f, out.string()) + " --kill-after member");
  EXPECT_EQ(killed.status, 128 + SIGKILL) << killed.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(temporaries_of(out), 1);
  EXPECT_TRUE(fs::exists(dir() / "hist_killed.partial" / "member-00" / "member.json"));

  const Result resumed = run("", args(f, out.string()) + " --resume");
  const json r = parse(resumed);
  // one line names the stale temporary it removed; none is left
  EXPECT_NE(resumed.err.find("rubblequake: removed 1 stale temporary directory of"), std::string::npos) << resumed.err;
  EXPECT_EQ(temporaries_of(out), 0);
  EXPECT_FALSE(fs::exists(dir() / "hist_killed.partial"));
  EXPECT_NE(r["resumed"].dump().find("1 finished member"), std::string::npos) << r["resumed"];
  for (int m = 0; m < 2; ++m) {
    const json &a = whole["members"][m], &b = r["members"][m];
    EXPECT_EQ(a["boulders_in_upper_layer"], b["boulders_in_upper_layer"]);
    // the same serial LAMMPS from the same bed restart and schedule: exactly equal
    for (const char* k : {"zcom_medium_initial", "zcom_medium_final", "energy_fraction_delivered", "steps", "schedule_events"})
      EXPECT_EQ(a[k].get<double>(), b[k].get<double>()) << "member " << m << " " << k;
  }
}

TEST(RunDirectory, StaleTemporariesOfDeadProcessesGoThoseOfLiveOnesStay) {
  const fs::path target = dir() / "rd_target";
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ::waitpid(child, nullptr, 0);  // its pid now names no process
  const fs::path dead = dir() / ("rd_target.tmp-" + std::to_string(child) + "-42");
  const fs::path live = dir() / ("rd_target.tmp-" + std::to_string(::getppid()) + "-7");  // our parent runs
  const fs::path other = dir() / ("rd_target_other.tmp-" + std::to_string(child) + "-1");  // another target
  const fs::path old = dir() / ("rd_target.old-" + std::to_string(child) + "-3");  // kept: no rd_target yet
  for (const auto& d : {dead, live, other, old}) fs::create_directories(d / "sub");
  const auto removed = rubblequake::output::remove_stale_temporaries(target.string());
  ASSERT_EQ(removed.size(), 1u);
  EXPECT_EQ(removed[0], dead.filename().string());
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
  EXPECT_TRUE(fs::exists(old));
}
