// The chain of docs/pipeline.md (rubblequake/pipeline/pipeline.h): frequency choice -> loading
// model -> collision history -> shaking schedule -> regolith bin (LAMMPS, at a preset) ->
// segregation metrics.  Every stage is the library call its own subcommand makes
// (resolve_frequency, history::make_loading / run_history, dem::Bin), in a file of its own
// (stage_frequency.cpp ... stage_outputs.cpp, run_context.h); each stage's result is saved in
// DIR.partial as it finishes, with its key in DIR.partial/manifest.json
// (rubblequake/pipeline/run_state.h), so that a resume reuses every stage whose inputs are
// unchanged (and the bin's own checkpoint).  DIR appears only when the run is complete.  This
// file checks the inputs, opens the run directory and runs the registered stages in order.
#include "rubblequake/pipeline/pipeline.h"

#include <mpi.h>

#include <algorithm>
#include <any>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <map>
#include <sstream>

#include "artifacts.h"
#include "ranks.h"
#include "run_context.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/core/hdf5_file.h"
#include "rubblequake/core/schedule_hdf5.h"
#include "rubblequake/dem/bin.h"
#include "rubblequake/dem/lammps.h"
#include "rubblequake/dem/parameters.h"
#include "rubblequake/dem/result_json.h"
#include "rubblequake/dem/series_columns.h"
#include "rubblequake/gravity/gravity.h"
#include "rubblequake/history/ellipsoid.h"
#include "rubblequake/history/history.h"
#include "rubblequake/meshes/meshes.h"
#include "rubblequake/output/output.h"
#include "rubblequake/output/progress.h"
#include "rubblequake/output/zcom_compare.h"
#include "rubblequake/pipeline/run_parameters.h"
#include "rubblequake/pipeline/run_state.h"
#include "rubblequake/pipeline/stages.h"
#include "rubblequake/core/content_key.h"

namespace fs = std::filesystem;

namespace rubblequake::pipeline {

using output::Progress;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string member_name(int m, int members) { return Ensemble(members, 1).directory_name(m); }

std::string parameters_text(const RunParameters& p, const dem::DemParameters& bin) {
  std::ostringstream out;
  write_parameters(p, out, [&](dealii::ParameterHandler& h) {
    dem::declare_parameters(h, dem::preset(bin.preset));
    dem::store_parameters(h, bin);
  });
  return out.str();
}

BinHooks hooks_for(std::ofstream* file, const std::string& bar_label) {
  auto bar = std::make_shared<Progress>(bar_label, 1000);
  dem::Hooks h;
  h.log = [file](const std::string& line) {
    if (file && file->is_open()) *file << line << "\n" << std::flush;
  };
  h.progress = [bar](const dem::ShakeProgress& pr) { bar->update(static_cast<long>(1000.0 * std::min(1.0, pr.fraction))); };
  return BinHooks{h, bar};
}

// ---- What the stages share (run_context.h) ----
// The key and file lines of a file a stage reads (a transfer table, a mesh): its bytes' key.
std::string file_inputs(const std::string& what, const std::string& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return what + " = " + file + " (absent)\n";
  return what + " = " + file + ", bytes key " + content_key(read_text(file)) + "\n";
}

// Removes the entries of `dir` named `name` or starting with one of `prefixes`.
void remove_entries(const fs::path& dir, const std::vector<std::string>& names, const std::vector<std::string>& prefixes) {
  std::error_code ec;
  std::vector<fs::path> gone;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    bool match = std::find(names.begin(), names.end(), n) != names.end();
    for (const auto& p : prefixes) match |= n.rfind(p, 0) == 0;
    if (match) gone.push_back(e.path());
  }
  for (const auto& g : gone) fs::remove_all(g, ec);
}

void RunContext::log(const std::string& line) {
  if (!root) return;
  std::fprintf(stderr, "\nrubblequake: %s\n", line.c_str());
  runlog << line << "\n" << std::flush;
}
fs::path RunContext::sched_file(int k) const {
  return partial / (k == 0 ? std::string("schedule.h5") : "schedule-" + std::to_string(k) + ".h5");
}
fs::path RunContext::bed_dir(int b) const { return partial / (n_beds == 1 ? std::string("bed") : "bed-" + std::to_string(b)); }
dem::DemParameters RunContext::bed_parameters(int b) const {
  dem::DemParameters bed_params = dem_params;
  bed_params.bed.seed = dem_params.bed.seed + static_cast<unsigned>(b);
  return bed_params;
}
void RunContext::after(const std::string& stage) const {
  if (options->after_stage) options->after_stage(stage);
}

Pipeline::Pipeline(RunOptions options) : options_(std::move(options)), state_(std::make_unique<RunContext>()) {
  state_->options = &options_;
}
Pipeline::~Pipeline() = default;

RunOutcome run(const RunOptions& options) { return Pipeline(options).run(); }

