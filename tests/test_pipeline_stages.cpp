// The stage registry of rubblequake::pipeline (rubblequake/pipeline/stages.h): a research code's
// stage is one source file with RQ_REGISTER_STAGE, as this file is.  Two stages are added: one
// after the history that finds each schedule's loudest event (its product read by the second),
// and one after the shake that reports it beside the bin's taps.  A whole ci run (the small bed
// of test_pipeline_library) runs them in order, reports them, and commits their files; a run
// stopped after the first added stage resumes reusing it, and a changed seed (the history's key)
// runs it again.  This file has its own executable: the registration is global.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "rubblequake/core/schedule_hdf5.h"
#include "rubblequake/pipeline/pipeline.h"
#include "rubblequake/pipeline/stages.h"
#include "support.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace rubblequake::pipeline;

namespace {

struct Loudest {
  std::vector<double> gamma;  ///< the largest Gamma of each history's schedule
  std::vector<long> event;    ///< its event index
};
int g_loud_runs = 0, g_loud_loads = 0;

void write_loudest_csv(const StageContext& c, const Loudest& l) {
  if (!c.writer) return;
  std::ofstream out(c.work / "loudest.csv");
  out.precision(17);
  out << "history,event,gamma\n";
  for (std::size_t k = 0; k < l.gamma.size(); ++k) out << k << "," << l.event[k] << "," << l.gamma[k] << "\n";
}

Stage make_loudest(StageContext& c) {
  Stage st;
  const fs::path saved = c.partial / "loudest.json";
  st.inputs = [&c] { return "history key = " + c.keys.at("history") + "\n"; };
  st.load = [&c, saved] {
    if (!fs::exists(saved)) return false;
    std::ifstream in(saved);
    const json j = json::parse(in);
    Loudest l{j.at("gamma").get<std::vector<double>>(), j.at("event").get<std::vector<long>>()};
    c.products["loudest"] = l;
    write_loudest_csv(c, l);  // DIR's temporary is new in every invocation
    ++g_loud_loads;
    return true;
  };
  st.run = [&c, saved](bool) {
    ++g_loud_runs;
    Loudest l;
    for (const auto& s : c.schedules) {
      long best = -1;
      for (std::size_t i = 0; i < s.events.size(); ++i)
        if (best < 0 || s.events[i].gamma > s.events[static_cast<std::size_t>(best)].gamma) best = static_cast<long>(i);
      l.event.push_back(best);
      l.gamma.push_back(best < 0 ? 0.0 : s.events[static_cast<std::size_t>(best)].gamma);
    }
    c.products["loudest"] = l;
    if (c.writer) std::ofstream(saved) << json{{"gamma", l.gamma}, {"event", l.event}}.dump();
    write_loudest_csv(c, l);
    c.log("loudest event of history 0: Gamma " + std::to_string(l.gamma.at(0)));
  };
  st.discard = [saved] { fs::remove(saved); };
  return st;
}
RQ_REGISTER_STAGE(35, "loudest", make_loudest);

Stage make_report(StageContext& c) {
  Stage st;
  st.inputs = [&c] { return "loudest key = " + c.keys.at("loudest") + "\nshake key = " + c.keys.at("shake") + "\n"; };
  st.run = [&c](bool) {
    const Loudest& l = c.product<Loudest>("loudest");
    if (c.writer)
      std::ofstream(c.work / "report.txt") << "loudest " << l.gamma.at(0) << " taps " << c.shake_result.taps.size() << "\n";
  };
  return st;
}
RQ_REGISTER_STAGE(55, "report", make_report);

const fs::path& dir() {
  static const fs::path d = rq_test::fresh_dir("pipeline_stages");
  return d;
}
RunOptions options(const std::string& out, const std::string& prm) {
  RunOptions o;
  o.parameters_file = prm;
  o.preset = "ci";
  o.out = (dir() / out).string();
  o.cache = (dir() / "cache").string();
  o.figures = false;
  return o;
}
std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
struct Stop : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace

TEST(PipelineStages, RegistryOrdersTheAddedStagesAmongTheBuiltInOnesAndRefusesClashes) {
  std::vector<std::string> names;
  for (const auto& d : registered_stages()) names.push_back(d.name);
  EXPECT_EQ(names, (std::vector<std::string>{"frequency", "loading", "history", "loudest", "bed", "shake", "report", "outputs"}));
  EXPECT_THROW(register_stage({36, "loudest", make_loudest}), std::invalid_argument);  // a name taken
  EXPECT_THROW(register_stage({30, "other", make_loudest}), std::invalid_argument);    // history's order
  EXPECT_THROW(register_stage({60, "late", make_loudest}), std::invalid_argument);     // outputs comes last
  EXPECT_THROW(register_stage({37, "empty", {}}), std::invalid_argument);
  EXPECT_THROW(register_stage({38, "posing", make_loudest, true}), std::invalid_argument);  // builtin: the six only
  EXPECT_EQ(registered_stages().size(), 8u);  // nothing half-registered
  // The built-in stages are in the registry as stages made on the context, like an added one;
  // outputs, which writes DIR, alone has no make.
  for (const auto& d : registered_stages()) {
    const bool six = d.name == "frequency" || d.name == "loading" || d.name == "history" || d.name == "bed" ||
                     d.name == "shake" || d.name == "outputs";
    EXPECT_EQ(d.builtin, six) << d.name;
    EXPECT_EQ(static_cast<bool>(d.make), d.name != "outputs") << d.name;
  }
}

TEST(PipelineStages, AddedStagesRunInOrderAreReportedAndResumeLikeTheBuiltInOnes) {
  const std::string prm = rq_test::small_run_prm(dir());
  g_loud_runs = g_loud_loads = 0;
  std::vector<std::string> seen;
  RunOptions whole = options("whole", prm);
  whole.after_stage = [&](const std::string& s) { seen.push_back(s); };
  const json w = json::parse(run(whole).result_json);
  EXPECT_EQ(seen, (std::vector<std::string>{"frequency", "loading", "history", "loudest", "bed", "member", "shake", "report"}));
  EXPECT_EQ(g_loud_runs, 1);
  for (const char* k : {"loudest", "report", "shake", "outputs"}) EXPECT_TRUE(w["stage_wall_s"].contains(k)) << k;
  // The added stage saw the schedule the bin played (the run's schedule.h5), and the second one
  // its product and the bin's result.
  const rubblequake::ShakingSchedule sched = rubblequake::read_schedule_hdf5((dir() / "whole" / "schedule.h5").string());
  double gmax = 0.0;
  for (const auto& e : sched.events) gmax = std::max(gmax, e.gamma);
  std::ifstream csv(dir() / "whole" / "loudest.csv");
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  EXPECT_EQ(header, "history,event,gamma");
  EXPECT_DOUBLE_EQ(std::stod(row.substr(row.rfind(',') + 1)), gmax) << row;
  std::ostringstream expect;
  expect << "loudest " << gmax << " taps " << w["taps"].size() << "\n";
  EXPECT_EQ(slurp(dir() / "whole" / "report.txt"), expect.str());
  EXPECT_NE(slurp(dir() / "whole" / "summary.md").find("| loudest | added stage |"), std::string::npos);

  // Stopped right after the added stage: its record is finished in the manifest, with its key.
  RunOptions stopped = options("stopped", prm);
  stopped.after_stage = [](const std::string& s) {
    if (s == "loudest") throw Stop("stop");
  };
  EXPECT_THROW(run(stopped), Stop);
  EXPECT_EQ(g_loud_runs, 2);
  const json m = json::parse(slurp(dir() / "stopped.partial" / "manifest.json"));
  ASSERT_EQ(m["stages"].size(), 4u);
  EXPECT_EQ(m["stages"][3]["name"], "loudest");
  EXPECT_EQ(m["stages"][3]["status"], "finished");
  EXPECT_TRUE(fs::exists(dir() / "stopped.partial" / "loudest.json"));

  // Resumed: reused, not run again, and the run's outcome is the uninterrupted one.
  RunOptions resumed = options("stopped", prm);
  resumed.resume = true;
  const json r = json::parse(run(resumed).result_json);
  EXPECT_EQ(g_loud_runs, 2);
  EXPECT_EQ(g_loud_loads, 1);
  EXPECT_EQ(r["resumed"], json({"frequency", "loading", "history", "loudest"}));
  EXPECT_EQ(r["zcom_medium_final"].get<double>(), w["zcom_medium_final"].get<double>());
  EXPECT_EQ(slurp(dir() / "stopped" / "loudest.csv"), slurp(dir() / "whole" / "loudest.csv"));

  // A changed seed changes the history's key and so the added stage's: it runs again.
  const std::string prm2 = (dir() / "seed2.prm").string();
  std::ofstream(prm2) << slurp(prm) << "subsection History\n  set Seed = 2\nend\n";
  RunOptions stopped2 = options("seed", prm);
  stopped2.after_stage = stopped.after_stage;
  EXPECT_THROW(run(stopped2), Stop);
  RunOptions changed = options("seed", prm2);
  changed.resume = true;
  changed.after_stage = stopped.after_stage;
  EXPECT_THROW(run(changed), Stop);
  EXPECT_EQ(g_loud_runs, 4);
  EXPECT_EQ(g_loud_loads, 1);
}
