// The chain of docs/pipeline.md (rubblequake/pipeline/pipeline.h): frequency choice -> loading
// model -> collision history -> shaking schedule -> regolith bin (LAMMPS, at a preset) ->
// segregation metrics.  Every stage is the library call its own subcommand makes
// (resolve_frequency, history::make_loading / run_history, dem::Bin); each stage's result is
// saved in DIR.partial as it finishes, with its key in DIR.partial/manifest.json
// (rubblequake/pipeline/run_state.h), so that a resume reuses every stage whose inputs are
// unchanged (and the bin's own checkpoint).  DIR appears only when the run is complete.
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
#include "members.h"
#include "ranks.h"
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
namespace {

using Clock = std::chrono::steady_clock;
using output::Progress;
using ojson = nlohmann::ordered_json;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

constexpr int kStageCount = 6;

// Member m of an ensemble of H histories x B beds is (history m / B, bed m % B): its seeds are
// functions of m alone (history seed ensemble_seed(History/Seed, m / B), bed seed
// Regolith bin/Bed/Seed + m % B), never of the rank or group that runs it.
std::string member_name(int m, int members) { return Ensemble(members, 1).directory_name(m); }


// The run's parameters as text: the registered stages' values and "Regolith bin" re-declared with
// its preset's defaults, set to the bin's values (the given file for a resume, parameters.prm).
std::string parameters_text(const RunParameters& p, const dem::DemParameters& bin) {
  std::ostringstream out;
  write_parameters(p, out, [&](dealii::ParameterHandler& h) {
    dem::declare_parameters(h, dem::preset(bin.preset));
    dem::store_parameters(h, bin);
  });
  return out.str();
}

// A double for result.json: null where it is not finite (as the run always wrote it).
ojson number(double v) { return std::isfinite(v) ? ojson(v) : ojson(nullptr); }

// The bin's log and progress hooks for one bed or member, with the progress bar they drive.
struct BinHooks {
  dem::Hooks hooks;
  std::shared_ptr<Progress> bar;
};
BinHooks hooks_for(std::ofstream* file, const std::string& bar_label) {
  auto bar = std::make_shared<Progress>(bar_label, 1000);
  dem::Hooks h;
  h.log = [file](const std::string& line) {
    if (file && file->is_open()) *file << line << "\n" << std::flush;
  };
  h.progress = [bar](const dem::ShakeProgress& pr) { bar->update(static_cast<long>(1000.0 * std::min(1.0, pr.fraction))); };
  return BinHooks{h, bar};
}

// One ensemble member's row of members.csv and run.h5's /members, read from its member.json.
struct MemberRow {
  double member = 0, history = 0, bed = 0, bed_seed = 0;
  double m_upper = 0, m_total = 0, l_upper = 0, l_total = 0;
  double zcom_m_start = 0, zcom_m_end = 0, zcom_l_end = 0;
  double energy_fraction = 0, shaken_time_s = 0, steps = 0, wall_s = 0;

  static MemberRow from(const MemberResult& m) {
    MemberRow r;
    r.member = m.member.index;
    r.history = m.member.history;
    r.bed = m.member.bed;
    r.bed_seed = static_cast<double>(m.bed_seed);
    r.m_upper = static_cast<double>(m.medium_upper);
    r.m_total = static_cast<double>(m.shake.medium_total);
    r.l_upper = static_cast<double>(m.large_upper);
    r.l_total = static_cast<double>(m.shake.large_total);
    r.zcom_m_start = m.zcom_medium_initial;
    r.zcom_m_end = m.zcom_medium_final;
    r.zcom_l_end = m.zcom_large_final;
    r.energy_fraction = m.shake.energy_fraction;
    r.shaken_time_s = m.shake.shaken_time;
    r.steps = static_cast<double>(m.shake.steps);
    r.wall_s = m.wall_s;
    return r;
  }
};

// The columns, in file order: name, unit, field.
struct MemberColumn {
  const char* name;
  const char* unit;
  double MemberRow::*field;
};
const MemberColumn kMemberColumns[] = {
    {"member", "1", &MemberRow::member},
    {"history", "1", &MemberRow::history},
    {"bed", "1", &MemberRow::bed},
    {"bed_seed", "1", &MemberRow::bed_seed},
    {"m_upper", "1", &MemberRow::m_upper},
    {"m_total", "1", &MemberRow::m_total},
    {"l_upper", "1", &MemberRow::l_upper},
    {"l_total", "1", &MemberRow::l_total},
    {"zcom_m_start", "1", &MemberRow::zcom_m_start},
    {"zcom_m_end", "1", &MemberRow::zcom_m_end},
    {"zcom_l_end", "1", &MemberRow::zcom_l_end},
    {"energy_fraction", "1", &MemberRow::energy_fraction},
    {"shaken_time_s", "s", &MemberRow::shaken_time_s},
    {"steps", "1", &MemberRow::steps},
    {"wall_s", "s", &MemberRow::wall_s},
};

// One field over the members.
std::vector<double> column(const std::vector<MemberRow>& rows, double MemberRow::*field) {
  std::vector<double> v;
  v.reserve(rows.size());
  for (const auto& r : rows) v.push_back(r.*field);
  return v;
}

}  // namespace

// Everything a run carries from one stage to the next.
struct Pipeline::State {
  Clock::time_point t_run = Clock::now();
  dem::DemParameters dem_params;
  RunParameters p;
  Ranks ranks;
  bool root = true;
  std::string out;
  fs::path partial;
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
  std::unique_ptr<Progress> stages;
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

  void log(const std::string& line) {
    if (!root) return;
    std::fprintf(stderr, "\nrubblequake: %s\n", line.c_str());
    runlog << line << "\n" << std::flush;
  }
  fs::path sched_file(int k) const {
    return partial / (k == 0 ? std::string("schedule.h5") : "schedule-" + std::to_string(k) + ".h5");
  }
  fs::path bed_dir(int b) const { return partial / (n_beds == 1 ? std::string("bed") : "bed-" + std::to_string(b)); }
  dem::DemParameters bed_parameters(int b) const {
    dem::DemParameters bed_params = dem_params;
    bed_params.bed.seed = dem_params.bed.seed + static_cast<unsigned>(b);
    return bed_params;
  }
};

Pipeline::Pipeline(RunOptions options) : options_(std::move(options)), state_(std::make_unique<State>()) {}
Pipeline::~Pipeline() = default;

RunOutcome run(const RunOptions& options) { return Pipeline(options).run(); }

namespace {

void after(const RunOptions& o, const std::string& stage) {
  if (o.after_stage) o.after_stage(stage);
}

}  // namespace

void Pipeline::check_inputs() {
  State& s = *state_;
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
  State& s = *state_;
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
  State& s = *state_;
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
    // The registered stages in order (stages.h): the built-in ones are this class's, an added
    // one runs through the run state like them; outputs is the last.
    for (const StageDefinition& d : stages) {
      if (d.name == "frequency") stage_frequency();
      else if (d.name == "loading") stage_loading();
      else if (d.name == "history") stage_history();
      else if (d.name == "bed") stage_beds();
      else if (d.name == "shake") stage_shake();
      else if (d.name != "outputs") stage_added(d);
    }
    if (!root) {
      ranks.barrier();  // until rank 0 has committed DIR
      dem::Lammps::forget_on_fatal_error(work);
      return RunOutcome{s.out, "", "", {}};
    }
    return stage_outputs();
  } catch (const InputError&) {
    if (!s.resume && root) {
      std::error_code ec;
      fs::remove_all(s.partial, ec);
    }
    throw;
  }
}