void Pipeline::check_inputs() {
  RunContext& s = *state_;
  const RunOptions& o = options_;
  const dem::DemParameters dem_defaults = dem::preset(o.preset);
  s.dem_params = dem_defaults;
  s.p = read_parameters(
      o.parameters_file, [&](dealii::ParameterHandler& h) { dem::declare_parameters(h, dem_defaults); },
      [&](dealii::ParameterHandler& h) { s.dem_params = dem::parse_parameters(h, dem_defaults); });
  RunParameters& p = s.p;
  dem::DemParameters& dem_params = s.dem_params;
  if (!o.out.empty()) p.output_directory = o.out;
  if (!o.figures) p.figures = false;
  dem_params.validate();
  if (o.ranks_per_member < 1)
    throw InputError("--ranks-per-member", std::to_string(o.ranks_per_member), "an integer 1 ... 1048576");
  s.ranks = split_ranks(o.ranks_per_member);
  s.root = s.ranks.world_rank == 0;
  s.out = p.output_directory;
  {
    const history::HistoryConfig c = history_config(p);
    try {
      history::parse_surface_point("History/Patch", c.patch, history::Ellipsoid::from_full_axes(c.body.axes));
    } catch (const InputError&) {
      throw InputError("History/Patch", "'" + c.patch + "' is not on the body's surface", "X1 | X2 | X3 | x,y,z on it");
    }
    if (c.loading.rfind("table:", 0) == 0 && !fs::is_regular_file(c.loading.substr(6)))
      throw InputError("History/Loading", "no transfer table '" + c.loading.substr(6) + "'", "table:FILE.h5 of an existing file");
    if (c.loading.rfind("fem-table:", 0) == 0) {
      if (!builtin_ellipsoid_size(c.loading) && !fs::is_regular_file(c.loading.substr(10)))
        throw InputError("History/Loading", "no mesh file '" + c.loading.substr(10) + "'",
                         "fem-table:MESH.msh of an existing mesh, or fem-table:ellipsoid[:H]");
      // The built-in ellipsoid's mesh size first: a size the machine cannot mesh and solve is the
      // problem to report, whatever the source width.
      if (const auto h = builtin_ellipsoid_size(c.loading)) {
        const Vec3 x = history::parse_surface_point("History/Patch", c.patch, history::Ellipsoid::from_full_axes(c.body.axes));
        const meshes::MeshSpec spec =
            meshes::ellipsoid_refined_near(c.body.axes, *h, x, *h / 8, 3 * p.diffusion_parameters().source_width);
        try {
          spec.validate();
        } catch (const InputError& e) {
          throw InputError("History/Loading", "'" + c.loading + "': mesh " + e.parameter() + " " + e.problem(), e.allowed());
        }
        meshes::require_fits_in_memory(spec, "History/Loading ('" + c.loading + "')", true);
      }
      if (!(p.diffusion_parameters().source_width > 0))
        throw InputError("Source/Width", "0 with the loading " + c.loading,
                         "> 0 m: the transfer table's finite-element solve needs a Gaussian source");
    }
  }
  s.n_hist = p.history.histories;
  s.n_beds = p.beds;
  s.n_members = s.n_hist * s.n_beds;
  s.ensemble = s.n_members > 1;
  s.given_prm = parameters_text(p, dem_params);
  // The bin's "auto" escape speed and gravity radius from the gravity stage at the patch
  // (docs/gravity.md §6, docs/dem.md §4): one patch point for both.
  {
    const history::HistoryConfig c = history_config(p);
    const Vec3 x = history::parse_surface_point("History/Patch", c.patch, history::Ellipsoid::from_full_axes(c.body.axes));
    if (dem_params.shake.escape_speed < 0) dem_params.shake.escape_speed = gravity::escape_speed(p.body, x, p.gravity);
    dem_params.shake.auto_gravity_radius = gravity::gravity_radius(p.body, x, p.gravity);
  }
  s.partial = s.out + ".partial";
  s.resume = o.resume;
  s.entries = parameter_entries(s.given_prm);
  // A resume needs the manifest of the interrupted run (DIR.partial/manifest.json, read by rank
  // 0 and shared).  Changed parameters are allowed: the stages whose keys they change run again.
  // Another --preset is refused: it changes every default of the bin, and is far more often a
  // forgotten option than a wish to throw the bed and the shaking away.
  if (s.resume) {
    if (!fs::exists(s.partial / "manifest.json"))
      throw InputError("--resume", "'" + s.partial.string() + "' holds no interrupted run", "the DIR of an interrupted run");
    const std::string text = s.ranks.broadcast(s.root ? read_text(s.partial / "manifest.json") : std::string());
    s.previous = RunManifest::parse(text, &s.previous_ok);
    if (s.previous_ok && s.previous.preset != dem_params.preset)
      throw InputError("--resume",
                       "the interrupted run in '" + s.partial.string() + "' used --preset " + s.previous.preset + ", not " +
                           dem_params.preset,
                       "--preset " + s.previous.preset + " (changed parameters are fine: the stages they touch run again)");
  }
}

