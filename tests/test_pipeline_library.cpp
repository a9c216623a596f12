// rubblequake::pipeline called in-process, as a research code calls it (rubblequake/pipeline/
// pipeline.h): the same small ci run as test_pipeline's (150 fines, 2 M, 2 s of shaking) gives the
// result `rubblequake run` gives for the same file, and a run stopped through the library's own
// option (RunOptions::after_stage throwing after a stage) resumes to exactly the uninterrupted
// result, with no environment variable and no process exit.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "rubblequake/core/errors.h"
#include "rubblequake/history/ellipsoid.h"
#include "rubblequake/history/history.h"
#include "rubblequake/pipeline/ensemble.h"
#include "rubblequake/pipeline/loading.h"
#include "rubblequake/pipeline/pipeline.h"
#include "rubblequake/pipeline/run_state.h"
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
std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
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
  // The run's one member in memory: the numbers of result.json.
  ASSERT_EQ(whole.members.size(), 1u);
  EXPECT_EQ(whole.members[0].member, (rubblequake::pipeline::Member{0, 0, 0}));
  EXPECT_EQ(whole.members[0].zcom_medium_final, w["zcom_medium_final"].get<double>());
  EXPECT_EQ(whole.members[0].shake.steps, w["steps"].get<long>());
  EXPECT_EQ(whole.members[0].shake.taps.size(), w["taps"].size());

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
  EXPECT_EQ(r["resumed"], json({"frequency", "loading", "history", "bed"}));
  EXPECT_FALSE(fs::exists(dir() / "stopped.partial"));
}

