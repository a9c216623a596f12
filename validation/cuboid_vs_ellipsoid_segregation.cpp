// cuboid_vs_ellipsoid_segregation — does the paper's cuboid change the segregation outcome?
//
// The same collision histories at one patch X of the Itokawa-like ellipsoid (Body defaults,
// 535 x 294 x 209 m) are loaded three ways:
//   cuboid:bounding-box   the closed form (eq. 2.4) in the 535 x 294 x 209 m box (the paper's model)
//   cuboid:equal-volume   the closed form in the box of the ellipsoid's volume
//   table (ellipsoid)     the finite-element reciprocity transfer table of the ellipsoid itself
// each at three seismic frequencies: the paper's f (eq. 2.14), Lamb's breathing mode of the
// equal-volume sphere and the FEM breathing mode of the ellipsoid (modal::seismic_frequency).
// One FEM solve serves every frequency: the table is carried to each damping rate 2 pi f / Q
// exactly (diffusion::with_damping_rate).
//
// Reported side by side: per-impact Gamma_i and duration ratios against the bounding-box cuboid
// at the same f (and against the paper's f at the same loading), Gamma_eq, the schedule's
// energy, and the outcome of the regolith bin shaken by each schedule from the same bed (M and
// L boulders in the upper layer, z-COM of M), with the spread between histories and between
// beds as the yardstick for whether a difference matters.
//
// The table is shown converged on the ellipsoid itself: it is computed at mesh size h (h0 near
// the patch) and h/2 (h0/2), and Gamma_i of every impact of every history and the schedule's
// energy are compared between the two (acceptance: < 1 %).  The finer table is the one used.
//
//   cuboid_vs_ellipsoid_segregation [--histories N] [--seed S] [--beds SEED,SEED] [--patch X2]
//       [--source-width sigma] [--size h] [--refine-size h0] [--table-h FILE --table-h2 FILE]
//       [--cache DIR] [--preset ci|laptop|paper] [--frequencies paper,lamb,fem] [--no-bin]
//       [--schedule ee|see|li|all] [--parameters FILE.prm] [--bin-loadings bounding-box,equal-volume,table]
//       [--out DIR]
//
// --schedule picks the schedule kind of every history (default see, the paper's); --parameters
// reads a file's subsection 'Regolith bin' over the preset (Quiet gamma, Between events = settle,
// Budget time = 0 and the contacts of a complete schedule, e.g. examples/bin-complete-schedule.prm);
// --bin-loadings shakes the bin for those loadings only (the histories of all three are computed
// and compared either way; the bounding-box cuboid, the reference, is always shaken).
//
// Tables given with --table-h/--table-h2 are used as they are (they must be of the patch, K and
// the ellipsoid; any damping rate); otherwise they are computed (Gmsh + one FEM solve each) and
// kept in --cache under a key of their inputs, as are the prepared beds (key: every input of
// the bed's preparation, dem::preparation_inputs).
// Writes summary.md, cases.csv, outcomes.csv, impacts.csv, convergence.csv and
// segregation.png into DIR, which appears only when complete.  Progress lines on stderr.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "rubblequake/pipeline/artifact_store.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/dem/bin.h"
#include "rubblequake/dem/options.h"
#include "rubblequake/dem/parameters.h"
#include "rubblequake/diffusion/fem/fem_diffusion.h"
#include "rubblequake/diffusion/table_damping.h"
#include "rubblequake/diffusion/transfer_table.h"
#include "rubblequake/history/comparison.h"
#include "rubblequake/history/ellipsoid.h"
#include "rubblequake/history/history.h"
#include "rubblequake/meshes/meshes.h"
#include "rubblequake/modal/seismic_frequency.h"
#include "rubblequake/output/output.h"

namespace fs = std::filesystem;
using namespace rubblequake;
using history::RatioSummary;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
const Clock::time_point t_start = Clock::now();

void progress(const std::string& line) {
  std::fprintf(stderr, "[%6.1f s] %s\n", since(t_start), line.c_str());
  std::fflush(stderr);
}

std::string num(double v, const char* fmt = "%.4g") {
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}


std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, sep))
    if (!part.empty()) out.push_back(part);
  return out;
}

struct Settings {
  int histories = 3;
  std::uint64_t seed = 1;
  std::vector<unsigned> beds{12345u, 24690u};
  std::string patch = "X2";
  double sigma = 10.0;
  double h = 40.0, h0 = 0.0;  // h0 = 0: h/8 (5 m at h = 40 m: two cells per sigma = 10 m)
  std::string table_h, table_h2;
  std::string cache = "runs/cache";
  std::string preset = "ci";
  std::vector<std::string> frequencies{"paper", "lamb", "fem"};
  bool bin = true;
  history::ScheduleKind schedule = history::ScheduleKind::SEE;
  std::string parameters;                 // a .prm whose 'Regolith bin' is read over the preset
  std::vector<bool> shake_loading{true, true, true};  // bounding-box, equal-volume, table
  std::string out = "runs/cuboid_vs_ellipsoid_segregation";
};

// ---- the transfer tables ----

struct TableInfo {
  std::string file;       // as computed / given (its own damping rate)
  double h = 0, h0 = 0;   // 0 if given
  std::size_t dofs = 0, sites = 0, samples = 0;
  double wall = 0, end_time = 0;
  bool reused = false;
  double max_slope = 0;   // max over sites of |d ln(eps e^{lambda t}) / d ln t| over the last two samples
  std::size_t failing = 0;  // sites above the 0.01 of metrics_from_samples
  bool duplicate_end = false;  // final time recorded twice (tables of solvers before the fix)
};