// ---- The stages' inputs and the files they keep in DIR.partial ----
// Each stage is a Stage of run_state.h: its canonical inputs (the entries of the given
// parameters it reads, the keys of the stages it reads from), how to load its saved product, how
// to run it and how to remove a stale product.  RunState decides, for every stage alike, whether
// a resume reuses it (a finished record of the same key) or runs it again.
namespace {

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

}  // namespace

// ---- An added stage (stages.h): made on the run's context, run or reused through the run state
// like the built-in ones, its wall time and reuse reported under its name ----
void Pipeline::stage_added(const StageDefinition& d) {
  State& s = *state_;
  Clock::time_point t0 = Clock::now();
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
                   s.products};
  Stage st = d.make(ctx);
  st.name = d.name;
  if (!st.inputs) throw std::invalid_argument("stage '" + d.name + "': no inputs function (its key hashes them)");
  if (!st.run) throw std::invalid_argument("stage '" + d.name + "': no run function");
  const RunState::Outcome r = s.run_state.run(st);
  s.keys[d.name] = r.key;
  if (r.reused) s.resumed.push_back(d.name);
  s.added_wall.emplace_back(d.name, seconds_since(t0));
  s.log("stage " + d.name + (r.reused ? " reused from " + s.partial.string() : " done"));
  s.stages->update(++s.stages_done);
  after(options_, d.name);
}

// ---- 1. frequency (every rank: the modal stage may be collective; rank 0 saves it) ----
void Pipeline::stage_frequency() {
  State& s = *state_;
  RunParameters& p = s.p;
  Clock::time_point t0 = Clock::now();
  const fs::path freq_file = s.partial / "frequency.json";
  s.frequency_from = p.frequency_choice;
  Stage st;
  st.name = "frequency";
  st.inputs = [&] { return entries_text(s.entries, {"Body", "Seismic properties"}); };
  st.load = [&] {
    if (!fs::exists(freq_file)) return false;
    const auto j = nlohmann::json::parse(read_text(freq_file), nullptr, false);
    if (j.is_discarded() || !j.contains("frequency_hz") || !j.contains("choice")) return false;
    p.seismic.frequency = j.at("frequency_hz").get<double>();
    p.frequency_resolved_from = j.at("resolved_from").get<std::string>();
    p.frequency_choice = j.at("choice").get<std::string>();
    s.frequency_from = j.at("from").get<std::string>();
    return true;
  };
  st.run = [&](bool) {
    std::ostringstream flog;
    resolve_frequency(p, flog);
    if (s.root && !flog.str().empty()) s.runlog << flog.str();
    if (s.root)
      output::write_file_atomically(freq_file.string(), nlohmann::json{{"frequency_hz", p.seismic.frequency},
                                                                       {"from", s.frequency_from},
                                                                       {"resolved_from", p.frequency_resolved_from},
                                                                       {"choice", p.frequency_choice}}
                                                                .dump() + "\n");
  };
  st.discard = [&] { remove_entries(s.partial, {"frequency.json"}, {}); };
  const RunState::Outcome r = s.run_state.run(st);
  s.keys["frequency"] = r.key;
  if (r.reused) s.resumed.push_back("frequency");
  s.wall[0] = seconds_since(t0);
  s.log("frequency f = " + format_number(p.seismic.frequency) + " Hz (" + s.frequency_from + ")");
  s.stages->update(++s.stages_done);
  after(options_, "frequency");
}

// ---- 2. loading model (saved as loading.json: the model's name and volume, and the loading the
// history reads, "table:FILE" for a transfer table computed into the cache) ----
void Pipeline::stage_loading() {
  State& s = *state_;
  const RunParameters& p = s.p;
  Clock::time_point t0 = Clock::now();
  s.c = history_config(p);
  history::HistoryConfig& c = s.c;
  const fs::path loading_file = s.partial / "loading.json";
  Stage st;
  st.name = "loading";
  st.inputs = [&] {
    std::string in = "frequency key = " + s.keys.at("frequency") + "\n" +
                     entries_text(s.entries, {"Body", "Seismic properties", "Cuboid", "Source", "History/Patch", "History/Loading"});
    if (c.loading.rfind("table:", 0) == 0) in += file_inputs("table", c.loading.substr(6));
    if (c.loading.rfind("fem-table:", 0) == 0 && !builtin_ellipsoid_size(c.loading)) in += file_inputs("mesh", c.loading.substr(10));
    return in;
  };
  st.load = [&] {
    if (!fs::exists(loading_file)) return false;
    const auto j = nlohmann::json::parse(read_text(loading_file), nullptr, false);
    if (j.is_discarded() || !j.contains("loading") || !j.contains("model")) return false;
    const std::string loading = j.at("loading").get<std::string>();
    if (loading.rfind("table:", 0) == 0 && !fs::is_regular_file(loading.substr(6))) return false;  // the cache was emptied
    c.loading = loading;
    s.loading_name = j.at("model").get<std::string>();
    s.loading_volume = j.at("volume").get<double>();
    s.cache_note = j.at("cache_note").get<std::string>();
    return true;
  };
  st.run = [&](bool) {
    if (c.loading.rfind("fem-table:", 0) == 0) {
      bool reused = false;
      std::ostringstream tlog;
      const Vec3 x = history::parse_surface_point("History/Patch", c.patch, history::Ellipsoid::from_full_axes(c.body.axes));
      std::string mesh = c.loading.substr(10);
      std::optional<Vec3> curved;
      if (const auto h = builtin_ellipsoid_size(c.loading)) {
        mesh = cached_ellipsoid_mesh(c.body.axes, *h, p.diffusion_parameters().source_width, x, options_.cache, tlog, s.ranks);
        curved = c.body.axes;
      }
      c.loading = "table:" + cached_transfer_table(mesh, p.diffusion_parameters(), x,
                                                      std::max({c.body.axes[0], c.body.axes[1], c.body.axes[2]}), curved,
                                                      options_.cache, reused, tlog, s.ranks);
      if (s.root) s.runlog << tlog.str();
      s.cache_note = reused ? "transfer table reused from the cache" : "transfer table computed and cached";
    }
    const auto loading = history::make_loading(c);
    s.loading_name = loading->model_name();
    s.loading_volume = loading->volume();
    if (s.root)
      output::write_file_atomically(loading_file.string(), nlohmann::json{{"loading", c.loading},
                                                                          {"model", s.loading_name},
                                                                          {"volume", s.loading_volume},
                                                                          {"cache_note", s.cache_note}}
                                                                   .dump() + "\n");
  };
  st.discard = [&] { remove_entries(s.partial, {"loading.json"}, {}); };
  const RunState::Outcome r = s.run_state.run(st);
  s.keys["loading"] = r.key;
  if (r.reused) s.resumed.push_back("loading");
  s.wall[1] = seconds_since(t0);
  s.log("loading model " + s.loading_name + " at " + c.patch + ", volume " + format_number(s.loading_volume) + " m^3" +
        (s.cache_note.empty() ? "" : "; " + s.cache_note));
  s.stages->update(++s.stages_done);
  after(options_, "loading");
}