// An ensemble as a library type: every member is run by exactly one group of any number of
// groups (round-robin, so the seeds never depend on the layout), and a two-bed ensemble run in
// process hands back its members in memory, equal to the member files and to result.json.
TEST(PipelineLibrary, EnsembleGivesEachMemberToOneGroupAndHandsItsResultsBack) {
  using rubblequake::pipeline::Ensemble;
  using rubblequake::pipeline::Member;
  const Ensemble e(3, 2);
  EXPECT_EQ(e.size(), 6);
  EXPECT_EQ(e.member(5), (Member{5, 2, 1}));  // history 5 / 2, bed 5 % 2
  EXPECT_THROW(e.member(6), std::out_of_range);
  for (int groups = 1; groups <= 7; ++groups) {
    std::vector<int> runs(6, 0);
    for (int g = 0; g < groups; ++g)
      for (const Member& m : e.members_of_group(g, groups)) {
        ++runs[static_cast<std::size_t>(m.index)];
        EXPECT_EQ(m.index % groups, g);
      }
    EXPECT_EQ(runs, std::vector<int>(6, 1)) << groups << " groups";
  }
  EXPECT_EQ(e.directory_name(3), "member-03");
  EXPECT_EQ(Ensemble(1, 101).directory_name(7), "member-007");  // sorts in member order
  EXPECT_THROW(Ensemble(0, 2), rubblequake::InputError);

  RunOptions o = options("ensemble");
  o.parameters_file = (dir() / "ensemble.prm").string();
  {
    std::ofstream f(o.parameters_file);
    // An upper layer deeper than the bed (1.05 m): both M boulders are in it from the start, so
    // the first sample's counts below are not the zeros of an empty sample.
    f << slurp(small_prm()) << "subsection Run\n set Beds = 2\nend\n"
      << "subsection Regolith bin\n subsection Shaking\n  set Upper layer = 1.5\n end\nend\n";
  }
  const auto run = rubblequake::pipeline::run(o);
  const json r = json::parse(run.result_json);
  ASSERT_EQ(run.members.size(), 2u);
  ASSERT_EQ(r["members"].size(), 2u);
  const auto files = rubblequake::pipeline::read_members((dir() / "ensemble").string());
  ASSERT_EQ(files.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& m = run.members[k];
    EXPECT_EQ(m.member, (Member{static_cast<int>(k), 0, static_cast<int>(k)}));
    EXPECT_EQ(m.bed_seed, r["members"][k]["bed_seed"].get<long>());
    EXPECT_EQ(m.zcom_medium_final, r["members"][k]["zcom_medium_final"].get<double>());
    EXPECT_EQ(m.medium_upper, r["members"][k]["boulders_in_upper_layer"]["M"].get<long>());
    EXPECT_EQ(m.shake.steps, r["members"][k]["steps"].get<long>());
    EXPECT_EQ(m.shake.taps.size(), r["members"][k]["taps"].size());
    EXPECT_FALSE(m.series.time.empty());
    EXPECT_EQ(m.series.time.size(), m.series.zcom_medium.size());
    EXPECT_EQ(m.series.zcom_medium.back(), m.zcom_medium_final);  // the series ends at the result
    // read back from DIR/member-NN/member.json: the same member
    EXPECT_EQ(files[k].member, m.member);
    EXPECT_EQ(files[k].zcom_medium_final, m.zcom_medium_final);
    EXPECT_EQ(files[k].series.time, m.series.time);
    EXPECT_EQ(files[k].shake.energy_fraction, m.shake.energy_fraction);
    // The first sample holds the bed's counts before the shaking (ensemble_sentence's start), in
    // memory and read back: the series' first values, not the zeros of an empty sample.
    EXPECT_EQ(m.series.medium_upper.front(), 2) << k;
    for (const auto* x : {&m, &files[k]}) {
      ASSERT_FALSE(x->shake.series.empty());
      EXPECT_EQ(x->shake.series.front().medium_upper, m.series.medium_upper.front()) << k;
      EXPECT_EQ(x->shake.series.front().large_upper, m.series.large_upper.front()) << k;
      EXPECT_EQ(x->shake.series.front().zcom_medium, m.zcom_medium_initial) << k;
    }
  }
  EXPECT_EQ(run.members[1].bed_seed, run.members[0].bed_seed + 1);
  // The spread: mean and sample standard deviation of the two, as result.json gives it.
  const auto spread = rubblequake::pipeline::spread_of(run.members);
  const double z0 = run.members[0].zcom_medium_final, z1 = run.members[1].zcom_medium_final;
  EXPECT_NEAR(spread.zcom_m_end.mean, 0.5 * (z0 + z1), 1e-15);
  EXPECT_NEAR(spread.zcom_m_end.std, std::abs(z0 - z1) / std::sqrt(2.0), 1e-15);
  EXPECT_EQ(spread.zcom_m_end.mean, r["spread"]["zcom_m_end"]["mean"].get<double>());
  EXPECT_EQ(spread.m_upper.std, r["spread"]["m_upper"]["std"].get<double>());
  // A single run's directory has no member files.
  EXPECT_THROW(rubblequake::pipeline::read_members((dir() / "whole").string()), rubblequake::RunError);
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

// ---- The run state (rubblequake/pipeline/run_state.h): DIR.partial/manifest.json ----

// The canonical entries of a parameter text and the selection a stage hashes: subsections and
// single entries by path, comments (also after a value) dropped, in file order.
TEST(RunState, ParameterEntriesAreCanonicalAndSelectedByPath) {
  using namespace rubblequake::pipeline;
  const std::string prm =
      "# a comment\nsubsection Body\n  # doc\n  set Axes = 1, 2, 3\nend\nsubsection History\n  set Patch = X2  # note\n"
      "  set Seed = 4\n  subsection Inner\n    set A = b c\n  end\nend\nsubsection Bodyless\n  set X = 1\nend\n";
  const auto e = parameter_entries(prm);
  ASSERT_EQ(e.size(), 5u);
  EXPECT_EQ(e[0], (std::pair<std::string, std::string>{"Body/Axes", "1, 2, 3"}));
  EXPECT_EQ(e[1], (std::pair<std::string, std::string>{"History/Patch", "X2"}));
  EXPECT_EQ(e[3], (std::pair<std::string, std::string>{"History/Inner/A", "b c"}));
  EXPECT_EQ(entries_text(e, {"Body", "History/Patch"}), "Body/Axes = 1, 2, 3\nHistory/Patch = X2\n");  // not Bodyless
  EXPECT_EQ(entries_text(e, {"History"}), "History/Patch = X2\nHistory/Seed = 4\nHistory/Inner/A = b c\n");
  EXPECT_NE(stage_key("a", "x"), stage_key("b", "x"));
  EXPECT_NE(stage_key("a", "x"), stage_key("a", "y"));
  EXPECT_EQ(stage_key("a", "x").size(), 16u);
}

// The runner alone, with stages that count their runs: a fresh run records each stage as
// finished; a resume reuses the finished stages of the same key, runs the one whose inputs
// changed (its stale product discarded first) and continues a started one of the same key.
TEST(RunState, ResumeReusesStagesOfTheSameKeyAndRunsTheOthers) {
  using namespace rubblequake::pipeline;
  const fs::path partial = dir() / "state.partial";
  fs::create_directories(partial);
  std::map<std::string, std::string> inputs = {{"a", "1"}, {"b", "2"}, {"c", "3"}};
  std::map<std::string, int> runs, loads, discards;
  std::map<std::string, bool> continued;
  std::vector<std::string> lines;
  RunState::Hooks hooks;
  hooks.log = [&](const std::string& l) { lines.push_back(l); };
  auto stage = [&](const std::string& n) {
    Stage st;
    st.name = n;
    st.inputs = [&, n] { return inputs[n]; };
    st.load = [&, n] { return ++loads[n], true; };
    st.run = [&, n](bool c) { ++runs[n], continued[n] = c; };
    st.discard = [&, n] { ++discards[n]; };
    return st;
  };
  {
    RunState rs(partial, false, true, RunManifest{}, "ci", hooks);
    rs.write();
    for (const char* n : {"a", "b", "c"}) rs.run(stage(n));
  }
  bool ok = false;
  RunManifest m = RunManifest::parse(slurp((partial / "manifest.json").string()), &ok);
  ASSERT_TRUE(ok);
  EXPECT_EQ(m.preset, "ci");
  ASSERT_EQ(m.stages.size(), 3u);
  for (const auto& r : m.stages) {
    EXPECT_TRUE(r.finished) << r.name;
    EXPECT_EQ(r.key, stage_key(r.name, inputs[r.name])) << r.name;
    EXPECT_EQ(r.inputs, inputs[r.name] + "\n") << r.name;  // kept as lines
  }
  EXPECT_TRUE(lines.empty());  // a run that is not resumed logs nothing of the run state
  // b's inputs change; c was interrupted (started, same key)
  inputs["b"] = "2'";
  m.stages[2].finished = false;
  runs.clear();
  RunState rs(partial, true, true, m, "ci", hooks);
  EXPECT_TRUE(rs.run(stage("a")).reused);
  EXPECT_FALSE(rs.run(stage("b")).reused);
  const auto c = rs.run(stage("c"));
  EXPECT_FALSE(c.reused);
  EXPECT_TRUE(c.continued);
  EXPECT_EQ(runs, (std::map<std::string, int>{{"b", 1}, {"c", 1}}));
  EXPECT_EQ(discards, (std::map<std::string, int>{{"b", 1}}));
  EXPECT_FALSE(continued["b"]);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "resume: a reused (key " + stage_key("a", "1") + ")");
  EXPECT_NE(lines[1].find("resume: b runs again"), std::string::npos) << lines[1];
  EXPECT_NE(lines[1].find("its inputs changed"), std::string::npos) << lines[1];
  EXPECT_NE(lines[2].find("resume: c continued"), std::string::npos) << lines[2];
  EXPECT_EQ(rs.manifest().find("b")->key, stage_key("b", "2'"));
  // not a manifest: no stage
  RunManifest::parse("{\"format\": 99}", &ok);
  EXPECT_FALSE(ok);
}