// The plateau diagnostic of metrics_from_samples at every site of a table.
void plateau_check(const diffusion::TransferTable& t, TableInfo& info) {
  // As metrics_from_samples: over the last two samples at distinct times.
  const std::size_t n = t.times.size() - 1;
  std::size_t n0 = n - 1;
  while (n0 > 0 && !(t.times[n0] < t.times[n] * (1.0 - 1e-9))) --n0;
  info.duplicate_end = n0 != n - 1;
  const double t0 = t.times[n0], t1 = t.times[n];
  info.max_slope = 0;
  info.failing = 0;
  for (const auto& v : t.values) {
    double s = INFINITY;
    if (t0 > 0 && v[n0] > 0 && v[n] > 0) s = (std::log(v[n] / v[n0]) + t.damping_rate * (t1 - t0)) / std::log(t1 / t0);
    info.max_slope = std::max(info.max_slope, std::fabs(s));
    if (!(std::fabs(s) <= 0.01)) ++info.failing;
  }
  info.sites = t.sites.size();
  info.samples = t.times.size();
  info.end_time = t.times.back();
  info.dofs = t.stats.n_dofs;
}

// Mesh (Gmsh, P2 curved boundary) and one solve at the paper's damping rate, cached by inputs.
TableInfo table_for(const Settings& s, double h, double h0, const Body& body, const Vec3& x,
                    const diffusion::DiffusionParameters& dp) {
  TableInfo info;
  info.h = h;
  info.h0 = h0;
  const Vec3 semi{body.axes[0] / 2, body.axes[1] / 2, body.axes[2] / 2};
  const double length = std::max({body.axes[0], body.axes[1], body.axes[2]});
  diffusion::fem::FemOptions o;
  // As `rubblequake run` for fem-table: T = max(200 s, 10 L^2 / K), 20 samples per decade.
  // v3: quadratic tables (the P2 edge midpoints as sites); v2 tables were linear.
  o.end_time = std::max(200.0, 10.0 * length * length / dp.diffusivity);
  o.samples_per_decade = 20;
  o.curved_axes = body.axes;  // full lengths; the key below keeps its semi-axes (old caches match)
  std::ostringstream in;
  in.precision(17);
  in << "segregation-table v3 semi=" << semi[0] << "," << semi[1] << "," << semi[2] << " h=" << h << " h0=" << h0
     << " radius=" << 3 * s.sigma << " patch=" << x[0] << "," << x[1] << "," << x[2] << " K=" << dp.diffusivity
     << " lambda=" << dp.damping_rate() << " sigma=" << dp.source_width << " end=" << o.end_time
     << " spd=" << o.samples_per_decade << " degree=" << o.degree << " solver=" << o.linear_solver
     << " rtol=" << o.relative_tolerance << " atol=" << o.absolute_tolerance << " cg=" << o.cg_tolerance;
  const pipeline::ArtifactStore store(s.cache);
  info.file = store.path("ellipsoid-table", in.str(), ".h5").string();
  if (fs::exists(info.file)) {
    info.reused = true;
    const auto t = diffusion::load_transfer_table(info.file);
    info.wall = t.stats.wall_seconds;
    plateau_check(t, info);
    progress("table h = " + num(h) + " m: reusing " + info.file + " (" + std::to_string(info.dofs) + " DoFs)");
    return info;
  }
  const meshes::MeshSpec spec = meshes::ellipsoid_refined_near(body.axes, h, x, h0, 3 * s.sigma);
  const std::string mesh =
      store.commit("ellipsoid", in.str(), ".msh", [&](const fs::path& tmp) { meshes::generate_mesh(spec, tmp.string()); })
          .path.string();
  const diffusion::fem::FemDiffusion solver(mesh, dp, o);
  progress("table h = " + num(h) + " m, h0 = " + num(h0) + " m: solving on " + std::to_string(solver.n_dofs()) +
           " DoFs (end time " + num(o.end_time) + " s)...");
  diffusion::TransferTable t = solver.transfer_table(x);
  t.volume = solver.volume();
  store.commit("ellipsoid-table", in.str(), ".h5", [&](const fs::path& tmp) { diffusion::save_transfer_table(t, tmp.string()); });
  info.wall = t.stats.wall_seconds;
  plateau_check(t, info);
  progress("table h = " + num(h) + " m: " + std::to_string(info.dofs) + " DoFs, " + std::to_string(info.sites) +
           " sites, " + num(info.wall) + " s; plateau |slope| max " + num(info.max_slope));
  return info;
}

TableInfo given_table(const std::string& file) {
  TableInfo info;
  info.file = file;
  info.reused = true;
  const auto t = diffusion::load_transfer_table(file);
  info.wall = t.stats.wall_seconds;
  plateau_check(t, info);
  return info;
}

// The table of `file` at damping rate lambda, written once into the cache (the table loading
// model reads files and checks the damping rate).
std::string table_at(const Settings& s, const std::string& file, double lambda) {
  const diffusion::TransferTable t = diffusion::load_transfer_table(file);
  if (std::fabs(t.damping_rate - lambda) <= 1e-12 * lambda) return file;
  std::ostringstream k;
  k.precision(17);
  k << fs::absolute(file).string() << " " << fs::file_size(file) << " lambda=" << lambda;
  const std::string out = pipeline::ArtifactStore(s.cache)
                              .commit("ellipsoid-table", k.str(), ".h5",
                                      [&](const fs::path& tmp) {
                                        diffusion::save_transfer_table(diffusion::with_damping_rate(t, lambda), tmp.string());
                                      })
                              .path.string();
  return out;
}

// ---- the histories ----

struct Case {
  int history = 0, model = 0, freq = 0;
  std::vector<double> gamma, duration, chord;
  std::vector<int> bin;
  double gamma1 = 0, gamma2 = 0, gamma3 = 0, gamma_eq = 0, energy = 0, shaken = 0;
  std::size_t events = 0;
  ShakingSchedule schedule;
};