// ---- 3. history and schedules (every rank computes them, deterministically from the seeds;
// rank 0 saves them).  History k's schedule: schedule.h5 (k = 0), schedule-k.h5 ----
void Pipeline::stage_history() {
  State& s = *state_;
  const history::HistoryConfig& c = s.c;
  const int n_hist = s.n_hist;
  Clock::time_point t0 = Clock::now();
  const fs::path hist_file = s.partial / "history.json";
  s.schedules.assign(static_cast<std::size_t>(n_hist), ShakingSchedule{});
  auto& schedules = s.schedules;
  nlohmann::json& hist = s.hist;
  Stage st;
  st.name = "history";
  st.inputs = [&] {
    return "loading key = " + s.keys.at("loading") + "\n" +
           entries_text(s.entries, {"Body", "Seismic properties", "Impactor", "Gravity", "Cuboid", "Source", "Signal", "History"});
  };
  st.load = [&] {
    bool have_saved = fs::exists(hist_file);
    for (int k = 0; k < n_hist && have_saved; ++k) have_saved = fs::exists(s.sched_file(k));
    if (!have_saved) return false;
    for (int k = 0; k < n_hist; ++k) schedules[k] = read_schedule_hdf5(s.sched_file(k).string());
    hist = nlohmann::json::parse(read_text(hist_file));
    return true;
  };
  st.run = [&](bool) {
    const history::HistoryResult r = history::run_history(c);
    if (r.no_impacts)
      throw RunError("no impactor sizes between D_min = " + format_number(r.bins.d_min) + " m and D_max = " +
                     format_number(r.bins.d_max) + " m: the history is empty");
    const auto& t = r.ensemble[0].totals;
    nlohmann::json per_history = nlohmann::json::array();
    for (const auto& e : r.ensemble)
      per_history.push_back({{"seed", e.seed}, {"sampled_impacts", {e.totals.impacts[0], e.totals.impacts[1]}}});
    hist = {{"d_min_m", r.bins.d_min},
            {"d_cut_m", r.bins.d_cut},
            {"d_max_m", r.bins.d_max},
            {"expected_impacts", {r.populations.expected[0], r.populations.expected[1]}},
            {"sampled_impacts", {t.impacts[0], t.impacts[1]}},
            {"normalisation_factor", r.normalisation_factor},
            {"gamma1", r.gamma1},
            {"gamma2", r.gamma2},
            {"gamma3", r.gamma3},
            {"gamma3_bin2", r.gamma3_bin2},
            {"gamma_eq", r.gamma_eq},
            {"gamma_eq_choice", history::to_string(c.gamma_eq)},
            {"schedule_kind", r.schedule.kind},
            {"histories", c.histories},
            {"seed", c.seed},
            {"per_history", per_history}};
    for (int k = 0; k < n_hist; ++k) schedules[k] = history::member_schedule(c, r, k);
    if (s.root) {
      for (int k = 0; k < n_hist; ++k) {
        const std::string tmp = s.sched_file(k).string() + ".tmp";
        write_schedule_hdf5(schedules[k], tmp);
        fs::rename(tmp, s.sched_file(k));
      }
      output::write_file_atomically(hist_file.string(), hist.dump() + "\n");
    }
  };
  st.discard = [&] { remove_entries(s.partial, {"history.json", "schedule.h5"}, {"schedule-"}); };
  const RunState::Outcome r = s.run_state.run(st);
  s.keys["history"] = r.key;
  if (r.reused) s.resumed.push_back("history");
  for (const auto& sch : schedules) sch.validate();
  const ShakingSchedule& schedule = schedules[0];
  // The bin's g_A follows the one gravity choice (docs/gravity.md): under Gravity/Model = local
  // it is the effective gravity at the patch, the g the schedule's Gamma was computed with.
  if (s.p.gravity.model == gravity::GravityModel::Local) {
    s.dem_params.shake.gravity = schedule.gravity;
    s.dem_params.prep.final_gravity = schedule.gravity;
  }
  s.wall[2] = seconds_since(t0);
  s.log("history: impacts " + std::to_string(hist["sampled_impacts"][0].get<long>()) + " (bin 1), " +
        std::to_string(hist["sampled_impacts"][1].get<long>()) + " (bin 2); Gamma_eq = " +
        format_number(hist["gamma_eq"].get<double>()) + "; schedule " + schedule.kind + ", " +
        std::to_string(schedule.events.size()) + " events, " + format_number(schedule.total_duration()) + " s" +
        (n_hist > 1 ? " (history 0 of " + std::to_string(n_hist) + ")" : ""));
  s.stages->update(++s.stages_done);
  s.ranks.barrier();
  after(options_, "history");

  // A schedule the bin would refuse (an amplitude beyond the box) is refused before any bed is
  // prepared; DIR.partial is removed with the error.
  for (const ShakingSchedule& sch : schedules) dem::require_playable(sch, s.dem_params.shake);
}