namespace {
// A variant of the small run's parameters: `extra` appended inside the same file.
std::string prm_with(const std::string& name, const std::string& budget, const std::string& history = "") {
  const std::string f = (dir() / (name + ".prm")).string();
  std::ofstream(f) << "subsection History\n set Schedule = see\nend\n"  // as rq_test::small_run_prm
                      "subsection Regolith bin\n subsection Bed\n  set Fines S count = 150\n  set Medium M count = 2\n"
                      "  set Large L count = 0\n  set Box x = 1.6\n  set Box y = 1.6\n  set Box height = 12\n end\n"
                      " subsection Shaking\n  set Budget time = "
                   << budget << "\n end\nend\n"
                   << (history.empty() ? "" : "subsection History\n" + history + "\nend\n");
  return f;
}
RunOptions options_for(const std::string& out, const std::string& prm) {
  RunOptions o = options(out);
  o.parameters_file = prm;
  return o;
}
// Stops the run right after `stage`.
RunOptions stopped_after(RunOptions o, const std::string& stage) {
  o.after_stage = [stage](const std::string& s) {
    if (s == stage) throw Stop("stop after " + stage);
  };
  return o;
}
json manifest_of(const std::string& out) {
  std::ifstream in(dir() / (out + ".partial") / "manifest.json");
  return json::parse(in);
}
std::string run_log(const std::string& out) { return slurp((dir() / out / "run.log").string()); }
bool has(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }
}  // namespace

