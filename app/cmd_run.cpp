// rubblequake run — the whole pipeline in one process (docs/pipeline.md): frequency choice ->
// loading model -> collision history -> shaking schedule -> regolith bin (LAMMPS, at a preset)
// -> segregation metrics.  Every stage is the library call its own subcommand makes
// (resolve_frequency, history::make_loading / run_history, dem::Bin); each stage's result is
// saved in DIR.partial as it finishes, so that --resume continues from the last finished stage
// (or the bin's own checkpoint).  DIR appears only when the run is complete.
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <unistd.h>

#include "cli.h"
#include "output.h"
#include "parameters.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/core/hdf5_file.h"
#include "rubblequake/core/schedule_hdf5.h"
#include "rubblequake/dem/bin.h"
#include "rubblequake/dem/lammps.h"
#include "rubblequake/dem/parameters.h"
#include "rubblequake/diffusion/fem/fem_diffusion.h"
#include "rubblequake/diffusion/fem/transfer_table_io.h"
#include "rubblequake/gravity/gravity.h"
#include "rubblequake/history/ellipsoid.h"
#include "rubblequake/history/history.h"
#include "rubblequake/meshes/meshes.h"
#include "rubblequake/output/zcom_compare.h"

namespace fs = std::filesystem;

namespace rubblequake::app {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The stages, in order; RQ_RUN_ABORT_AFTER=<stage> makes the process end at once (no cleanup,
// as a kill would) right after that stage's result is saved: the resume test uses it.
const char* const kStages[] = {"frequency", "loading", "history", "bed", "shake", "outputs"};
constexpr int kStageCount = 6;

void maybe_abort_after(const std::string& stage) {
  const char* a = std::getenv("RQ_RUN_ABORT_AFTER");
  if (a && stage == a) {
    std::fprintf(stderr, "rubblequake: RQ_RUN_ABORT_AFTER=%s: stopping here (test hook)\n", a);
    std::fflush(stderr);
    std::_Exit(75);
  }
}

// FNV-1a, 64 bit: the cache key of a transfer table (stable across runs and machines).
std::uint64_t fnv1a(const std::string& s, std::uint64_t h = 1469598103934665603ull) {
  for (unsigned char ch : s) h = (h ^ ch) * 1099511628211ull;
  return h;
}
// The key of a cache entry: that hash in 16 hex digits.
std::string cache_key(std::uint64_t h) {
  char key[17];
  std::snprintf(key, sizeof key, "%016llx", static_cast<unsigned long long>(h));
  return key;
}

// ---- the ensemble and its groups of ranks (docs/pipeline.md, "Ensembles") ----

// Under mpirun the world is split into groups of `ranks per member` ranks (MPI_Comm_split, as
// LAMMPS's multi-partition mode does); group g runs members g, g + groups, ... (round-robin by
// index), each with its own LAMMPS instance on the group's communicator.  Without a launcher
// (MPI not initialised here) there is one group of one rank and LAMMPS takes MPI_COMM_WORLD.
struct Ranks {
  bool mpi = false;
  int world_rank = 0, world_size = 1, group = 0, groups = 1, group_rank = 0, per_member = 1;
  MPI_Comm comm = MPI_COMM_NULL;
  int fortran_comm = -1;  ///< for dem::Bin; -1 = MPI_COMM_WORLD (one rank)
  void barrier() const {
    if (mpi) MPI_Barrier(MPI_COMM_WORLD);
  }
  std::string broadcast(std::string s) const {
    if (!mpi || world_size == 1) return s;
    int n = static_cast<int>(s.size());
    MPI_Bcast(&n, 1, MPI_INT, 0, MPI_COMM_WORLD);
    s.resize(static_cast<std::size_t>(n));
    MPI_Bcast(s.data(), n, MPI_CHAR, 0, MPI_COMM_WORLD);
    return s;
  }
  int broadcast(int v) const {
    if (mpi && world_size > 1) MPI_Bcast(&v, 1, MPI_INT, 0, MPI_COMM_WORLD);
    return v;
  }
};

Ranks split_ranks(int per_member) {
  Ranks r;
  r.per_member = per_member;
  int init = 0;
  MPI_Initialized(&init);
  if (!init) {
    if (per_member != 1)
      throw InputError("--ranks-per-member", std::to_string(per_member) + " without mpirun (one rank)",
                       "1, or run under mpirun -np N with N a multiple of it");
    return r;
  }
  r.mpi = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &r.world_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &r.world_size);
  if (per_member < 1 || r.world_size % per_member != 0)
    throw InputError("--ranks-per-member", std::to_string(per_member) + " does not divide the " +
                     std::to_string(r.world_size) + " ranks", "a divisor of mpirun's -np");
  r.groups = r.world_size / per_member;
  r.group = r.world_rank / per_member;
  MPI_Comm_split(MPI_COMM_WORLD, r.group, r.world_rank, &r.comm);
  MPI_Comm_rank(r.comm, &r.group_rank);
  r.fortran_comm = static_cast<int>(MPI_Comm_c2f(r.comm));
  return r;
}

// Member m of an ensemble of H histories x B beds is (history m / B, bed m % B): its seeds are
// functions of m alone (history seed ensemble_seed(History/Seed, m / B), bed seed
// Regolith bin/Bed/Seed + m % B), never of the rank or group that runs it.
std::string member_name(int m, int members) {
  const int width = std::max(2, static_cast<int>(std::to_string(members - 1).size()));
  std::string n = std::to_string(m);
  return "member-" + std::string(static_cast<std::size_t>(std::max(0, width - static_cast<int>(n.size()))), '0') + n;
}

// A number of a member.json: NaN where it holds null (nlohmann writes NaN, e.g. the z-COM of L
// in a bed without L, as null).
double num_of(const nlohmann::json& j) { return j.is_null() ? std::nan("") : j.get<double>(); }

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}
// Sample standard deviation (n - 1): the spread of the members as an estimate of that of the
// population of histories or beds; 0 for a single member.
double std_of(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean_of(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}


// History/Loading = fem-table:MESH: the reciprocity transfer table of the mesh at the patch (one
// FEM solve, as `rubblequake transfer-table`), cached in cache_dir under a key that hashes every
// input of the solve (the mesh file's bytes, K, f, Q, sigma, the patch, the solver options).
// Returns the table's path; `reused` says whether the cache had it.
// Under mpirun the solve is distributed over MPI_COMM_WORLD (every rank takes part); rank 0
// decides whether the cache has the table and alone writes it.
std::string cached_transfer_table(const std::string& mesh, const diffusion::DiffusionParameters& diffusion_params, const Vec3& patch,
                                  double body_length, const std::optional<Vec3>& curved_axes, const fs::path& cache_dir,
                                  bool& reused, std::ostream& log, const Ranks& ranks) {
  diffusion::fem::FemOptions opt;
  opt.curved_axes = curved_axes;  // the built-in ellipsoid: its quadratic (curved) boundary
  // The table must end on the plateau eps = exp(-lambda t) (the loading model checks it): the
  // slowest diffusive mode across the body's longest axis L decays as exp(-pi^2 K t / L^2), so
  // T = 10 L^2 / K leaves it at exp(-99); at least 200 s (as test_transfer_cli's small body).
  opt.end_time = std::max(200.0, 10.0 * body_length * body_length / diffusion_params.diffusivity);
  opt.samples_per_decade = 20;
  std::ostringstream inputs;
  inputs.precision(17);
  inputs << "K=" << diffusion_params.diffusivity << " f=" << diffusion_params.frequency << " Q=" << diffusion_params.quality << " sigma=" << diffusion_params.source_width
         << " patch=" << patch[0] << "," << patch[1] << "," << patch[2] << " end=" << opt.end_time
         << " spd=" << opt.samples_per_decade << " degree=" << opt.degree << " solver=" << opt.linear_solver
         << " rtol=" << opt.relative_tolerance << " atol=" << opt.absolute_tolerance << " format=2";  // 2: quadratic tables
  if (curved_axes) inputs << " curved=" << (*curved_axes)[0] << "," << (*curved_axes)[1] << "," << (*curved_axes)[2];
  const std::string key = cache_key(fnv1a(inputs.str(), fnv1a(read_text(mesh))));
  const fs::path file = cache_dir / ("transfer-" + key + ".h5");
  reused = ranks.broadcast(ranks.world_rank == 0 && fs::exists(file) ? 1 : 0) != 0;
  if (reused) {
    log << "transfer table: reusing " << file.string() << " (key " << key << ")\n";
    return file.string();
  }
  if (ranks.world_rank == 0) fs::create_directories(cache_dir);
  const diffusion::fem::FemDiffusion solver(mesh, diffusion_params, opt);
  log << "transfer table: solving on " << solver.n_dofs() << " DoFs (key " << key << ")\n";
  diffusion::fem::TransferTable table = solver.transfer_table(patch);
  table.volume = solver.volume();
  if (ranks.world_rank == 0) {
    const std::string tmp = file.string() + ".tmp";
    diffusion::fem::save_transfer_table(table, tmp);
    fs::rename(tmp, file);
    write_file_atomically(file.string() + ".inputs", "mesh=" + mesh + " " + inputs.str() + "\n");
  }
  ranks.barrier();
  return file.string();
}

// History/Loading = fem-table:ellipsoid[:H]: the built-in ellipsoid of Body/Axes, meshed at size H
// (default 40 m) and H/8 within 3 sigma of the patch (as cuboid_vs_ellipsoid_segregation, whose
// tables converge there to 0.36 % impact by impact from H = 40 m to 20 m; docs/fem-diffusion.md
// section 7c).  The size, or nothing if `loading` names a mesh file.
std::optional<double> builtin_ellipsoid_size(const std::string& loading) {
  const std::string name = "fem-table:ellipsoid";
  if (loading.rfind(name, 0) != 0 || (loading.size() > name.size() && loading[name.size()] != ':')) return std::nullopt;
  if (loading.size() == name.size()) return 40.0;
  const std::string v = loading.substr(name.size() + 1);
  char* end = nullptr;
  const double h = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !(h > 0) || !std::isfinite(h))
    throw InputError("History/Loading", "'" + loading + "'", "fem-table:ellipsoid or fem-table:ellipsoid:H with a mesh size H > 0 m");
  return h;
}

