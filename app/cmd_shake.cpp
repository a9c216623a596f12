// rubblequake shake — the regolith bin (sec:dem): a bed of tab-gs grains shaken by a schedule in
// LAMMPS (in this process), with the segregation metrics of Sec. 5.
#include <mpi.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli.h"
#include "output.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/dem/bin.h"
#include "rubblequake/dem/lammps.h"
#include "rubblequake/dem/parameters.h"
#include "rubblequake/dem/result_json.h"
#include "rubblequake/dem/series_columns.h"
#include "rubblequake/gravity/gravity.h"
#include "rubblequake/history/ellipsoid.h"
#include "rubblequake/output/zcom_compare.h"

namespace fs = std::filesystem;

namespace rubblequake::app {
namespace {

int mpi_rank() {
  int init = 0, rank = 0;
  MPI_Initialized(&init);
  if (init) MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  return rank;
}
int mpi_size() {
  int init = 0, size = 1;
  MPI_Initialized(&init);
  if (init) MPI_Comm_size(MPI_COMM_WORLD, &size);
  return size;
}
std::string broadcast(std::string s) {
  if (mpi_size() == 1) return s;
  int n = static_cast<int>(s.size());
  MPI_Bcast(&n, 1, MPI_INT, 0, MPI_COMM_WORLD);
  s.resize(n);
  MPI_Bcast(s.data(), n, MPI_CHAR, 0, MPI_COMM_WORLD);
  return s;
}

// A bar on a terminal (events, simulated time, estimated time left), plain lines otherwise.
class ShakeBar {
 public:
  ShakeBar() : tty_(isatty(STDERR_FILENO)) {}
  void update(const dem::ShakeProgress& p) {
    const int pct = static_cast<int>(100.0 * std::min(1.0, p.fraction));
    const double eta = p.fraction > 1e-6 ? std::max(0.0, p.wall_seconds * (1.0 - p.fraction) / p.fraction) : 0.0;
    char tail[200];
    // While a tap settles the schedule time stands still: say how long the bed has been followed
    // and the most it may take, not a time left that would read ~0 s for the whole flight.
    if (p.settling)
      std::snprintf(tail, sizeof tail, " %3d%%  events %ld/%ld  settling after event %ld: %.4g s of at most %.4g s", pct,
                    p.events_done, p.events_total, p.events_done + 1, p.settle_time, p.settle_limit);
    else
      std::snprintf(tail, sizeof tail, " %3d%%  events %ld/%ld  t = %.4g s  left ~%.0f s", pct, p.events_done,
                    p.events_total, p.schedule_time, eta);
    // Without a terminal: a line every 10 % of the run, every 10 % of a settling limit, and at
    // least one a minute while a tap settles.
    const int settle_decile = p.settling && p.settle_limit > 0 ? static_cast<int>(10.0 * p.settle_time / p.settle_limit) : -1;
    if (tty_) {
      const int width = 30, filled = pct * width / 100;
      std::fprintf(stderr, "\rshake [%s%s]%s   ", std::string(filled, '#').c_str(),
                   std::string(width - filled, ' ').c_str(), tail);
      std::fflush(stderr);
      shown_ = true;
    } else if (pct / 10 != last_ / 10 || settle_decile != last_settle_ || (p.settling && p.wall_seconds >= last_wall_ + 60.0)) {
      std::fprintf(stderr, "shake:%s\n", tail);
      last_wall_ = p.wall_seconds;
    }
    last_ = pct;
    last_settle_ = settle_decile;
  }
  void line(const std::string& s) {
    if (tty_ && shown_) std::fprintf(stderr, "\n");
    shown_ = false;
    std::fprintf(stderr, "rubblequake: %s\n", s.c_str());
  }
  void finish() {
    if (tty_ && shown_) std::fprintf(stderr, "\n");
  }

