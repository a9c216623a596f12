// fig:difficA across runs: the z-COM(M)/depth series of several bin runs in one figure, and the
// spread of the final metrics between them (zcom_compare.h).
#include "rubblequake/output/zcom_compare.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "rubblequake/core/errors.h"
#include "rubblequake/output/output.h"

namespace fs = std::filesystem;

namespace rubblequake::output {

namespace {
std::string g12(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

// Labels go into a CSV cell and a gnuplot title: no separators, quotes or line breaks.
std::string clean_label(const std::string& l) {
  std::string s = l;
  for (char& c : s)
    if (c == ',' || c == '"' || c == '\'' || c == '\n' || c == '\r' || c == '\\') c = '_';
  return s;
}

void mean_sd(const std::vector<double>& v, double& mean, double& sd) {
  mean = 0.0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  sd = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
}

void check_runs(const std::vector<ZcomRun>& runs) {
  if (runs.empty()) throw InputError("runs", "none given", "at least one run to compare");
  for (const auto& r : runs) {
    if (r.time.empty()) throw InputError("run '" + r.label + "'", "has no sample", "a z-COM series of at least one sample");
    if (r.time.size() != r.zcom_m.size())
      throw InputError("run '" + r.label + "'",
                       std::to_string(r.time.size()) + " times but " + std::to_string(r.zcom_m.size()) + " z-COM values",
                       "series of equal length");
  }
}
}  // namespace

ZcomSpread zcom_spread(const std::vector<ZcomRun>& runs) {
  check_runs(runs);
  std::vector<double> z, m, l;
  for (const auto& r : runs) {
    z.push_back(r.zcom_m.back());
    m.push_back(r.m_upper);
    l.push_back(r.l_upper);
  }
  ZcomSpread s;
  s.runs = runs.size();
  mean_sd(z, s.zcom_final_mean, s.zcom_final_sd);
  mean_sd(m, s.m_upper_mean, s.m_upper_sd);
  mean_sd(l, s.l_upper_mean, s.l_upper_sd);
  return s;
}

std::string write_zcom_comparison(const fs::path& out_dir, const std::vector<ZcomRun>& runs) {
  check_runs(runs);
  if (!fs::is_directory(out_dir))
    throw InputError("output directory", "'" + out_dir.string() + "' is not a directory", "an existing directory");
  const ZcomSpread s = zcom_spread(runs);

  // All series in long format (one row per sample), the figure's data.
  {
    std::ostringstream o;
    o << "# rubblequake: z-COM of M / bed depth against shaking time, " << runs.size() << " runs (docs/dem.md)\n"
      << "run,label,time_s,zcom_medium_normalized\n";
    for (std::size_t i = 0; i < runs.size(); ++i)
      for (std::size_t k = 0; k < runs[i].time.size(); ++k)
        o << i << "," << clean_label(runs[i].label) << "," << g12(runs[i].time[k]) << "," << g12(runs[i].zcom_m[k]) << "\n";
    write_file_atomically((out_dir / "zcom_runs.csv").string(), o.str());
  }
  // The spread: one row per run, then the mean and the sample standard deviation.
  {
    std::vector<double> mt, lt;
    for (const auto& r : runs) {
      mt.push_back(r.m_total);
      lt.push_back(r.l_total);
    }
    double mt_mean, mt_sd, lt_mean, lt_sd;
    mean_sd(mt, mt_mean, mt_sd);
    mean_sd(lt, lt_mean, lt_sd);
    std::ostringstream o;
    o << "# rubblequake: final z-COM(M)/depth and upper-layer counts of " << runs.size()
      << " runs; mean and sample standard deviation (n - 1) across them\n"
      << "label,zcom_medium_final,medium_upper,large_upper,medium_total,large_total\n";
    for (const auto& r : runs)
      o << clean_label(r.label) << "," << g12(r.zcom_m.back()) << "," << r.m_upper << "," << r.l_upper << "," << r.m_total
        << "," << r.l_total << "\n";
    o << "mean," << g12(s.zcom_final_mean) << "," << g12(s.m_upper_mean) << "," << g12(s.l_upper_mean) << "," << g12(mt_mean)
      << "," << g12(lt_mean) << "\n";
    o << "sd," << g12(s.zcom_final_sd) << "," << g12(s.m_upper_sd) << "," << g12(s.l_upper_sd) << "," << g12(mt_sd) << ","
      << g12(lt_sd) << "\n";
    write_file_atomically((out_dir / "zcom_spread.csv").string(), o.str());
  }
  // The figure: one line per run with at least two samples (a time series of one point is not
  // drawn).
  std::vector<std::size_t> drawn;
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (runs[i].time.size() >= 2) drawn.push_back(i);
  if (drawn.empty()) return "no figure: every run has fewer than 2 samples of z-COM(M)";
  {
    std::ostringstream g;
    char stats[160];
    std::snprintf(stats, sizeof stats, "final z-COM of %zu runs: mean %.4g, sd %.2g", runs.size(), s.zcom_final_mean,
                  s.zcom_final_sd);
    // Two title lines: with ten members' keys outside on the right, one line was cut on the left.
    g << "set terminal pngcairo noenhanced size 900,540\nset output 'fig_zcom_compare.png'\nset datafile separator ','\n"
      << "set title \"z-COM of M against shaking time\\n(" << stats << ")\"\n"
      << "set xlabel 'shaking time (s)'\nset ylabel 'z-COM of M / bed depth'\nset key outside right\nplot ";
    for (std::size_t k = 0; k < drawn.size(); ++k) {
      const std::size_t i = drawn[k];
      g << (k ? ", \\\n     " : "") << "'zcom_runs.csv' using ($1==" << i << "?$3:1/0):4 with lines lw 2 title '"
        << clean_label(runs[i].label) << "'";
    }
    g << "\n";
    write_file_atomically((out_dir / "fig_zcom_compare.gp").string(), g.str());
  }
  const bool ok = run_gnuplot((out_dir / "fig_zcom_compare.gp").string());
  std::string note = ok ? "fig_zcom_compare.png: " + std::to_string(drawn.size()) + (drawn.size() == 1 ? " run drawn" : " runs drawn")
                        : "no figure: gnuplot failed or is missing (fig_zcom_compare.gp is kept)";
  if (ok && drawn.size() < runs.size())
    note += " (" + std::to_string(runs.size() - drawn.size()) + " with fewer than 2 samples left out)";
  return note;
}

ZcomRun read_zcom_run(const fs::path& shake_dir, const std::string& label, const std::string& parameter) {
  const std::string allowed = "a finished 'rubblequake shake' output directory (metrics.csv, result.json)";
  if (!fs::is_directory(shake_dir))
    throw InputError(parameter, "'" + shake_dir.string() + "' is not a directory", allowed);
  ZcomRun r;
  r.label = label.empty() ? fs::absolute(shake_dir).lexically_normal().filename().string() : label;
  if (r.label.empty()) r.label = fs::absolute(shake_dir).lexically_normal().parent_path().filename().string();
  const fs::path csv = shake_dir / "metrics.csv", res = shake_dir / "result.json";
  std::ifstream in(csv);
  if (!in) throw InputError(parameter, "'" + csv.string() + "' is missing", allowed);
  std::string line;
  std::vector<std::string> header;
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string cell;
    while (std::getline(ss, cell, ',')) out.push_back(cell);
    return out;
  };
  int ct = -1, cz = -1, cm = -1, cl = -1;
  long row = 0;
  std::vector<std::string> last;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (header.empty()) {
      header = split(line);
      for (int i = 0; i < static_cast<int>(header.size()); ++i) {
        if (header[i] == "time_s") ct = i;
        if (header[i] == "zcom_medium_normalized") cz = i;
        if (header[i] == "medium_upper") cm = i;
        if (header[i] == "large_upper") cl = i;
      }
      if (ct < 0 || cz < 0 || cm < 0 || cl < 0)
        throw InputError(parameter, "'" + csv.string() + "' lacks a column (time_s, zcom_medium_normalized, medium_upper, large_upper)",
                         allowed);
      continue;
    }
    ++row;
    const auto cells = split(line);
    const int need = std::max(std::max(ct, cz), std::max(cm, cl));
    try {
      if (static_cast<int>(cells.size()) <= need) throw std::invalid_argument("short row");
      r.time.push_back(std::stod(cells[ct]));
      r.zcom_m.push_back(std::stod(cells[cz]));
    } catch (const std::exception&) {
      throw InputError(parameter, "'" + csv.string() + "' row " + std::to_string(row) + " is not a row of numbers", allowed);
    }
    last = cells;
  }
  if (r.time.empty()) throw InputError(parameter, "'" + csv.string() + "' holds no sample", allowed);
  try {
    r.m_upper = std::stoi(last[cm]);
    r.l_upper = std::stoi(last[cl]);
  } catch (const std::exception&) {
    throw InputError(parameter, "'" + csv.string() + "': the last row's upper-layer counts are not integers", allowed);
  }
  std::ifstream jin(res);
  if (!jin) throw InputError(parameter, "'" + res.string() + "' is missing", allowed);
  try {
    const nlohmann::json j = nlohmann::json::parse(jin);
    r.m_total = j.at("boulders_total").at("M").get<int>();
    r.l_total = j.at("boulders_total").at("L").get<int>();
  } catch (const std::exception& e) {
    throw InputError(parameter, "'" + res.string() + "' is not a shake result (" + e.what() + ")", allowed);
  }
  return r;
}

}  // namespace rubblequake::output
