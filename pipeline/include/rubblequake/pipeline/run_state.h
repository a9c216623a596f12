#pragma once
// The run state of an interrupted run (docs/pipeline.md, "Resume"): DIR.partial/manifest.json
// lists the stages of the run in order, each with its key (rubblequake/core/content_key.h of the
// stage's canonical inputs: the parameter entries it reads and the keys of the stages it reads
// from) and whether it finished.  A resume reuses a finished stage whose key is unchanged, like a
// build tool, and runs again every stage whose key differs (its stale products removed first).
//
// The logic is written once, here, for every stage: a stage is its name, its inputs, how to load
// its saved product, how to run (and save) it and how to remove a stale product (Stage).  The
// pipeline's stages (stages.h: the built-in ones in pipeline/src/stage_*.cpp, and any a research
// code adds) are Stage values that Pipeline::run hands to RunState.
//
// No deal.II, LAMMPS or MPI in this header: several ranks agree through the callbacks of
// RunState (the pipeline passes its MPI reductions and barrier).
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace rubblequake::pipeline {

/// The format of manifest.json; a manifest of another format is read as no finished stage.
inline constexpr int kRunStateFormat = 1;

/// One stage of the manifest.
struct StageRecord {
  std::string name;
  std::string key;     ///< stage_key(name, inputs)
  bool finished = false;  ///< false: started (its products may be partial, e.g. the bin's checkpoint)
  std::string inputs;  ///< the canonical inputs that were hashed (kept for humans)
};

/// DIR.partial/manifest.json: the stages in the order the run reached them.
struct RunManifest {
  std::string preset;  ///< the run's --preset (a resume with another preset is refused)
  std::vector<StageRecord> stages;

  const StageRecord* find(const std::string& name) const;
  /// Replaces the stage's record, or appends it.
  void set(const StageRecord& record);
  /// The JSON text (nlohmann::ordered_json, indented): {"format", "preset", "stages": [{"name",
  /// "key", "status": "finished" | "started", "inputs": [lines]}]}.
  std::string text() const;
  /// The manifest of `text`; one of another format, or of text that is not a manifest, has no
  /// stages (`ok` false then).
  static RunManifest parse(const std::string& text, bool* ok = nullptr);
  /// Writes text() atomically (a temporary beside `file`, then a rename).
  void write(const std::filesystem::path& file) const;
};

/// The key of a stage: content_key of its name, the run-state format and its inputs.
std::string stage_key(const std::string& name, const std::string& inputs);

/// The entries of a parameter file's text (.prm, as parameters.prm is written): one pair
/// ("Subsection/.../Entry", value) per `set`, in file order, comments and blanks dropped.
std::vector<std::pair<std::string, std::string>> parameter_entries(const std::string& prm_text);
/// The entries under any of `paths` (a subsection, "Body", or one entry, "History/Patch"), one
/// "path = value" line each, in file order: the canonical text of the parameters a stage reads.
std::string entries_text(const std::vector<std::pair<std::string, std::string>>& entries,
                         const std::vector<std::string>& paths);

/// A stage as the run state sees it.
struct Stage {
  std::string name;
  /// The canonical inputs (evaluated when the stage is reached, after the stages before it).
  std::function<std::string()> inputs;
  /// Takes the saved product from DIR.partial (called on every rank); false where it is not
  /// there or not readable (the stage then runs).  Empty: the stage always runs.
  std::function<bool()> load;
  /// Runs the stage and saves its product.  `continue_partial`: the manifest holds this stage
  /// with the same key, so its own partial products (the bin's checkpoint, finished ensemble
  /// members, beds) may be continued from; otherwise they must not be read.
  std::function<void(bool continue_partial)> run;
  /// Removes the stage's saved products of another key (called on the writing rank only).
  std::function<void()> discard;
  /// After the stage has run or been reused (`reused`: taken from DIR.partial), on every rank:
  /// its line of the run's log and what it derives from its product.  Empty: nothing.  The
  /// pipeline calls it (RunState does not).
  std::function<void(bool reused)> finished;
};

/// The run's stages through the manifest.  `partial`: DIR.partial; `resume`: whether the run
/// continues an interrupted one (`previous`: its manifest); `writer`: this rank writes the
/// manifest (rank 0).  `all`: the logical AND of a flag over the ranks (identity on one rank);
/// `sync`: a barrier; `log`: one line of the run's log.
class RunState {
 public:
  struct Hooks {
    std::function<bool(bool)> all;
    std::function<void()> sync;
    std::function<void(const std::string&)> log;
  };
  RunState() = default;
  RunState(std::filesystem::path partial, bool resume, bool writer, RunManifest previous, std::string preset, Hooks hooks);

  struct Outcome {
    std::string key;
    bool reused = false;            ///< taken from DIR.partial, not run
    bool continued = false;         ///< run with continue_partial (the same key, not finished)
  };
  /// Reuses the stage (resume, finished with the same key, load() true) or runs it: its record is
  /// written as started before run() and as finished after.
  Outcome run(const Stage& stage);
  /// Writes the manifest as it stands (the writer only).
  void write() const;
  const RunManifest& manifest() const { return current_; }
  std::filesystem::path file() const { return partial_ / "manifest.json"; }

 private:
  std::filesystem::path partial_;
  bool resume_ = false, writer_ = true;
  RunManifest previous_, current_;
  Hooks hooks_;
};

}  // namespace rubblequake::pipeline