 private:
  bool tty_;
  bool shown_ = false;
  int last_ = -1, last_settle_ = -1;
  double last_wall_ = 0.0;
};

// {"M": m, "L": l}
nlohmann::ordered_json json_counts(long m, long l) {
  nlohmann::ordered_json c;
  c["M"] = m;
  c["L"] = l;
  return c;
}
// {"S": n[0], "M": n[1], "L": n[2]}
nlohmann::ordered_json json_counts(const long (&n)[3]) {
  nlohmann::ordered_json c;
  c["S"] = n[0];
  c["M"] = n[1];
  c["L"] = n[2];
  return c;
}

// Returns a line for summary.md on the time-series figure.
std::string write_figures(const RunDirectory& rd, const dem::ShakeResult& r, double upper_layer, double box_x) {
  // Side view (fig:partA12): final grains x-z, sized by diameter, coloured by class.
  {
    std::ofstream g(rd.path("fig_side_view.gp"));
    g << "set terminal pngcairo size 900,600\nset output 'fig_side_view.png'\n"
      << "set title 'final bed, side view (x-z); S grey, M blue, L yellow'\nset xlabel 'x (m)'\nset ylabel 'z (m)'\n"
      << "set size ratio -1\nset xrange [0:" << box_x << "]\nunset key\n"
      << "plot 'final.dump' every ::9 using ($2==1?$4:1/0):6:($3/2) with circles lc rgb '#bbbbbb' "
         "fs transparent solid 0.25 noborder, \\\n"
         "     '' every ::9 using ($2==2?$4:1/0):6:($3/2) with circles lc rgb '#1f4fd0' fs solid 0.9, \\\n"
         "     '' every ::9 using ($2==3?$4:1/0):6:($3/2) with circles lc rgb '#f0c020' fs solid 0.9\n";
  }
  // Upper-layer counts (fig:partA3) and z-COM of M against time (fig:difficA).
  {
    std::ofstream g(rd.path("fig_upper_layer.gp"));
    const auto& last = r.series.back();
    g << "set terminal pngcairo size 600,450\nset output 'fig_upper_layer.png'\n"
      << "set title 'boulders in the upper layer (" << upper_layer << " m below the surface)'\n"
      << "set style data histograms\nset style fill solid 0.8\nset yrange [0:*]\nset ylabel 'number'\n"
      << "$d << EOD\nclass upper total\nM " << last.medium_upper << " " << r.medium_total << "\nL "
      << last.large_upper << " " << r.large_total << "\nEOD\n"
      << "plot $d using 2:xtic(1) title 'in the upper layer', '' using 3 title 'total'\n";
  }
  {
    const int time = dem::series_column("time_s");  // metrics.csv's columns by name
    std::ofstream g(rd.path("fig_zcom.gp"));
    g << "set terminal pngcairo size 800,500\nset output 'fig_zcom.png'\nset datafile separator ','\n"
      << "set xlabel 'shaking time (s)'\nset ylabel 'z-COM of M / bed depth'\nset key bottom right\n"
      << "plot 'metrics.csv' using " << time << ":" << dem::series_column("zcom_medium_normalized")
      << " with lines lw 2 title 'M', '' using " << time << ":" << dem::series_column("zcom_large_normalized")
      << " with lines title 'L'\n";
  }
  run_gnuplot(rd.path("fig_side_view.gp"));
  run_gnuplot(rd.path("fig_upper_layer.gp"));
  // A time series of fewer than 2 samples (a prepare-only run) is not a figure: no script, no PNG.
  if (r.series.size() < 2) {
    std::error_code ec;
    fs::remove(rd.path("fig_zcom.gp"), ec);
    return "fig_zcom.png not drawn: the z-COM time series has " + std::to_string(r.series.size()) +
           " sample (at least 2 are needed)";
  }
  return run_gnuplot(rd.path("fig_zcom.gp")) ? "fig_zcom.png: z-COM of M and L against shaking time"
                                             : "fig_zcom.png not drawn (gnuplot missing or failed; fig_zcom.gp is kept)";
}

// `shake --compare DIR [DIR ...] --out OUT`: fig:difficA across finished runs (nothing is
// shaken).  Every directory is read before OUT is created: a bad one is an InputError and leaves
// nothing behind.
int run_compare(const std::vector<std::string>& dirs, const std::string& out, bool json) {
  if (dirs.empty())
    throw InputError("--compare", "needs at least one directory", "--compare DIR [DIR ...]: finished 'rubblequake shake' outputs");
  std::vector<output::ZcomRun> runs;
  for (const auto& d : dirs) {
    std::error_code ec;
    if (fs::exists(out) && fs::exists(d) && fs::equivalent(out, d, ec))
      throw InputError("--out", "'" + out + "' is one of the runs compared", "a new directory for the comparison");
    runs.push_back(output::read_zcom_run(d));
  }
  for (size_t i = 0; i < runs.size(); ++i)
    for (size_t k = 0; k < i; ++k)
      if (runs[k].label == runs[i].label) runs[i].label += " (" + std::to_string(i + 1) + ")";
  RunDirectory rd(out);
  const std::string note = output::write_zcom_comparison(rd.path(""), runs);
  const output::ZcomSpread sp = output::zcom_spread(runs);
  nlohmann::ordered_json labels = nlohmann::ordered_json::array();
  for (const auto& run : runs) {
    std::string l;
    for (char c : run.label) l += (c == '"' || c == '\\') ? '_' : c;
    labels.push_back(l);
  }
  nlohmann::ordered_json j;
  j["output"] = out;
  j["runs"] = runs.size();
  j["labels"] = labels;
  j["zcom_medium_final_mean"] = sp.zcom_final_mean;
  j["zcom_medium_final_sd"] = sp.zcom_final_sd;
  j["medium_upper_mean"] = sp.m_upper_mean;
  j["medium_upper_sd"] = sp.m_upper_sd;
  j["large_upper_mean"] = sp.l_upper_mean;
  j["large_upper_sd"] = sp.l_upper_sd;
  j["figure"] = note;
  write_file_atomically(rd.path("result.json"), j.dump() + "\n");
  std::ostringstream sm;
  sm << "# rubblequake shake --compare\n\n" << runs.size() << " runs:";
  for (size_t i = 0; i < runs.size(); ++i) sm << (i ? ", " : " ") << runs[i].label << " (" << dirs[i] << ")";
  sm << "\n\n- final z-COM(M)/depth: mean " << sp.zcom_final_mean << ", sd " << sp.zcom_final_sd
     << "\n- M in the upper layer: mean " << sp.m_upper_mean << ", sd " << sp.m_upper_sd << "\n- L in the upper layer: mean "
     << sp.l_upper_mean << ", sd " << sp.l_upper_sd << " (sample standard deviations, n - 1)\n- " << note
     << "\n\nFiles: zcom_runs.csv (every run's series), zcom_spread.csv (final values, mean, sd), fig_zcom_compare.png\n";
  write_file_atomically(rd.path("summary.md"), sm.str());
  rd.commit();
  if (json)
    std::cout << j.dump() << "\n";
  else
    std::cout << "wrote " << out << ": " << runs.size() << " runs, final z-COM(M)/depth " << sp.zcom_final_mean << " +- "
              << sp.zcom_final_sd << "; " << note << "\n";
  return 0;
}

int run_shake(const std::vector<std::string>& in_args) {
  // --compare takes several directories: collected here, the flag left for the parser.
  std::vector<std::string> args, compare_dirs;
  for (size_t i = 0; i < in_args.size(); ++i) {
    if (in_args[i] == "--compare" || in_args[i].rfind("--compare=", 0) == 0) {
      if (in_args[i].size() > 10) compare_dirs.push_back(in_args[i].substr(10));
      while (i + 1 < in_args.size() && in_args[i + 1].rfind("--", 0) != 0) compare_dirs.push_back(in_args[++i]);
      args.push_back("--compare");
      continue;
    }
    args.push_back(in_args[i]);
  }
  Options o("shake",
            "shake --preset ci|laptop|paper [--schedule FILE] [--bed DIR] [--parameters FILE] --out DIR\n"
            "                   [--resume DIR] [--budget-time T] [--seed N] [--save-bed DIR] [--json]\n"
            "       shake --compare DIR [DIR ...] --out DIR [--json]",
            "Shakes a bed of grains (tab-gs: fines 0.25 m, M 0.75 m, L 1.5 m, +-10 %, 3200 kg/m^3) in a box\n"
            "periodic in x and y with a bottom wall and an open top, in LAMMPS (in this process; serial or\n"
            "under mpirun).  Without --bed the bed is prepared as in the paper: random insertion, settling\n"
            "under Earth gravity, a rotation about y, resettling, then g_A (8.5e-5 m/s^2); it is saved in\n"
            "DIR/bed (restart + bed.json) for later runs.  The bottom wall moves as each event of the\n"
            "schedule prescribes (CSV, docs/schedule-format.md; SI units: s, Hz, m); without --schedule the\n"
            "paper's Gamma_3 EE case (Gamma = 101.35, f = 0.0197 Hz, 26.15 years = 8.25e8 s).  A schedule\n"
            "beyond reach stops at the preset's budget and reports the fraction of its energy delivered.\n"
            "Writes metrics.csv/.h5 (upper-layer counts, z-COM of M / depth, depth), dumps for OVITO,\n"
            "the LAMMPS input deck (in.lammps, for lmp) and PNG figures into DIR, only when complete;\n"
            "checkpoints go to DIR.partial (resume an interrupted run with --resume DIR.partial).\n"
            "Presets: ci (600 S, 4 M, 1 L in 3 x 3 m), laptop (10000 S, 10 M, 1 L in 9 x 9 m), paper\n"
            "(50000 S, 50 M, 5 L in 20 x 20 m; a cluster job under mpirun).  docs/dem.md has the details.\n"
            "With --compare DIR [DIR ...] nothing is shaken: the z-COM(M)/depth series of finished shake\n"
            "outputs are drawn in one figure (fig:difficA across runs or seeds), and the mean and standard\n"
            "deviation of their final z-COM and upper-layer counts written to DIR/zcom_spread.csv.");
  o.value("preset", "NAME", "ci | laptop | paper", "ci")
      .value("schedule", "FILE", "shaking schedule (.csv)")
      .value("bed", "DIR", "a prepared bed (a directory with bed.json + bed.restart)")
      .value("parameters", "FILE", "parameter file with subsection 'Regolith bin' (see --print-parameters)")
      .value("out", "DIR", "output directory (written when complete)")
      .value("resume", "DIR", "continue the interrupted run whose checkpoints are in DIR (OUT.partial)")
      .value("budget-time", "T", "stop after T s of shaking (overrides the preset), s")
      .value("checkpoint-interval", "T", "checkpoint every T s of simulated time (0: none)")
      .value("seed", "N", "seed of the bed (sizes and positions)")
      .value("gravity", "G",
             "g_A of the bin from the gravity choice (as for history): constant (8.5e-5 m/s^2) | constant:VALUE | "
             "local | local:no-spin (the built-in ellipsoid's effective gravity at --patch); overrides the preset's g_A")
      .value("patch", "X", "patch X1|X2|X3|x,y,z on the built-in ellipsoid (body frame, m) for --gravity local", "X2")
      .value("save-bed", "DIR", "also copy the prepared bed to DIR")
      .flag("compare", "DIR [DIR ...]: compare finished shake output directories (z-COM figure and spread) into --out")
      .flag("prepare-only", "prepare (or load) the bed, write it and its description, do not shake")
      .flag("print-parameters", "print the 'Regolith bin' subsection as this run would use it (preset, --parameters, --gravity) and exit")
      .flag("json", "print one JSON object on stdout");
  if (!o.parse(args, std::cout)) return 0;
  if (o.is_set("compare")) {
    if (!o.given("out")) throw InputError("--out", "is required", "an output directory for the comparison");
    return run_compare(compare_dirs, o.str("out"), o.is_set("json"));
  }
  dem::DemParameters p = dem::preset(o.str("preset"));
  if (o.given("parameters")) p = dem::read_parameters_file(o.str("parameters"), p);
  if (o.given("budget-time")) {
    p.shake.budget_time = o.number("budget-time");
    require_non_negative("--budget-time", p.shake.budget_time, "s");
  }
  if (o.given("checkpoint-interval")) {
    p.shake.checkpoint_interval = o.number("checkpoint-interval");
    require_non_negative("--checkpoint-interval", p.shake.checkpoint_interval, "s");
  }
  if (o.given("seed")) {
    const double s = o.number("seed");
    if (!(s >= 0) || s != std::floor(s) || s > 4e9) throw InputError("--seed", "got " + o.str("seed"), "an integer >= 0");
    p.bed.seed = static_cast<unsigned>(s);
  }
  if (o.given("gravity")) {
    // The same gravity choice as the history stage (docs/gravity.md): g_A at the patch.
    const Body body;
    const gravity::GravityChoice choice = gravity::parse_gravity_choice(o.str("gravity"), "--gravity");
    const Vec3 x = history::parse_surface_point("--patch", o.str("patch"), history::Ellipsoid::from_full_axes(body.axes));
    const double g = choice.model == gravity::GravityModel::Constant ? choice.constant_value : choice.at(body, x);
    p.shake.gravity = g;
    p.prep.final_gravity = g;
  } else if (o.given("patch")) {
    throw InputError("--patch", "is only used with --gravity", "--gravity local|local:no-spin together with --patch");
  }
  if (o.is_set("print-parameters")) {
    dem::print_parameters(std::cout, p);
    return 0;
  }
  p.validate();
  if (!o.given("out")) throw InputError("--out", "is required", "an output directory");
  const std::string out = o.str("out");
  const bool resume = o.given("resume");
  std::string partial = out + ".partial";
  if (resume) {
    partial = o.str("resume");
    if (!fs::exists(fs::path(partial) / "current" / "state.json") && fs::exists(fs::path(partial + ".partial") / "current"))
      partial += ".partial";
    if (!fs::exists(fs::path(partial) / "current" / "state.json"))
      throw InputError("--resume", "'" + o.str("resume") + "' holds no checkpoint (current/state.json)",
                       "the OUT.partial directory of an interrupted run");
    if (!fs::exists(fs::path(partial) / "bed" / "bed.json"))
      throw InputError("--resume", "'" + partial + "' holds no bed", "the OUT.partial directory of an interrupted run");
  }
  // The one place where a schedule file is read (dem::read_schedule_file).
  const ShakingSchedule schedule =
      o.given("schedule") ? dem::read_schedule_file(o.str("schedule")) : dem::paper_gamma3_schedule(p.shake.gravity);
  schedule.validate();
  // A schedule the bin would refuse is refused now, before a bed is prepared or a file written.
  if (!o.is_set("prepare-only")) dem::require_playable(schedule, p.shake);
  if (o.given("bed")) dem::check_bed_files(o.str("bed"));

  const int rank = mpi_rank();
  std::unique_ptr<RunDirectory> rd;
  if (rank == 0) rd = std::make_unique<RunDirectory>(out);
  const std::string work = broadcast(rank == 0 ? rd->path("") : "");
  dem::Lammps::remove_on_fatal_error(work);
  ShakeBar bar;
  std::ofstream runlog;
  if (rank == 0) runlog.open((fs::path(work) / "shake.log").string());
  dem::Hooks hooks;
  hooks.log = [&](const std::string& line) {
    if (rank != 0) return;
    bar.line(line);
    runlog << line << "\n" << std::flush;
  };
  hooks.progress = [&](const dem::ShakeProgress& pr) {
    if (rank == 0) bar.update(pr);
  };
  const long n_s = p.bed.classes[0].count, n_m = p.bed.classes[1].count, n_l = p.bed.classes[2].count;
  hooks.log("preset " + p.preset + ": " + std::to_string(n_s) + " S, " + std::to_string(n_m) + " M, " +
            std::to_string(n_l) + " L grains in a " + format_number(p.bed.box_x) + " m x " + format_number(p.bed.box_y) +
            " m box, " + format_number(p.bed.box_height) + " m high; " + std::to_string(schedule.events.size()) +
            " events, " + format_number(schedule.total_duration()) + " s of shaking" +
            (p.shake.budget_time > 0 ? ", budget " + format_number(p.shake.budget_time) + " s" : ""));

  dem::Bin bin(p, work);
  dem::BedDescription bed;
  const std::string bed_dir = (fs::path(partial) / "bed").string();
  if (resume) {
    bed = bin.load_bed(bed_dir);
  } else if (o.given("bed")) {
    bed = bin.load_bed(o.str("bed"));
  } else {
    bed = bin.prepare(hooks);
  }
  if (!resume) {
    if (rank == 0) {
      std::error_code ec;
      fs::remove_all(partial, ec);
    }
    bin.save_bed(bed_dir);
  }
  bin.save_bed((fs::path(work) / "bed").string());
  if (o.given("save-bed")) bin.save_bed(o.str("save-bed"));
  bin.dump((fs::path(work) / "initial.dump").string());

  dem::ShakeResult r;
  if (!o.is_set("prepare-only")) {
    r = bin.shake(schedule, hooks, partial, resume);
  } else {
    r.series.push_back(bin.measure());
    for (int t : bin.lammps().gather_type()) {
      r.medium_total += t == 2;
      r.large_total += t == 3;
    }
    r.stop_reason = "prepare only";
  }
  bar.finish();
  bin.dump((fs::path(work) / "final.dump").string());
  bin.write_deck((fs::path(work) / "in.lammps").string());

  const dem::Metrics& last = r.series.back();
  nlohmann::ordered_json j;
  j["output"] = out;
  j["preset"] = p.preset;
  j["boulders_in_upper_layer"] = json_counts(last.medium_upper, last.large_upper);
  j["boulders_total"] = json_counts(r.medium_total, r.large_total);
  std::vector<double> t, zc, depth;
  for (const auto& m : r.series) {
    t.push_back(m.time);
    zc.push_back(m.zcom_medium);
    depth.push_back(m.depth);
  }
  j["time_s"] = t;
  j["zcom_medium_normalized"] = zc;
  j["bed_depth_m"] = depth;
  j["energy_fraction_delivered"] = r.energy_fraction;
  j["energy_delivered_J_per_kg"] = r.energy_delivered;
  j["energy_total_J_per_kg"] = r.energy_total;
  j["events_capped"] = r.events_capped;
  j["energy_capped_J_per_kg"] = r.energy_capped;
  j["stop_reason"] = r.stop_reason;
  j["quiet_gamma"] = p.shake.quiet_gamma;
  j["quiet_speed_m_per_s"] = p.shake.quiet_speed;
  // events_played .. max_overlap_over_d_s: dem's writer of a shake's result (result_json.h)
  const auto outcome = nlohmann::ordered_json::parse(dem::shake_result_json(r, dem::ResultJson::shake));
  for (const auto& kv : outcome.items()) j[kv.key()] = kv.value();
  j["shaken_time_s"] = r.shaken_time;
  j["events_done"] = r.events_done;
  j["events_total"] = r.events_total;
  j["grains"] = json_counts(bed.counts);
  j["box_m"] = Vec3{bed.box_x, bed.box_y, bed.box_height};
  j["bed_depth_initial_m"] = bed.surface;
  j["packing_core"] = bed.packing_core;
  j["packing_bulk"] = bed.packing_bulk;
  j["upper_layer_m"] = p.shake.upper_layer;
  j["timestep_s"] = r.timestep;
  j["steps"] = r.steps;
  j["cloud_steps"] = r.cloud_steps;  // run at Cloud step factor times timestep_s
  j["cloud_time_s"] = r.cloud_time;
  j["cloud_step_factor"] = p.shake.cloud_step_factor;
  j["quench_held_taps"] = p.shake.quench_held_taps;  // quenched_energy_J: what it removed
  j["quench_settle_s"] = p.shake.quench_settle;
  j["wall_work_J"] = r.wall_work;
  j["kinetic_change_J"] = r.kinetic_change;
  j["potential_change_J"] = r.potential_change;
  j["elastic_change_J"] = r.elastic_change;
  j["tangential_energy_bound_J"] = r.tangential_bound;
  j["dissipated_J"] = r.dissipated();
  j["ranks"] = mpi_size();
  j["wall_seconds"] = r.wall_seconds;
  if (rank == 0) {
    dem::write_series_csv(r, rd->path("metrics.csv"));
    dem::write_taps_csv(r, rd->path("taps.csv"));
    dem::write_series_hdf5(r, bed, rd->path("metrics.h5"));
    write_file_atomically(rd->path("result.json"), j.dump() + "\n");
    const std::string figure_note = write_figures(*rd, r, p.shake.upper_layer, bed.box_x);
    const std::string quiet = dem::quiet_rule(p.shake);  // "" where nothing is elided
    std::ostringstream sm;
    sm << "# rubblequake shake\n\n"
       << (o.is_set("prepare-only") ? "" : dem::outcome_sentence(r, schedule, p.shake) + "\n\n") << "preset " << p.preset << ": " << bed.counts[0] << " S, " << bed.counts[1] << " M, "
       << bed.counts[2] << " L in " << bed.box_x << " m x " << bed.box_y << " m\n\n"
       << "- bed depth " << bed.surface << " m, packing " << bed.packing_core << " (core), " << bed.packing_bulk
       << " (bulk)\n- stopped: " << r.stop_reason << " after " << r.shaken_time << " s of shaking (" << r.steps
       << " steps of " << r.timestep << " s)\n- energy delivered: " << r.energy_fraction << " of the schedule's\n"
       << (r.events_capped > 0 ? "- amplitude cap " + format_number(p.shake.amplitude_cap) + " m: " +
                                     std::to_string(r.events_capped) + " events capped, the schedule's energy " +
                                     format_number(r.energy_capped / r.energy_total) + " of it as given\n"
                               : "")
       << (!quiet.empty()
               ? "- quiet events (" + quiet + "): " +
                     std::to_string(r.events_elided) + " elided, largest Gamma " + format_number(r.gamma_elided_max) +
                     ", " + format_number(r.energy_total > 0 ? r.energy_elided / r.energy_total : 0.0) +
                     " of the schedule's energy; " + std::to_string(r.events_done) + " of " +
                     std::to_string(r.events_total) + " events played\n"
               : "")
       << "- taps (events played, the bed measured after each" << (p.shake.between_events == "settle" ? " at rest" : "")
       << "): " << r.taps.size()
       << dem::tap_endings_note(r, p.shake)
       << (r.taps.empty() ? "" : "; z-COM(M)/depth after the last: " + format_number(r.taps.back().metrics.zcom_medium))
       << "\n"
       << "- grains escaped (upward faster than " << format_number(r.escape_speed) << " m/s above the bed"
       << (r.escape_speed > 0 ? "" : ": removal off") << "): S " << r.escaped[0] << ", M " << r.escaped[1] << ", L "
       << r.escaped[2] << "\n"
       << "- largest contact overlap at the samples: " << format_number(r.max_overlap_over_d) << " d_S"
       << (r.max_overlap_over_d > dem::kOverlapWarning ? " (ABOVE the bound " + format_number(dem::kOverlapWarning) + ")" : "")
       << "\n"
       << "- upper layer (" << p.shake.upper_layer << " m): M " << last.medium_upper << "/" << r.medium_total << ", L "
       << last.large_upper << "/" << r.large_total << "\n- z-COM(M)/depth: " << r.series.front().zcom_medium << " -> "
       << last.zcom_medium << "\n";
    if (!o.is_set("prepare-only"))
      sm << "- energy (J): wall work W " << r.wall_work << " = kinetic change " << r.kinetic_change << " + potential change "
         << r.potential_change << " + elastic (contact springs) change " << r.elastic_change << " + dissipated "
         << r.dissipated() << " (tangential springs, left out of the balance: at most " << r.tangential_bound << ")\n";
    sm << "- " << figure_note << "\n\nFiles: metrics.csv, metrics.h5, initial.dump, final.dump (OVITO), in.lammps "
       << "(lmp -in in.lammps replays the LAMMPS part), log.lammps, shake.log, bed/, fig_*.png\n";
    write_file_atomically(rd->path("summary.md"), sm.str());
    {
      std::ofstream prm(rd->path("parameters.prm"));
      dem::print_parameters(prm, p);
    }
    rd->commit();
    dem::Lammps::forget_on_fatal_error(work);
    std::error_code ec;
    fs::remove_all(partial, ec);
    if (o.is_set("json")) {
      std::cout << j.dump() << "\n";
    } else {
      std::cout << "wrote " << out << ": upper layer M " << last.medium_upper << "/" << r.medium_total << ", L "
                << last.large_upper << "/" << r.large_total << "; z-COM(M)/depth " << last.zcom_medium
                << "; energy delivered " << r.energy_fraction << " (" << r.stop_reason << ")\n";
    }
  }
  return 0;
}

}  // namespace

RQ_REGISTER_SUBCOMMAND("shake", "the regolith bin: a bed of grains shaken by a schedule in LAMMPS (sec:dem)",
                       run_shake);

}  // namespace rubblequake::app
