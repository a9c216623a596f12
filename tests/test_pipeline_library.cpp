// rubblequake::pipeline called in-process, as a research code calls it (rubblequake/pipeline/
// pipeline.h): the same small ci run as test_pipeline's (150 fines, 2 M, 2 s of shaking) gives the
// result `rubblequake run` gives for the same file, and a run stopped through the library's own
// option (RunOptions::after_stage throwing after a stage) resumes to exactly the uninterrupted
// result, with no environment variable and no process exit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "rubblequake/core/errors.h"
#include "rubblequake/history/ellipsoid.h"
#include "rubblequake/history/history.h"
#include "rubblequake/pipeline/loading.h"
#include "rubblequake/pipeline/pipeline.h"
#include "support.h"

namespace fs = std::filesystem;
using nlohmann::json;
using rubblequake::pipeline::RunOptions;

namespace {

const fs::path& dir() {
  static const fs::path d = rq_test::fresh_dir("pipeline_library");
  return d;
}
std::string small_prm() { return rq_test::small_run_prm(dir()); }
RunOptions options(const std::string& out) {
  RunOptions o;
  o.parameters_file = small_prm();
  o.preset = "ci";
  o.out = (dir() / out).string();
  o.cache = (dir() / "cache").string();
  o.bed_cache = false;  // every run prepares its own bed: equal results show reproducibility
  o.figures = false;
  return o;
}
// The numbers two runs of the same parameters and seeds must share to the last digit (serial
// LAMMPS from the same restart file is deterministic).
void expect_same_outcome(const json& a, const json& b) {
  for (const char* k : {"impacts_per_bin", "boulders_in_upper_layer", "boulders_total", "grains", "taps", "stop_reason"})
    EXPECT_EQ(a[k], b[k]) << k;
  for (const char* k : {"frequency_hz", "d_min_m", "d_max_m", "bed_depth_m", "zcom_medium_initial", "zcom_medium_final",
                        "energy_fraction_delivered", "steps", "simulated_time_s"})
    EXPECT_EQ(a[k].get<double>(), b[k].get<double>()) << k;
}
struct Stop : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace

TEST(PipelineLibrary, InProcessRunEqualsTheCommandLineAndResumesAfterAStopOption) {
  const auto whole = rubblequake::pipeline::run(options("whole"));
  ASSERT_FALSE(whole.result_json.empty());
  const json w = json::parse(whole.result_json);
  EXPECT_TRUE(fs::exists(dir() / "whole" / "summary.md"));
  EXPECT_FALSE(fs::exists(dir() / "whole.partial"));
  EXPECT_NE(whole.line.find("z-COM(M)/depth"), std::string::npos) << whole.line;
  // result.json on disk is the text returned
  std::ifstream in(dir() / "whole" / "result.json");
  EXPECT_EQ(json::parse(in), w);

  // The command line on the same file: the same outcome.
  const auto cli = rq_test::run_rubblequake("run --preset ci --no-figures --no-bed-cache --parameters " + small_prm() +
                                            " --out " + (dir() / "cli").string() + " --cache " + (dir() / "cache").string() +
                                            " --json");
  ASSERT_EQ(cli.status, 0) << cli.err;
  expect_same_outcome(w, json::parse(cli.out));

  // Stopped by the library's option right after the bed is saved: DIR.partial stays, no DIR.
  RunOptions stopped = options("stopped");
  std::vector<std::string> seen;
  stopped.after_stage = [&](const std::string& stage) {
    seen.push_back(stage);
    if (stage == "bed") throw Stop("stop after the bed");
  };
  EXPECT_THROW(rubblequake::pipeline::run(stopped), Stop);
  EXPECT_EQ(seen, (std::vector<std::string>{"frequency", "loading", "history", "bed"}));
  EXPECT_FALSE(fs::exists(dir() / "stopped"));
  EXPECT_TRUE(fs::exists(dir() / "stopped.partial" / "bed" / "bed.json"));

  RunOptions resumed = options("stopped");
  resumed.resume = true;
  const json r = json::parse(rubblequake::pipeline::run(resumed).result_json);
  expect_same_outcome(w, r);
  EXPECT_EQ(r["resumed"], json({"frequency", "history", "bed"}));
  EXPECT_FALSE(fs::exists(dir() / "stopped.partial"));
}

// Bad input through the library: the same InputError the command line reports, nothing written.
TEST(PipelineLibrary, BadInputIsAnInputErrorAndLeavesNothing) {
  RunOptions o = options("bad");
  o.preset = "huge";
  EXPECT_THROW(rubblequake::pipeline::run(o), rubblequake::InputError);
  o = options("bad");
  o.ranks_per_member = 2;  // no mpirun here
  try {
    rubblequake::pipeline::run(o);
    FAIL() << "two ranks per member without mpirun";
  } catch (const rubblequake::InputError& e) {
    EXPECT_EQ(e.parameter(), "--ranks-per-member");
  }
  EXPECT_FALSE(fs::exists(dir() / "bad"));
  EXPECT_FALSE(fs::exists(dir() / "bad.partial"));
}

// The loading model "fem-table" (rubblequake/pipeline/loading.h), as `history --loading
// fem-table:...` uses it: on a small body (40 x 30 x 20 m, mesh size 20 m, sigma = 3 m) the first
// call meshes and solves once, the second reuses both, and the model is the transfer table read
// back: the same peak as "table:FILE" of the cached file at an impact site.
TEST(PipelineLibrary, FemTableLoadingIsComputedOnceCachedAndReadAsATable) {
  const fs::path cache = dir() / "fem-cache";
  rubblequake::pipeline::register_fem_table_patch_signal(cache.string());
  rubblequake::history::HistoryConfig c;
  c.body.axes = {40.0, 30.0, 20.0};
  c.source_width = 3.0;
  c.loading = "fem-table:ellipsoid:20";
  auto entries = [&](const std::string& prefix, const std::string& ext) {
    std::vector<fs::path> v;
    for (const auto& e : fs::directory_iterator(cache))
      if (e.path().filename().string().rfind(prefix, 0) == 0 && e.path().extension() == ext) v.push_back(e.path());
    return v;
  };
  const auto a = rubblequake::history::make_loading(c);
  ASSERT_EQ(entries("ellipsoid-", ".msh").size(), 1u);
  const auto tables = entries("transfer-", ".h5");
  ASSERT_EQ(tables.size(), 1u);
  const auto mtime = fs::last_write_time(tables[0]);
  const auto again = rubblequake::history::make_loading(c);
  EXPECT_EQ(entries("transfer-", ".h5").size(), 1u);
  EXPECT_EQ(fs::last_write_time(tables[0]), mtime);  // reused, not solved again
  c.loading = "table:" + tables[0].string();
  const auto t = rubblequake::history::make_loading(c);
  const rubblequake::Vec3 site =
      rubblequake::history::parse_surface_point("site", "X1", rubblequake::history::Ellipsoid::from_full_axes(c.body.axes));
  const double pa = a->metrics(site).peak_value, pt = t->metrics(site).peak_value;
  EXPECT_GT(pa, 0.0);
  EXPECT_EQ(pa, pt);
  EXPECT_EQ(again->metrics(site).peak_value, pt);
  // without a Gaussian source there is no table to solve for
  c.loading = "fem-table:ellipsoid:20";
  c.source_width = 0.0;
  EXPECT_THROW(rubblequake::history::make_loading(c), rubblequake::InputError);
}

namespace {
// Remove this process's scratch directory after the last test.
class Cleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir().parent_path(), ec);
  }
};
const auto* const kCleanup [[maybe_unused]] = ::testing::AddGlobalTestEnvironment(new Cleanup);
}  // namespace