// ---- 4. the beds: bed b by group b mod groups (bed b seeded Bed/Seed + b) ----
// Prepared beds are cached like transfer tables (docs/pipeline.md, "Caches"; artifacts.h): a
// later run with the same inputs copies the bed instead of preparing it again, so that the
// examples at one preset share their bed and the bin then costs only its shaking.  The stage's
// inputs are those of its beds' preparation (bed_inputs, with g_A from the history under
// Gravity/Model = local), so a change of the history or the shaking alone keeps the beds.
void Pipeline::stage_beds() {
  State& s = *state_;
  const Ranks& ranks = s.ranks;
  const int n_beds = s.n_beds;
  Clock::time_point t0 = Clock::now();
  const bool bed_cache = options_.bed_cache;
  const fs::path cache_dir = options_.cache;
  const fs::path note_file = s.partial / "beds.json";
  Stage st;
  st.name = "bed";
  st.inputs = [&] {
    std::string in = "Run/Beds = " + std::to_string(n_beds) + "\n";
    for (int b = 0; b < n_beds; ++b)
      in += "bed " + std::to_string(b) + ": " + bed_cache_entry(s.bed_parameters(b), ranks.per_member, cache_dir).inputs + "\n";
    return in;
  };
  st.load = [&] {
    for (int b = 0; b < n_beds; ++b)
      if (!fs::exists(s.bed_dir(b) / "bed.json")) return false;
    if (fs::exists(note_file)) {
      const auto j = nlohmann::json::parse(read_text(note_file), nullptr, false);
      if (!j.is_discarded()) s.bed_note = j.value("bed_cache", std::string());
    }
    return true;
  };
  st.run = [&](bool continue_partial) {
    int beds_from_cache = 0, beds_prepared = 0;
    bool any_bed_resumed = false;
    for (int b = ranks.group; b < n_beds; b += ranks.groups) {
      if (continue_partial && fs::exists(s.bed_dir(b) / "bed.json")) {
        any_bed_resumed = true;
        continue;
      }
      const BedCacheEntry entry = bed_cache_entry(s.bed_parameters(b), ranks.per_member, cache_dir);
      const int hit = ranks.group_broadcast(bed_cache && ranks.group_rank == 0 && bed_cache_has(entry) ? 1 : 0);
      if (hit) {
        if (ranks.group_rank == 0) copy_bed_files(entry.dir, s.bed_dir(b));
        ranks.group_barrier();
        ++beds_from_cache;
        continue;
      }
      const std::string prep_work = s.ensemble ? (s.partial / ("prep-" + std::to_string(b))).string() : s.work;
      std::ofstream prep_log;
      if (ranks.group_rank == 0 && s.ensemble) {
        fs::create_directories(prep_work);
        prep_log.open((fs::path(prep_work) / "prep.log").string());
      }
      auto bin_hooks = hooks_for(s.ensemble ? &prep_log : (s.root ? &s.runlog : nullptr), "bed " + std::to_string(b));
      dem::Bin prep(s.bed_parameters(b), prep_work, ranks.fortran_comm);
      prep.prepare(bin_hooks.hooks);
      prep.save_bed(s.bed_dir(b).string());
      ++beds_prepared;
      if (bed_cache && ranks.group_rank == 0) bed_cache_store(entry, s.bed_dir(b));
    }
    if (ranks.mpi) {
      int counts[2] = {ranks.group_rank == 0 ? beds_from_cache : 0, ranks.group_rank == 0 ? beds_prepared : 0};
      MPI_Allreduce(MPI_IN_PLACE, counts, 2, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
      beds_from_cache = counts[0];
      beds_prepared = counts[1];
    }
    if (beds_from_cache > 0)
      s.bed_note = (n_beds == 1 ? std::string("bed") : std::to_string(beds_from_cache) + " of " + std::to_string(n_beds) + " beds") +
                   " reused from the cache " + cache_dir.string();
    else if (beds_prepared > 0)
      s.bed_note = bed_cache ? "prepared and cached" : "prepared (--no-bed-cache)";
    ranks.barrier();
    if (continue_partial && ranks.broadcast(any_bed_resumed ? 1 : 0)) s.resumed.push_back(n_beds == 1 ? "bed" : "beds");
    if (s.root) output::write_file_atomically(note_file.string(), nlohmann::json{{"bed_cache", s.bed_note}}.dump() + "\n");
  };
  st.discard = [&] { remove_entries(s.partial, {"bed", "beds.json"}, {"bed-", "prep-"}); };
  const RunState::Outcome r = s.run_state.run(st);
  s.keys["bed"] = r.key;
  if (r.reused) s.resumed.push_back(n_beds == 1 ? "bed" : "beds");
  if (!s.bed_note.empty()) s.log("bed: " + s.bed_note);
  s.wall[3] = seconds_since(t0);
  s.stages->update(++s.stages_done);
  after(options_, "bed");
}

// ---- 5. shaking: member m by group m mod groups, always from its saved bed (so that a
// resumed run and an uninterrupted one start the bin from the same restart file).  A single
// run writes into DIR itself (so its product is not kept in DIR.partial: a resume shakes again,
// from the bin's checkpoint if the stage's key is the same); an ensemble member into
// DIR.partial/member-NN/, which a resume of the same key keeps (a finished member is not run
// again) and which moves into DIR at the end ----
void Pipeline::stage_shake() {
  State& s = *state_;
  const Ranks& ranks = s.ranks;
  const int n_beds = s.n_beds, n_members = s.n_members;
  const bool ensemble = s.ensemble;
  const fs::path& partial = s.partial;
  const nlohmann::json& hist = s.hist;
  Clock::time_point t0 = Clock::now();
  Stage st;
  st.name = "shake";
  st.inputs = [&] {
    return "history key = " + s.keys.at("history") + "\nbed key = " + s.keys.at("bed") + "\npreset = " + s.dem_params.preset +
           "\nranks per member = " + std::to_string(ranks.per_member) + "\n" + entries_text(s.entries, {"Regolith bin", "Run"});
  };
  if (ensemble) {
    st.load = [&] {
      for (int m = 0; m < n_members; ++m)
        if (!fs::exists(partial / member_name(m, n_members) / "member.json")) return false;
      return true;
    };
  }
  int members_resumed = 0;
  st.run = [&](bool continue_partial) {
    for (const Member& member : Ensemble(s.n_hist, n_beds).members_of_group(ranks.group, ranks.groups)) {
      const int m = member.index, h = member.history, b = member.bed;
      const fs::path mdir = ensemble ? partial / member_name(m, n_members) : fs::path(s.work);
      if (ensemble && continue_partial && fs::exists(mdir / "member.json")) {
        if (ranks.group_rank == 0) ++members_resumed;  // counted once per member, whatever its ranks
        continue;
      }
      if (ensemble) {
        std::error_code ec;
        fs::create_directories(mdir, ec);
      }
      const Clock::time_point tm = Clock::now();
      std::ofstream member_log;
      if (ensemble && ranks.group_rank == 0) member_log.open((mdir / "run.log").string());
      auto bin_hooks = hooks_for(ensemble ? &member_log : (s.root ? &s.runlog : nullptr),
                                 ensemble ? "bin " + member_name(m, n_members) : std::string("bin"));
      const ShakingSchedule& sch = s.schedules[static_cast<std::size_t>(h)];
      dem::Bin bin(s.bed_parameters(b), mdir.string(), ranks.fortran_comm);
      const dem::BedDescription mbed = bin.load_bed(s.bed_dir(b).string());
      bin.save_bed((mdir / "bed").string());
      bin.dump((mdir / "initial.dump").string());
      const fs::path ckpt = ensemble ? partial / ("bin-" + std::to_string(m)) : partial / "bin";
      if (ranks.group_rank == 0) fs::create_directories(ckpt);
      ranks.group_barrier();
      const bool bin_resume = continue_partial && fs::exists(ckpt / "current" / "state.json");
      if (bin_resume) s.resumed.push_back(ensemble ? "shake " + member_name(m, n_members) + " (checkpoint)" : "shake (checkpoint)");
      const dem::ShakeResult msr = bin.shake(sch, bin_hooks.hooks, ckpt.string(), bin_resume);
      bin_hooks.bar->finish();
      bin.dump((mdir / "final.dump").string());
      bin.write_deck((mdir / "in.lammps").string());
      if (!ensemble) {
        s.sr = msr;
        s.bed = mbed;
      } else if (ranks.group_rank == 0) {
        // The member's own files, then member.json last (its presence marks the member done).
        dem::write_series_csv(msr, (mdir / "metrics.csv").string());
        dem::write_taps_csv(msr, (mdir / "taps.csv").string());
        dem::write_series_hdf5(msr, mbed, (mdir / "metrics.h5").string());
        write_schedule_hdf5(sch, (mdir / "schedule.h5").string());
        write_schedule_csv(sch, (mdir / "schedule.csv").string());
        nlohmann::json series = {{"time", nlohmann::json::array()}, {"zcom_medium", nlohmann::json::array()},
                                 {"zcom_large", nlohmann::json::array()}, {"medium_upper", nlohmann::json::array()},
                                 {"large_upper", nlohmann::json::array()}};
        for (const auto& x : msr.series) {
          series["time"].push_back(x.time);
          series["zcom_medium"].push_back(x.zcom_medium);
          series["zcom_large"].push_back(x.zcom_large);
          series["medium_upper"].push_back(x.medium_upper);
          series["large_upper"].push_back(x.large_upper);
        }
        const dem::Metrics& f = msr.series.front();
        const dem::Metrics& l = msr.series.back();
        // The member's own keys, and the shake result's as dem writes them for a member (read back
        // by stage_outputs with dem::shake_result_from_json).
        nlohmann::json mj = {
            {"member", m}, {"history", h}, {"bed", b},
            {"history_seed", hist["per_history"].is_array() ? hist["per_history"][h]["seed"] : nlohmann::json(nullptr)},
            {"bed_seed", mbed.seed},
            {"impacts_per_bin", hist["per_history"].is_array() ? hist["per_history"][h]["sampled_impacts"] : nlohmann::json(nullptr)},
            {"schedule_events", sch.events.size()}, {"schedule_duration_s", sch.total_duration()},
            {"grains", {{"S", mbed.counts[0]}, {"M", mbed.counts[1]}, {"L", mbed.counts[2]}}},
            {"bed_depth_m", mbed.surface},
            {"boulders_in_upper_layer", {{"M", l.medium_upper}, {"L", l.large_upper}}},
            {"zcom_medium_initial", f.zcom_medium}, {"zcom_medium_final", l.zcom_medium}, {"zcom_large_final", l.zcom_large},
            {"ranks", ranks.per_member}, {"wall_s", seconds_since(tm)}, {"series", series}};
        mj.update(nlohmann::json::parse(dem::shake_result_json(msr, dem::ResultJson::member)));
        output::write_file_atomically((mdir / "member.json").string(), mj.dump() + "\n");
        member_log.close();
      }
      after(options_, "member");
    }
    ranks.barrier();
  };
  st.discard = [&] { remove_entries(partial, {"bin"}, {"bin-", "member-"}); };
  const RunState::Outcome r = s.run_state.run(st);
  s.keys["shake"] = r.key;
  {
    int n = r.reused ? (ranks.world_rank == 0 ? n_members : 0) : members_resumed;
    if (ranks.mpi && ranks.world_size > 1) MPI_Allreduce(MPI_IN_PLACE, &n, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
    if (n > 0) s.resumed.push_back(std::to_string(n) + " finished member" + (n > 1 ? "s" : ""));
  }
  s.wall[4] = seconds_since(t0);
  s.stages->update(++s.stages_done);
  after(options_, "shake");
}

// ---- 6. outputs (rank 0 gathers the members from their member.json and writes the run) ----
RunOutcome Pipeline::stage_outputs() {
  State& s = *state_;
  const RunOptions& o = options_;
  const RunParameters& p = s.p;
  const dem::DemParameters& dem_params = s.dem_params;
  const Ranks& ranks = s.ranks;
  const int n_hist = s.n_hist, n_beds = s.n_beds, n_members = s.n_members;
  const bool ensemble = s.ensemble;
  const fs::path& partial = s.partial;
  const nlohmann::json& hist = s.hist;
  const history::HistoryConfig& c = s.c;
  const ShakingSchedule& schedule = s.schedules[0];
  output::RunDirectory& rd = *s.rd;
  dem::ShakeResult& sr = s.sr;
  dem::BedDescription& bed = s.bed;
  std::vector<nlohmann::json>& members = s.members;
  auto& wall = s.wall;
  Clock::time_point t0 = Clock::now();
  std::vector<MemberResult> results;  // the members in memory (RunOutcome::members)
  if (ensemble) {
    for (int m = 0; m < n_members; ++m) {
      const fs::path f = partial / member_name(m, n_members) / "member.json";
      if (!fs::exists(f)) throw RunError("member " + std::to_string(m) + " left no result in '" + f.string() + "'");
      members.push_back(nlohmann::json::parse(read_text(f)));
      results.push_back(member_result_from_json(members.back(), f.string()));
    }
    // The first member stands for the run in the keys of a single run (bed, schedule, outcome).
    const MemberResult& m0 = results.front();
    bed = dem::BedDescription{};
    for (int k = 0; k < 3; ++k) bed.counts[k] = m0.grains[static_cast<std::size_t>(k)];
    bed.surface = m0.bed_depth_m;
    nlohmann::json bj = nlohmann::json::parse(read_text(s.bed_dir(0) / "bed.json"));
    bed.box_x = bj.at("box_m").at(0).get<double>();
    bed.box_y = bj.at("box_m").at(1).get<double>();
    bed.packing_core = bj.value("packing_core", 0.0);
    // its shake result (first and last samples only); the schedule's energy is member 0's schedule's
    sr = m0.shake;
    sr.energy_total = schedule.total_energy();
  }
  const dem::Metrics& first = sr.series.front();
  const dem::Metrics& last = sr.series.back();
  if (!ensemble) {
    dem::write_series_csv(sr, rd.path("metrics.csv"));
    dem::write_taps_csv(sr, rd.path("taps.csv"));
    dem::write_series_hdf5(sr, bed, rd.path("metrics.h5"));
    write_schedule_hdf5(schedule, rd.path("schedule.h5"));
    write_schedule_csv(schedule, rd.path("schedule.csv"));
  }
  const std::string used = parameters_text(p, dem_params);
  output::write_file_atomically(rd.path("parameters.prm"), used);

  // The member table and the spread across members.
  std::vector<output::ZcomRun> member_series;  // for the z-COM comparison figure
  std::vector<MemberRow> rows;
  for (const MemberResult& m : results) {
    rows.push_back(MemberRow::from(m));
    output::ZcomRun zr;
    zr.label = member_name(m.member.index, n_members) + " history " + std::to_string(m.member.history) + " bed " +
               std::to_string(m.member.bed);
    zr.time = m.series.time;
    zr.zcom_m = m.series.zcom_medium;
    zr.m_upper = static_cast<int>(m.medium_upper);
    zr.l_upper = static_cast<int>(m.large_upper);
    zr.m_total = static_cast<int>(m.shake.medium_total);
    zr.l_total = static_cast<int>(m.shake.large_total);
    member_series.push_back(std::move(zr));
  }
  // The spread across the members (ensemble.h's spread_of), in result.json's order.
  const EnsembleSpread es = spread_of(results);
  struct SpreadRow {
    const char* key;
    const char* what;
    Spread v;
  };
  const std::vector<SpreadRow> spread = {{"m_upper", "M in the upper layer", es.m_upper},
                                         {"l_upper", "L in the upper layer", es.l_upper},
                                         {"zcom_m_end", "z-COM(M)/depth at the end", es.zcom_m_end},
                                         {"zcom_m_change", "z-COM(M)/depth change", es.zcom_m_change},
                                         {"energy_fraction", "energy fraction delivered", es.energy_fraction}};
  ojson spread_json = ojson::object();
  for (const auto& sp : spread) spread_json[sp.key] = ojson{{"mean", number(sp.v.mean)}, {"std", number(sp.v.std)}};
  if (ensemble) {
    std::vector<std::string> comments = {
        "rubblequake run: one row per ensemble member (history index, bed index; bed seed = Regolith bin/Bed/Seed + bed)",
        "m_upper, l_upper: boulders within the upper layer at the end; zcom: z-COM / bed depth; wall_s: the member's wall time"};
    for (const auto& sp : spread)
      comments.push_back(std::string(sp.key) + ": mean " + format_number(sp.v.mean) + ", std " +
                         format_number(sp.v.std) + " (sample, n - 1)");
    std::vector<std::string> names;
    std::vector<std::vector<double>> columns;
    for (const auto& c : kMemberColumns) {
      names.push_back(c.name);
      columns.push_back(column(rows, c.field));
    }
    output::write_csv(rd.path("members.csv"), comments, names, columns);
  }

  bool png = false;
  if (p.figures) {
    // metrics.csv's columns by name (dem/series_columns.h)
    const auto using_ = [](const char* y) { return " using " + std::to_string(dem::series_column("time_s")) + ":" +
                                                   std::to_string(dem::series_column(y)); };
    std::ofstream g(rd.path("figures.gp"));
    g << "set terminal pngcairo size 800,500\nset datafile separator ','\nset grid\n";
    if (!ensemble) {
      g << "set output 'fig_zcom.png'\nset xlabel 'shaking time (s)'\nset ylabel 'z-COM / bed depth'\nset key bottom right\n"
        << "plot 'metrics.csv' every ::2" << using_("zcom_medium_normalized") << " with linespoints lw 2 title 'M', '' every ::2"
        << using_("zcom_large_normalized") << " with linespoints title 'L'\n"
        << "set output 'fig_upper_layer.png'\nset ylabel 'boulders in the upper layer'\n"
        << "plot 'metrics.csv' every ::2" << using_("medium_upper") << " with linespoints lw 2 title 'M', '' every ::2"
        << using_("large_upper") << " with linespoints title 'L'\n";
      if (!sr.taps.empty()) {
        // fig_taps.png: the outcome at rest after each played event, with the event's Gamma
        // (taps.csv's columns by name, dem/series_columns.h).
        const auto tap = [](const char* y) { return std::to_string(dem::tap_column(y)); };
        g << "set output 'fig_taps.png'\nset datafile columnheaders\nset xlabel 'tap (played event, in order)'\n"
          << "set ylabel 'z-COM(M) / bed depth, at rest after the tap'\nset y2label 'Gamma of the event at the wall'\n"
          << "set logscale y2\nset y2tics\nset ytics nomirror\nset key top left\n"
          << "plot 'taps.csv' using " << tap("tap") << ":" << tap("gamma")
          << " axes x1y2 with impulses lc rgb '#bbbbbb' title 'Gamma (right axis)', '' using " << tap("tap") << ":"
          << tap("zcom_medium_normalized") << " with linespoints lw 2 pt 7 title 'z-COM(M) / depth'\n"
          << "unset logscale y2\nunset y2tics\nunset y2label\nset ytics mirror\nset datafile nocolumnheaders\n";
      }
    } else {
      // the members' z-COM: fig_zcom_compare.png (write_zcom_comparison below)
      g << "set output 'fig_upper_layer.png'\nset xlabel 'shaking time (s)'\nset ylabel 'M in the upper layer'\n"
        << "set key outside right\nplot ";
      for (int m = 0; m < n_members; ++m)
        g << (m ? ", " : "") << "'" << member_name(m, n_members) << "/metrics.csv' every ::2" << using_("medium_upper")
          << " with lines lw 2 title '" << member_name(m, n_members) << "'";
      g << "\n";
    }
    g.close();
    if (ensemble) {  // the members' directories move into DIR first (the script reads them there)
      for (int m = 0; m < n_members; ++m) fs::rename(partial / member_name(m, n_members), rd.path(member_name(m, n_members)));
    }
    png = output::run_gnuplot(rd.path("figures.gp"));
  } else if (ensemble) {
    for (int m = 0; m < n_members; ++m) fs::rename(partial / member_name(m, n_members), rd.path(member_name(m, n_members)));
  }
  // fig:difficA / fig:diffchA: every member's z-COM(M)/depth in one figure, with the spread
  // (output/zcom_compare.h: fig_zcom_compare.png, zcom_runs.csv, zcom_spread.csv).
  std::string zcom_note;
  if (ensemble && p.figures) {
    zcom_note = output::write_zcom_comparison(rd.path(""), member_series);
    s.log("z-COM comparison of the members: " + zcom_note);
  }
  wall[5] = seconds_since(t0);
  const double total_wall = seconds_since(s.t_run);

  // Shaking/Amplitude cap: what the bin played of the schedule (history 0's, for an ensemble).
  long events_capped = 0;
  const ShakingSchedule capped =
      dem::cap_amplitudes(dem::round_durations(schedule, dem_params.shake), dem_params.shake, events_capped);
  const double energy_kept = schedule.total_energy() > 0 ? capped.total_energy() / schedule.total_energy() : 1.0;
  const std::string cap_note =
      dem_params.shake.amplitude_cap > 0
          ? "; amplitude cap " + format_number(dem_params.shake.amplitude_cap) + " m: " + std::to_string(events_capped) +
                " events capped, energy played " + format_number(energy_kept) + " of the schedule's"
          : "";
  dem::Elision elided_again;  // the bin's own count is sr's; this is only the schedule it played
  const double program_ratio =
      dem::program_energy_ratio(dem::elide_quiet(capped, dem_params.shake, elided_again), dem_params.shake);
  const double energy_elided_fraction = schedule.total_energy() > 0 ? sr.energy_elided / schedule.total_energy() : 0.0;

  ojson stage_wall = ojson::object();
  for (int i = 0; i < kStageCount; ++i) stage_wall[stage_names()[static_cast<std::size_t>(i)]] = number(wall[i]);
  for (const auto& [name, w] : s.added_wall) stage_wall[name] = number(w);
  const ojson resumed_json = s.resumed;
  ojson j;
  j["output"] = s.out;
  j["preset"] = dem_params.preset;
  j["frequency_hz"] = number(p.seismic.frequency);
  j["frequency_choice"] = s.frequency_from;
  j["loading"] = s.loading_name;
  j["patch"] = c.patch;
  j["transfer_table_cache"] = s.cache_note;
  j["bed_cache"] = s.bed_note;
  j["d_min_m"] = number(hist["d_min_m"].get<double>());
  j["d_cut_m"] = number(hist["d_cut_m"].get<double>());
  j["d_max_m"] = number(hist["d_max_m"].get<double>());
  j["impacts_per_bin"] = {hist["sampled_impacts"][0].get<long>(), hist["sampled_impacts"][1].get<long>()};
  j["expected_impacts_per_bin"] = {number(hist["expected_impacts"][0].get<double>()),
                                   number(hist["expected_impacts"][1].get<double>())};
  j["gamma_eq"] = ojson{{"gamma1", number(hist["gamma1"].get<double>())},
                        {"gamma2", number(hist["gamma2"].get<double>())},
                        {"gamma3", number(hist["gamma3"].get<double>())},
                        {"gamma3_bin2", number(hist.value("gamma3_bin2", 0.0))},
                        {"used", hist["gamma_eq_choice"].get<std::string>()},
                        {"value", number(hist["gamma_eq"].get<double>())}};
  j["schedule_kind"] = schedule.kind;
  j["schedule_events"] = schedule.events.size();
  j["schedule_duration_s"] = number(schedule.total_duration());
  j["amplitude_cap_m"] = number(dem_params.shake.amplitude_cap);
  j["events_capped"] = events_capped;
  j["schedule_energy_played_fraction"] = number(energy_kept);
  j["duration_rounding"] = dem_params.shake.duration_rounding;
  j["program_energy_ratio"] = number(program_ratio);
  j["quiet_gamma"] = number(dem_params.shake.quiet_gamma);
  // events_played .. max_overlap_over_d_s: dem's writer of a shake's result (result_json.h)
  const ojson shake_keys = ojson::parse(dem::shake_result_json(sr, dem::ResultJson::run));
  for (const auto& kv : shake_keys.items()) j[kv.key()] = kv.value();
  j["grains"] = ojson{{"S", bed.counts[0]}, {"M", bed.counts[1]}, {"L", bed.counts[2]}};
  j["bed_depth_m"] = number(bed.surface);
  j["boulders_in_upper_layer"] = ojson{{"M", last.medium_upper}, {"L", last.large_upper}};
  j["boulders_total"] = ojson{{"M", sr.medium_total}, {"L", sr.large_total}};
  j["upper_layer_m"] = number(dem_params.shake.upper_layer);
  j["zcom_medium_initial"] = number(first.zcom_medium);
  j["zcom_medium_final"] = number(last.zcom_medium);
  j["zcom_large_final"] = number(last.zcom_large);
  j["energy_fraction_delivered"] = number(sr.energy_fraction);
  j["shaken_time_s"] = number(sr.shaken_time);
  j["stop_reason"] = sr.stop_reason;
  j["steps"] = sr.steps;
  j["stage_wall_s"] = stage_wall;
  j["wall_seconds"] = number(total_wall);
  j["resumed"] = resumed_json;
  if (ensemble) {
    ojson mj = ojson::array();
    for (auto m : members) {
      m.erase("series");
      mj.push_back(ojson::parse(m.dump()));
    }
    j["histories"] = n_hist;
    j["beds"] = n_beds;
    j["members"] = mj;
    j["spread"] = spread_json;
    j["ranks"] = ranks.world_size;
    j["ranks_per_member"] = ranks.per_member;
    j["groups"] = ranks.groups;
  }
  const std::string json_text = j.dump();
  output::write_file_atomically(rd.path("result.json"), json_text + "\n");

  {  // run.h5: the outcome with units, every parameter as an attribute of /parameters
    Hdf5File h5(rd.path("run.h5"));
    write_parameters_hdf5(h5, used);
    h5.scalar("/frequency", p.seismic.frequency, "Hz", "seismic frequency f used by the run");
    h5.scalar("/d_min", hist["d_min_m"].get<double>(), "m", "smallest impactor diameter of bin 1");
    h5.scalar("/d_cut", hist["d_cut_m"].get<double>(), "m", "diameter between bin 1 and bin 2");
    h5.scalar("/d_max", hist["d_max_m"].get<double>(), "m", "largest impactor diameter of bin 2");
    h5.scalar("/gamma_eq", hist["gamma_eq"].get<double>(), "1", "Gamma_eq of the schedule (History/Gamma eq)");
    h5.scalar("/medium_in_upper_layer", static_cast<double>(last.medium_upper), "1", "M boulders in the upper layer at the end");
    h5.scalar("/large_in_upper_layer", static_cast<double>(last.large_upper), "1", "L boulders in the upper layer at the end");
    h5.scalar("/zcom_medium_final", last.zcom_medium, "1", "z-COM of the M boulders / bed depth at the end");
    std::vector<double> w(wall.begin(), wall.end());
    h5.dataset("/stage_wall", w, "s", "wall time of the stages frequency, loading, history, bed, shake, outputs");
    if (ensemble) {
      h5.group("/members");
      for (const auto& c : kMemberColumns)
        h5.dataset(std::string("/members/") + c.name, column(rows, c.field), c.unit, std::string("per member: ") + c.name);
    }
    h5.close();
  }

  std::string resumed_text = "[";
  for (std::size_t i = 0; i < s.resumed.size(); ++i) resumed_text += (i ? ", " : "") + ojson(s.resumed[i]).dump();
  resumed_text += "]";
  std::string added_rows;  // the added stages (stages.h), between shake and outputs
  for (const auto& [name, w] : s.added_wall) added_rows += "| " + name + " | added stage | " + format_number(w) + " |\n";
  std::ostringstream md;
  md << "# rubblequake run\n\n"
     << (ensemble ? "" : dem::outcome_sentence(sr, schedule, dem_params.shake) + "\n\n") << "## Inputs\n\n"
     << "- body " << format_number(p.body.axes[0]) << " x " << format_number(p.body.axes[1]) << " x "
     << format_number(p.body.axes[2]) << " m (full axes), bulk density " << format_number(p.body.bulk_density)
     << " kg/m^3, g = " << format_number(p.body.surface_gravity) << " m/s^2\n"
     << "- K_s = " << format_number(p.seismic.diffusivity) << " m^2/s, Q = " << format_number(p.seismic.quality)
     << ", v_p = " << format_number(p.seismic.p_wave_speed) << " m/s\n"
     << "- patch " << c.patch << ", loading " << s.loading_name << ", seed " << c.seed << ", " << c.histories << " histories\n"
     << "- bin preset " << dem_params.preset << ": " << bed.counts[0] << " S, " << bed.counts[1] << " M, " << bed.counts[2]
     << " L in " << format_number(bed.box_x) << " m x " << format_number(bed.box_y) << " m\n"
     << (ensemble ? "- ensemble: " + std::to_string(n_hist) + " histories x " + std::to_string(n_beds) + " beds (bed seeds " +
                        std::to_string(dem_params.bed.seed) + ".." + std::to_string(dem_params.bed.seed + n_beds - 1) + ") = " +
                        std::to_string(n_members) + " members, on " + std::to_string(ranks.world_size) + " rank(s) in " +
                        std::to_string(ranks.groups) + " group(s) of " + std::to_string(ranks.per_member) + "\n"
                  : std::string())
     << (!o.parameters_file.empty() ? "- parameter file " + o.parameters_file + "\n" : "- the built-in defaults\n")
     << "\n## Stages\n\n| stage | key numbers | wall time (s) |\n|---|---|---|\n"
     << "| frequency | f = " << format_number(p.seismic.frequency) << " Hz (" << s.frequency_from << ") | " << format_number(wall[0]) << " |\n"
     << "| loading | " << s.loading_name << ", volume " << format_number(s.loading_volume) << " m^3"
     << (s.cache_note.empty() ? "" : "; " + s.cache_note) << " | " << format_number(wall[1]) << " |\n"
     << "| history | D_min " << format_number(hist["d_min_m"].get<double>()) << " m, D_c " << format_number(hist["d_cut_m"].get<double>())
     << " m, D_max " << format_number(hist["d_max_m"].get<double>()) << " m; impacts " << hist["sampled_impacts"][0].get<long>()
     << " (bin 1), " << hist["sampled_impacts"][1].get<long>() << " (bin 2); Gamma_1 " << format_number(hist["gamma1"].get<double>())
     << ", Gamma_2 " << format_number(hist["gamma2"].get<double>()) << ", Gamma_3 " << format_number(hist["gamma3"].get<double>())
     << "; Gamma_eq " << format_number(hist["gamma_eq"].get<double>()) << " (" << hist["gamma_eq_choice"].get<std::string>() << ")"
     << (n_hist > 1 ? " (history 0)" : "") << " | " << format_number(wall[2]) << " |\n"
     << "| schedule | " << schedule.kind << ", " << schedule.events.size() << " events, " << format_number(schedule.total_duration())
     << " s" << cap_note << (n_hist > 1 ? " (history 0)" : "") << " | (in history) |\n"
     << "| bed | depth " << format_number(bed.surface) << " m" << (ensemble ? " (member 0)" : ", packing " + format_number(bed.packing_core) + " (core)")
     << (s.bed_note.empty() ? "" : "; " + s.bed_note) << " | " << format_number(wall[3]) << " |\n"
     << "| shake | " << format_number(sr.shaken_time) << " s shaken (" << sr.stop_reason << "), " << sr.steps
     << " steps, energy fraction delivered " << format_number(sr.energy_fraction) << "; durations played as "
     << dem_params.shake.duration_rounding << " (the wall's program carries " << format_number(program_ratio)
     << " times the played events' energy)"
     << (dem_params.shake.quiet_gamma > 0
             ? "; " + std::to_string(sr.events_done) + " of " + std::to_string(sr.events_total) + " events played, " +
                   std::to_string(sr.events_elided) + " quiet ones elided (Gamma at the wall below " +
                   format_number(dem_params.shake.quiet_gamma) + ", largest " + format_number(sr.gamma_elided_max) + ", " +
                   format_number(energy_elided_fraction) + " of the energy)"
             : "")
     << (ensemble ? " (member 0)" : "") << " | "
     << format_number(wall[4]) << " |\n"
     << added_rows << "| outputs | | " << format_number(wall[5]) << " |\n";
  if (!ensemble) {
    md << "\n## Outcome\n\n"
       << "- boulders in the upper layer (" << format_number(dem_params.shake.upper_layer) << " m): M " << last.medium_upper << "/"
       << sr.medium_total << ", L " << last.large_upper << "/" << sr.large_total << "\n"
       << "- z-COM of M / depth: " << format_number(first.zcom_medium) << " -> " << format_number(last.zcom_medium) << "\n";
    md << "- taps (events played, the bed measured after each" << (dem_params.shake.between_events == "settle" ? " at rest" : "")
       << "): " << j["taps"].size()
       << (sr.taps_not_at_rest > 0 && dem_params.shake.between_events == "settle"
               ? ", " + std::to_string(sr.taps_not_at_rest) + " of them STILL MOVING at their settling limit"
               : "")
       << "\n"
       << "- grains escaped (upward faster than the escape speed " << format_number(sr.escape_speed)
       << " m/s above the bed): S " << sr.escaped[0] << ", M " << sr.escaped[1] << ", L " << sr.escaped[2] << "\n"
       << "- largest contact overlap at the samples: " << format_number(sr.max_overlap_over_d) << " d_S"
       << (sr.max_overlap_over_d > dem::kOverlapWarning ? " (ABOVE the bound " + format_number(dem::kOverlapWarning) +
                                                              ": contacts too soft for this shaking)"
                                                        : "")
       << "\n";
  } else {
    md << "\n## Members\n\n| member | history | bed (seed) | M upper | L upper | z-COM(M)/depth start -> end | energy fraction | wall (s) |\n"
       << "|---|---|---|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const MemberRow& r = rows[i];
      md << "| " << member_name(static_cast<int>(i), n_members) << " | " << r.history << " | " << r.bed << " ("
         << r.bed_seed << ") | " << r.m_upper << "/" << r.m_total << " | " << r.l_upper << "/" << r.l_total << " | "
         << format_number(r.zcom_m_start) << " -> " << format_number(r.zcom_m_end) << " | "
         << format_number(r.energy_fraction) << " | " << format_number(r.wall_s) << " |\n";
    }
    md << "\n## Spread across the " << n_members << " members (mean, sample std)\n\n";
    for (const auto& sp : spread)
      md << "- " << sp.what << ": " << format_number(sp.v.mean) << " +- " << format_number(sp.v.std) << "\n";
    md << "- upper layer " << format_number(dem_params.shake.upper_layer) << " m\n";
  }
  md << "- total wall time " << format_number(total_wall) << " s"
     << (s.resumed.empty() ? std::string() : " (this invocation; resumed: " + resumed_text + ")") << "\n\n";
  if (!ensemble) {
    md << "Files: result.json, run.h5, schedule.h5, schedule.csv, metrics.csv, metrics.h5, initial.dump, final.dump (OVITO), "
          "in.lammps, log.lammps, run.log, bed/, parameters.prm, taps.csv"
       << (png ? ", fig_zcom.png, fig_upper_layer.png" : "") << (png && !sr.taps.empty() ? ", fig_taps.png" : "");
  } else {
    md << "Files: result.json, run.h5, members.csv, run.log, parameters.prm" << (png ? ", fig_upper_layer.png" : "")
       << (p.figures ? ", zcom_runs.csv, zcom_spread.csv" : "")
       << (zcom_note.rfind("fig_zcom_compare.png", 0) == 0 ? ", fig_zcom_compare.png" : "")
       << "; per member in member-NN/: schedule.h5, schedule.csv, metrics.csv, taps.csv, metrics.h5, initial.dump, final.dump "
          "(OVITO), in.lammps, log.lammps, run.log, bed/, member.json";
  }
  md << "\n";
  output::write_file_atomically(rd.path("summary.md"), md.str());
  s.runlog.close();
  rd.commit();
  ranks.barrier();
  dem::Lammps::forget_on_fatal_error(s.work);
  s.stages->finish();
  std::error_code ec;
  fs::remove_all(partial, ec);

  RunOutcome outcome{s.out, json_text, "", {}};
  if (!ensemble) {
    outcome.line = "wrote " + s.out + ": upper layer M " + std::to_string(last.medium_upper) + "/" + std::to_string(sr.medium_total) +
                   ", L " + std::to_string(last.large_upper) + "/" + std::to_string(sr.large_total) + "; z-COM(M)/depth " +
                   format_number(first.zcom_medium) + " -> " + format_number(last.zcom_medium) + " (" + sr.stop_reason + ")";
  } else {
    outcome.line = "wrote " + s.out + ": " + std::to_string(n_members) + " members; M in the upper layer " +
                   format_number(es.m_upper.mean) + " +- " + format_number(es.m_upper.std) +
                   ", z-COM(M)/depth at the end " + format_number(es.zcom_m_end.mean) + " +- " +
                   format_number(es.zcom_m_end.std);
  }
  if (!ensemble) {  // the run's one member, as an ensemble's member would hold it
    MemberResult one;
    one.bed_seed = dem_params.bed.seed;
    one.grains = {bed.counts[0], bed.counts[1], bed.counts[2]};
    one.bed_depth_m = bed.surface;
    one.zcom_medium_initial = first.zcom_medium;
    one.zcom_medium_final = last.zcom_medium;
    one.zcom_large_final = last.zcom_large;
    one.medium_upper = last.medium_upper;
    one.large_upper = last.large_upper;
    one.wall_s = wall[4];
    one.shake = sr;
    for (const dem::Metrics& x : sr.series) {
      one.series.time.push_back(x.time);
      one.series.zcom_medium.push_back(x.zcom_medium);
      one.series.zcom_large.push_back(x.zcom_large);
      one.series.medium_upper.push_back(x.medium_upper);
      one.series.large_upper.push_back(x.large_upper);
    }
    results.push_back(std::move(one));
  }
  outcome.members = std::move(results);
  return outcome;
}

}  // namespace rubblequake::pipeline
