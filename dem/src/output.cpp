// Time series of the segregation metrics: CSV and HDF5.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/hdf5_file.h"
#include "rubblequake/dem/bin.h"
#include "rubblequake/dem/series_columns.h"

namespace rubblequake::dem {

namespace {
std::string g17(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

// The one list of the series' columns (docs/dem.md, docs/schedule-format.md "metrics.h5").
const std::vector<SeriesColumn> kSeriesColumns = {
    {"time_s", "time", "s", "schedule time shaken", [](const Metrics& m) { return m.time; }, false},
    {"run_time_s", "run_time", "s", "simulated time incl. settling", [](const Metrics& m) { return m.run_time; }, false},
    {"surface_m", "surface", "m", "measured bed surface above the wall", [](const Metrics& m) { return m.surface; }, false},
    {"depth_m", "depth", "m", "measured bed depth (surface - bottom)", [](const Metrics& m) { return m.depth; }, false},
    {"medium_upper", "medium_upper", "1", "M boulders in the upper layer",
     [](const Metrics& m) { return static_cast<double>(m.medium_upper); }, true},
    {"large_upper", "large_upper", "1", "L boulders in the upper layer",
     [](const Metrics& m) { return static_cast<double>(m.large_upper); }, true},
    {"zcom_medium_normalized", "zcom_medium_normalized", "1", "z-COM of M / bed depth",
     [](const Metrics& m) { return m.zcom_medium; }, false},
    {"zcom_large_normalized", "zcom_large_normalized", "1", "z-COM of L / bed depth",
     [](const Metrics& m) { return m.zcom_large; }, false},
    {"kinetic_energy_J", "kinetic_energy", "J", "kinetic energy incl. rotation", [](const Metrics& m) { return m.kinetic; }, false},
    {"zmax_m", nullptr, "m", "highest grain top", [](const Metrics& m) { return m.zmax; }, false},
    {"energy_fraction", "energy_fraction", "1", "fraction of the schedule energy delivered",
     [](const Metrics& m) { return m.energy_fraction; }, false},
};

// taps.csv (docs/dem.md § 5).
const std::vector<TapColumn> kTapColumns = {
    {"tap", "1", [](const Tap&) { return 0.0; }, true},
    {"event", "1", [](const Tap& t) { return static_cast<double>(t.event); }, true},
    {"gamma", "1", [](const Tap& t) { return t.gamma; }, false},
    {"time_s", "s", [](const Tap& t) { return t.time; }, false},
    {"run_time_s", "s", [](const Tap& t) { return t.metrics.run_time; }, false},
    {"at_rest", "1", [](const Tap& t) { return t.at_rest ? 1.0 : 0.0; }, true},
    {"settle_limit_s", "s", [](const Tap& t) { return t.settle_limit; }, false},
    {"up_speed_m_per_s", "m/s", [](const Tap& t) { return t.up_speed; }, false},
    {"zcom_medium_normalized", "1", [](const Tap& t) { return t.metrics.zcom_medium; }, false},
    {"depth_m", "m", [](const Tap& t) { return t.metrics.depth; }, false},
    {"medium_upper", "1", [](const Tap& t) { return static_cast<double>(t.metrics.medium_upper); }, true},
    {"large_upper", "1", [](const Tap& t) { return static_cast<double>(t.metrics.large_upper); }, true},
    {"escaped_S", "1", [](const Tap& t) { return static_cast<double>(t.escaped[0]); }, true},
    {"escaped_M", "1", [](const Tap& t) { return static_cast<double>(t.escaped[1]); }, true},
    {"escaped_L", "1", [](const Tap& t) { return static_cast<double>(t.escaped[2]); }, true},
    {"aloft", "1", [](const Tap& t) { return static_cast<double>(t.aloft); }, true},
    {"landed", "1", [](const Tap& t) { return t.landed ? 1.0 : 0.0; }, true},
    {"fast_forwarded", "1", [](const Tap& t) { return static_cast<double>(t.fast_forwarded); }, true},
    {"quenched", "1", [](const Tap& t) { return t.quenched ? 1.0 : 0.0; }, true},
    {"quench_settle_s", "s", [](const Tap& t) { return t.quench_settle; }, false},
    {"quench_settled", "1", [](const Tap& t) { return t.quench_settled ? 1.0 : 0.0; }, true},
};
}  // namespace

const std::vector<SeriesColumn>& series_columns() { return kSeriesColumns; }

const std::vector<TapColumn>& tap_columns() { return kTapColumns; }

int tap_column(const std::string& name) {
  for (std::size_t i = 0; i < kTapColumns.size(); ++i)
    if (name == kTapColumns[i].name) return static_cast<int>(i) + 1;
  throw std::invalid_argument("taps.csv has no column '" + name + "'");
}

void write_taps_csv(const ShakeResult& r, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << "# rubblequake: the bed measured after each played event (tap), at rest unless at_rest = 0 (landed = 1: Landed hold s after landing; quenched = 1: then brought to rest; docs/dem.md)\n";
    const char* sep = "";
    for (const auto& c : kTapColumns) {
      out << sep << c.name;
      sep = ",";
    }
    out << "\n";
    long k = 0;
    for (const Tap& t : r.taps) {
      ++k;
      sep = "";
      for (const auto& c : kTapColumns) {
        out << sep;
        if (std::string(c.name) == "tap")
          out << k;
        else if (c.count)
          out << static_cast<long>(c.value(t));
        else
          out << g17(c.value(t));
        sep = ",";
      }
      out << "\n";
    }
    if (!out) throw RunError("cannot write '" + tmp + "'");
  }
  std::filesystem::rename(tmp, path);
}

int series_column(const std::string& name) {
  for (std::size_t i = 0; i < kSeriesColumns.size(); ++i)
    if (name == kSeriesColumns[i].name) return static_cast<int>(i) + 1;
  throw std::invalid_argument("metrics.csv has no column '" + name + "' (columns: " + series_header() + ")");
}

std::string series_header() {
  std::string h;
  for (const auto& c : kSeriesColumns) h += (h.empty() ? "" : ",") + std::string(c.name);
  return h;
}

void write_series_csv(const ShakeResult& r, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << "# rubblequake shake: segregation metrics (docs/dem.md)\n" << series_header() << "\n";
    for (const auto& m : r.series) {
      const char* sep = "";
      for (const auto& c : kSeriesColumns) {
        const double v = c.value(m);
        out << sep;
        if (c.count)
          out << static_cast<long>(v);
        else
          out << g17(v);
        sep = ",";
      }
      out << "\n";
    }
    if (!out) throw RunError("cannot write '" + tmp + "'");
  }
  std::filesystem::rename(tmp, path);
}

