#pragma once
// Internal to the pipeline: the state a run carries from one stage to the next (RunContext), the
// built-in stages that make their Stage (run_state.h) on it, one source file each
// (stage_frequency.cpp ... stage_shake.cpp, and stage_outputs.cpp, which writes DIR), and the
// helpers they share.  Pipeline::run() (pipeline.cpp) runs every registered stage (stages.h) the
// same way: it makes the stage, runs or reuses it through the run state, then calls its finished().
#include <any>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "ranks.h"
#include "rubblequake/core/schedule.h"
#include "rubblequake/dem/bin.h"
#include "rubblequake/dem/options.h"
#include "rubblequake/history/history.h"
#include "rubblequake/output/output.h"
#include "rubblequake/output/progress.h"
#include "rubblequake/pipeline/pipeline.h"
#include "rubblequake/pipeline/run_parameters.h"
#include "rubblequake/pipeline/run_state.h"

namespace rubblequake::pipeline {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0);
std::string read_text(const std::filesystem::path& p);

/// The built-in stages, as stage_names() lists them; wall times are kept in this order.
inline constexpr int kStageCount = 6;

/// Member m's directory name (member-NN).  Member m of an ensemble of H histories x B beds is
/// (history m / B, bed m % B): its seeds are functions of m alone, never of the rank or group
/// that runs it.
std::string member_name(int m, int members);

/// The run's parameters as text: the registered stages' values and "Regolith bin" re-declared
/// with its preset's defaults, set to the bin's values (the given file for a resume, parameters.prm).
std::string parameters_text(const RunParameters& p, const dem::DemParameters& bin);

/// The bin's log and progress hooks for one bed or member, with the progress bar they drive.
struct BinHooks {
  dem::Hooks hooks;
  std::shared_ptr<output::Progress> bar;
};
BinHooks hooks_for(std::ofstream* file, const std::string& bar_label);

/// The key and file lines of a file a stage reads (a transfer table, a mesh): its bytes' key.
std::string file_inputs(const std::string& what, const std::string& file);
/// Removes the entries of `dir` named one of `names` or starting with one of `prefixes`.
void remove_entries(const std::filesystem::path& dir, const std::vector<std::string>& names,
                    const std::vector<std::string>& prefixes);

/// Everything a run carries from one stage to the next.
struct RunContext {
  const RunOptions* options = nullptr;
  Clock::time_point t_run = Clock::now();
  dem::DemParameters dem_params;
  RunParameters p;
  Ranks ranks;
  bool root = true;
  std::string out;
  std::filesystem::path partial;
  bool resume = false;
  int n_hist = 1, n_beds = 1, n_members = 1;
  bool ensemble = false;
  std::string given_prm;  ///< the parameters as given (the stages' inputs are taken from it)
  std::vector<std::pair<std::string, std::string>> entries;  ///< given_prm's entries
  RunManifest previous;  ///< the interrupted run's manifest (resume)
  bool previous_ok = false;
  RunState run_state;  ///< DIR.partial/manifest.json and the reuse of stages (run_state.h)
  std::map<std::string, std::string> keys;  ///< the key of each stage reached
  std::unique_ptr<output::RunDirectory> rd;
  std::string work;
  std::unique_ptr<output::Progress> stages;
  std::vector<double> wall = std::vector<double>(kStageCount, 0.0);
  std::vector<std::string> resumed;
  long stages_done = 0;  ///< for the stages' progress bar
  std::vector<std::pair<std::string, double>> added_wall;  ///< the added stages' wall times, in order
  std::map<std::string, std::any> products;  ///< the added stages' products (stages.h)
  std::ofstream runlog;
  // products of the stages
  std::string frequency_from;
  history::HistoryConfig c;
  std::string cache_note;
  std::string loading_name;
  double loading_volume = 0.0;
  std::vector<ShakingSchedule> schedules;
  nlohmann::json hist;
  std::string bed_note;
  dem::ShakeResult sr;       ///< single run: the bin's result (an ensemble: member 0's, from member.json)
  dem::BedDescription bed;
  std::vector<nlohmann::json> members;

  void log(const std::string& line);
  std::filesystem::path sched_file(int k) const;
  std::filesystem::path bed_dir(int b) const;
  dem::DemParameters bed_parameters(int b) const;
  /// RunOptions::after_stage, where one is given.
  void after(const std::string& stage) const;
};

// The built-in stages (docs/pipeline.md), one file each: the Stage of run_state.h made on the
// run's context (its inputs, load, run, discard, and finished: its log line and what it derives
// from its product).  The registry (stages.cpp) lists them.
Stage frequency_stage(RunContext& s);
Stage loading_stage(RunContext& s);
Stage history_stage(RunContext& s);
Stage bed_stage(RunContext& s);
Stage shake_stage(RunContext& s);
/// The last stage, on rank 0: the reports from the products, then DIR committed.  Not a stage of
/// the run state: its product is DIR itself, and DIR.partial goes with the commit.
RunOutcome write_outputs(RunContext& s);

}  // namespace rubblequake::pipeline
