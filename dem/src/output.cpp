// Time series of the segregation metrics: CSV and HDF5.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/hdf5_file.h"
#include "rubblequake/dem/bin.h"

namespace rubblequake::dem {

namespace {
std::string g17(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}
}  // namespace

void write_series_csv(const ShakeResult& r, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << "# rubblequake shake: segregation metrics (docs/dem.md)\n"
        << "time_s,run_time_s,surface_m,depth_m,medium_upper,large_upper,zcom_medium_normalized,zcom_large_normalized,"
           "kinetic_energy_J,zmax_m,energy_fraction\n";
    for (const auto& m : r.series)
      out << g17(m.time) << "," << g17(m.run_time) << "," << g17(m.surface) << "," << g17(m.depth) << "," << m.medium_upper << ","
          << m.large_upper << "," << g17(m.zcom_medium) << "," << g17(m.zcom_large) << "," << g17(m.kinetic) << ","
          << g17(m.zmax) << "," << g17(m.energy_fraction) << "\n";
    if (!out) throw RunError("cannot write '" + tmp + "'");
  }
  std::filesystem::rename(tmp, path);
}

void write_series_hdf5(const ShakeResult& r, const BedDescription& bed, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    Hdf5File f(tmp);
    f.group("/series");
    auto col = [&](const char* name, auto get, const char* units, const char* what) {
      std::vector<double> v;
      for (const auto& m : r.series) v.push_back(static_cast<double>(get(m)));
      f.dataset(std::string("/series/") + name, v, units, what);
    };
    col("time", [](const Metrics& m) { return m.time; }, "s", "schedule time shaken");
    col("run_time", [](const Metrics& m) { return m.run_time; }, "s", "simulated time incl. settling");
    col("surface", [](const Metrics& m) { return m.surface; }, "m", "measured bed surface above the wall");
    col("depth", [](const Metrics& m) { return m.depth; }, "m", "measured bed depth (surface - bottom)");
    col("medium_upper", [](const Metrics& m) { return m.medium_upper; }, "1", "M boulders in the upper layer");
    col("large_upper", [](const Metrics& m) { return m.large_upper; }, "1", "L boulders in the upper layer");
    col("zcom_medium_normalized", [](const Metrics& m) { return m.zcom_medium; }, "1", "z-COM of M / bed depth");
    col("zcom_large_normalized", [](const Metrics& m) { return m.zcom_large; }, "1", "z-COM of L / bed depth");
    col("kinetic_energy", [](const Metrics& m) { return m.kinetic; }, "J", "kinetic energy incl. rotation");
    col("energy_fraction", [](const Metrics& m) { return m.energy_fraction; }, "1", "fraction of the schedule energy delivered");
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