void write_series_hdf5(const ShakeResult& r, const BedDescription& bed, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    Hdf5File f(tmp);
    f.group("/series");
    for (const auto& c : kSeriesColumns) {
      if (!c.hdf5_name) continue;
      std::vector<double> v;
      v.reserve(r.series.size());
      for (const auto& m : r.series) v.push_back(c.value(m));
      f.dataset(std::string("/series/") + c.hdf5_name, v, c.unit, c.what);
    }
    // The run's single numbers: scalar datasets with a units attribute, plain names
    // (docs/schedule-format.md, "metrics.h5").
    f.attribute("/", "stop_reason", r.stop_reason);
    f.scalar("/energy_fraction_delivered", r.energy_fraction, "1", "fraction of the schedule's energy delivered");
    f.scalar("/energy_total", r.energy_total, "J/kg", "specific energy of the whole schedule");
    f.scalar("/timestep", r.timestep, "s", "DEM time step");
    f.scalar("/steps", static_cast<double>(r.steps), "1", "DEM steps of the shaking");
    f.scalar("/bed_depth", bed.surface, "m", "depth of the prepared bed (measured surface above the wall)");
    f.scalar("/bed_packing_core", bed.packing_core, "1", "solid fraction of the bed's core");
    f.scalar("/wall_work", r.wall_work, "J", "work done by the wall on the grains");
    f.scalar("/kinetic_change", r.kinetic_change, "J", "change of the grains' kinetic energy");
    f.scalar("/potential_change", r.potential_change, "J", "change of the grains' potential energy");
    f.scalar("/elastic_change", r.elastic_change, "J", "change of the contacts' elastic energy");
    f.scalar("/dissipated", r.dissipated(), "J", "energy dissipated in contacts (the ledger's remainder)");
    f.scalar("/tangential_energy_bound", r.tangential_bound, "J", "bound on the tangential springs' energy");
    f.close();
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace rubblequake::dem
