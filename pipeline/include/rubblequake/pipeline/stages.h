#pragma once
// The registry of the run's stages, built like the subcommand registry: the six built-in stages
// of docs/pipeline.md (frequency, loading, history, bed, shake, outputs; one source file each in
// pipeline/src, stage_NAME.cpp, each making its Stage on the context as an added stage does) are
// in it from the start,
// and a research code adds a stage of its own with RQ_REGISTER_STAGE in one source file of its
// program (linked as an object file, as an executable's sources are; a registration in a static
// library would be dropped by the linker).  Pipeline::run() runs every registered stage in order.
//
// An added stage is a Stage of run_state.h made on a StageContext: its canonical inputs (hashed
// into its key in DIR.partial/manifest.json, so a resume reuses it exactly when they are
// unchanged), how to load its saved product, how to run it (and save its product under
// context.partial) and how to remove a stale product.  It reads the typed products of the stages
// before it from the context, and keeps its own in context.products.  What it writes under
// context.work is committed with the run directory.  result.json's stage_wall_s and resumed list
// name it like a built-in stage.
//
// No deal.II, LAMMPS or MPI in this header.
#include <any>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "rubblequake/core/schedule.h"
#include "rubblequake/dem/bin.h"
#include "rubblequake/dem/options.h"
#include "rubblequake/pipeline/run_parameters.h"
#include "rubblequake/pipeline/run_state.h"

namespace rubblequake::pipeline {

struct RunOptions;
struct RunContext;

/// What a stage sees: the run's facts and the typed products of the stages before it.
struct StageContext {
  const RunOptions& options;
  std::filesystem::path partial;  ///< DIR.partial: a stage saves its product here
  std::filesystem::path work;     ///< DIR's temporary: files here are committed with DIR
  bool writer = true;             ///< this rank writes files (rank 0; every rank runs the stage)
  /// The given parameters' entries ("Subsection/Entry", value), for entries_text().
  const std::vector<std::pair<std::string, std::string>>& entries;
  /// The key of every stage reached so far (a stage that reads another's product puts its key
  /// into its own inputs).
  const std::map<std::string, std::string>& keys;
  std::function<void(const std::string&)> log;  ///< one line of the run's log (rank 0 prints it)

  // The built-in stages' products (each valid once its stage has run or been reused):
  RunParameters& parameters;               ///< frequency: parameters.seismic.frequency resolved
  dem::DemParameters& bin;                 ///< the "Regolith bin" subsection, escape speed resolved
  std::vector<ShakingSchedule>& schedules;  ///< history: one schedule per history
  const dem::ShakeResult& shake_result;    ///< shake: a single run's result (an ensemble: member 0's)

  /// The products of added stages, by name.
  std::map<std::string, std::any>& products;
  /// The run's own state, which the built-in stages read and fill (pipeline/src/run_context.h;
  /// opaque here: an added stage uses the typed products above).
  RunContext* run = nullptr;
  /// The product `name` as a T; RunError naming it when it is absent or of another type.
  template <class T>
  T& product(const std::string& name) {
    auto it = products.find(name);
    if (it == products.end()) missing_product(name, "absent");
    if (T* v = std::any_cast<T>(&it->second)) return *v;
    missing_product(name, "of another type");
    throw;  // not reached
  }

 private:
  [[noreturn]] static void missing_product(const std::string& name, const char* why);
};

struct StageDefinition {
  /// Position in the run: the built-in stages are frequency 10, loading 20, history 30, bed 40,
  /// shake 50, outputs 60; an added stage takes a free order below 60 (outputs comes last).
  int order = 0;
  std::string name;
  /// Makes the stage on the run's context (called when the stage is reached).  Empty only for
  /// outputs, the last stage, which writes DIR from the products (not a stage of the run state).
  std::function<Stage(StageContext&)> make;
  /// One of the six of docs/pipeline.md (stage_names()): its wall time is result.json's
  /// stage_wall_s entry of that name and its finished() says what a resume reused.
  bool builtin = false;
};

/// Adds a stage; std::invalid_argument for an empty make, an order not below 60, or a name or
/// order already registered.  Returns true (for the static registration).
bool register_stage(StageDefinition definition);
/// Every registered stage, built-in ones included, by ascending order.
std::vector<StageDefinition> registered_stages();

#define RQ_STAGE_CONCAT2(a, b) a##b
#define RQ_STAGE_CONCAT(a, b) RQ_STAGE_CONCAT2(a, b)
/// RQ_REGISTER_STAGE(35, "my-stage", make_fn): make_fn is Stage(StageContext&).
#define RQ_REGISTER_STAGE(ORDER, NAME, MAKE)                                               \
  static const bool RQ_STAGE_CONCAT(rq_stage_registered_, __LINE__) [[maybe_unused]] = \
      ::rubblequake::pipeline::register_stage({ORDER, NAME, MAKE})

}  // namespace rubblequake::pipeline
