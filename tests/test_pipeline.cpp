// `rubblequake run`, the whole pipeline end to end on a small bin (the ci preset with a bed of
// 150 fines and 2 M, seconds): the JSON and summary.md carry the documented keys, the same seed
// gives identical counts, bad input is one line + exit 2 with no run directory, and a run killed
// after a stage (the test hook --kill-after kills the process there, as the machine would)
// continues with --resume to exactly the result of an uninterrupted run.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>
#include <nlohmann/json.hpp>

#include "support.h"
#include "rubblequake/core/hdf5_file.h"

namespace fs = std::filesystem;
using nlohmann::json;
using rq_test::run_rubblequake;

namespace {
const fs::path& dir() {
  static fs::path d;
  if (d.empty()) {
    d = fs::temp_directory_path() / ("rq_pipeline_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
  }
  return d;
}
std::string small_prm() { return rq_test::small_run_prm(dir()); }
int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}
json run_json(const std::string& out, const std::string& extra = "") {
  // --no-bed-cache: every run prepares its own bed, so that equal results show reproducibility
  const auto r = run_rubblequake("run --preset ci --no-figures --no-bed-cache --parameters " + small_prm() + " --out " + out +
                                 " --json " + extra);
  EXPECT_EQ(r.status, 0) << r.err;
  return r.status == 0 ? json::parse(r.out) : json::object();
}
// The numbers that must agree between two runs of the same parameters and seed.
void expect_same_outcome(const json& a, const json& b) {
  for (const char* k : {"impacts_per_bin", "boulders_in_upper_layer", "boulders_total", "grains"}) EXPECT_EQ(a[k], b[k]) << k;
  // serial LAMMPS from the same restart file is deterministic: the floats agree exactly
  for (const char* k : {"frequency_hz", "d_min_m", "d_max_m", "bed_depth_m", "zcom_medium_initial", "zcom_medium_final",
                        "energy_fraction_delivered", "steps"})
    EXPECT_EQ(a[k].get<double>(), b[k].get<double>()) << k;
  EXPECT_EQ(a["gamma_eq"]["value"].get<double>(), b["gamma_eq"]["value"].get<double>());
}
const json& reference() {
  static json j = run_json((dir() / "ref").string());
  return j;
}
}  // namespace

