#pragma once
// fig:difficA: the z-COM of the M boulders (normalised by the bed depth) against shaking time for
// several bin runs in one figure, and the spread between the runs (mean and standard deviation of
// the final z-COM and of the final M and L upper-layer counts) as CSV.  Used by
// `rubblequake shake --compare` and for the members of an ensemble; docs/dem.md describes the
// files.  No LAMMPS here: a run is given by its series, or read from a finished shake directory.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace rubblequake::output {

/// One bin run: its label in the figure and the CSV, the time series of z-COM(M)/depth, and the
/// final upper-layer counts with the totals.
struct ZcomRun {
  std::string label;
  std::vector<double> time;    ///< shaking time, s
  std::vector<double> zcom_m;  ///< (z-COM of M - bed bottom) / bed depth at each time
  int m_upper = 0, l_upper = 0;  ///< M and L boulders in the upper layer at the end
  int m_total = 0, l_total = 0;  ///< M and L boulders in the bed
};

/// Mean and standard deviation across runs (sample standard deviation, n - 1 in the
/// denominator; 0 for a single run) of the final z-COM(M)/depth and of the final counts.
struct ZcomSpread {
  std::size_t runs = 0;
  double zcom_final_mean = 0, zcom_final_sd = 0;
  double m_upper_mean = 0, m_upper_sd = 0;
  double l_upper_mean = 0, l_upper_sd = 0;
};

/// The spread of `runs`.  InputError if runs is empty or a run has no sample.
ZcomSpread zcom_spread(const std::vector<ZcomRun>& runs);

/// Writes into the existing directory out_dir (each file atomically):
///  - zcom_runs.csv:   label index, run label, time_s, zcom_medium_normalized (all runs, long format);
///  - zcom_spread.csv: one row per run (label, final z-COM, M/L upper, M/L total), then the rows
///                     "mean" and "sd" (ZcomSpread);
///  - fig_zcom_compare.png (and its gnuplot script fig_zcom_compare.gp): one line per run, drawn
///    only for runs with at least 2 samples; no figure when no run has 2 (a line in the returned
///    note says so).  A failed gnuplot leaves no PNG.
/// Returns a one-line note on the figure ("drawn", or why not).
/// InputError if runs is empty, a run's time and zcom_m differ in length or are empty.
std::string write_zcom_comparison(const std::filesystem::path& out_dir, const std::vector<ZcomRun>& runs);

/// Reads a finished `rubblequake shake` output directory: metrics.csv (time_s,
/// zcom_medium_normalized, medium_upper, large_upper) and result.json (boulders_total).  The
/// label defaults to the directory's name.  InputError(parameter, ...) if the directory, a file
/// or a column is missing or unreadable.
ZcomRun read_zcom_run(const std::filesystem::path& shake_dir, const std::string& label = "",
                      const std::string& parameter = "--compare");

}  // namespace rubblequake::output