void Pipeline::open_run_directory() {
  RunContext& s = *state_;
  const Ranks& ranks = s.ranks;
  const bool root = s.root, resume = s.resume;
  const fs::path& partial = s.partial;
  // Rank 0 makes the run directory (a temporary until commit(); stale temporaries of DIR that a
  // killed run left are removed there, with one line) and tells the others its path.
  {
    std::string failure;
    if (root) {
      try {
        s.rd = std::make_unique<output::RunDirectory>(s.out);
        if (!resume) {
          std::error_code ec;
          fs::remove_all(partial, ec);
          fs::create_directories(partial);
        }
        output::write_file_atomically((partial / "parameters.prm").string(), s.given_prm);
        s.work = s.rd->path("");
      } catch (const InputError& e) {
        failure = e.what();
        if (!ranks.mpi || ranks.world_size == 1) throw;
      }
    }
    s.work = ranks.broadcast(s.work);
    if (s.work.empty()) {
      if (root) throw InputError("output directory", failure, "a writable path");
      throw InputError("output directory", "refused on rank 0", "a writable path");
    }
  }
  dem::Lammps::remove_on_fatal_error(s.work);
  // The run state: every rank decides alike (the same manifest, the flags ANDed over the ranks);
  // rank 0 writes it before any stage runs (its presence marks DIR.partial as a run to resume).
  RunState::Hooks hooks;
  hooks.all = [&ranks](bool v) {
    if (!ranks.mpi || ranks.world_size == 1) return v;
    int x = v ? 1 : 0;
    MPI_Allreduce(MPI_IN_PLACE, &x, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
    return x != 0;
  };
  hooks.sync = [&ranks] { ranks.barrier(); };
  hooks.log = [&s](const std::string& line) { s.log(line); };
  s.run_state = RunState(partial, resume, root, s.previous, s.dem_params.preset, hooks);
  if (resume && !s.previous_ok && root)
    std::fprintf(stderr, "\nrubblequake: resume: '%s' is not a manifest of this version: every stage runs again\n",
                 (partial / "manifest.json").string().c_str());
  s.run_state.write();
  ranks.barrier();
}

RunOutcome Pipeline::run() {
  RunContext& s = *state_;
  check_inputs();
  open_run_directory();
  const Ranks& ranks = s.ranks;
  const bool root = s.root;
  const std::string& work = s.work;
  // Bad input found only by a stage (a mesh the FEM solver rejects, ...) leaves nothing behind
  // either; a run failure (RunError) keeps DIR.partial for the resume.
  try {
    const std::vector<StageDefinition> stages = registered_stages();
    s.stages = std::make_unique<Progress>("stages", static_cast<long>(stages.size()));
    if (root) s.runlog.open((fs::path(work) / "run.log").string());
    s.stages->update(0);
    if (s.ensemble || ranks.world_size > 1)
      s.log("ensemble: " + std::to_string(s.n_hist) + " histories x " + std::to_string(s.n_beds) + " beds = " +
            std::to_string(s.n_members) + " members; " + std::to_string(ranks.world_size) + " ranks in " +
            std::to_string(ranks.groups) + " groups of " + std::to_string(ranks.per_member));
    // The registered stages in order (stages.h), built-in and added alike, through the run state;
    // outputs is the last (it writes DIR, on rank 0).
    for (const StageDefinition& d : stages)
      if (d.name != "outputs") run_stage(d);
    if (!root) {
      ranks.barrier();  // until rank 0 has committed DIR
      dem::Lammps::forget_on_fatal_error(work);
      return RunOutcome{s.out, "", "", {}};
    }
    return write_outputs(s);
  } catch (const InputError&) {
    if (!s.resume && root) {
      std::error_code ec;
      fs::remove_all(s.partial, ec);
    }
    throw;
  }
}


// ---- One registered stage (stages.h): made on the run's context, run or reused through the run
// state, then finished; its key, wall time and reuse reported under its name ----
void Pipeline::run_stage(const StageDefinition& d) {
  RunContext& s = *state_;
  const Clock::time_point t0 = Clock::now();
  StageContext ctx{options_,
                   s.partial,
                   fs::path(s.work),
                   s.root,
                   s.entries,
                   s.keys,
                   [&s](const std::string& line) { s.log(line); },
                   s.p,
                   s.dem_params,
                   s.schedules,
                   s.sr,
                   s.products,
                   &s};
  Stage st = d.make(ctx);
  st.name = d.name;
  if (!st.inputs) throw std::invalid_argument("stage '" + d.name + "': no inputs function (its key hashes them)");
  if (!st.run) throw std::invalid_argument("stage '" + d.name + "': no run function");
  const RunState::Outcome r = s.run_state.run(st);
  s.keys[d.name] = r.key;
  if (r.reused && !d.builtin) s.resumed.push_back(d.name);  // a built-in stage says it in finished()
  if (st.finished) st.finished(r.reused);
  if (d.builtin) {
    const auto& names = stage_names();
    s.wall[static_cast<std::size_t>(std::find(names.begin(), names.end(), d.name) - names.begin())] = seconds_since(t0);
  } else {
    s.added_wall.emplace_back(d.name, seconds_since(t0));
    s.log("stage " + d.name + (r.reused ? " reused from " + s.partial.string() : " done"));
  }
  s.stages->update(++s.stages_done);
  s.after(d.name);
}

}  // namespace rubblequake::pipeline