// (a) Stopped after the history: the manifest lists frequency, loading and history, finished,
// each with the key of its inputs; nothing of the later stages.  A resume of a DIR without an
// interrupted run is still an InputError.
TEST(RunManifest, ListsTheFinishedStagesWithTheirKeys) {
  EXPECT_THROW(rubblequake::pipeline::run(stopped_after(options("m_a"), "history")), Stop);
  const json m = manifest_of("m_a");
  EXPECT_EQ(m["format"], 1);
  EXPECT_EQ(m["preset"], "ci");
  ASSERT_EQ(m["stages"].size(), 3u) << m.dump(2);
  const std::vector<std::string> names = {"frequency", "loading", "history"};
  for (std::size_t i = 0; i < 3; ++i) {
    const json& st = m["stages"][i];
    EXPECT_EQ(st["name"], names[i]);
    EXPECT_EQ(st["status"], "finished");
    std::string inputs;
    for (const auto& l : st["inputs"]) inputs += l.get<std::string>() + "\n";
    EXPECT_EQ(st["key"], rubblequake::pipeline::stage_key(names[i], inputs)) << names[i];
  }
  // upstream keys are inputs: loading names frequency's key, history loading's
  EXPECT_EQ(m["stages"][1]["inputs"][0], "frequency key = " + m["stages"][0]["key"].get<std::string>());
  EXPECT_EQ(m["stages"][2]["inputs"][0], "loading key = " + m["stages"][1]["key"].get<std::string>());
  RunOptions none = options("m_none");
  none.resume = true;
  EXPECT_THROW(rubblequake::pipeline::run(none), rubblequake::InputError);
  // another preset is refused, and the partial run is kept
  RunOptions laptop = options("m_a");
  laptop.resume = true;
  laptop.preset = "laptop";
  EXPECT_THROW(rubblequake::pipeline::run(laptop), rubblequake::InputError);
  EXPECT_TRUE(fs::exists(dir() / "m_a.partial" / "manifest.json"));
}

