#pragma once
// rubblequake::pipeline — the whole chain of docs/pipeline.md as a library call: the seismic
// frequency -> the loading model at the patch (the cuboid in closed form or a transfer table) ->
// the collision history and its shaking schedule -> the regolith bin (LAMMPS) -> the
// segregation metrics and the run's reports.  `rubblequake run` is option parsing and one call
// of run(); a research code that links rubblequake::pipeline runs the same chain with the same
// parameter files, caches and resume.
//
// In the deal.II tutorials' shape: Pipeline(options).run() checks every input before anything is
// written, then runs the stages in order, saving each stage's result in DIR.partial as it
// finishes, with its key in DIR.partial/manifest.json (run_state.h; so that RunOptions::resume
// reuses every stage whose inputs are unchanged and continues the bin from its own checkpoint),
// and writes DIR only when the run is complete.
//
// No deal.II, LAMMPS or MPI in this header.  Under mpirun (MPI initialised by the caller) the
// ranks are split into groups of RunOptions::ranks_per_member that run whole ensemble members.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rubblequake/pipeline/ensemble.h"

namespace rubblequake::pipeline {

/// The bin preset of a run that names none (rubblequake run without --preset).
inline constexpr const char* kDefaultPreset = "laptop";

/// The built-in stages, in order, as the run names them (result.json's stage_wall_s, the resume
/// list).  A research code adds stages of its own between them (stages.h, registered_stages()).
inline const std::vector<std::string>& stage_names() {
  static const std::vector<std::string> names = {"frequency", "loading", "history", "bed", "shake", "outputs"};
  return names;
}

struct RunOptions {
  /// Parameter file (.prm, the stages' subsections and "Regolith bin"); "" = the built-in
  /// defaults (the paper's Itokawa case).
  std::string parameters_file;
  /// ci | laptop | paper: the defaults of subsection "Regolith bin".
  std::string preset = kDefaultPreset;
  /// The run directory; "" = Output/Directory of the parameters.
  std::string out;
  /// Cache of prepared beds, meshes and transfer tables (docs/pipeline.md, "Caches").
  std::string cache = "runs/cache";
  /// Under mpirun: ranks of each group (one LAMMPS instance per member).
  int ranks_per_member = 1;
  /// Continue the interrupted run of DIR from DIR.partial: every stage whose key (its inputs,
  /// run_state.h) is that of DIR.partial/manifest.json is reused, the others run again, so the
  /// parameters may have changed (InputError: no interrupted run, or another preset).
  bool resume = false;
  /// Reuse a cached bed of the same inputs, and cache the beds prepared.
  bool bed_cache = true;
  /// Draw the PNG figures (gnuplot), unless Output/Figures says no.
  bool figures = true;
  /// Called on every rank right after a stage's result is saved, with the stage's name
  /// (stage_names(), an added stage's (stages.h), and "member" after each ensemble member).  A hook may throw to stop the run
  /// there, leaving DIR.partial for a resume; `rubblequake run` uses it for its test hook.
  std::function<void(const std::string& stage)> after_stage;
};

struct StageDefinition;
struct RunContext;

struct RunOutcome {
  std::string output;       ///< the run directory
  std::string result_json;  ///< the text of result.json ("" on ranks other than 0)
  std::string line;         ///< the one-line summary `rubblequake run` prints
  /// The members' results in memory (rank 0; empty on the other ranks): an ensemble's H x B
  /// members in member order, or a single run's one member (ensemble.h).
  std::vector<MemberResult> members;
};

/// Runs the chain.  InputError for bad input (nothing left behind: no DIR, no DIR.partial unless
/// resuming), RunError for a run failure (DIR.partial kept for resume).
RunOutcome run(const RunOptions& options);

class Pipeline {
 public:
  explicit Pipeline(RunOptions options);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;
  /// Checks the inputs, then runs the stages in order; InputError / RunError as run().
  RunOutcome run();

 private:
  void check_inputs();       ///< every check before anything is written (every rank alike)
  void open_run_directory();  ///< DIR's temporary and DIR.partial (rank 0), resume checks
  /// A registered stage (stages.h), built-in or added: made on the run's context, run or reused
  /// through the run state, then finished.  The last stage, outputs, writes DIR on rank 0.
  void run_stage(const StageDefinition& definition);
  RunOptions options_;
  std::unique_ptr<RunContext> state_;  ///< the run's state and the stages' products (pipeline/src/run_context.h)
};

}  // namespace rubblequake::pipeline