// The mesh of the built-in ellipsoid, generated once into the cache under the hash of its inputs.
std::string cached_ellipsoid_mesh(const Vec3& axes, double h, double sigma, const Vec3& patch, const fs::path& cache_dir,
                                  std::ostream& log, const Ranks& ranks) {
  const meshes::MeshSpec spec = meshes::ellipsoid_refined_near(axes, h, patch, h / 8, 3 * sigma);
  std::ostringstream in;
  in.precision(17);
  in << "ellipsoid axes=" << axes[0] << "," << axes[1] << "," << axes[2] << " h=" << h << " h0=" << h / 8
     << " radius=" << 3 * sigma << " near=" << patch[0] << "," << patch[1] << "," << patch[2] << " format=1";
  const fs::path file = cache_dir / ("ellipsoid-" + cache_key(fnv1a(in.str())) + ".msh");
  if (ranks.world_rank == 0 && !fs::exists(file)) {
    fs::create_directories(cache_dir);
    const fs::path tmp = cache_dir / ("ellipsoid-" + cache_key(fnv1a(in.str())) + ".tmp-" + std::to_string(::getpid()) + ".msh");
    const meshes::MeshInfo info = meshes::generate_mesh(spec, tmp.string());
    fs::rename(tmp, file);
    write_file_atomically(file.string() + ".inputs", in.str() + "\n");
    log << "built-in ellipsoid: meshed " << file.string() << " (" << info.n_tetrahedra << " tetrahedra)\n";
  } else if (ranks.world_rank == 0) {
    log << "built-in ellipsoid: reusing " << file.string() << "\n";
  }
  ranks.barrier();
  return file.string();
}