Case run_case(const history::HistoryConfig& c, int hist, int model, int freq) {
  const history::HistoryResult r = history::run_history(c);
  if (r.no_impacts) throw RunError("history " + std::to_string(hist) + ": no impacts");
  Case k;
  k.history = hist;
  k.model = model;
  k.freq = freq;
  for (std::size_t i = 0; i < r.loads.size(); ++i) {
    k.gamma.push_back(r.loads[i].gamma);
    k.duration.push_back(r.loads[i].duration);
    k.chord.push_back(r.loads[i].chord);
    k.bin.push_back(r.impacts[i].bin);
  }
  k.gamma1 = r.gamma1;
  k.gamma2 = r.gamma2;
  k.gamma3 = r.gamma3;
  k.gamma_eq = r.gamma_eq;
  k.schedule = r.schedule;
  k.energy = r.schedule.total_energy();
  k.shaken = r.schedule.total_duration();
  k.events = r.schedule.events.size();
  return k;
}

std::vector<double> select(const std::vector<double>& v, const std::vector<int>& bin, int which) {
  std::vector<double> out;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (which == 0 || bin[i] == which) out.push_back(v[i]);
  return out;
}

std::string ratio_text(const RatioSummary& r) {
  if (r.count == 0) return "–";
  return num(r.median, "%.3f") + " [" + num(r.p05, "%.3f") + ", " + num(r.p95, "%.3f") + "]";
}

struct Outcome {
  int history = 0, model = 0, freq = 0;
  unsigned bed = 0;
  long m_upper = 0, l_upper = 0, m_total = 0, l_total = 0;
  double zcom_m0 = 0, zcom_m = 0, zcom_l = 0, energy_fraction = 0, shaken = 0, wall = 0;
  std::string stop;
  long played = 0, elided = 0, loud = 0, not_at_rest = 0, escaped = 0, steps = 0;
  double gamma_played_max = 0, energy_elided_fraction = 0;
};

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / static_cast<double>(v.size());
}
double range(const std::vector<double>& v) {
  if (v.empty()) return NAN;
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return *hi - *lo;
}

}  // namespace