// (b) The resume after that reuses frequency, loading and history (their saved files untouched),
// runs the bed and the shaking, and ends with the uninterrupted run's result.
TEST(RunManifest, ResumeReusesTheFinishedStagesAndEndsLikeAnUninterruptedRun) {
  const json whole = json::parse(rubblequake::pipeline::run(options("m_whole")).result_json);
  EXPECT_THROW(rubblequake::pipeline::run(stopped_after(options("m_b"), "history")), Stop);
  const fs::path sched = dir() / "m_b.partial" / "schedule.h5";
  const auto mtime = fs::last_write_time(sched);
  RunOptions resumed = options("m_b");
  resumed.resume = true;
  bool checked = false;
  resumed.after_stage = [&](const std::string& s) {
    if (s != "history") return;
    EXPECT_EQ(fs::last_write_time(sched), mtime);  // not written again
    checked = true;
  };
  const json r = json::parse(rubblequake::pipeline::run(resumed).result_json);
  EXPECT_TRUE(checked);
  expect_same_outcome(whole, r);
  EXPECT_EQ(r["resumed"], json({"frequency", "loading", "history"}));
  const std::string log = run_log("m_b");
  for (const char* s : {"resume: frequency reused (key ", "resume: loading reused (key ", "resume: history reused (key ",
                        "resume: bed runs again", "resume: shake runs again"})
    EXPECT_TRUE(has(log, s)) << s << "\n" << log;
  EXPECT_FALSE(has(run_log("m_whole"), "resume:"));
  // the reports agree but for the wall times and the resume
  EXPECT_EQ(slurp((dir() / "m_whole" / "metrics.csv").string()), slurp((dir() / "m_b" / "metrics.csv").string()));
  EXPECT_FALSE(fs::exists(dir() / "m_b.partial"));
}

// (c) Stopped after the bed, resumed with another shaking budget (an entry only the bin's
// shaking reads): every stage up to the bed is reused, the shaking runs with the new budget, and
// the result is that of a fresh run with it.
TEST(RunManifest, ChangedShakingRerunsOnlyTheShake) {
  EXPECT_THROW(rubblequake::pipeline::run(stopped_after(options_for("m_c", prm_with("budget2", "2")), "bed")), Stop);
  RunOptions resumed = options_for("m_c", prm_with("budget15", "1.5"));
  resumed.resume = true;
  const json r = json::parse(rubblequake::pipeline::run(resumed).result_json);
  const json fresh = json::parse(rubblequake::pipeline::run(options_for("m_c_fresh", prm_with("budget15", "1.5"))).result_json);
  expect_same_outcome(fresh, r);
  EXPECT_LT(r["shaken_time_s"].get<double>(), 1.6);
  EXPECT_EQ(r["resumed"], json({"frequency", "loading", "history", "bed"}));
  const std::string log = run_log("m_c");
  EXPECT_TRUE(has(log, "resume: bed reused (key ")) << log;
  EXPECT_TRUE(has(log, "resume: shake runs again")) << log;
}

// (d) Stopped after the bed, resumed with another History entry (the seed): frequency and
// loading are reused, the history runs again and so does the shaking that reads it; the bed,
// whose preparation reads nothing of the history here (constant gravity), keeps its key and is
// reused.  The result is that of a fresh run with the new seed.
TEST(RunManifest, ChangedHistoryRerunsTheHistoryAndTheShake) {
  EXPECT_THROW(rubblequake::pipeline::run(stopped_after(options_for("m_d", prm_with("seed1", "2")), "bed")), Stop);
  const json first = manifest_of("m_d");
  RunOptions resumed = options_for("m_d", prm_with("seed2", "2", "  set Seed = 2"));
  resumed.resume = true;
  json during;
  resumed.after_stage = [&](const std::string& s) {
    if (s == "bed") during = manifest_of("m_d");
  };
  const json r = json::parse(rubblequake::pipeline::run(resumed).result_json);
  const json fresh = json::parse(rubblequake::pipeline::run(options_for("m_d_fresh", prm_with("seed2", "2", "  set Seed = 2"))).result_json);
  expect_same_outcome(fresh, r);
  EXPECT_EQ(r["gamma_eq"], fresh["gamma_eq"]);
  EXPECT_EQ(r["resumed"], json({"frequency", "loading", "bed"}));
  const std::string log = run_log("m_d");
  EXPECT_TRUE(has(log, "resume: history runs again")) << log;
  EXPECT_TRUE(has(log, "its inputs changed")) << log;
  EXPECT_TRUE(has(log, "resume: shake runs again")) << log;
  // the manifest after the bed: the history's key is new, the others are the interrupted run's
  ASSERT_EQ(during["stages"].size(), 4u) << during.dump(2);
  EXPECT_EQ(during["stages"][0]["key"], first["stages"][0]["key"]);
  EXPECT_EQ(during["stages"][1]["key"], first["stages"][1]["key"]);
  EXPECT_NE(during["stages"][2]["key"], first["stages"][2]["key"]);
  EXPECT_EQ(during["stages"][3]["key"], first["stages"][3]["key"]);
}