int run_pipeline(const std::vector<std::string>& args) {
  Options o("run",
            "run [--parameters FILE.prm] [--preset ci|laptop|paper] --out DIR [--resume] [--ranks-per-member N]\n"
            "    [--no-figures] [--json]",
            "The whole pipeline (docs/pipeline.md): the seismic frequency (Seismic properties/Frequency\n"
            "choice), the loading model at the patch (History/Loading: the cuboid in closed form or a\n"
            "transfer table), the collision history and its shaking schedule (subsection History), the\n"
            "regolith bin shaken by that schedule in LAMMPS (subsection Regolith bin, defaults from\n"
            "--preset), and the segregation metrics.  Without a parameter file: the paper's Itokawa case.\n"
            "Writes summary.md, result.json, run.h5 (every parameter as an attribute), schedule.h5/.csv,\n"
            "metrics.csv/.h5, LAMMPS dumps (OVITO), in.lammps, PNG figures and parameters.prm into DIR,\n"
            "which appears only once the run is complete.  Each stage's result is kept in DIR.partial as it\n"
            "finishes; --resume continues an interrupted run from there (the bin from its last checkpoint).\n"
            "An ensemble (History/Histories > 1 or Run/Beds > 1) shakes a bin for every (history, bed)\n"
            "member, each in DIR/member-NN/, with a member table (members.csv) and the spread across\n"
            "members; under mpirun the ranks are split into groups of --ranks-per-member that run whole\n"
            "members, with a result that does not depend on the number of ranks.\n"
            "SI units, except History/Lifetime, which the file gives in years (converted to s).");
  o.value("parameters", "FILE", "parameter file (.prm): the stages' subsections and 'Regolith bin'")
      .value("preset", "NAME", "ci | laptop | paper: the defaults of subsection Regolith bin", "laptop")
      .value("out", "DIR", "run directory (overrides Output/Directory)")
      .value("cache", "DIR", "cache of prepared beds and of the transfer tables of History/Loading = fem-table:MESH", "runs/cache")
      .value("ranks-per-member", "N", "under mpirun: ranks of each group (one LAMMPS instance per member)", "1")
      .flag("resume", "continue the interrupted run of the same parameters from DIR.partial")
      .flag("no-bed-cache", "prepare the bed even if the cache holds one of the same inputs, and do not cache it")
      .flag("no-figures", "do not draw PNG figures")
      .flag("json", "print one JSON object on stdout");
  if (!o.parse(args, std::cout)) return 0;
  const Clock::time_point t_run = Clock::now();

  // ---- inputs: every check before anything is written (every rank checks alike) ----
  const dem::DemParameters dem_defaults = dem::preset(o.str("preset"));
  dem::DemParameters dem_params = dem_defaults;
  RunParameters p = read_parameters(
      o.given("parameters") ? o.str("parameters") : "",
      [&](dealii::ParameterHandler& h) { dem::declare_parameters(h, dem_defaults); },
      [&](dealii::ParameterHandler& h) { dem_params = dem::parse_parameters(h, dem_defaults); });
  if (o.given("out")) p.output_directory = o.str("out");
  if (o.is_set("no-figures")) p.figures = false;
  dem_params.validate();
  const int per_member = static_cast<int>(o.integer("ranks-per-member", 1, 1 << 20));
  const Ranks ranks = split_ranks(per_member);
  const bool root = ranks.world_rank == 0;
  const std::string out = p.output_directory;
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
  const int n_hist = p.history.histories, n_beds = p.beds, n_members = n_hist * n_beds;
  const bool ensemble = n_members > 1;
  // The parameters as given (before the frequency is resolved) identify the run for --resume.
  std::ostringstream given_prm;
  write_parameters(p, given_prm);
  dem::print_parameters(given_prm, dem_params);
  const fs::path partial = out + ".partial";
  const bool resume = o.is_set("resume");
  if (resume) {
    if (!fs::exists(partial / "parameters.prm"))
      throw InputError("--resume", "'" + partial.string() + "' holds no interrupted run", "the DIR of an interrupted run");
    if (read_text(partial / "parameters.prm") != given_prm.str())
      throw InputError("--resume", "the parameters differ from those of the interrupted run in '" + partial.string() + "'",
                       "the same parameter file and preset");
  }
  // Rank 0 makes the run directory (a temporary until commit(); stale temporaries of DIR that a
  // killed run left are removed there, with one line) and tells the others its path.
  std::unique_ptr<RunDirectory> rd;
  std::string work;
  {
    std::string failure;
    if (root) {
      try {
        rd = std::make_unique<RunDirectory>(out);
        if (!resume) {
          std::error_code ec;
          fs::remove_all(partial, ec);
          fs::create_directories(partial);
          write_file_atomically((partial / "parameters.prm").string(), given_prm.str());
        }
        work = rd->path("");
      } catch (const InputError& e) {
        failure = e.what();
        if (!ranks.mpi || ranks.world_size == 1) throw;
      }
    }
    work = ranks.broadcast(work);
    if (work.empty()) {
      if (root) throw InputError("output directory", failure, "a writable path");
      throw InputError("output directory", "refused on rank 0", "a writable path");
    }
  }
  dem::Lammps::remove_on_fatal_error(work);
  // Bad input found only by a stage (a mesh the FEM solver rejects, ...) leaves nothing behind
  // either; a run failure (RunError) keeps DIR.partial for --resume.
  try {

  Progress stages("stages", kStageCount);
  std::vector<double> wall(kStageCount, 0.0);
  std::vector<std::string> resumed;
  std::ofstream runlog;
  if (root) runlog.open((fs::path(work) / "run.log").string());
  auto log = [&](const std::string& line) {
    if (!root) return;
    std::fprintf(stderr, "\nrubblequake: %s\n", line.c_str());
    runlog << line << "\n" << std::flush;
  };
  stages.update(0);
  if (ensemble || ranks.world_size > 1)
    log("ensemble: " + std::to_string(n_hist) + " histories x " + std::to_string(n_beds) + " beds = " +
        std::to_string(n_members) + " members; " + std::to_string(ranks.world_size) + " ranks in " +
        std::to_string(ranks.groups) + " groups of " + std::to_string(ranks.per_member));

  // ---- 1. frequency (every rank: the modal stage may be collective; rank 0 saves it) ----
  Clock::time_point t0 = Clock::now();
  const fs::path freq_file = partial / "frequency.json";
  std::string frequency_from = p.frequency_choice;
  if (resume && fs::exists(freq_file)) {
    const auto j = nlohmann::json::parse(read_text(freq_file));
    p.seismic.frequency = j.at("frequency_hz").get<double>();
    p.frequency_resolved_from = j.at("from").get<std::string>();
    p.frequency_choice = "paper";
    frequency_from = j.at("from").get<std::string>();
    resumed.push_back("frequency");
  } else {
    std::ostringstream flog;
    resolve_frequency(p, flog);
    if (root && !flog.str().empty()) runlog << flog.str();
    if (root)
      write_file_atomically(freq_file.string(),
                            nlohmann::json{{"frequency_hz", p.seismic.frequency}, {"from", frequency_from}}.dump() + "\n");
  }
  wall[0] = seconds_since(t0);
  log("frequency f = " + format_number(p.seismic.frequency) + " Hz (" + frequency_from + ")");
  stages.update(1);
  maybe_abort_after("frequency");

  // ---- 2. loading model ----
  t0 = Clock::now();
  history::HistoryConfig c = history_config(p);
  std::string cache_note;
  if (c.loading.rfind("fem-table:", 0) == 0) {
    bool reused = false;
    std::ostringstream tlog;
    const Vec3 x = history::parse_surface_point("History/Patch", c.patch, history::Ellipsoid::from_full_axes(c.body.axes));
    std::string mesh = c.loading.substr(10);
    std::optional<Vec3> curved;
    if (const auto h = builtin_ellipsoid_size(c.loading)) {
      mesh = cached_ellipsoid_mesh(c.body.axes, *h, p.diffusion_parameters().source_width, x, o.str("cache"), tlog, ranks);
      curved = c.body.axes;
    }
    c.loading = "table:" + cached_transfer_table(mesh, p.diffusion_parameters(), x,
                                                    std::max({c.body.axes[0], c.body.axes[1], c.body.axes[2]}), curved,
                                                    o.str("cache"), reused, tlog, ranks);
    if (root) runlog << tlog.str();
    cache_note = reused ? "transfer table reused from the cache" : "transfer table computed and cached";
  }
  const auto loading = history::make_loading(c);
  const std::string loading_name = loading->model_name();
  wall[1] = seconds_since(t0);
  log("loading model " + loading_name + " at " + c.patch + ", volume " + format_number(loading->volume()) + " m^3" +
      (cache_note.empty() ? "" : "; " + cache_note));
  stages.update(2);
  maybe_abort_after("loading");

  // ---- 3. history and schedules (every rank computes them, deterministically from the seeds;
  // rank 0 saves them).  History k's schedule: schedule.h5 (k = 0), schedule-k.h5 ----
  t0 = Clock::now();
  auto sched_file = [&](int k) { return partial / (k == 0 ? std::string("schedule.h5") : "schedule-" + std::to_string(k) + ".h5"); };
  const fs::path hist_file = partial / "history.json";
  std::vector<ShakingSchedule> schedules(static_cast<std::size_t>(n_hist));
  nlohmann::json hist;
  bool have_saved = resume && fs::exists(hist_file);
  for (int k = 0; k < n_hist && have_saved; ++k) have_saved = fs::exists(sched_file(k));
  if (have_saved) {
    for (int k = 0; k < n_hist; ++k) schedules[k] = read_schedule_hdf5(sched_file(k).string());
    hist = nlohmann::json::parse(read_text(hist_file));
    resumed.push_back("history");
  } else {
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
    if (root) {
      for (int k = 0; k < n_hist; ++k) {
        const std::string tmp = sched_file(k).string() + ".tmp";
        write_schedule_hdf5(schedules[k], tmp);
        fs::rename(tmp, sched_file(k));
      }
      write_file_atomically(hist_file.string(), hist.dump() + "\n");
    }
  }
  for (const auto& s : schedules) s.validate();
  const ShakingSchedule& schedule = schedules[0];
  // The bin's g_A follows the one gravity choice (docs/gravity.md): under Gravity/Model = local
  // it is the effective gravity at the patch, the g the schedule's Gamma was computed with.
  if (p.gravity.model == gravity::GravityModel::Local) {
    dem_params.shake.gravity = schedule.gravity;
    dem_params.prep.final_gravity = schedule.gravity;
  }
  wall[2] = seconds_since(t0);
  log("history: impacts " + std::to_string(hist["sampled_impacts"][0].get<long>()) + " (bin 1), " +
      std::to_string(hist["sampled_impacts"][1].get<long>()) + " (bin 2); Gamma_eq = " +
      format_number(hist["gamma_eq"].get<double>()) + "; schedule " + schedule.kind + ", " +
      std::to_string(schedule.events.size()) + " events, " + format_number(schedule.total_duration()) + " s" +
      (n_hist > 1 ? " (history 0 of " + std::to_string(n_hist) + ")" : ""));
  stages.update(3);
  ranks.barrier();
  maybe_abort_after("history");

  // A schedule the bin would refuse (an amplitude beyond the box) is refused before any bed is
  // prepared; DIR.partial is removed with the error.
  for (const ShakingSchedule& sch : schedules) dem::require_playable(sch, dem_params.shake);

  // ---- 4. the beds: bed b by group b mod groups (bed b seeded Bed/Seed + b) ----
  t0 = Clock::now();
  auto bed_dir = [&](int b) { return partial / (n_beds == 1 ? std::string("bed") : "bed-" + std::to_string(b)); };
  auto bed_parameters = [&](int b) {
    dem::DemParameters bed_params = dem_params;
    bed_params.bed.seed = dem_params.bed.seed + static_cast<unsigned>(b);
    return bed_params;
  };
  // The bin's log and progress hooks for one bed or member, with the progress bar they drive.
  struct BinHooks {
    dem::Hooks hooks;
    std::shared_ptr<Progress> bar;
  };
  auto hooks_for = [&](std::ofstream* file, const std::string& bar_label) {
    auto bar = std::make_shared<Progress>(bar_label, 1000);
    dem::Hooks h;
    h.log = [file](const std::string& line) {
      if (file && file->is_open()) *file << line << "\n" << std::flush;
    };
    h.progress = [bar](const dem::ShakeProgress& pr) { bar->update(static_cast<long>(1000.0 * std::min(1.0, pr.fraction))); };
    return BinHooks{h, bar};
  };
  // Prepared beds are cached like transfer tables (docs/pipeline.md, "Caches"): bed b goes to
  // CACHE/bed-KEY/ (bed.json + bed.restart), KEY the FNV-1a hash of every input of the preparation
  // (dem::preparation_inputs) and of the group's rank count (a bed prepared on other ranks differs
  // in its last digits).  A later run with the same inputs copies it instead of preparing again:
  // the examples at one preset share their bed, and the bin then costs only its shaking.
  const bool bed_cache = !o.is_set("no-bed-cache");
  const fs::path cache_dir = o.str("cache");
  auto bed_cache_entry = [&](int b) {
    const std::string inputs = dem::preparation_inputs(bed_parameters(b)) + " | ranks=" + std::to_string(ranks.per_member) + " | format=2";
    return std::make_pair(cache_dir / ("bed-" + cache_key(fnv1a(inputs))), inputs);
  };
  auto copy_bed_files = [](const fs::path& from, const fs::path& to) {
    fs::create_directories(to);
    for (const auto& e : fs::directory_iterator(from))
      if (e.is_regular_file()) fs::copy_file(e.path(), to / e.path().filename(), fs::copy_options::overwrite_existing);
  };
  int beds_from_cache = 0, beds_prepared = 0;
  bool any_bed_resumed = false;
  for (int b = ranks.group; b < n_beds; b += ranks.groups) {
    if (resume && fs::exists(bed_dir(b) / "bed.json")) {
      any_bed_resumed = true;
      continue;
    }
    const auto entry = bed_cache_entry(b);
    int hit = 0;
    if (bed_cache && ranks.group_rank == 0) {
      try {
        dem::check_bed_files(entry.first.string());
        hit = 1;
      } catch (const InputError&) {  // no such entry (or not a bed): prepare it
      }
    }
    if (ranks.mpi) MPI_Bcast(&hit, 1, MPI_INT, 0, ranks.comm);
    if (hit) {
      if (ranks.group_rank == 0) copy_bed_files(entry.first, bed_dir(b));
      if (ranks.mpi) MPI_Barrier(ranks.comm);
      ++beds_from_cache;
      continue;
    }
    const std::string prep_work = ensemble ? (partial / ("prep-" + std::to_string(b))).string() : work;
    std::ofstream prep_log;
    if (ranks.group_rank == 0 && ensemble) {
      fs::create_directories(prep_work);
      prep_log.open((fs::path(prep_work) / "prep.log").string());
    }
    auto bin_hooks = hooks_for(ensemble ? &prep_log : (root ? &runlog : nullptr), "bed " + std::to_string(b));
    dem::Bin prep(bed_parameters(b), prep_work, ranks.fortran_comm);
    prep.prepare(bin_hooks.hooks);
    prep.save_bed(bed_dir(b).string());
    ++beds_prepared;
    if (bed_cache && ranks.group_rank == 0) {
      // Into a temporary beside the entry, renamed at once: a reader sees a whole entry or none
      // (two runs that prepared the same bed: the second rename fails and its copy is dropped).
      const fs::path tmp = entry.first.string() + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(b);
      std::error_code ec;
      fs::remove_all(tmp, ec);
      copy_bed_files(bed_dir(b), tmp);
      write_file_atomically((tmp / "inputs.txt").string(), entry.second + "\n");
      fs::rename(tmp, entry.first, ec);
      if (ec) fs::remove_all(tmp, ec);
    }
  }
  if (ranks.mpi) {
    int counts[2] = {ranks.group_rank == 0 ? beds_from_cache : 0, ranks.group_rank == 0 ? beds_prepared : 0};
    MPI_Allreduce(MPI_IN_PLACE, counts, 2, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
    beds_from_cache = counts[0];
    beds_prepared = counts[1];
  }
  std::string bed_note;
  if (beds_from_cache > 0)
    bed_note = (n_beds == 1 ? std::string("bed") : std::to_string(beds_from_cache) + " of " + std::to_string(n_beds) + " beds") +
               " reused from the cache " + cache_dir.string();
  else if (beds_prepared > 0)
    bed_note = bed_cache ? "prepared and cached" : "prepared (--no-bed-cache)";
  if (!bed_note.empty()) log("bed: " + bed_note);
  ranks.barrier();
  if (resume && ranks.broadcast(any_bed_resumed ? 1 : 0)) resumed.push_back(n_beds == 1 ? "bed" : "beds");
  wall[3] = seconds_since(t0);
  stages.update(4);
  maybe_abort_after("bed");

  // ---- 5. shaking: member m by group m mod groups, always from its saved bed (so that a
  // resumed run and an uninterrupted one start the bin from the same restart file).  A single
  // run writes into DIR itself; an ensemble member into DIR.partial/member-NN/, which --resume
  // keeps (a finished member is not run again) and which moves into DIR at the end ----
  t0 = Clock::now();
  // Single run: the bin's results, for the outputs below (rank 0 runs it).
  dem::ShakeResult sr;
  std::string taps_text = "[]";  // member 0's taps as JSON (from the run, or from member.json on resume)
  dem::BedDescription bed;
  std::vector<int> members_resumed;
  for (int m = ranks.group; m < n_members; m += ranks.groups) {
    const int h = m / n_beds, b = m % n_beds;
    const fs::path mdir = ensemble ? partial / member_name(m, n_members) : fs::path(work);
    if (ensemble && resume && fs::exists(mdir / "member.json")) {
      members_resumed.push_back(m);
      continue;
    }
    if (ensemble) {
      std::error_code ec;
      fs::create_directories(mdir, ec);
    }
    const Clock::time_point tm = Clock::now();
    std::ofstream member_log;
    if (ensemble && ranks.group_rank == 0) member_log.open((mdir / "run.log").string());
    auto bin_hooks = hooks_for(ensemble ? &member_log : (root ? &runlog : nullptr),
                        ensemble ? "bin " + member_name(m, n_members) : std::string("bin"));
    const ShakingSchedule& sch = schedules[static_cast<std::size_t>(h)];
    dem::Bin bin(bed_parameters(b), mdir.string(), ranks.fortran_comm);
    const dem::BedDescription mbed = bin.load_bed(bed_dir(b).string());
    bin.save_bed((mdir / "bed").string());
    bin.dump((mdir / "initial.dump").string());
    const fs::path ckpt = ensemble ? partial / ("bin-" + std::to_string(m)) : partial / "bin";
    if (ranks.group_rank == 0) fs::create_directories(ckpt);
    if (ranks.mpi) MPI_Barrier(ranks.comm);
    const bool bin_resume = resume && fs::exists(ckpt / "current" / "state.json");
    if (bin_resume) resumed.push_back(ensemble ? "shake " + member_name(m, n_members) + " (checkpoint)" : "shake (checkpoint)");
    const dem::ShakeResult msr = bin.shake(sch, bin_hooks.hooks, ckpt.string(), bin_resume);
    bin_hooks.bar->finish();
    bin.dump((mdir / "final.dump").string());
    bin.write_deck((mdir / "in.lammps").string());
    if (!ensemble) {
      sr = msr;
      taps_text = dem::taps_json(msr.taps);
      bed = mbed;
    } else if (ranks.group_rank == 0) {
      // The member's own files, then member.json last (its presence marks the member done).
      dem::write_series_csv(msr, (mdir / "metrics.csv").string());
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
      const nlohmann::json mj = {
          {"member", m}, {"history", h}, {"bed", b},
          {"history_seed", hist["per_history"].is_array() ? hist["per_history"][h]["seed"] : nlohmann::json(nullptr)},
          {"bed_seed", mbed.seed},
          {"impacts_per_bin", hist["per_history"].is_array() ? hist["per_history"][h]["sampled_impacts"] : nlohmann::json(nullptr)},
          {"schedule_events", sch.events.size()}, {"schedule_duration_s", sch.total_duration()},
          {"grains", {{"S", mbed.counts[0]}, {"M", mbed.counts[1]}, {"L", mbed.counts[2]}}},
          {"bed_depth_m", mbed.surface},
          {"boulders_in_upper_layer", {{"M", l.medium_upper}, {"L", l.large_upper}}},
          {"boulders_total", {{"M", msr.medium_total}, {"L", msr.large_total}}},
          {"zcom_medium_initial", f.zcom_medium}, {"zcom_medium_final", l.zcom_medium}, {"zcom_large_final", l.zcom_large},
          {"energy_fraction_delivered", msr.energy_fraction}, {"shaken_time_s", msr.shaken_time},
          {"stop_reason", msr.stop_reason}, {"steps", msr.steps}, {"ranks", ranks.per_member},
          {"events_total", msr.events_total}, {"events_played", msr.events_done}, {"events_elided", msr.events_elided},
          {"taps", nlohmann::json::parse(dem::taps_json(msr.taps))}, {"taps_not_at_rest", msr.taps_not_at_rest},
          {"simulated_time_s", msr.run_time},
          {"energy_elided_J_per_kg", msr.energy_elided}, {"gamma_elided_max", msr.gamma_elided_max},
          {"wall_s", seconds_since(tm)}, {"series", series}};
      write_file_atomically((mdir / "member.json").string(), mj.dump() + "\n");
      member_log.close();
    }
    maybe_abort_after("member");
  }
  {
    int n = static_cast<int>(members_resumed.size());
    if (ranks.mpi && ranks.world_size > 1) MPI_Allreduce(MPI_IN_PLACE, &n, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
    if (n > 0) resumed.push_back(std::to_string(n) + " finished member" + (n > 1 ? "s" : ""));
  }
  ranks.barrier();
  wall[4] = seconds_since(t0);
  stages.update(5);
  maybe_abort_after("shake");

  // ---- 6. outputs (rank 0 gathers the members from their member.json and writes the run) ----
  if (!root) {
    ranks.barrier();  // until rank 0 has committed DIR
    dem::Lammps::forget_on_fatal_error(work);
    return 0;
  }
  t0 = Clock::now();
  std::vector<nlohmann::json> members;
  if (ensemble) {
    for (int m = 0; m < n_members; ++m) {
      const fs::path f = partial / member_name(m, n_members) / "member.json";
      if (!fs::exists(f)) throw RunError("member " + std::to_string(m) + " left no result in '" + f.string() + "'");
      members.push_back(nlohmann::json::parse(read_text(f)));
    }
    // The first member stands for the run in the keys of a single run (bed, schedule, outcome).
    bed = dem::BedDescription{};
    const auto& m0 = members.front();
    bed.counts[0] = m0["grains"]["S"].get<long>();
    bed.counts[1] = m0["grains"]["M"].get<long>();
    bed.counts[2] = m0["grains"]["L"].get<long>();
    bed.surface = num_of(m0["bed_depth_m"]);
    nlohmann::json bj = nlohmann::json::parse(read_text(bed_dir(0) / "bed.json"));
    bed.box_x = bj.at("box_m").at(0).get<double>();
    bed.box_y = bj.at("box_m").at(1).get<double>();
    bed.packing_core = bj.value("packing_core", 0.0);
    sr.medium_total = m0["boulders_total"]["M"].get<long>();
    sr.large_total = m0["boulders_total"]["L"].get<long>();
    sr.energy_fraction = num_of(m0["energy_fraction_delivered"]);
    sr.shaken_time = num_of(m0["shaken_time_s"]);
    sr.stop_reason = m0["stop_reason"].get<std::string>();
    sr.steps = m0["steps"].get<long>();
    sr.events_total = m0.value("events_total", 0L);
    sr.events_done = m0.value("events_played", 0L);
    sr.events_elided = m0.value("events_elided", 0L);
    sr.energy_elided = m0.value("energy_elided_J_per_kg", 0.0);
    sr.gamma_elided_max = m0.value("gamma_elided_max", 0.0);
    sr.run_time = m0.value("simulated_time_s", 0.0);
    sr.taps_not_at_rest = m0.value("taps_not_at_rest", 0L);
    taps_text = m0.contains("taps") ? m0["taps"].dump() : "[]";
    dem::Metrics a, z;
    a.zcom_medium = num_of(m0["zcom_medium_initial"]);
    z.zcom_medium = num_of(m0["zcom_medium_final"]);
    z.zcom_large = num_of(m0["zcom_large_final"]);
    z.medium_upper = m0["boulders_in_upper_layer"]["M"].get<long>();
    z.large_upper = m0["boulders_in_upper_layer"]["L"].get<long>();
    sr.series = {a, z};
  }
  const dem::Metrics& first = sr.series.front();
  const dem::Metrics& last = sr.series.back();
  if (!ensemble) {
    dem::write_series_csv(sr, rd->path("metrics.csv"));
    dem::write_series_hdf5(sr, bed, rd->path("metrics.h5"));
    write_schedule_hdf5(schedule, rd->path("schedule.h5"));
    write_schedule_csv(schedule, rd->path("schedule.csv"));
  }
  std::ostringstream used;
  write_parameters(p, used);
  dem::print_parameters(used, dem_params);
  write_file_atomically(rd->path("parameters.prm"), used.str());

  // The member table and the spread across members.
  std::vector<output::ZcomRun> member_series;  // for the z-COM comparison figure
  std::vector<double> col[15];
  const char* const kColumns[15] = {"member", "history", "bed", "bed_seed", "m_upper", "m_total", "l_upper", "l_total",
                                    "zcom_m_start", "zcom_m_end", "zcom_l_end", "energy_fraction", "shaken_time_s",
                                    "steps", "wall_s"};
  for (const auto& m : members) {
    const double v[15] = {num_of(m["member"]), num_of(m["history"]), num_of(m["bed"]),
                          num_of(m["bed_seed"]), num_of(m["boulders_in_upper_layer"]["M"]),
                          num_of(m["boulders_total"]["M"]), num_of(m["boulders_in_upper_layer"]["L"]),
                          num_of(m["boulders_total"]["L"]), num_of(m["zcom_medium_initial"]),
                          num_of(m["zcom_medium_final"]), num_of(m["zcom_large_final"]),
                          num_of(m["energy_fraction_delivered"]), num_of(m["shaken_time_s"]),
                          num_of(m["steps"]), num_of(m["wall_s"])};
    for (int i = 0; i < 15; ++i) col[i].push_back(v[i]);
    output::ZcomRun s;
    s.label = member_name(m["member"].get<int>(), n_members) + " history " + std::to_string(m["history"].get<int>()) +
              " bed " + std::to_string(m["bed"].get<int>());
    s.time = m["series"]["time"].get<std::vector<double>>();
    for (const auto& x : m["series"]["zcom_medium"]) s.zcom_m.push_back(num_of(x));
    s.m_upper = m["boulders_in_upper_layer"]["M"].get<int>();
    s.l_upper = m["boulders_in_upper_layer"]["L"].get<int>();
    s.m_total = m["boulders_total"]["M"].get<int>();
    s.l_total = m["boulders_total"]["L"].get<int>();
    member_series.push_back(std::move(s));
  }
  std::vector<double> zcom_change;
  for (std::size_t i = 0; i < col[9].size(); ++i) zcom_change.push_back(col[9][i] - col[8][i]);
  struct Spread {
    const char* key;
    const char* what;
    std::vector<double> v;
  };
  const std::vector<Spread> spread = {{"m_upper", "M in the upper layer", col[4]},
                                      {"l_upper", "L in the upper layer", col[6]},
                                      {"zcom_m_end", "z-COM(M)/depth at the end", col[9]},
                                      {"zcom_m_change", "z-COM(M)/depth change", zcom_change},
                                      {"energy_fraction", "energy fraction delivered", col[11]}};
  Json spread_json;
  for (const auto& s : spread) spread_json.object(s.key, Json().num("mean", mean_of(s.v)).num("std", std_of(s.v)));
  if (ensemble) {
    std::vector<std::string> comments = {
        "rubblequake run: one row per ensemble member (history index, bed index; bed seed = Regolith bin/Bed/Seed + bed)",
        "m_upper, l_upper: boulders within the upper layer at the end; zcom: z-COM / bed depth; wall_s: the member's wall time"};
    for (const auto& s : spread)
      comments.push_back(std::string(s.key) + ": mean " + format_number(mean_of(s.v)) + ", std " + format_number(std_of(s.v)) +
                         " (sample, n - 1)");
    std::vector<std::vector<double>> columns(col, col + 15);
    write_csv(rd->path("members.csv"), comments, std::vector<std::string>(kColumns, kColumns + 15), columns);
  }

  bool png = false;
  if (p.figures) {
    std::ofstream g(rd->path("figures.gp"));
    g << "set terminal pngcairo size 800,500\nset datafile separator ','\nset grid\n";
    if (!ensemble) {
      g << "set output 'fig_zcom.png'\nset xlabel 'shaking time (s)'\nset ylabel 'z-COM / bed depth'\nset key bottom right\n"
        << "plot 'metrics.csv' every ::2 using 1:7 with linespoints lw 2 title 'M', '' every ::2 using 1:8 with linespoints title 'L'\n"
        << "set output 'fig_upper_layer.png'\nset ylabel 'boulders in the upper layer'\n"
        << "plot 'metrics.csv' every ::2 using 1:5 with linespoints lw 2 title 'M', '' every ::2 using 1:6 with linespoints title 'L'\n";
    } else {
      // the members' z-COM: fig_zcom_compare.png (write_zcom_comparison below)
      g << "set output 'fig_upper_layer.png'\nset xlabel 'shaking time (s)'\nset ylabel 'M in the upper layer'\n"
        << "set key outside right\nplot ";
      for (int m = 0; m < n_members; ++m)
        g << (m ? ", " : "") << "'" << member_name(m, n_members) << "/metrics.csv' every ::2 using 1:5 with lines lw 2 title '"
          << member_name(m, n_members) << "'";
      g << "\n";
    }
    g.close();
    if (ensemble) {  // the members' directories move into DIR first (the script reads them there)
      for (int m = 0; m < n_members; ++m) fs::rename(partial / member_name(m, n_members), rd->path(member_name(m, n_members)));
    }
    png = run_gnuplot(rd->path("figures.gp"));
  } else if (ensemble) {
    for (int m = 0; m < n_members; ++m) fs::rename(partial / member_name(m, n_members), rd->path(member_name(m, n_members)));
  }
  // fig:difficA / fig:diffchA: every member's z-COM(M)/depth in one figure, with the spread
  // (output/zcom_compare.h: fig_zcom_compare.png, zcom_runs.csv, zcom_spread.csv).
  std::string zcom_note;
  if (ensemble && p.figures) {
    zcom_note = output::write_zcom_comparison(rd->path(""), member_series);
    log("z-COM comparison of the members: " + zcom_note);
  }
  wall[5] = seconds_since(t0);
  const double total_wall = seconds_since(t_run);

  // Shaking/Amplitude cap: what the bin played of the schedule (history 0's, for an ensemble).
  long events_capped = 0;
  const double energy_kept = schedule.total_energy() > 0
                                 ? dem::cap_amplitudes(schedule, dem_params.shake, events_capped).total_energy() / schedule.total_energy()
                                 : 1.0;
  const std::string cap_note =
      dem_params.shake.amplitude_cap > 0
          ? "; amplitude cap " + format_number(dem_params.shake.amplitude_cap) + " m: " + std::to_string(events_capped) +
                " events capped, energy played " + format_number(energy_kept) + " of the schedule's"
          : "";

  Json stage_wall;
  for (int i = 0; i < kStageCount; ++i) stage_wall.num(kStages[i], wall[i]);
  std::string resumed_json = "[";
  for (std::size_t i = 0; i < resumed.size(); ++i) resumed_json += (i ? ", " : "") + json_string(resumed[i]);
  resumed_json += "]";
  Json j;
  j.str("output", out).str("preset", dem_params.preset)
      .num("frequency_hz", p.seismic.frequency).str("frequency_choice", frequency_from)
      .str("loading", loading_name).str("patch", c.patch).str("transfer_table_cache", cache_note).str("bed_cache", bed_note)
      .num("d_min_m", hist["d_min_m"].get<double>()).num("d_cut_m", hist["d_cut_m"].get<double>())
      .num("d_max_m", hist["d_max_m"].get<double>())
      .array("impacts_per_bin", {hist["sampled_impacts"][0].get<double>(), hist["sampled_impacts"][1].get<double>()})
      .array("expected_impacts_per_bin", {hist["expected_impacts"][0].get<double>(), hist["expected_impacts"][1].get<double>()})
      .object("gamma_eq", Json().num("gamma1", hist["gamma1"].get<double>()).num("gamma2", hist["gamma2"].get<double>())
                              .num("gamma3", hist["gamma3"].get<double>())
                              .num("gamma3_bin2", hist.value("gamma3_bin2", 0.0)).str("used", hist["gamma_eq_choice"].get<std::string>())
                              .num("value", hist["gamma_eq"].get<double>()))
      .str("schedule_kind", schedule.kind).num("schedule_events", static_cast<double>(schedule.events.size()))
      .num("schedule_duration_s", schedule.total_duration())
      .num("amplitude_cap_m", dem_params.shake.amplitude_cap).num("events_capped", static_cast<double>(events_capped))
      .num("schedule_energy_played_fraction", energy_kept)
      .num("quiet_gamma", dem_params.shake.quiet_gamma).num("events_played", static_cast<double>(sr.events_done))
      .num("events_elided", static_cast<double>(sr.events_elided))
      .num("energy_elided_fraction", schedule.total_energy() > 0 ? sr.energy_elided / schedule.total_energy() : 0.0)
      .num("gamma_elided_max", sr.gamma_elided_max)
      .num("simulated_time_s", sr.run_time).raw("taps", taps_text)
      .num("taps_not_at_rest", static_cast<double>(sr.taps_not_at_rest))
      .raw("grains", "{\"S\": " + std::to_string(bed.counts[0]) + ", \"M\": " + std::to_string(bed.counts[1]) +
                         ", \"L\": " + std::to_string(bed.counts[2]) + "}")
      .num("bed_depth_m", bed.surface)
      .raw("boulders_in_upper_layer", "{\"M\": " + std::to_string(last.medium_upper) + ", \"L\": " + std::to_string(last.large_upper) + "}")
      .raw("boulders_total", "{\"M\": " + std::to_string(sr.medium_total) + ", \"L\": " + std::to_string(sr.large_total) + "}")
      .num("upper_layer_m", dem_params.shake.upper_layer)
      .num("zcom_medium_initial", first.zcom_medium).num("zcom_medium_final", last.zcom_medium)
      .num("zcom_large_final", last.zcom_large)
      .num("energy_fraction_delivered", sr.energy_fraction).num("shaken_time_s", sr.shaken_time)
      .str("stop_reason", sr.stop_reason).num("steps", static_cast<double>(sr.steps))
      .object("stage_wall_s", stage_wall).num("wall_seconds", total_wall).raw("resumed", resumed_json);
  if (ensemble) {
    nlohmann::json mj = nlohmann::json::array();
    for (auto m : members) {
      m.erase("series");
      mj.push_back(m);
    }
    j.num("histories", n_hist).num("beds", n_beds).raw("members", mj.dump()).object("spread", spread_json)
        .num("ranks", ranks.world_size).num("ranks_per_member", ranks.per_member).num("groups", ranks.groups);
  }
  const std::string json_text = j.dump();
  write_file_atomically(rd->path("result.json"), json_text + "\n");

  {  // run.h5: the outcome with units, every parameter as an attribute of /parameters
    Hdf5File h5(rd->path("run.h5"));
    write_parameters_hdf5(h5, used.str());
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
      const char* const kUnits[15] = {"1", "1", "1", "1", "1", "1", "1", "1", "1", "1", "1", "1", "s", "1", "s"};
      for (int i = 0; i < 15; ++i)
        h5.dataset(std::string("/members/") + kColumns[i], col[i], kUnits[i], std::string("per member: ") + kColumns[i]);
    }
    h5.close();
  }

  std::ostringstream md;
  md << "# rubblequake run\n\n"
     << (ensemble ? "" : dem::outcome_sentence(sr, schedule, dem_params.shake) + "\n\n") << "## Inputs\n\n"
     << "- body " << format_number(p.body.axes[0]) << " x " << format_number(p.body.axes[1]) << " x "
     << format_number(p.body.axes[2]) << " m (full axes), bulk density " << format_number(p.body.bulk_density)
     << " kg/m^3, g = " << format_number(p.body.surface_gravity) << " m/s^2\n"
     << "- K_s = " << format_number(p.seismic.diffusivity) << " m^2/s, Q = " << format_number(p.seismic.quality)
     << ", v_p = " << format_number(p.seismic.p_wave_speed) << " m/s\n"
     << "- patch " << c.patch << ", loading " << loading_name << ", seed " << c.seed << ", " << c.histories << " histories\n"
     << "- bin preset " << dem_params.preset << ": " << bed.counts[0] << " S, " << bed.counts[1] << " M, " << bed.counts[2]
     << " L in " << format_number(bed.box_x) << " m x " << format_number(bed.box_y) << " m\n"
     << (ensemble ? "- ensemble: " + std::to_string(n_hist) + " histories x " + std::to_string(n_beds) + " beds (bed seeds " +
                        std::to_string(dem_params.bed.seed) + ".." + std::to_string(dem_params.bed.seed + n_beds - 1) + ") = " +
                        std::to_string(n_members) + " members, on " + std::to_string(ranks.world_size) + " rank(s) in " +
                        std::to_string(ranks.groups) + " group(s) of " + std::to_string(ranks.per_member) + "\n"
                  : std::string())
     << (o.given("parameters") ? "- parameter file " + o.str("parameters") + "\n" : "- the built-in defaults\n")
     << "\n## Stages\n\n| stage | key numbers | wall time (s) |\n|---|---|---|\n"
     << "| frequency | f = " << format_number(p.seismic.frequency) << " Hz (" << frequency_from << ") | " << format_number(wall[0]) << " |\n"
     << "| loading | " << loading_name << ", volume " << format_number(loading->volume()) << " m^3"
     << (cache_note.empty() ? "" : "; " + cache_note) << " | " << format_number(wall[1]) << " |\n"
     << "| history | D_min " << format_number(hist["d_min_m"].get<double>()) << " m, D_c " << format_number(hist["d_cut_m"].get<double>())
     << " m, D_max " << format_number(hist["d_max_m"].get<double>()) << " m; impacts " << hist["sampled_impacts"][0].get<long>()
     << " (bin 1), " << hist["sampled_impacts"][1].get<long>() << " (bin 2); Gamma_1 " << format_number(hist["gamma1"].get<double>())
     << ", Gamma_2 " << format_number(hist["gamma2"].get<double>()) << ", Gamma_3 " << format_number(hist["gamma3"].get<double>())
     << "; Gamma_eq " << format_number(hist["gamma_eq"].get<double>()) << " (" << hist["gamma_eq_choice"].get<std::string>() << ")"
     << (n_hist > 1 ? " (history 0)" : "") << " | " << format_number(wall[2]) << " |\n"
     << "| schedule | " << schedule.kind << ", " << schedule.events.size() << " events, " << format_number(schedule.total_duration())
     << " s" << cap_note << (n_hist > 1 ? " (history 0)" : "") << " | (in history) |\n"
     << "| bed | depth " << format_number(bed.surface) << " m" << (ensemble ? " (member 0)" : ", packing " + format_number(bed.packing_core) + " (core)")
     << (bed_note.empty() ? "" : "; " + bed_note) << " | " << format_number(wall[3]) << " |\n"
     << "| shake | " << format_number(sr.shaken_time) << " s shaken (" << sr.stop_reason << "), " << sr.steps
     << " steps, energy fraction delivered " << format_number(sr.energy_fraction)
     << (dem_params.shake.quiet_gamma > 0
             ? "; " + std::to_string(sr.events_done) + " of " + std::to_string(sr.events_total) + " events played, " +
                   std::to_string(sr.events_elided) + " quiet ones elided (Gamma at the wall below " +
                   format_number(dem_params.shake.quiet_gamma) + ", largest " + format_number(sr.gamma_elided_max) + ", " +
                   format_number(schedule.total_energy() > 0 ? sr.energy_elided / schedule.total_energy() : 0.0) +
                   " of the energy)"
             : "")
     << (ensemble ? " (member 0)" : "") << " | "
     << format_number(wall[4]) << " |\n"
     << "| outputs | | " << format_number(wall[5]) << " |\n";
  if (!ensemble) {
    md << "\n## Outcome\n\n"
       << "- boulders in the upper layer (" << format_number(dem_params.shake.upper_layer) << " m): M " << last.medium_upper << "/"
       << sr.medium_total << ", L " << last.large_upper << "/" << sr.large_total << "\n"
       << "- z-COM of M / depth: " << format_number(first.zcom_medium) << " -> " << format_number(last.zcom_medium) << "\n";
    md << "- taps (events played, the bed measured after each" << (dem_params.shake.between_events == "settle" ? " at rest" : "")
       << "): " << nlohmann::json::parse(taps_text).size()
       << (sr.taps_not_at_rest > 0 && dem_params.shake.between_events == "settle"
               ? ", " + std::to_string(sr.taps_not_at_rest) + " of them STILL MOVING at their settling limit"
               : "")
       << "\n";
  } else {
    md << "\n## Members\n\n| member | history | bed (seed) | M upper | L upper | z-COM(M)/depth start -> end | energy fraction | wall (s) |\n"
       << "|---|---|---|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < members.size(); ++i)
      md << "| " << member_name(static_cast<int>(i), n_members) << " | " << col[1][i] << " | " << col[2][i] << " ("
         << col[3][i] << ") | " << col[4][i] << "/" << col[5][i] << " | " << col[6][i] << "/" << col[7][i] << " | "
         << format_number(col[8][i]) << " -> " << format_number(col[9][i]) << " | " << format_number(col[11][i]) << " | "
         << format_number(col[14][i]) << " |\n";
    md << "\n## Spread across the " << n_members << " members (mean, sample std)\n\n";
    for (const auto& s : spread)
      md << "- " << s.what << ": " << format_number(mean_of(s.v)) << " +- " << format_number(std_of(s.v)) << "\n";
    md << "- upper layer " << format_number(dem_params.shake.upper_layer) << " m\n";
  }
  md << "- total wall time " << format_number(total_wall) << " s"
     << (resumed.empty() ? std::string() : " (this invocation; resumed: " + resumed_json + ")") << "\n\n";
  if (!ensemble) {
    md << "Files: result.json, run.h5, schedule.h5, schedule.csv, metrics.csv, metrics.h5, initial.dump, final.dump (OVITO), "
          "in.lammps, log.lammps, run.log, bed/, parameters.prm"
       << (png ? ", fig_zcom.png, fig_upper_layer.png" : "");
  } else {
    md << "Files: result.json, run.h5, members.csv, run.log, parameters.prm" << (png ? ", fig_upper_layer.png" : "")
       << (p.figures ? ", zcom_runs.csv, zcom_spread.csv" : "")
       << (zcom_note.rfind("fig_zcom_compare.png", 0) == 0 ? ", fig_zcom_compare.png" : "")
       << "; per member in member-NN/: schedule.h5, schedule.csv, metrics.csv, metrics.h5, initial.dump, final.dump "
          "(OVITO), in.lammps, log.lammps, run.log, bed/, member.json";
  }
  md << "\n";
  write_file_atomically(rd->path("summary.md"), md.str());
  runlog.close();
  rd->commit();
  ranks.barrier();
  dem::Lammps::forget_on_fatal_error(work);
  stages.finish();
  std::error_code ec;
  fs::remove_all(partial, ec);
  if (o.is_set("json")) {
    std::cout << json_text << "\n";
  } else if (!ensemble) {
    std::cout << "wrote " << out << ": upper layer M " << last.medium_upper << "/" << sr.medium_total << ", L "
              << last.large_upper << "/" << sr.large_total << "; z-COM(M)/depth " << format_number(first.zcom_medium)
              << " -> " << format_number(last.zcom_medium) << " (" << sr.stop_reason << ")\n";
  } else {
    std::cout << "wrote " << out << ": " << n_members << " members; M in the upper layer " << format_number(mean_of(col[4]))
              << " +- " << format_number(std_of(col[4])) << ", z-COM(M)/depth at the end " << format_number(mean_of(col[9]))
              << " +- " << format_number(std_of(col[9])) << "\n";
  }
  } catch (const InputError&) {
    if (!resume && root) {
      std::error_code ec;
      fs::remove_all(partial, ec);
    }
    throw;
  }
  return 0;
}

}  // namespace

RQ_REGISTER_SUBCOMMAND("run", "the whole pipeline: frequency, loading, history, schedule, bin, metrics (docs/pipeline.md)",
                       run_pipeline);

}  // namespace rubblequake::app
