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