// (e) An ensemble of two beds stopped after its first member, resumed with another shaking
// budget: the beds are reused, the finished member is not (its key changed: every member shakes
// again), and the members are those of a fresh run with the new budget.
TEST(RunManifest, ChangedShakingOfAnEnsembleKeepsTheBedsAndShakesEveryMemberAgain) {
  const std::string beds = "subsection Run\n  set Beds = 2\nend\n";
  auto ensemble_prm = [&](const std::string& name, const std::string& budget) {
    const std::string f = prm_with(name, budget);
    std::ofstream(f, std::ios::app) << beds;
    return f;
  };
  EXPECT_THROW(rubblequake::pipeline::run(stopped_after(options_for("m_e", ensemble_prm("ens2", "2")), "member")), Stop);
  EXPECT_TRUE(fs::exists(dir() / "m_e.partial" / "member-00" / "member.json"));
  RunOptions resumed = options_for("m_e", ensemble_prm("ens15", "1.5"));
  resumed.resume = true;
  const json r = json::parse(rubblequake::pipeline::run(resumed).result_json);
  const json fresh = json::parse(rubblequake::pipeline::run(options_for("m_e_fresh", ensemble_prm("ens15", "1.5"))).result_json);
  EXPECT_EQ(r["resumed"], json({"frequency", "loading", "history", "beds"}));
  ASSERT_EQ(r["members"].size(), 2u);
  ASSERT_EQ(fresh["members"].size(), 2u);
  for (std::size_t m = 0; m < 2; ++m) {
    json a = r["members"][m], b = fresh["members"][m];
    a.erase("wall_s");
    b.erase("wall_s");
    EXPECT_EQ(a, b) << m;
    EXPECT_LT(a["shaken_time_s"].get<double>(), 1.6);
  }
  EXPECT_TRUE(has(run_log("m_e"), "resume: shake runs again")) << run_log("m_e");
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

// The first line of an ensemble's summary.md (pipeline::ensemble_sentence): from members built by
// hand, no bin run.  The mean and sample std are those of the members' own numbers, the loudest
// event is the largest tap Gamma of any member, and members that stopped early are named by stop.
namespace {
rubblequake::pipeline::MemberResult member_of(double z0, double z1, long m0, long m1, long l0, long l1, double gamma,
                                              const std::string& stop) {
  rubblequake::pipeline::MemberResult m;
  m.zcom_medium_initial = z0;
  m.zcom_medium_final = z1;
  m.medium_upper = m1;
  m.large_upper = l1;
  rubblequake::dem::Metrics a, b;
  a.zcom_medium = z0;
  a.medium_upper = m0;
  a.large_upper = l0;
  b.zcom_medium = z1;
  b.medium_upper = m1;
  b.large_upper = l1;
  m.shake.series = {a, b};
  rubblequake::dem::Tap t;
  t.gamma = gamma;
  t.at_rest = true;
  t.metrics = b;
  // At the event's end, as the bin measures it in "settle" mode: a loud event played for half a
  // period leaves grains moving up at about the wall's peak speed Gamma g / (2 pi f) (1.26e-2
  // m/s measured at Gamma = 9.5 on the ci bed, 1.23 m deep); a quiet one creeps at ~1e-4 m/s.
  t.metrics.depth = 1.23;
  t.settle_limit = 900;
  t.up_speed = gamma >= 1 ? gamma * 8.5e-5 / (2 * M_PI * 0.0197) : 1e-4;
  m.shake.taps = {t};
  m.shake.stop_reason = stop;
  m.shake.events_done = 352;
  m.shake.events_elided = 61217;
  return m;
}
}  // namespace

TEST(EnsembleSentence, SaysWhoFinishedTheLoudestEventAndTheChangeAcrossMembers) {
  using rubblequake::pipeline::ensemble_sentence;
  // Three beds of one history, every schedule complete, the loudest tap Gamma = 9.52: the rise is
  // +0.16, +0.19, +0.10 (mean 0.15, sample std 0.0458), the end 0.63, 0.66, 0.71 (mean 0.667).
  const std::vector<rubblequake::pipeline::MemberResult> done = {
      member_of(0.47, 0.63, 0, 1, 0, 1, 6.9, "schedule complete"),
      member_of(0.47, 0.66, 0, 1, 0, 1, 9.52, "schedule complete"),
      member_of(0.61, 0.71, 0, 1, 0, 1, 8.8, "schedule complete")};
  const std::string s = ensemble_sentence(done, "all", 1, 3, 8.5e-5);
  EXPECT_EQ(s.rfind("All 3 members (1 history x 3 beds) played the whole all schedule (352 events played, the quiet ones elided)", 0), 0u) << s;
  EXPECT_NE(s.find("the loudest event (Gamma = 9.52 at the wall) threw the bed off it"), std::string::npos) << s;
  // The loudest tap decides: the same members with that tap's bed never launched (an event far
  // shorter than a period: 3.5e-5 m/s at its end) did not throw the bed, whatever its Gamma.
  std::vector<rubblequake::pipeline::MemberResult> brief = done;
  brief[1].shake.taps[0].up_speed = 3.5e-5;
  const std::string b = ensemble_sentence(brief, "all", 1, 3, 8.5e-5);
  EXPECT_NE(b.find("the loudest event reached Gamma = 9.52 at the wall but did not throw the bed"), std::string::npos) << b;
  EXPECT_EQ(b.find("threw"), std::string::npos) << b;
  // Without the bin's gravity the sentence claims only the acceleration.
  const std::string g0 = ensemble_sentence(done, "all", 1, 3);
  EXPECT_NE(g0.find("the loudest event (Gamma = 9.52 at the wall) accelerated the wall faster than gravity"),
            std::string::npos) << g0;
  EXPECT_NE(s.find("rose by +0.150 +- 0.046 (mean +- std across members) to 0.667 +- 0.040"), std::string::npos) << s;
  EXPECT_NE(s.find("M 0.0 +- 0.0 -> 1.0 +- 0.0 and L 0.0 +- 0.0 -> 1.0 +- 0.0"), std::string::npos) << s;
  // One member stopped at its budget, every event below Gamma = 1, no change beyond 0.01.
  const std::vector<rubblequake::pipeline::MemberResult> quiet = {
      member_of(0.5, 0.503, 3, 3, 0, 0, 0.4, "schedule complete"),
      member_of(0.5, 0.499, 3, 3, 0, 0, 0.6, "budget time")};
  const std::string q = ensemble_sentence(quiet, "see", 2, 1);
  EXPECT_EQ(q.rfind("1 of 2 members (2 histories x 1 bed) played the whole see schedule", 0), 0u) << q;
  EXPECT_NE(q.find("; 1 stopped at the budget time"), std::string::npos) << q;
  EXPECT_NE(q.find("at Gamma <= 0.6 the wall never accelerates faster than gravity, so the beds stayed on it"),
            std::string::npos) << q;
  EXPECT_NE(q.find("showed no measurable change, +0.001 +- 0.003"), std::string::npos) << q;
}
