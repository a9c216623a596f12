// The built-in stage 6, outputs (run_context.h): rank 0 gathers the members (an ensemble's from
// their member.json) and writes the run's reports from the typed products (result.json, run.h5,
// summary.md, members.csv, the figures), then commits DIR.
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "members.h"
#include "run_context.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/core/hdf5_file.h"
#include "rubblequake/core/schedule_hdf5.h"
#include "rubblequake/dem/lammps.h"
#include "rubblequake/dem/result_json.h"
#include "rubblequake/dem/series_columns.h"
#include "rubblequake/output/zcom_compare.h"
#include "rubblequake/pipeline/ensemble.h"

namespace fs = std::filesystem;

namespace rubblequake::pipeline {
namespace {

using ojson = nlohmann::ordered_json;

// A double for result.json: null where it is not finite (as the run always wrote it).
ojson number(double v) { return std::isfinite(v) ? ojson(v) : ojson(nullptr); }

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

RunOutcome write_outputs(RunContext& s) {
  const RunOptions& o = *s.options;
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
  j["quiet_speed_m_per_s"] = number(dem_params.shake.quiet_speed);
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

  std::string resumed_text;  // summary.md's words for what a resume reused (result.json has the list)
  for (std::size_t i = 0; i < s.resumed.size(); ++i) resumed_text += (i ? ", " : "") + s.resumed[i];
  std::string added_rows;  // the added stages (stages.h), between shake and outputs
  for (const auto& [name, w] : s.added_wall) added_rows += "| " + name + " | added stage | " + format_number(w) + " |\n";
  const std::string quiet = dem::quiet_rule(dem_params.shake);  // "" where nothing is elided
  std::ostringstream md;
  md << "# rubblequake run\n\n"
     << (ensemble ? ensemble_sentence(results, schedule.kind, n_hist, n_beds, dem_params.shake.gravity) : dem::outcome_sentence(sr, schedule, dem_params.shake))
     << "\n\n## Inputs\n\n"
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
     << (!quiet.empty()
             ? "; " + std::to_string(sr.events_done) + " of " + std::to_string(sr.events_total) + " events played, " +
                   std::to_string(sr.events_elided) + " quiet ones elided (" + quiet +
                   ", largest Gamma " + format_number(sr.gamma_elided_max) + ", " +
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
       << dem::tap_endings_note(sr, dem_params.shake)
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
