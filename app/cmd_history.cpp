// rubblequake history — the collision history at a patch: limits, populations, seeded
// histories, loads through a loading model, Gamma_eq and the shaking schedule (docs/history.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli.h"
#include "output.h"
#include "parameters.h"
#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/core/physical_ranges.h"
#include "rubblequake/core/schedule_hdf5.h"
#include "rubblequake/history/history.h"

namespace rubblequake::app {
namespace {
using namespace history;
namespace fs = std::filesystem;

std::string f(double v) { return format_number(v); }
std::string g17(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

bool ends_with(const std::string& s, const std::string& e) {
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

/// Fails early (exit 2, nothing written) if `path` cannot be created.
void require_writable(const std::string& option, const std::string& path) {
  const std::string probe = path + ".probe-tmp";
  std::ofstream out(probe);
  if (!out) throw InputError(option, "cannot write '" + path + "'", "a path in an existing, writable directory");
  out.close();
  std::remove(probe.c_str());
}

// impacts.csv: one row per impact.
struct ImpactRow {
  std::size_t index;
  const Impact* impact;
  const ImpactLoad* load;
};
const std::vector<CsvColumn<ImpactRow>>& impact_columns() {
  static const std::vector<CsvColumn<ImpactRow>> c = {
      {"index", [](std::ostream& o, const ImpactRow& r) { o << r.index; }},
      {"time_s", [](std::ostream& o, const ImpactRow& r) { o << g17(r.impact->time); }},
      {"site_x_m", [](std::ostream& o, const ImpactRow& r) { o << g17(r.impact->site[0]); }},
      {"site_y_m", [](std::ostream& o, const ImpactRow& r) { o << g17(r.impact->site[1]); }},
      {"site_z_m", [](std::ostream& o, const ImpactRow& r) { o << g17(r.impact->site[2]); }},
      {"diameter_m", [](std::ostream& o, const ImpactRow& r) { o << g17(r.impact->diameter); }},
      {"bin", [](std::ostream& o, const ImpactRow& r) { o << r.impact->bin; }},
      {"distance_m", [](std::ostream& o, const ImpactRow& r) { o << g17(r.load->chord); }},
      {"surface_distance_m", [](std::ostream& o, const ImpactRow& r) { o << g17(r.load->surface_distance); }},
      {"peak_eps", [](std::ostream& o, const ImpactRow& r) { o << g17(r.load->peak_eps); }},
      {"peak_time_s", [](std::ostream& o, const ImpactRow& r) { o << g17(r.load->peak_time); }},
      {"gamma", [](std::ostream& o, const ImpactRow& r) { o << g17(r.load->gamma); }},
      {"amplitude_m", [](std::ostream& o, const ImpactRow& r) { o << g17(r.load->amplitude); }},
      {"fall_off_time_s", [](std::ostream& o, const ImpactRow& r) { o << g17(r.load->fall_off_time); }},
      {"duration_s", [](std::ostream& o, const ImpactRow& r) { o << g17(r.load->duration); }},
      {"integral_s", [](std::ostream& o, const ImpactRow& r) { o << g17(r.load->integral); }},
      {"energy_literal_J_s_per_kg", [](std::ostream& o, const ImpactRow& r) { o << g17(r.load->energy_literal); }},
      {"energy_dissipated_J_per_kg", [](std::ostream& o, const ImpactRow& r) { o << g17(r.load->energy_dissipated); }},
  };
  return c;
}
std::string impacts_csv(const std::vector<Impact>& im, const std::vector<ImpactLoad>& l) {
  std::vector<ImpactRow> rows;
  rows.reserve(im.size());
  for (std::size_t i = 0; i < im.size(); ++i) rows.push_back({i, &im[i], &l[i]});
  std::ostringstream s;
  s << "# rubblequake history: one row per impact, sorted by time; body frame (centred, principal axes)\n";
  write_csv(s, impact_columns(), rows);
  return s.str();
}

// limits_vs_size.csv (fig:grancompetentB).
const std::vector<CsvColumn<SizeSweepRow>>& limit_columns() {
  static const std::vector<CsvColumn<SizeSweepRow>> c = {
      {"body_diameter_m", [](std::ostream& o, const SizeSweepRow& r) { o << g17(r.body_diameter); }},
      {"d_min_m", [](std::ostream& o, const SizeSweepRow& r) { o << g17(r.d_min); }},
      {"d_cut_m", [](std::ostream& o, const SizeSweepRow& r) { o << g17(r.d_cut); }},
      {"d_max_m", [](std::ostream& o, const SizeSweepRow& r) { o << g17(r.d_max); }},
      {"gravity_m_per_s2", [](std::ostream& o, const SizeSweepRow& r) { o << g17(r.gravity); }},
      {"frequency_hz", [](std::ostream& o, const SizeSweepRow& r) { o << g17(r.frequency); }},
  };
  return c;
}

// ehistory.csv (fig:ehistory).
const std::vector<CsvColumn<ImpactPointRatio>>& ehistory_columns() {
  static const std::vector<CsvColumn<ImpactPointRatio>> c = {
      {"index", [](std::ostream& o, const ImpactPointRatio& q) { o << q.index; }},
      {"time_yr", [](std::ostream& o, const ImpactPointRatio& q) { o << g17(q.time / constants::seconds_per_year); }},
      {"distance_m", [](std::ostream& o, const ImpactPointRatio& q) { o << g17(q.distance); }},
      {"diameter_m", [](std::ostream& o, const ImpactPointRatio& q) { o << g17(q.diameter); }},
      {"bin", [](std::ostream& o, const ImpactPointRatio& q) { o << q.bin; }},
      {"eps_x", [](std::ostream& o, const ImpactPointRatio& q) { o << g17(q.eps_x); }},
      {"eps_impact_point", [](std::ostream& o, const ImpactPointRatio& q) { o << g17(q.eps_0); }},
      {"ratio", [](std::ostream& o, const ImpactPointRatio& q) { o << g17(q.ratio); }},
  };
  return c;
}

double weighted_distance(const std::vector<Impact>& im, const Vec3& x) {
  double num = 0, den = 0;
  for (const auto& i : im)
    if (i.bin == 2) num += distance(i.site, x) * i.diameter, den += i.diameter;
  return den > 0 ? num / den : 0.0;
}

struct Comparison {
  std::string model;
  double ratio_median = 0, ratio_min = 0, ratio_max = 0;
  std::array<double, 2> energy{};  ///< the other model's energy per bin (reading of the run)
};

Comparison compare(const HistoryConfig& c, const HistoryResult& r, const std::string& model) {
  HistoryConfig o = c;
  o.loading = model;
  const auto loading = make_loading(o);
  const ShakingSetup s = shaking_setup(o, *loading);
  LoadingOptions lo = c.load;
  lo.surface_distance = false;
  const auto loads = load_history(r.impacts, *loading, Ellipsoid::from_full_axes(c.body.axes), s, c.gravity, lo);
  Comparison cmp;
  cmp.model = loading->model_name();
  std::vector<double> ratio;
  for (std::size_t i = 0; i < loads.size(); ++i) {
    ratio.push_back(loads[i].gamma / r.loads[i].gamma);
    cmp.energy[r.impacts[i].bin - 1] +=
        c.reading == EnergyReading::Literal ? loads[i].energy_literal : loads[i].energy_dissipated;
  }
  std::sort(ratio.begin(), ratio.end());
  if (!ratio.empty()) {
    cmp.ratio_median = ratio[ratio.size() / 2];
    cmp.ratio_min = ratio.front();
    cmp.ratio_max = ratio.back();
  }
  return cmp;
}

void write_report(const HistoryConfig& c, const HistoryResult& r, const RunParameters& p, const std::string& target,
                  const Comparison* cmp) {
  RunDirectory dir(target);
  const auto& im = r.impacts;
  const auto& l = r.loads;
  write_file_atomically(dir.path("impacts.csv"), impacts_csv(im, l));
  write_schedule_hdf5(r.schedule, dir.path("schedule.h5"));
  write_schedule_csv(r.schedule, dir.path("schedule.csv"));
  const double yr = constants::seconds_per_year;

  // tab:enrec from the same history at X1, X2, X3 (same loading model and options)
  struct PatchRow {
    std::string name;
    HistoryTotals t;
    double d_i;
  };
  std::vector<PatchRow> patches;
  for (const std::string x : {"X1", "X2", "X3"}) {
    HistoryConfig o = c;
    o.patch = x;
    const auto loading = make_loading(o);
    const ShakingSetup s = shaking_setup(o, *loading);
    LoadingOptions lo = c.load;
    lo.surface_distance = false;
    lo.duration = DurationModel::Eq316;  // totals do not depend on the duration model
    const auto loads = load_history(im, *loading, Ellipsoid::from_full_axes(c.body.axes), s, c.gravity, lo);
    patches.push_back({x, history_totals(im, loads, c.gamma_bins_per_decade), weighted_distance(im, loading->patch())});
  }

  // fig:grancompetentB: limits against the body's diameter
  std::vector<double> sizes;
  for (int i = 0; i <= 12; ++i) sizes.push_back(100.0 * std::pow(10.0, i / 4.0));  // 0.1 .. 100 km
  std::ostringstream lim;
  lim << "# D_min, D_c, D_max against the body diameter: the body scaled, g ~ D, f ~ 1/D, N of the reference body\n";
  write_csv(lim, limit_columns(), limits_against_size(c, sizes));
  write_file_atomically(dir.path("limits_vs_size.csv"), lim.str());

  // fig:ehistory: eps_p at X over eps_p at the impact point against distance, first 1000 years
  const ImpactPointRatios ratios = impact_point_ratios(c, im, l, 1000.0 * yr);
  {
    std::ostringstream e;
    e << "# fig:ehistory: peak eps at X over the peak eps at the impact point (" << ratios.reference
      << "; loading " << r.loading_model << ", source width sigma = " << g17(c.source_width)
      << " m), impacts of history 0 in the first 1000 years\n";
    write_csv(e, ehistory_columns(), ratios.rows);
    write_file_atomically(dir.path("ehistory.csv"), e.str());
  }

  // figures (gnuplot scripts beside the data), the CSVs' columns by name
  const auto im_col = [](const char* name) { return std::to_string(csv_column(impact_columns(), name)); };
  const auto eh_col = [](const char* name) { return std::to_string(csv_column(ehistory_columns(), name)); };
  const auto lim_col = [](const char* name) { return std::to_string(csv_column(limit_columns(), name)); };
  const std::string im_d = im_col("diameter_m"), im_bin = im_col("bin"), im_dist = im_col("distance_m");
  // A figure with nothing to draw is left out (gnuplot stops the whole script at a plot without
  // valid points): no impact in the first 1000 years, or a history without bin-2 impacts.
  bool have_ratios = false, have_bin2 = false;
  for (const auto& row : ratios.rows) have_ratios = have_ratios || row.ratio > 0;
  for (const auto& i : im) have_bin2 = have_bin2 || i.bin == 2;
  std::vector<std::string> figures = {"fig_exptdist.png"};
  if (have_ratios) figures.push_back("fig_ehistory.png");
  if (have_bin2) {
    figures.push_back("fig_peakgamma.png");
    figures.push_back("fig_falloff.png");
  }
  figures.push_back("fig_grancompetentB.png");
  std::ostringstream ehistory_plot, bin2_plots;
  ehistory_plot << "set output 'fig_ehistory.png'\nset title 'eps_p at X / eps_p at the impact point (sigma = "
     << f(c.source_width) << " m), first 1000 years'\n"
     << "set xlabel 'distance from X (m)'\nset ylabel 'eps_p / eps_{p0}'\nset logscale y\n"
     << "plot 'ehistory.csv' skip 2 using " << eh_col("distance_m") << ":($" << eh_col("bin") << "==1&&$" << eh_col("ratio")
     << ">0?$" << eh_col("ratio") << ":1/0) with points pt 7 ps 0.4 title 'bin 1', \\\n"
     << "     '' skip 2 using " << eh_col("distance_m") << ":($" << eh_col("bin") << "==2&&$" << eh_col("ratio") << ">0?$"
     << eh_col("ratio") << ":1/0) with points pt 7 ps 0.8 title 'bin 2'\n"
     << "unset logscale\n";
  bin2_plots << "set output 'fig_peakgamma.png'\nset title 'Gamma at X for bin-2 impacts'\n"
     << "set xlabel 'distance from X (m)'\nset ylabel 'Gamma'\nset logscale y\nset cblabel 'D (m)'\n"
     << "plot 'impacts.csv' skip 2 using " << im_dist << ":($" << im_bin << "==2?$" << im_col("gamma") << ":1/0):" << im_d
     << " with points pt 7 ps 0.6 palette title ''\n"
     << "set output 'fig_falloff.png'\nset title 'Duration at X for bin-2 impacts (" << to_string(c.load.duration)
     << ")'\nset ylabel 'duration (s)'\n"
     << "plot 'impacts.csv' skip 2 using " << im_dist << ":($" << im_bin << "==2?$" << im_col("duration_s") << ":1/0):" << im_d
     << " with points pt 7 ps 0.6 palette title ''\n";
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,600 enhanced font 'Sans,11'\nset datafile separator ','\nset grid\n"
     << "set output 'fig_exptdist.png'\nset title 'Impactor diameters of the history (" << to_string(c.sizes.distribution)
     << " within each bin)'\nset xlabel 'D (m)'\nset ylabel 'impacts per bin width'\nset logscale xy\n"
     << "binw(x) = 10**(floor(log10(x)*20)/20.0)\n"
     << "plot 'impacts.csv' skip 2 using (binw($" << im_d << ")):($" << im_bin
     << "==1?1:1/0) smooth frequency with steps lw 2 title 'bin 1', \\\n"
     << "     '' skip 2 using (binw($" << im_d << ")):($" << im_bin << "==2?1:1/0) smooth frequency with steps lw 2 title 'bin 2'\n"
     << "unset logscale\n" << (have_ratios ? ehistory_plot.str() : std::string())
     << "set xrange [*:*]\nset yrange [*:*]\n" << (have_bin2 ? bin2_plots.str() : std::string())
     << "set output 'fig_grancompetentB.png'\nset title 'Impactor-size limits against the body diameter'\n"
     << "set xlabel 'body diameter (m)'\nset ylabel 'impactor diameter (m)'\nset logscale xy\nunset colorbox\n"
     << "plot 'limits_vs_size.csv' skip 2 using " << lim_col("body_diameter_m") << ":" << lim_col("d_min_m")
     << " with linespoints lw 2 title 'D_{min}', \\\n"
     << "     '' skip 2 using " << lim_col("body_diameter_m") << ":" << lim_col("d_max_m")
     << " with linespoints lw 2 title 'D_{max}'\n";
  write_file_atomically(dir.path("figures.gp"), gp.str());
  bool png = false;
  if (p.figures) png = run_gnuplot(dir.path("figures.gp"));

  std::ostringstream md;
  const auto& t = r.ensemble[0].totals;
  const EquivalentShaking e1 = equivalent_shaking(r.gamma1, 1.0, c.seismic.frequency, r.schedule.gravity);
  auto dt_years = [&](double gamma, double energy) {
    return equivalent_shaking(gamma, energy, c.seismic.frequency, r.schedule.gravity).duration / yr;
  };
  (void)e1;
  const double e_lit = t.energy_literal[0] + t.energy_literal[1], e_dis = t.energy_dissipated[0] + t.energy_dissipated[1];
  md << "# rubblequake history\n\n"
     << "Body " << f(c.body.axes[0]) << " x " << f(c.body.axes[1]) << " x " << f(c.body.axes[2]) << " m, patch "
     << c.patch << " = (" << f(r.patch[0]) << ", " << f(r.patch[1]) << ", " << f(r.patch[2]) << ") m, loading "
     << r.loading_model << ", normalisation N = " << f(r.normalisation_factor) << ", seed " << c.seed << ", "
     << c.histories << " histories.\n\n"
     << "## Limits and populations (tab-2)\n\n| | bin 1 | bin 2 |\n|---|---|---|\n"
     << "| diameter range (m) | " << f(r.bins.d_min) << "-" << f(r.bins.d_cut) << " | " << f(r.bins.d_cut) << "-"
     << f(r.bins.d_max) << " |\n| number of MBOs | " << f(r.populations.objects[0]) << " | " << f(r.populations.objects[1])
     << " |\n| expected impacts | " << f(r.populations.expected[0]) << " | " << f(r.populations.expected[1])
     << " |\n| sampled impacts (history 0) | " << t.impacts[0] << " | " << t.impacts[1] << " |\n\n"
     << "Computed limits with this loading model: D_min = " << f(r.limits.d_min) << " m, D_c = " << f(r.limits.d_cut)
     << " m (NaN: sigma = 0), D_max = " << f(r.limits.d_max) << " m (Q*_D = " << f(r.limits.qstar) << " J/kg, "
     << to_string(c.qstar.law) << ").\n\n"
     << "## meanimpact (Gamma_eq, A_E, Delta t_E)\n\n"
     << "| Gamma_eq | value | A_E (m) | A_E/d (d = 0.25 m) | Delta t_E, dissipated (yr) | Delta t_E, literal (yr) |\n"
        "|---|---|---|---|---|---|\n";
  for (const auto& [name, gamma] : std::vector<std::pair<std::string, double>>{{"Gamma_1", r.gamma1}, {"Gamma_2", r.gamma2}, {"Gamma_3", r.gamma3}, {"Gamma_3 (bin-2 mode)", r.gamma3_bin2}}) {
    if (!(gamma > 0)) continue;  // no bin-2 impact in a history: no bin-2 mode
    const EquivalentShaking e = equivalent_shaking(gamma, e_dis, c.seismic.frequency, r.schedule.gravity);
    md << "| " << name << " | " << f(gamma) << " | " << f(e.amplitude) << " | " << f(e.amplitude / 0.25) << " | "
       << f(dt_years(gamma, e_dis)) << " | " << f(dt_years(gamma, e_lit)) << " |\n";
  }
  md << "\n## tab:enrec (the same history at X1, X2, X3)\n\n"
     << "| | X1 | X2 | X3 |\n|---|---|---|---|\n";
  for (int b = 0; b < 2; ++b) {
    md << "| bin " << b + 1 << ", sum of int eps_s dt (J s/kg) |";
    for (const auto& pr : patches) md << " " << f(pr.t.energy_literal[b]) << " |";
    md << "\n";
  }
  for (int b = 0; b < 2; ++b) {
    md << "| bin " << b + 1 << ", dissipated (J/kg) |";
    for (const auto& pr : patches) md << " " << f(pr.t.energy_dissipated[b]) << " |";
    md << "\n";
  }
  md << "| d_I (m) |";
  for (const auto& pr : patches) md << " " << f(pr.d_i) << " |";
  md << "\n\n";
  if (cmp)
    md << "## Loading models on the same history\n\n" << r.loading_model << " vs " << cmp->model
       << ": per-impact Gamma ratio (" << cmp->model << " / " << r.loading_model << ") median " << f(cmp->ratio_median)
       << ", min " << f(cmp->ratio_min) << ", max " << f(cmp->ratio_max) << "; energy per bin " << f(cmp->energy[0])
       << ", " << f(cmp->energy[1]) << " vs " << f(c.reading == EnergyReading::Literal ? t.energy_literal[0] : t.energy_dissipated[0])
       << ", " << f(c.reading == EnergyReading::Literal ? t.energy_literal[1] : t.energy_dissipated[1]) << ".\n\n";
  {  // fig:ehistory in numbers: the closest and the farthest impact of the first 1000 years
    const ImpactPointRatio* near = nullptr;
    const ImpactPointRatio* far = nullptr;
    for (const auto& q : ratios.rows) {
      if (!near || q.distance < near->distance) near = &q;
      if (!far || q.distance > far->distance) far = &q;
    }
    md << "## Energy at X relative to the impact point (fig:ehistory)\n\n";
    if (!near) {
      md << "No impact in the first 1000 years.\n\n";
    } else if (!std::isfinite(near->eps_0)) {
      md << "The source width is 0: eps_p at the impact point is infinite and the ratio undefined (set "
            "Source/Source width > 0).\n\n";
    } else {
      md << "eps_p at X over eps_p at the impact point (" << ratios.reference << ", sigma = " << f(c.source_width)
         << " m), " << ratios.rows.size() << " impacts of the first 1000 years: closest " << f(near->distance)
         << " m: " << f(100.0 * near->ratio) << " %; farthest " << f(far->distance) << " m: " << f(100.0 * far->ratio)
         << " % (paper: 94.87 % at 28 m, 50.55 % at 313 m; docs/paper-reproduction.md).  `ehistory.csv`.\n\n";
    }
  }
  md << "## Schedule\n\n" << r.schedule.kind << " with Gamma_eq = " << f(r.gamma_eq) << " (" << to_string(c.gamma_eq)
     << "), " << r.schedule.events.size() << " events, energy " << f(r.schedule.total_energy()) << " "
     << r.schedule.attributes.at("energy_units") << ", duration model " << to_string(c.load.duration) << ".\n\n"
     << "Files: `impacts.csv`, `ehistory.csv`, `schedule.h5`, `schedule.csv`, `limits_vs_size.csv`, `figures.gp`"
     << [&] {
          std::string list;
          if (png)
            for (const auto& fig : figures) list += ", `" + fig + "`";
          return list;
        }()
     << ", `parameters.prm`.\n";
  write_file_atomically(dir.path("summary.md"), md.str());
  std::ostringstream prm;
  write_parameters(p, prm);
  write_file_atomically(dir.path("parameters.prm"), prm.str());
  dir.commit();
}

int run_history_cmd(const std::vector<std::string>& args) {
  Options o("history",
            "history [--parameters FILE] [--patch X2|x,y,z] [--loading cuboid|table:FILE] [--d-min m]\n"
            "                   [--d-cut m] [--d-max m] [--lifetime yr] [--histories n] [--gamma3-histories n] [--seed s]\n"
            "                   [--schedule ee|see|li|all] [--gamma-eq gamma1|gamma2|gamma3|gamma3-bin2]\n"
            "                   [--gravity constant|constant:VALUE|local|local:no-spin]\n"
            "                   [--duration eq-3.16|transient|lift-off|fixed] [--impacts-csv FILE]\n"
            "                   [--out FILE.h5] [--threads n] [--compare MODEL] [--report DIR] [--json]",
            "The collision history at a patch X (docs/history.md): impactor limits and populations\n"
            "(eqs. 3.14, 3.15), an ensemble of seeded stochastic histories (Poisson counts, sizes within\n"
            "each bin, sites uniform by area on the ellipsoid, uniform times), the shaking each impact\n"
            "delivers to X through the loading model, Gamma_eq (meanimpact) and the EE/SEE/LI shaking\n"
            "schedule for the bin stage.  Without a parameter file the paper's Itokawa case applies\n"
            "(subsection History of rubblequake --print-parameters).  SI units; the lifetime is in years\n"
            "(converted to s).  Points are in the body frame (centred, principal axes).");
  o.value("parameters", "FILE", "parameter file (.prm)")
      .value("patch", "P", "X1 | X2 | X3 | x,y,z on the surface, m (default: History/Patch)")
      .value("loading", "MODEL", "cuboid | cuboid:bounding-box | cuboid:equal-volume | table:FILE | fem-table:ellipsoid[:H] | fem-table:MESH (cached in runs/cache)")
      .value("d-min", "m", "D_min (sets the limits as given)")
      .value("d-cut", "m", "D_c between bin 1 and bin 2")
      .value("d-max", "m", "D_max")
      .value("lifetime", "yr", "lifetime, YEARS (converted to s)")
      .value("gamma3-histories", "n", "histories Gamma_3 averages over (0 = --histories; History/Gamma_3 histories)")
      .value("histories", "n", "histories in the ensemble (>= 1)")
      .value("seed", "s", "seed of the ensemble (>= 0)")
      .value("schedule", "KIND", "ee | see | li | all")
      .value("gamma-eq", "CHOICE", "gamma1 | gamma2 | gamma3 | gamma3-bin2")
      .value("duration", "MODEL", "eq-3.16 | transient | lift-off | fixed")
      .value("gravity", "G", "g at the patch for Gamma, A and D_min: constant (Body/Surface gravity) | constant:VALUE "
                             "(m/s^2) | local (|g_eff| of the body's ellipsoid there) | local:no-spin (|g|); default: "
                             "subsection Gravity")
      .value("impacts-csv", "FILE", "one row per impact of history 0 (header names columns and units)")
      .value("out", "FILE.h5", "the shaking schedule (HDF5; FILE.csv beside it holds the same events)")
      .value("threads", "n", "threads for the ensemble (output independent of it)")
      .value("compare", "MODEL", "a second loading model on the same history (Gamma ratio, totals)")
      .value("report", "DIR", "run directory: summary.md (tab-2, meanimpact, tab:enrec), figures, CSV, HDF5")
      .flag("json", "print one JSON object on stdout");
  if (!o.parse(args, std::cout)) return 0;

  RunParameters p = read_parameters(o.given("parameters") ? o.str("parameters") : "");
  if (o.given("gravity")) apply_gravity_option(p, o.str("gravity"));
  HistoryConfig c = history_config(p);
  auto integer = [&](const std::string& name, long lo) {
    const double v = o.number(name);
    if (!(v >= lo) || v != std::floor(v) || v > 1e9)
      throw InputError("--" + name, "got " + o.str(name), "an integer >= " + std::to_string(lo));
    return static_cast<long>(v);
  };
  if (o.given("patch")) c.patch = o.str("patch");
  if (o.given("loading")) c.loading = o.str("loading");
  if (c.loading == "cuboid") c.loading = "cuboid:" + diffusion::to_string(p.cuboid_choice);
  if (o.given("d-min") || o.given("d-cut") || o.given("d-max")) c.limits = LimitsChoice::Given;
  if (o.given("d-min")) c.bins.d_min = o.number("d-min");
  if (o.given("d-cut")) c.bins.d_cut = o.number("d-cut");
  if (o.given("d-max")) c.bins.d_max = o.number("d-max");
  try {
    if (c.limits == LimitsChoice::Given) c.bins.validate();
  } catch (const InputError& e) {
    throw InputError("--" + e.parameter(), e.problem(), e.allowed());
  }
  if (o.given("lifetime")) {
    const double yr = o.number("lifetime");
    physical::require("--lifetime (History/Lifetime)", yr, physical::lifetime_years);
    c.lifetime = yr * constants::seconds_per_year;
  }
  if (o.given("histories")) c.histories = static_cast<int>(integer("histories", 1));
  if (o.given("gamma3-histories")) c.gamma3_histories = static_cast<int>(integer("gamma3-histories", 0));
  if (o.given("seed")) c.seed = static_cast<std::uint64_t>(integer("seed", 0));
  if (o.given("threads")) c.threads = static_cast<int>(integer("threads", 1));
  if (o.given("schedule")) c.schedule = parse_schedule_kind(o.str("schedule"));
  if (o.given("gamma-eq")) c.gamma_eq = parse_gamma_eq(o.str("gamma-eq"));
  if (o.given("duration")) c.load.duration = parse_duration_model(o.str("duration"));
  // the patch is checked now so that the message names the option
  try {
    parse_surface_point("--patch", c.patch, Ellipsoid::from_full_axes(c.body.axes));
  } catch (const InputError&) {
    if (o.given("patch")) throw;
    throw InputError("History/Patch", "'" + c.patch + "' is not on the body's surface", "X1 | X2 | X3 | x,y,z on it");
  }
  if (o.given("out") && !(ends_with(o.str("out"), ".h5") || ends_with(o.str("out"), ".hdf5")))
    throw InputError("--out", "'" + o.str("out") + "' is not an HDF5 file name", "FILE.h5");
  if (o.given("out")) require_writable("--out", o.str("out"));
  if (o.given("impacts-csv")) require_writable("--impacts-csv", o.str("impacts-csv"));
  if (o.given("report")) {
    const fs::path parent = fs::absolute(o.str("report")).parent_path();
    if (!fs::is_directory(parent)) throw InputError("--report", "no directory '" + parent.string() + "'", "an existing parent directory");
  }

  Progress bar("histories", c.histories);
  const HistoryResult r = run_history(c, c.histories > 1 ? ProgressFn([&](long d, long) { bar.update(d); }) : ProgressFn{});
  if (c.histories > 1) bar.finish();
  if (r.no_impacts && (o.given("out") || o.given("impacts-csv") || o.given("report")))
    throw RunError("no impactor sizes between D_min = " + f(r.bins.d_min) + " m and D_max = " + f(r.bins.d_max) +
                   " m: nothing to write");
  Comparison cmp;
  const bool with_cmp = o.given("compare") && !r.no_impacts;
  if (with_cmp) cmp = compare(c, r, o.str("compare"));

  // outputs: everything computed first, then written (each file atomically)
  if (o.given("impacts-csv")) write_file_atomically(o.str("impacts-csv"), impacts_csv(r.impacts, r.loads));
  if (o.given("out")) {
    const std::string h5 = o.str("out");
    const std::string csv = h5.substr(0, h5.find_last_of('.')) + ".csv";
    write_schedule_hdf5(r.schedule, h5);
    write_schedule_csv(r.schedule, csv);
  }
  if (o.given("report")) write_report(c, r, p, o.str("report"), with_cmp ? &cmp : nullptr);

  const HistoryTotals t = r.no_impacts ? HistoryTotals{} : r.ensemble[0].totals;
  const bool lit = c.reading == EnergyReading::Literal;
  if (o.is_set("json")) {
    nlohmann::ordered_json j;
    j["expected_impacts"] = r.populations.expected;
    j["sampled_impacts"] = t.impacts;
    j["d_min"] = r.bins.d_min;
    j["d_cut"] = r.bins.d_cut;
    j["d_max"] = r.bins.d_max;
    j["gamma_eq"]["gamma1"] = r.gamma1;
    j["gamma_eq"]["gamma2"] = r.gamma2;
    j["gamma_eq"]["gamma3"] = r.gamma3;
    j["gamma_eq"]["gamma3_bin2"] = r.gamma3_bin2;
    j["gamma_eq"]["used"] = to_string(c.gamma_eq);
    j["gamma_eq"]["value"] = r.gamma_eq;
    j["energy_received"] = lit ? t.energy_literal : t.energy_dissipated;
    j["energy_units"] = lit ? "J s/kg" : "J/kg";
    j["energy_reading"] = to_string(c.reading);
    j["energy_literal"] = t.energy_literal;
    j["energy_dissipated"] = t.energy_dissipated;
    j["d_I"] = t.d_i;
    if (!r.no_impacts) {
      const Ellipsoid e = Ellipsoid::from_full_axes(c.body.axes);
      for (const char* x : {"X1", "X2", "X3"})
        j["d_I_patches"][x] = weighted_distance(r.impacts, parse_surface_point(x, x, e));
    }
    j["objects"] = r.populations.objects;
    j["limits_computed"]["d_min"] = r.limits.d_min;
    j["limits_computed"]["d_cut"] = r.limits.d_cut;
    j["limits_computed"]["d_max"] = r.limits.d_max;
    j["limits_computed"]["qstar_J_per_kg"] = r.limits.qstar;
    j["limits_computed"]["farthest_distance"] = r.limits.farthest_distance;
    j["limits"] = to_string(c.limits);
    j["gravity"] = p.gravity.name();
    j["gravity_at_patch"] = r.limits.gravity;
    j["normalisation_factor"] = r.normalisation_factor;
    j["loading"] = r.loading_model;
    j["patch"] = r.patch;
    j["histories"] = c.histories;
    j["seed"] = c.seed;
    j["duration_model"] = to_string(c.load.duration);
    j["schedule"] = to_string(c.schedule);
    j["schedule_events"] = r.schedule.events.size();
    j["schedule_energy"] = r.no_impacts ? 0.0 : r.schedule.total_energy();
    if (with_cmp) {
      j["comparison"]["model"] = cmp.model;
      j["comparison"]["gamma_ratio_median"] = cmp.ratio_median;
      j["comparison"]["gamma_ratio_min"] = cmp.ratio_min;
      j["comparison"]["gamma_ratio_max"] = cmp.ratio_max;
      j["comparison"]["energy_received"] = cmp.energy;
    }
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "history at " << c.patch << " (" << r.loading_model << "), N = " << f(r.normalisation_factor) << "\n"
              << "  bins (m): [" << f(r.bins.d_min) << ", " << f(r.bins.d_cut) << ") [" << f(r.bins.d_cut) << ", "
              << f(r.bins.d_max) << "]   computed limits: D_min " << f(r.limits.d_min) << ", D_c " << f(r.limits.d_cut)
              << ", D_max " << f(r.limits.d_max) << "\n"
              << "  expected impacts " << f(r.populations.expected[0]) << ", " << f(r.populations.expected[1])
              << "; sampled " << t.impacts[0] << ", " << t.impacts[1] << "\n";
    if (!r.no_impacts)
      std::cout << "  Gamma_1 " << f(r.gamma1) << ", Gamma_2 " << f(r.gamma2) << ", Gamma_3 " << f(r.gamma3)
                << " (bin-2 mode " << f(r.gamma3_bin2) << ")"
                << "; energy received " << f(lit ? t.energy_literal[0] : t.energy_dissipated[0]) << ", "
                << f(lit ? t.energy_literal[1] : t.energy_dissipated[1]) << (lit ? " J s/kg" : " J/kg") << "; d_I "
                << f(t.d_i) << " m\n  schedule " << r.schedule.kind << ": " << r.schedule.events.size() << " events\n";
  }
  return 0;
}

}  // namespace

RQ_REGISTER_SUBCOMMAND("history", "collision history at a patch: limits, populations, histories, shaking schedule",
                       run_history_cmd);

}  // namespace rubblequake::app