TEST(Pipeline, ChainRunsAndReportsTheDocumentedKeys) {
  const json& j = reference();
  for (const char* k : {"output", "preset", "frequency_hz", "frequency_choice", "loading", "patch", "d_min_m", "d_cut_m",
                        "d_max_m", "impacts_per_bin", "gamma_eq", "schedule_kind", "schedule_events", "grains",
                        "bed_depth_m", "boulders_in_upper_layer", "boulders_total", "zcom_medium_initial",
                        "zcom_medium_final", "energy_fraction_delivered", "stop_reason", "stage_wall_s", "wall_seconds"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["preset"], "ci");
  // the built-in default is the paper's f = 0.0197 Hz (Frequency choice = paper)
  EXPECT_DOUBLE_EQ(j["frequency_hz"].get<double>(), 0.0197);
  // the small bed: 150 fines and 2 M (no L), as the parameter file says
  EXPECT_EQ(j["grains"]["S"], 150);
  EXPECT_EQ(j["grains"]["M"], 2);
  EXPECT_EQ(j["boulders_total"]["M"], 2);
  // the history of the default (Itokawa, limits as given 0.015-0.1-1.43 m) has tens of thousands
  // of bin-1 impacts (expected 60,326, docs/history.md) and about 940 of bin 2
  EXPECT_GT(j["impacts_per_bin"][0].get<double>(), 5e4);
  EXPECT_GT(j["impacts_per_bin"][1].get<double>(), 800);
  EXPECT_GT(j["gamma_eq"]["value"].get<double>(), 0.0);
  EXPECT_GE(j["boulders_in_upper_layer"]["M"].get<int>(), 0);
  EXPECT_LE(j["boulders_in_upper_layer"]["M"].get<int>(), 2);
  for (const char* s : {"frequency", "loading", "history", "bed", "shake", "outputs"})
    EXPECT_TRUE(j["stage_wall_s"].contains(s)) << s;
  const fs::path out = dir() / "ref";
  for (const char* f : {"summary.md", "result.json", "run.h5", "schedule.h5", "schedule.csv", "metrics.csv", "metrics.h5",
                        "initial.dump", "final.dump", "in.lammps", "parameters.prm"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(dir() / "ref.partial"));  // removed once the run is complete
  {  // run.h5 and metrics.h5 as docs/schedule-format.md lays them out: units as attributes
    const rubblequake::Hdf5Reader h5((out / "run.h5").string());
    EXPECT_DOUBLE_EQ(h5.scalar("/frequency"), 0.0197);
    EXPECT_EQ(h5.attribute_string("/frequency", "units"), "Hz");
    EXPECT_DOUBLE_EQ(h5.attribute_double("/parameters/Body", "Bulk density"), 1900.0);  // a number, not text
    EXPECT_EQ(h5.attribute_string("/parameters/Body", "Bulk density units"), "kg/m^3");
    EXPECT_EQ(h5.attribute_string("/parameters/Body", "Axes units"), "m");
    EXPECT_EQ(h5.attribute_string("/parameters/History", "Patch"), "X2");
    EXPECT_EQ(h5.attribute_string("/parameters/History", "Lifetime units"), "yr");
    EXPECT_NE(h5.attribute_string("/", "parameters.prm").find("subsection Body"), std::string::npos);
    std::vector<std::size_t> dims;
    EXPECT_EQ(h5.dataset("/stage_wall", dims).size(), 6u);
    const rubblequake::Hdf5Reader m((out / "metrics.h5").string());
    EXPECT_GT(m.scalar("/energy_total"), 0.0);
    EXPECT_EQ(m.attribute_string("/energy_total", "units"), "J/kg");
    EXPECT_FALSE(m.has("/energy_total_J_per_kg"));
  }
  std::ifstream in(out / "summary.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* s : {"## Inputs", "## Stages", "## Outcome", "Gamma_eq", "D_min", "upper layer", "z-COM", "wall time"})
    EXPECT_NE(md.find(s), std::string::npos) << s;
  // It opens with one sentence: where the run stopped, and why nothing (or something) moved.
  const std::string first = md.substr(md.find("\n\n") + 2, md.find("\n", md.find("\n\n") + 2) - md.find("\n\n") - 2);
  EXPECT_EQ(first.rfind("The ", 0), 0u) << first;
  EXPECT_NE(first.find("Gamma"), std::string::npos) << first;
  EXPECT_NE(first.find("schedule"), std::string::npos) << first;
  // parameters.prm as used runs again to the same result
  const auto again = run_rubblequake("run --preset ci --no-figures --parameters " + (out / "parameters.prm").string() +
                                     " --out " + (dir() / "again").string() + " --json");
  ASSERT_EQ(again.status, 0) << again.err;
  expect_same_outcome(j, json::parse(again.out));
}

TEST(Pipeline, SameSeedGivesIdenticalCounts) {
  expect_same_outcome(reference(), run_json((dir() / "same").string()));
}

TEST(Pipeline, BadInputIsOneLineExitTwoAndNoDirectory) {
  const fs::path out = dir() / "bad";
  const std::string bad = (dir() / "bad.prm").string();
  std::ofstream(bad) << "subsection Regolith bin\n subsection Bed\n  set Fines S count = -5\n end\nend\n";
  const std::string unknown = (dir() / "unknown.prm").string();
  std::ofstream(unknown) << "subsection History\n  set No such entry = 1\nend\n";
  for (const std::string& args : {"--parameters " + bad, "--parameters " + unknown, std::string("--preset huge"),
                                  "--parameters " + (dir() / "missing.prm").string(), std::string("--resume")}) {
    const auto r = run_rubblequake("run " + args + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find("rubblequake: error:"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
    EXPECT_FALSE(fs::exists(out.string() + ".partial")) << args;
  }
}

// Killed after the history stage, and after the bed: --resume ends with the same result as the
// uninterrupted reference, and says which stages it took from DIR.partial.
TEST(Pipeline, ResumeAfterAStageEndsWithTheSameResult) {
  for (const std::string stage : {"history", "bed"}) {
    const fs::path out = dir() / ("resume_" + stage);
    const auto killed = run_rubblequake("run --preset ci --no-figures --no-bed-cache --parameters " + small_prm() + " --out " +
                                        out.string() + " --kill-after " + stage);
    EXPECT_EQ(killed.status, 128 + SIGKILL) << killed.err;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_TRUE(fs::exists(out.string() + ".partial/schedule.h5"));
    // a resume with other parameters is refused (exit 2) and keeps the partial run
    const auto other = run_rubblequake("run --preset laptop --no-bed-cache --parameters " + small_prm() + " --out " +
                                       out.string() + " --resume --no-figures");
    EXPECT_EQ(other.status, 2) << other.err;
    const json j = run_json(out.string(), "--resume");
    expect_same_outcome(reference(), j);
    bool took_history = false;
    for (const auto& s : j["resumed"]) took_history |= s == "history";
    EXPECT_TRUE(took_history) << j["resumed"];
    EXPECT_FALSE(fs::exists(out.string() + ".partial"));
  }
}

// History/Loading = fem-table:MESH: the first run computes the transfer table of the mesh and
// caches it under the hash of its inputs; the second run with the same inputs reuses the file (no
// solve); another quality factor is another key.  A small ellipsoid body (100 x 60 x 40 m,
// h = 6.5 m, as test_transfer_cli) keeps the solve to seconds.  This test checks the cache only,
// from the loading stage's log line, whatever the later stages decide (the tables of solvers
// before one-sample-per-output-time ended with a duplicated final time and were refused by the
// plateau check, docs/pipeline.md).
TEST(Pipeline, TransferTableIsCachedByItsInputs) {
  const fs::path mesh = dir() / "small.msh", cache = dir() / "cache";
  ASSERT_EQ(run_rubblequake("mesh --shape ellipsoid --axes 100,60,40 --size 10 --out " + mesh.string()).status, 0);
  auto prm = [&](double q) {
    const std::string f = (dir() / ("fem" + std::to_string(static_cast<int>(q)) + ".prm")).string();
    std::ofstream(f) << "subsection Body\n  set Axes = 100, 60, 40\nend\n"
                        "subsection Seismic properties\n  set Diffusivity = 500\n  set Quality factor = " << q << "\nend\n"
                        "subsection Source\n  set Width = 8\nend\n"
                        "subsection History\n  set Loading = fem-table:" << mesh.string() << "\n  set Collision radius = 30\nend\n"
                     << "subsection Regolith bin\n subsection Bed\n  set Fines S count = 150\n  set Medium M count = 2\n"
                        "  set Large L count = 0\n  set Box x = 1.6\n  set Box y = 1.6\n  set Box height = 12\n end\n"
                        " subsection Shaking\n  set Budget time = 1\n end\nend\n";
    return f;
  };
  auto go = [&](const std::string& p, const std::string& out) {
    return run_rubblequake("run --preset ci --no-figures --no-bed-cache --parameters " + p + " --cache " + cache.string() + " --out " +
                           (dir() / out).string());
  };
  auto tables = [&] {
    int n = 0;
    for (const auto& e : fs::directory_iterator(cache)) n += e.path().extension() == ".h5";
    return n;
  };
  const auto a = go(prm(50), "fem_a");
  EXPECT_NE(a.err.find("transfer table computed and cached"), std::string::npos) << a.err;
  EXPECT_EQ(tables(), 1);
  const auto b = go(prm(50), "fem_b");
  EXPECT_NE(b.err.find("transfer table reused from the cache"), std::string::npos) << b.err;
  EXPECT_EQ(tables(), 1);
  const auto c = go(prm(60), "fem_c");
  EXPECT_NE(c.err.find("transfer table computed and cached"), std::string::npos) << c.err;
  EXPECT_EQ(tables(), 2);
  // whatever the stage after it decides, a refused run leaves no run directory behind
  for (const char* d : {"fem_a", "fem_b", "fem_c"})
    if (fs::exists(dir() / d)) {
      EXPECT_TRUE(fs::exists(dir() / d / "summary.md")) << d;
    }
}

// History/Loading = fem-table:ellipsoid[:H]: the run meshes the built-in ellipsoid of Body/Axes
// itself (size H, H/8 within 3 sigma of the patch), solves on its curved (P2) boundary and caches
// mesh and table by their inputs; the second run reuses both.  The curved boundary shows in the
// loading model's volume: within 1e-3 of pi/6 ABC (O(h^3); measured 0.99963), where the faceted
// mesh of the same size falls short by O(h^2) (0.951 for this mesh).  A bad size and a zero source width are one-line
// input errors (exit 2) naming the parameter.
TEST(Pipeline, BuiltInEllipsoidTableIsMeshedSolvedAndCached) {
  const fs::path cache = dir() / "cache_builtin";
  auto prm = [&](const std::string& loading, double width) {
    const std::string f = (dir() / ("builtin" + std::to_string(static_cast<int>(width)) + ".prm")).string();
    std::ofstream(f) << "subsection Body\n  set Axes = 100, 60, 40\nend\n"
                        "subsection Seismic properties\n  set Diffusivity = 500\nend\n"
                        "subsection Source\n  set Width = " << width << "\nend\n"
                        "subsection History\n  set Loading = " << loading << "\n  set Collision radius = 30\nend\n"
                     << "subsection Regolith bin\n subsection Bed\n  set Fines S count = 150\n  set Medium M count = 2\n"
                        "  set Large L count = 0\n  set Box x = 1.6\n  set Box y = 1.6\n  set Box height = 12\n end\n"
                        " subsection Shaking\n  set Budget time = 1\n end\nend\n";
    return f;
  };
  auto go = [&](const std::string& p, const std::string& out) {
    return run_rubblequake("run --preset ci --no-figures --no-bed-cache --json --parameters " + p + " --cache " +
                           cache.string() + " --out " + (dir() / out).string());
  };
  const auto a = go(prm("fem-table:ellipsoid:20", 3), "builtin_a");
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_NE(a.err.find("transfer table computed and cached"), std::string::npos) << a.err;
  int meshes = 0;
  for (const auto& e : fs::directory_iterator(cache)) meshes += e.path().extension() == ".msh";
  EXPECT_EQ(meshes, 1);
  const json ja = json::parse(a.out);
  EXPECT_EQ(ja["loading"].get<std::string>().rfind("table:", 0), 0u) << ja["loading"];
  // The loading model's volume, from its log line "..., volume V m^3".
  const std::size_t v = a.err.find(", volume ");
  ASSERT_NE(v, std::string::npos) << a.err;
  const double volume = std::stod(a.err.substr(v + 9));
  const double exact = M_PI / 6.0 * 100 * 60 * 40;
  std::printf("built-in ellipsoid: table volume / (pi/6 ABC) = %.6f\n", volume / exact);
  EXPECT_NEAR(volume / exact, 1.0, 1e-3);
  const auto b = go(prm("fem-table:ellipsoid:20", 3), "builtin_b");
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_NE(b.err.find("transfer table reused from the cache"), std::string::npos) << b.err;
  EXPECT_EQ(json::parse(b.out)["zcom_medium_final"], ja["zcom_medium_final"]);
  for (const auto& [loading, width, parameter] :
       {std::tuple<std::string, double, std::string>{"fem-table:ellipsoid:-3", 3, "History/Loading"},
        {"fem-table:ellipsoid:x", 3, "History/Loading"},
        {"fem-table:ellipsoid", 0, "Source/Width"}}) {
    const auto r = go(prm(loading, width), "builtin_bad");
    EXPECT_EQ(r.status, 2) << loading;
    EXPECT_NE(r.err.find(parameter), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir() / "builtin_bad"));
    EXPECT_FALSE(fs::exists(dir() / "builtin_bad.partial"));
  }
}

// The prepared bed is cached under the hash of every input of its preparation: a second run of
// the same parameters copies it from the cache (no preparation; the same bed, so the same
// outcome to the last digit), a run that changes only the shaking reuses it too, and another bed
// seed is another entry.  The entry holds the inputs it was keyed by.
TEST(Pipeline, BedIsCachedByTheInputsOfItsPreparation) {
  const fs::path cache = dir() / "bed_cache";
  auto go = [&](const std::string& out, const std::string& extra_prm) {
    const std::string f = (dir() / (out + ".prm")).string();
    {
      std::ifstream in(small_prm());
      std::ofstream o(f);
      o << in.rdbuf() << extra_prm;
    }
    const auto r = run_rubblequake("run --preset ci --no-figures --json --parameters " + f + " --cache " + cache.string() +
                                   " --out " + (dir() / out).string());
    EXPECT_EQ(r.status, 0) << r.err;
    return r.status == 0 ? json::parse(r.out) : json::object();
  };
  auto entries = [&] {
    int n = 0;
    for (const auto& e : fs::directory_iterator(cache))
      n += e.is_directory() && e.path().filename().string().rfind("bed-", 0) == 0 &&
           e.path().filename().string().find(".tmp-") == std::string::npos;
    return n;
  };
  const json a = go("bed_a", "");
  EXPECT_EQ(a["bed_cache"], "prepared and cached");
  ASSERT_EQ(entries(), 1);
  for (const auto& e : fs::directory_iterator(cache)) {
    if (!e.is_directory()) continue;
    EXPECT_TRUE(fs::exists(e.path() / "bed.json"));
    EXPECT_TRUE(fs::exists(e.path() / "bed.restart"));
    std::ifstream in(e.path().string() + ".inputs");
    std::string line;
    std::getline(in, line);
    EXPECT_NE(line.find("seed=12345"), std::string::npos) << line;
    EXPECT_NE(line.find("ranks=1"), std::string::npos) << line;
  }
  const json b = go("bed_b", "");
  EXPECT_NE(b["bed_cache"].get<std::string>().find("reused from the cache"), std::string::npos) << b["bed_cache"];
  expect_same_outcome(a, b);
  // the shaking is not an input of the bed: a shorter budget reuses it
  const json c = go("bed_c", "subsection Regolith bin\n subsection Shaking\n  set Budget time = 1\n end\nend\n");
  EXPECT_NE(c["bed_cache"].get<std::string>().find("reused from the cache"), std::string::npos) << c["bed_cache"];
  EXPECT_EQ(c["bed_depth_m"].get<double>(), a["bed_depth_m"].get<double>());
  EXPECT_EQ(entries(), 1);
  // another bed seed is another bed
  const json d = go("bed_d", "subsection Regolith bin\n subsection Bed\n  set Seed = 777\n end\nend\n");
  EXPECT_EQ(d["bed_cache"], "prepared and cached");
  EXPECT_NE(d["bed_depth_m"].get<double>(), a["bed_depth_m"].get<double>());
  EXPECT_EQ(entries(), 2);
}

// Remove this process's scratch directory after the last test.
class Cleanup : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(dir()); }
};
const auto* const kCleanup [[maybe_unused]] = ::testing::AddGlobalTestEnvironment(new Cleanup);
