#pragma once
// The columns of the metrics time series: one table, from which metrics.csv (header and rows),
// the /series datasets of metrics.h5 and the column numbers of the figure scripts that plot
// metrics.csv all come.  A script asks for a column by its name; a name not in the table throws.
#include <string>
#include <vector>

#include "rubblequake/dem/bin.h"

namespace rubblequake::dem {

/// One column of metrics.csv (and, where hdf5_name is set, one dataset under /series in metrics.h5).
struct SeriesColumn {
  const char* name;                  ///< the field of metrics.csv's header line
  const char* hdf5_name;             ///< the dataset /series/<hdf5_name>; nullptr: not in metrics.h5
  const char* unit;                  ///< "s", "m", "J" or "1"
  const char* what;                  ///< what it is (the dataset's description in metrics.h5)
  double (*value)(const Metrics&);   ///< the sample's value
  bool count;                        ///< a whole number (written as an integer in the CSV)
};

/// The columns of metrics.csv, in order.
const std::vector<SeriesColumn>& series_columns();

/// The 1-based number of the column `name` in metrics.csv (gnuplot's `using N`).
/// std::invalid_argument when no column has that name.
int series_column(const std::string& name);

/// metrics.csv's header line (the column names joined by ',', no newline).
std::string series_header();

/// One column of taps.csv: one row per tap (played event, the bed measured after it at rest).
struct TapColumn {
  const char* name;               ///< the field of taps.csv's header line
  const char* unit;
  double (*value)(const Tap&);
  bool count;                     ///< a whole number (written as an integer)
};

/// The columns of taps.csv, in order: tap (1-based), event, gamma, time_s, run_time_s (the
/// run's simulated time at the measurement), at_rest (1/0), settle_limit_s, up_speed_m_per_s,
/// zcom_medium_normalized, depth_m, medium_upper, large_upper, escaped_S, escaped_M, escaped_L,
/// aloft, landed (1/0: taken Landed hold s after the bed landed), fast_forwarded (fines moved along
/// their free flights to the bed before the tap: Fast-forward flights), quenched (1/0: a held tap brought
/// to rest before it was measured: Quench held taps).  The tap's number is its row's; the value function of "tap" returns 0.
const std::vector<TapColumn>& tap_columns();
/// The 1-based number of the column `name` in taps.csv; std::invalid_argument when none.
int tap_column(const std::string& name);

/// taps.csv: the at-rest outcome after each played event (ShakeResult::taps), written
/// atomically; a header and no rows when no event was played.
void write_taps_csv(const ShakeResult& r, const std::string& path);

}  // namespace rubblequake::dem