int main(int argc, char** argv) {
  Settings s;
  try {
    const std::string usage =
        "--histories N | --seed S | --beds SEED,SEED | --patch X1|X2|X3 | --source-width sigma | --size h | "
        "--refine-size h0 | --table-h FILE | --table-h2 FILE | --cache DIR | --preset ci|laptop|paper | "
        "--frequencies paper,lamb,fem | --no-bin | --schedule ee|see|li|all | --parameters FILE.prm | "
        "--bin-loadings bounding-box,equal-volume,table | --out DIR";
    for (int a = 1; a < argc; ++a) {
      const std::string k = argv[a];
      if (k == "--help" || k == "-h") {
        std::cout << "cuboid_vs_ellipsoid_segregation " << usage << "\n(see the comment at the top of the source and "
                  << "docs/fem-diffusion.md section 7c)\n";
        return 0;
      }
      if (k == "--no-bin") {
        s.bin = false;
        continue;
      }
      if (a + 1 >= argc) throw InputError(k, "needs a value", usage);
      const std::string v = argv[++a];
      if (k == "--histories") s.histories = std::stoi(v);
      else if (k == "--seed") s.seed = std::stoull(v);
      else if (k == "--beds") {
        s.beds.clear();
        for (const auto& b : split(v, ',')) s.beds.push_back(static_cast<unsigned>(std::stoul(b)));
      } else if (k == "--patch") s.patch = v;
      else if (k == "--source-width") s.sigma = std::stod(v);
      else if (k == "--size") s.h = std::stod(v);
      else if (k == "--refine-size") s.h0 = std::stod(v);
      else if (k == "--table-h") s.table_h = v;
      else if (k == "--table-h2") s.table_h2 = v;
      else if (k == "--cache") s.cache = v;
      else if (k == "--preset") s.preset = v;
      else if (k == "--frequencies") s.frequencies = split(v, ',');
      else if (k == "--out") s.out = v;
      else if (k == "--schedule") s.schedule = history::parse_schedule_kind(v);
      else if (k == "--parameters") s.parameters = v;
      else if (k == "--bin-loadings") {
        s.shake_loading = {true, false, false};
        for (const auto& l : split(v, ',')) {
          if (l == "bounding-box") s.shake_loading[0] = true;
          else if (l == "equal-volume") s.shake_loading[1] = true;
          else if (l == "table") s.shake_loading[2] = true;
          else throw InputError("--bin-loadings", "'" + l + "'", "bounding-box, equal-volume, table (comma-separated)");
        }
      } else throw InputError(k, "unknown option", usage);
    }
    if (s.histories < 1) throw InputError("--histories", "got " + std::to_string(s.histories), ">= 1");
    if (s.beds.empty()) throw InputError("--beds", "no seed", "one or more bed seeds, comma-separated");
    require_positive("--source-width", s.sigma, "m");
    require_positive("--size", s.h, "m");
    if (s.h0 == 0.0) s.h0 = s.h / 8;
    require_positive("--refine-size", s.h0, "m");
    if (s.table_h.empty() != s.table_h2.empty())
      throw InputError("--table-h", "given without its partner", "both --table-h and --table-h2, or neither");
    for (const auto& f : s.frequencies)
      if (f != "paper" && f != "lamb" && f != "fem") throw InputError("--frequencies", "'" + f + "'", "paper, lamb, fem");
    if (std::find(s.frequencies.begin(), s.frequencies.end(), "paper") == s.frequencies.end())
      s.frequencies.insert(s.frequencies.begin(), "paper");  // the reference of the convergence check
    const dem::DemParameters dem_base = s.parameters.empty()
                                            ? dem::preset(s.preset)  // InputError for an unknown preset
                                            : dem::read_parameters_file(s.parameters, dem::preset(s.preset));

    const Body body;
    history::HistoryConfig base;  // the paper's Itokawa case
    base.body = body;
    base.source_width = s.sigma;
    base.patch = s.patch;
    base.histories = 1;
    base.schedule = s.schedule;
    const Vec3 x = history::parse_surface_point("--patch", s.patch, history::Ellipsoid::from_full_axes(body.axes));
    output::RunDirectory dir(s.out);

    // 1. Frequencies.
    std::vector<double> freq;
    for (const auto& name : s.frequencies) {
      modal::SeismicFrequencyInputs in;
      in.paper_frequency = base.seismic.frequency;
      in.full_axes = {body.axes[0], body.axes[1], body.axes[2]};
      in.p_wave_speed = base.seismic.p_wave_speed;
      in.density = body.bulk_density;
      const auto choice = name == "paper" ? modal::FrequencyChoice::Paper
                          : name == "lamb" ? modal::FrequencyChoice::LambEqualVolume
                                           : modal::FrequencyChoice::FemBreathing;
      if (name == "fem") progress("frequency: FEM breathing mode of the ellipsoid...");
      freq.push_back(modal::seismic_frequency(choice, in));
      progress("frequency " + name + ": f = " + num(freq.back(), "%.5g") + " Hz");
    }
    const int nf = static_cast<int>(freq.size());

    // 2. Tables at h and h/2 (at the paper's damping rate; carried to each f).
    diffusion::DiffusionParameters dp;
    dp.diffusivity = base.seismic.diffusivity;
    dp.frequency = freq[0];
    dp.quality = base.seismic.quality;
    dp.source_width = s.sigma;
    TableInfo coarse, fine;
    if (!s.table_h.empty()) {
      coarse = given_table(s.table_h);
      fine = given_table(s.table_h2);
    } else {
      coarse = table_for(s, s.h, s.h0, body, x, dp);
      fine = table_for(s, s.h / 2, s.h0 / 2, body, x, dp);
    }
    std::vector<std::string> fine_at(nf);
    for (int f = 0; f < nf; ++f) {
      const double lambda = 2 * M_PI * freq[f] / base.seismic.quality;
      fine_at[f] = table_at(s, fine.file, lambda);
    }
    const std::string coarse_at = table_at(s, coarse.file, 2 * M_PI * freq[0] / base.seismic.quality);

    // 3. Histories x loadings x frequencies.
    const std::vector<std::string> model_names{"cuboid:bounding-box", "cuboid:equal-volume", "table (ellipsoid)"};
    std::vector<Case> cases;
    std::vector<Case> coarse_cases;  // table at h, paper's f
    auto find = [&](int hist, int model, int f) -> const Case& {
      for (const Case& k : cases)
        if (k.history == hist && k.model == model && k.freq == f) return k;
      throw RunError("internal: missing case");
    };
    for (int i = 0; i < s.histories; ++i) {
      for (int f = 0; f < nf; ++f)
        for (int m = 0; m < 3; ++m) {
          history::HistoryConfig c = base;
          c.seed = s.seed + static_cast<std::uint64_t>(i);
          c.seismic.frequency = freq[f];
          c.loading = m == 0 ? "cuboid:bounding-box" : m == 1 ? "cuboid:equal-volume" : "table:" + fine_at[f];
          const Clock::time_point t0 = Clock::now();
          cases.push_back(run_case(c, i, m, f));
          const Case& k = cases.back();
          if (k.gamma.size() != cases.front().gamma.size() && k.history == 0)
            throw RunError("the loadings sampled different histories (" + std::to_string(k.gamma.size()) + " against " +
                           std::to_string(cases.front().gamma.size()) + " impacts)");
          progress("history " + std::to_string(i) + " (seed " + std::to_string(c.seed) + "), " + model_names[m] + ", f " +
                   s.frequencies[f] + ": " + std::to_string(k.gamma.size()) + " impacts, Gamma_eq " + num(k.gamma_eq) +
                   ", energy " + num(k.energy) + " J/kg, " + std::to_string(k.events) + " events (" + num(since(t0), "%.1f") +
                   " s)");
        }
      history::HistoryConfig c = base;
      c.seed = s.seed + static_cast<std::uint64_t>(i);
      c.seismic.frequency = freq[0];
      c.loading = "table:" + coarse_at;
      coarse_cases.push_back(run_case(c, i, 2, 0));
      progress("history " + std::to_string(i) + ", table at h (convergence): Gamma_eq " + num(coarse_cases.back().gamma_eq));
    }

    // 4. Convergence of the table: h against h/2, per history.
    std::ostringstream conv_md, conv_csv;
    conv_csv << "# Gamma_i and schedule energy, table at h against h/2, paper's f\n"
             << "history,impacts,gamma_median_ratio,gamma_p99_abs_change,gamma_max_abs_change,bin2_gamma_max_abs_change,"
                "gamma_eq_change,energy_change,duration_max_abs_change,gamma1_change,fraction_within_1pct\n";
    // Two readings of "Gamma at the patch converged": the schedule's (Gamma_eq, Gamma_1 = the mean
    // of Gamma_i, and the energy) and every single impact's Gamma_i.
    bool converged = true, converged_schedule = true;
    double worst_gamma = 0, worst_energy = 0, worst_p99 = 0, worst_g1 = 0, worst_geq = 0, least_within = 1;
    conv_md << "| history | impacts | Γ_i(h)/Γ_i(h/2) median | 99th pct of abs(change) | max abs(change), all | max, bin 2 | "
               "impacts within 1 % | Γ_1 change | Γ_eq change | schedule energy change | duration max abs(change) |\n"
               "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (int i = 0; i < s.histories; ++i) {
      const Case &a = coarse_cases[i], &b = find(i, 2, 0);
      const RatioSummary g = history::ratio_summary(a.gamma, b.gamma);
      const RatioSummary g2 = history::ratio_summary(select(a.gamma, a.bin, 2), select(b.gamma, b.bin, 2));
      const RatioSummary d = history::ratio_summary(a.duration, b.duration);
      const double de = history::relative_change(a.energy, b.energy), dg = history::relative_change(a.gamma_eq, b.gamma_eq);
      const double dg1 = history::relative_change(a.gamma1, b.gamma1);
      std::size_t within = 0, pairs = 0;
      for (std::size_t k = 0; k < a.gamma.size() && k < b.gamma.size(); ++k)
        if (b.gamma[k] > 0 && std::isfinite(a.gamma[k])) {
          ++pairs;
          within += std::fabs(a.gamma[k] / b.gamma[k] - 1.0) < 0.01;
        }
      const double fraction = pairs ? static_cast<double>(within) / static_cast<double>(pairs) : 0.0;
      worst_gamma = std::max(worst_gamma, g.max_abs_change);
      worst_p99 = std::max(worst_p99, g.p99_abs_change);
      worst_energy = std::max(worst_energy, std::fabs(de));
      worst_g1 = std::max(worst_g1, std::fabs(dg1));
      worst_geq = std::max(worst_geq, std::fabs(dg));
      least_within = std::min(least_within, fraction);
      converged = converged && g.max_abs_change < 0.01 && std::fabs(de) < 0.01;
      converged_schedule = converged_schedule && std::fabs(dg) < 0.01 && std::fabs(dg1) < 0.01 && std::fabs(de) < 0.01;
      conv_md << "| " << i << " | " << g.count << " | " << num(g.median, "%.5f") << " | " << num(100 * g.p99_abs_change, "%.3f")
              << " % | " << num(100 * g.max_abs_change, "%.3f") << " % | " << num(100 * g2.max_abs_change, "%.3f") << " % | "
              << num(100 * fraction, "%.2f") << " % | " << num(100 * dg1, "%+.3f") << " % | "
              << num(100 * dg, "%+.3f") << " % | " << num(100 * de, "%+.3f") << " % | " << num(100 * d.max_abs_change, "%.3f")
              << " % |\n";
      conv_csv << i << "," << g.count << "," << g.median << "," << g.p99_abs_change << "," << g.max_abs_change << ","
               << g2.max_abs_change << "," << dg << "," << de << "," << d.max_abs_change << "," << dg1 << "," << fraction << "\n";
    }

    // 5. Per-impact ratios, pooled over the histories.
    auto pooled = [&](int ma, int fa, int mb, int fb, int which, bool duration) {
      std::vector<double> a, b;
      for (int i = 0; i < s.histories; ++i) {
        const Case &ka = find(i, ma, fa), &kb = find(i, mb, fb);
        const auto va = select(duration ? ka.duration : ka.gamma, ka.bin, which);
        const auto vb = select(duration ? kb.duration : kb.gamma, kb.bin, which);
        a.insert(a.end(), va.begin(), va.end());
        b.insert(b.end(), vb.begin(), vb.end());
      }
      return history::ratio_summary(a, b);
    };
    std::ostringstream ratio_md;
    ratio_md << "| f | loading | Γ_i / Γ_i(bounding-box), all impacts | bin 2 | duration ratio, all | bin 2 |\n"
                "|---|---|---|---|---|---|\n";
    for (int f = 0; f < nf; ++f)
      for (int m = 1; m < 3; ++m)
        ratio_md << "| " << s.frequencies[f] << " | " << model_names[m] << " | " << ratio_text(pooled(m, f, 0, f, 0, false))
                 << " | " << ratio_text(pooled(m, f, 0, f, 2, false)) << " | " << ratio_text(pooled(m, f, 0, f, 0, true))
                 << " | " << ratio_text(pooled(m, f, 0, f, 2, true)) << " |\n";
    std::ostringstream freq_md;
    if (nf > 1) {
      freq_md << "| loading | f | Γ_i / Γ_i(paper f), all impacts | bin 2 | duration ratio, all | bin 2 |\n"
                 "|---|---|---|---|---|---|\n";
      for (int m = 0; m < 3; ++m)
        for (int f = 1; f < nf; ++f)
          freq_md << "| " << model_names[m] << " | " << s.frequencies[f] << " | " << ratio_text(pooled(m, f, m, 0, 0, false))
                  << " | " << ratio_text(pooled(m, f, m, 0, 2, false)) << " | " << ratio_text(pooled(m, f, m, 0, 0, true))
                  << " | " << ratio_text(pooled(m, f, m, 0, 2, true)) << " |\n";
    }

    // 6. Gamma_eq and the schedule's energy: mean over the histories, spread between them.
    std::ostringstream sched_md, cases_csv;
    cases_csv << "history,seed,loading,frequency_choice,frequency_hz,impacts,gamma1,gamma2,gamma3,gamma_eq,"
                 "schedule_energy_J_per_kg,schedule_events,schedule_duration_s\n";
    for (const Case& k : cases)
      cases_csv << k.history << "," << s.seed + k.history << "," << model_names[k.model] << "," << s.frequencies[k.freq]
                << "," << freq[k.freq] << "," << k.gamma.size() << "," << k.gamma1 << "," << k.gamma2 << "," << k.gamma3
                << "," << k.gamma_eq << "," << k.energy << "," << k.events << "," << k.shaken << "\n";
    sched_md << "| f | loading | Γ_eq mean | Γ_eq range over histories | Γ_eq / bounding-box (per history, mean) | Γ_1 mean | "
                "Γ_1 range over histories | Γ_1 / bounding-box (mean) | energy mean (J/kg) | energy range over histories | "
                "energy / bounding-box (mean) |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (int f = 0; f < nf; ++f)
      for (int m = 0; m < 3; ++m) {
        std::vector<double> g, e, gr, er, g1, g1r;
        for (int i = 0; i < s.histories; ++i) {
          const Case &k = find(i, m, f), &r = find(i, 0, f);
          g1.push_back(k.gamma1);
          g1r.push_back(k.gamma1 / r.gamma1);
          g.push_back(k.gamma_eq);
          e.push_back(k.energy);
          gr.push_back(k.gamma_eq / r.gamma_eq);
          er.push_back(k.energy / r.energy);
        }
        const auto [glo, ghi] = std::minmax_element(g.begin(), g.end());
        const auto [elo, ehi] = std::minmax_element(e.begin(), e.end());
        const auto [g1lo, g1hi] = std::minmax_element(g1.begin(), g1.end());
        sched_md << "| " << s.frequencies[f] << " (" << num(freq[f], "%.4g") << " Hz) | " << model_names[m] << " | "
                 << num(mean(g)) << " | " << num(*glo) << " – " << num(*ghi) << " | " << num(mean(gr), "%.3f") << " | "
                 << num(mean(g1)) << " | " << num(*g1lo) << " – " << num(*g1hi) << " | " << num(mean(g1r), "%.3f") << " | "
                 << num(mean(e)) << " | " << num(*elo) << " – " << num(*ehi) << " | " << num(mean(er), "%.3f") << " |\n";
      }

    // 7. The bin: every schedule from the same beds.
    std::vector<Outcome> outcomes;
    dem::BedDescription bed_info;
    if (s.bin) {
      const std::string work = dir.path("lammps-work");
      fs::create_directories(work);
      for (unsigned seed : s.beds) {
        dem::DemParameters dp_bed = dem_base;
        dp_bed.bed.seed = seed;
        // The run's own bed entry (pipeline::bed_inputs: every input of the preparation, 1 rank),
        // so that this program and `rubblequake run` share their prepared beds.
        const pipeline::ArtifactStore store(s.cache);
        const std::string inputs = pipeline::bed_inputs(dem::preparation_inputs(dp_bed), 1);
        const fs::path bed_dir = store.path("bed", inputs);
        if (!fs::exists(bed_dir / "bed.json")) {
          progress("bed " + std::to_string(seed) + " (" + s.preset + "): preparing...");
          dem::Bin prep(dp_bed, work);
          prep.prepare();
          store.commit("bed", inputs, "", [&](const fs::path& tmp) { prep.save_bed(tmp.string()); });
        } else {
          progress("bed " + std::to_string(seed) + " (" + s.preset + "): reusing " + bed_dir.string());
        }
        for (const Case& k : cases) {
          if (!s.shake_loading[k.model]) continue;
          dem::Bin bin(dp_bed, work);
          bed_info = bin.load_bed(bed_dir.string());
          const Clock::time_point t0 = Clock::now();
          const dem::ShakeResult r = bin.shake(k.schedule);
          Outcome o;
          o.history = k.history;
          o.model = k.model;
          o.freq = k.freq;
          o.bed = seed;
          o.m_upper = r.series.back().medium_upper;
          o.l_upper = r.series.back().large_upper;
          o.m_total = r.medium_total;
          o.l_total = r.large_total;
          o.zcom_m0 = r.series.front().zcom_medium;
          o.zcom_m = r.series.back().zcom_medium;
          o.zcom_l = r.series.back().zcom_large;
          o.energy_fraction = r.energy_fraction;
          o.shaken = r.shaken_time;
          o.stop = r.stop_reason;
          o.played = static_cast<long>(r.taps.size());
          o.elided = r.events_elided;
          for (const auto& t : r.taps) {
            o.gamma_played_max = std::max(o.gamma_played_max, t.gamma);
            o.loud += t.gamma >= 1.0 ? 1 : 0;
          }
          o.not_at_rest = r.taps_not_at_rest;
          o.escaped = r.escaped[0] + r.escaped[1] + r.escaped[2];
          o.steps = r.steps;
          o.energy_elided_fraction = r.energy_total > 0 ? r.energy_elided / r.energy_total : 0.0;
          o.wall = since(t0);
          outcomes.push_back(o);
          progress("bin, bed " + std::to_string(seed) + ", history " + std::to_string(k.history) + ", " + model_names[k.model] +
                   ", f " + s.frequencies[k.freq] + ": M " + std::to_string(o.m_upper) + "/" + std::to_string(o.m_total) +
                   ", L " + std::to_string(o.l_upper) + "/" + std::to_string(o.l_total) + ", z-COM(M) " +
                   num(o.zcom_m0, "%.4f") + " -> " + num(o.zcom_m, "%.4f") + "; " + std::to_string(o.played) +
                   " events played (" + std::to_string(o.loud) + " with Gamma >= 1, largest " + num(o.gamma_played_max) +
                   "), " + std::to_string(o.elided) + " elided; " + o.stop + " (" + num(o.wall, "%.1f") + " s)");
        }
      }
      fs::remove_all(work);
    }
    std::ostringstream out_csv, out_md;
    out_csv << "history,bed_seed,loading,frequency_choice,m_upper,m_total,l_upper,l_total,zcom_m_initial,zcom_m_final,"
               "zcom_l_final,energy_fraction_delivered,shaken_s,stop_reason,events_played,events_elided,"
               "energy_elided_fraction,played_gamma_ge_1,largest_gamma_played,taps_not_at_rest,grains_escaped,steps\n";
    for (const Outcome& o : outcomes)
      out_csv << o.history << "," << o.bed << "," << model_names[o.model] << "," << s.frequencies[o.freq] << "," << o.m_upper
              << "," << o.m_total << "," << o.l_upper << "," << o.l_total << "," << o.zcom_m0 << "," << o.zcom_m << ","
              << o.zcom_l << "," << o.energy_fraction << "," << o.shaken << "," << o.stop << "," << o.played << ","
              << o.elided << "," << o.energy_elided_fraction << "," << o.loud << "," << o.gamma_played_max << ","
              << o.not_at_rest << "," << o.escaped << "," << o.steps << "\n";
    if (s.bin) {
      auto get = [&](int hist, unsigned bed, int m, int f) -> const Outcome& {
        for (const Outcome& o : outcomes)
          if (o.history == hist && o.bed == bed && o.model == m && o.freq == f) return o;
        throw RunError("internal: missing outcome");
      };
      // The yardsticks: the largest range over the histories at a fixed bed, and over the beds at
      // a fixed history, of the same loading and f.
      out_md << "| f | loading | M up (mean) | L up (mean) | z-COM(M) change (mean) | Δ z-COM(M) vs bounding-box (paired mean) | "
                "spread between histories: M, z-COM change | spread between beds: M, z-COM change | "
                "events played / elided (mean) | played with Γ ≥ 1 (mean) | largest Γ played | taps not at rest, grains escaped (sum) |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
      for (int f = 0; f < nf; ++f)
        for (int m = 0; m < 3; ++m) {
          if (!s.shake_loading[m]) continue;
          std::vector<double> mu, lu, dz, ddz, pl, el, ld;
          double gmax = 0;
          long nrest = 0, nesc = 0;
          double sh_m = 0, sh_z = 0, sb_m = 0, sb_z = 0;
          for (int i = 0; i < s.histories; ++i)
            for (unsigned b : s.beds) {
              const Outcome &o = get(i, b, m, f), &r = get(i, b, 0, f);
              mu.push_back(o.m_upper);
              lu.push_back(o.l_upper);
              dz.push_back(o.zcom_m - o.zcom_m0);
              ddz.push_back((o.zcom_m - o.zcom_m0) - (r.zcom_m - r.zcom_m0));
              pl.push_back(o.played);
              el.push_back(o.elided);
              ld.push_back(o.loud);
              gmax = std::max(gmax, o.gamma_played_max);
              nrest += o.not_at_rest;
              nesc += o.escaped;
            }
          for (unsigned b : s.beds) {
            std::vector<double> vm, vz;
            for (int i = 0; i < s.histories; ++i) {
              vm.push_back(get(i, b, m, f).m_upper);
              vz.push_back(get(i, b, m, f).zcom_m - get(i, b, m, f).zcom_m0);
            }
            sh_m = std::max(sh_m, range(vm));
            sh_z = std::max(sh_z, range(vz));
          }
          for (int i = 0; i < s.histories; ++i) {
            std::vector<double> vm, vz;
            for (unsigned b : s.beds) {
              vm.push_back(get(i, b, m, f).m_upper);
              vz.push_back(get(i, b, m, f).zcom_m - get(i, b, m, f).zcom_m0);
            }
            sb_m = std::max(sb_m, range(vm));
            sb_z = std::max(sb_z, range(vz));
          }
          out_md << "| " << s.frequencies[f] << " | " << model_names[m] << " | " << num(mean(mu), "%.2f") << " | "
                 << num(mean(lu), "%.2f") << " | " << num(mean(dz), "%+.2e") << " | " << num(mean(ddz), "%+.2e") << " | "
                 << num(sh_m, "%.0f") << ", " << num(sh_z, "%.2e") << " | " << num(sb_m, "%.0f") << ", " << num(sb_z, "%.2e")
                 << " | " << num(mean(pl), "%.1f") << " / " << num(mean(el), "%.0f") << " | " << num(mean(ld), "%.1f") << " | "
                 << num(gmax, "%.3g") << " | " << nrest << ", " << nesc << " |\n";
        }
    }

    // 8. Per impact, history 0, paper's f: the figure's data.
    {
      const Case &bb = find(0, 0, 0), &ev = find(0, 1, 0), &tb = find(0, 2, 0), &co = coarse_cases[0];
      std::ostringstream csv;
      csv << "# history 0 (seed " << s.seed << "), paper's f; Gamma_i of each loading and of the table at h\n"
          << "index,bin,chord_m,gamma_bb,gamma_ev,gamma_table,gamma_table_h,duration_bb,duration_ev,duration_table,"
             "ratio_ev,ratio_table,convergence\n";
      csv.precision(8);
      for (std::size_t i = 0; i < bb.gamma.size(); ++i) {
        auto ratio = [](double a, double b) { return b > 0 ? a / b : NAN; };
        csv << i << "," << bb.bin[i] << "," << bb.chord[i] << "," << bb.gamma[i] << "," << ev.gamma[i] << "," << tb.gamma[i]
            << "," << co.gamma[i] << "," << bb.duration[i] << "," << ev.duration[i] << "," << tb.duration[i] << ","
            << ratio(ev.gamma[i], bb.gamma[i]) << "," << ratio(tb.gamma[i], bb.gamma[i]) << ","
            << ratio(co.gamma[i], tb.gamma[i]) - 1 << "\n";
      }
      output::write_file_atomically(dir.path("impacts.csv"), csv.str());
    }
    output::write_file_atomically(dir.path("cases.csv"), cases_csv.str());
    output::write_file_atomically(dir.path("outcomes.csv"), out_csv.str());
    output::write_file_atomically(dir.path("convergence.csv"), conv_csv.str());

    std::ostringstream gp;
    gp << "set terminal pngcairo size 1400,520 enhanced font 'Sans,10'\nset output 'segregation.png'\n"
       << "set datafile separator ','\nset multiplot layout 1,2\nset grid\nset logscale x\n"
       << "set xlabel 'chord distance of the impact from the patch (m)'\n"
       << "set title 'Per-impact {/Symbol G}_i against the bounding-box cuboid (history 0, paper f)'\n"
       << "set ylabel '{/Symbol G}_i / {/Symbol G}_i(bounding-box)'\nset key top right\n"
       << "plot 'impacts.csv' every ::1 using 3:11 with points pt 7 ps 0.3 title 'equal-volume cuboid', \\\n"
       << "     '' every ::1 using 3:12 with points pt 6 ps 0.3 title 'ellipsoid (FEM table)'\n"
       << "set title 'Convergence of the table: {/Symbol G}_i(h) / {/Symbol G}_i(h/2) - 1'\n"
       << "set ylabel 'relative change'\nset key off\n"
       << "plot 'impacts.csv' every ::1 using 3:13 with points pt 7 ps 0.3\nunset multiplot\n";
    output::write_file_atomically(dir.path("segregation.gp"), gp.str());
    output::run_gnuplot(dir.path("segregation.gp"));

    // summary.md
    std::ostringstream md;
    md << "# Cuboid vs ellipsoid, through to segregation\n\n"
       << "Body: the Itokawa-like ellipsoid " << body.axes[0] << " x " << body.axes[1] << " x " << body.axes[2]
       << " m; patch " << s.patch << " = (" << x[0] << ", " << x[1] << ", " << x[2] << ") m; Gaussian source sigma = "
       << s.sigma << " m (all three loadings); K = " << base.seismic.diffusivity << " m^2/s, Q = " << base.seismic.quality
       << "; histories: the paper's Itokawa case (History defaults), seeds " << s.seed << " ... "
       << s.seed + s.histories - 1 << "; schedule " << history::to_string(base.schedule) << ", Gamma_eq = "
       << history::to_string(base.gamma_eq) << ".\n\n## Frequencies\n\n| choice | f (Hz) |\n|---|---|\n";
    for (int f = 0; f < nf; ++f) md << "| " << s.frequencies[f] << " | " << num(freq[f], "%.5g") << " |\n";
    md << "\n## The ellipsoid's transfer tables\n\n| table | h (m) | h0 near the patch (m) | DoFs | sites | samples | end time (s) | "
          "solve (s) | plateau: max abs(slope) | sites failing 0.01 | final time twice |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const TableInfo* t : {&coarse, &fine})
      md << "| " << (t == &coarse ? "h" : "h/2") << " | " << (t->h > 0 ? num(t->h) : "given") << " | "
         << (t->h0 > 0 ? num(t->h0) : "–") << " | " << t->dofs << " | " << t->sites << " | " << t->samples << " | "
         << num(t->end_time) << " | " << num(t->wall, "%.1f") << (t->reused ? " (cached)" : "") << " | "
         << num(t->max_slope, "%.2e") << " | " << t->failing << " | " << (t->duplicate_end ? "yes" : "no") << " |\n";
    md << "\n### Convergence, h against h/2 (paper's f), every impact of each history\n\n" << conv_md.str()
       << "\nConvergence of the schedule's Gamma at the patch (abs(change) of Gamma_eq, of Gamma_1 = the mean of Gamma_i, and "
          "of the schedule energy < 1 %): **"
       << (converged_schedule ? "met" : "NOT met") << "** (worst Gamma_eq " << num(100 * worst_geq, "%.3f") << " %, Gamma_1 "
       << num(100 * worst_g1, "%.3f") << " %, energy " << num(100 * worst_energy, "%.3f") << " %).\n"
       << "\nConvergence of every single impact (abs(change) of Gamma_i of every impact < 1 %): **"
       << (converged ? "met" : "NOT met") << "** (worst Gamma_i " << num(100 * worst_gamma, "%.3f") << " %, worst 99th "
       << "percentile " << num(100 * worst_p99, "%.3f") << " %, at least " << num(100 * least_within, "%.2f")
       << " % of the impacts of every history within 1 %).\n"
       << "\n## Per-impact ratios against the bounding-box cuboid at the same f (median [5th, 95th percentile], pooled over "
          "the histories)\n\n"
       << ratio_md.str();
    if (nf > 1) md << "\n## Per-impact ratios against the paper's f at the same loading\n\n" << freq_md.str();
    md << "\n## Gamma_eq and the schedule's energy\n\n" << sched_md.str()
       << "\nGamma_eq = " << history::to_string(base.gamma_eq) << "; Gamma_3 is the centre of the fullest bin of a log10 "
       << "histogram with " << base.gamma_bins_per_decade << " bins per decade, so it moves in steps of 10^(1/"
       << base.gamma_bins_per_decade << ") = " << num(std::pow(10.0, 1.0 / base.gamma_bins_per_decade), "%.3f")
       << "; Gamma_1 (the mean of Gamma_i) is the continuous measure of the same shift.\n";
    if (s.bin) {
      md << "\n## The bin (preset `" << s.preset << "`, beds";
      for (unsigned b : s.beds) md << " " << b;
      md << "; " << bed_info.counts[0] << " S, " << bed_info.counts[1] << " M, " << bed_info.counts[2]
         << " L, depth " << num(bed_info.surface, "%.3f") << " m, upper layer " << dem_base.shake.upper_layer
         << " m, budget " << dem_base.shake.budget_time << " s of shaking"
         << (dem_base.shake.budget_time > 0 ? "" : " (none: every schedule to its stop)") << ", Quiet gamma "
         << dem_base.shake.quiet_gamma
         << (dem_base.shake.quiet_speed > 0 ? ", Quiet speed " + num(dem_base.shake.quiet_speed, "%g") + " m/s" : "")
         << ", stiffness scale " << dem_base.contact.stiffness_scale
         << (s.parameters.empty() ? "" : ", parameters " + s.parameters) << ")\n\n"
         << out_md.str()
         << "\nM up, L up: boulders with their centre in the upper layer at the end; z-COM(M) change: final - initial "
            "(normalised by the depth). A difference between loadings matters only where it exceeds the spread between "
            "histories and between beds.\n";
      if (s.preset == "ci" && dem_base.shake.budget_time > 0)
        md << "\nThe `ci` bin is a smoke-scale yardstick: a 3 x 3 m bed shallower than the upper layer, shaken for the "
              "budget only (a fraction of the schedule); the real comparison is `--preset laptop`.\n";
    } else {
      md << "\n(no bin: --no-bin)\n";
    }
    md << "\nFiles: cases.csv (per history, loading, f), outcomes.csv (per bin run), impacts.csv (history 0, per impact), "
          "convergence.csv, segregation.png. Wall time " << num(since(t_start), "%.0f") << " s.\n";
    output::write_file_atomically(dir.path("summary.md"), md.str());
    dir.commit();
    std::cout << md.str() << "\nwrote " << s.out << "/\n";
    return 0;
  } catch (const InputError& e) {
    std::cerr << "cuboid_vs_ellipsoid_segregation: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "cuboid_vs_ellipsoid_segregation: error: " << e.what() << "\n";
    return 1;
  }
}
