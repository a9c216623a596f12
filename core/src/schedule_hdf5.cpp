#include "rubblequake/core/schedule_hdf5.h"

#include <hdf5.h>

#include <cstdio>
#include <vector>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/hdf5_file.h"

namespace rubblequake {
namespace {

// Format 2 names the event datasets plainly, their unit in the "units" attribute; format 1
// used the CSV column names (start_s, ..., energy_J_per_kg), which the reader still accepts.
struct Column {
  const char* name;
  const char* format1_name;
  const char* units;
  const char* description;
};
const Column kColumns[] = {
    {"start", "start_s", "s", "start of the event from the start of the schedule"},
    {"duration", "duration_s", "s", "duration of the shaking"},
    {"frequency", "frequency_hz", "Hz", "frequency f of the base motion"},
    {"amplitude", "amplitude_m", "m", "amplitude A of the base motion"},
    {"gamma", "gamma", "1", "A (2 pi f)^2 / g at the schedule's gravity"},
    {"bin", "bin", "1", "population bin of the impact (1, 2; 0 = equivalent event)"},
    {"impact_index", "impact_index", "1", "index of the impact in its history (-1 = equivalent event)"},
    {"energy", "energy_J_per_kg", "J/kg", "specific energy the event delivers (schedule's energy reading)"},
    {"background", "background", "1", "1: superimposed on the other events (SEE background)"},
};

bool ends_with(const std::string& s, const std::string& e) {
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

herr_t collect_attribute(hid_t loc, const char* name, const H5A_info_t*, void* data) {
  auto* out = static_cast<std::vector<std::string>*>(data);
  out->push_back(name);
  (void)loc;
  return 0;
}

}  // namespace

void write_schedule_hdf5(const ShakingSchedule& s, const std::string& path) {
  s.validate();
  const std::string tmp = path + ".tmp";
  {
    FILE* probe = std::fopen(tmp.c_str(), "wb");
    if (!probe) throw InputError("schedule output", "cannot write " + path, "a writable path");
    std::fclose(probe);
  }
  try {
    Hdf5File f(tmp);
    // Format 2: the gravity is a scalar dataset with its unit as an attribute (format 1 had the
    // root attribute gravity_m_per_s2, which the reader still accepts).
    f.attribute("/", "format", "rubblequake shaking schedule, format 2 (docs/schedule-format.md)");
    f.attribute("/", "kind", s.kind);
    f.scalar("/gravity", s.gravity, "m/s^2", "g at the patch that the events' gamma refers to");
    for (const auto& [k, v] : s.attributes)
      if (k != "format" && k != "kind" && k != "gravity_m_per_s2") f.attribute("/", k, v);
    f.group("/events");
    std::vector<std::vector<double>> cols(9, std::vector<double>(s.events.size()));
    for (std::size_t i = 0; i < s.events.size(); ++i) {
      const ShakingEvent& e = s.events[i];
      const double v[9] = {e.start, e.duration, e.frequency, e.amplitude, e.gamma, double(e.bin),
                           double(e.impact_index), e.energy, e.background ? 1.0 : 0.0};
      for (int c = 0; c < 9; ++c) cols[c][i] = v[c];
    }
    for (int c = 0; c < 9; ++c)
      f.dataset(std::string("/events/") + kColumns[c].name, cols[c], kColumns[c].units, kColumns[c].description);
    bool any_envelope = false;
    for (const auto& e : s.events) any_envelope = any_envelope || !e.envelope.empty();
    if (any_envelope) {
      f.group("/envelopes");
      for (std::size_t i = 0; i < s.events.size(); ++i) {
        const auto& env = s.events[i].envelope;
        if (env.empty()) continue;
        std::vector<double> flat;
        for (const auto& [t, a] : env) flat.push_back(t), flat.push_back(a);
        f.dataset("/envelopes/" + std::to_string(i), env.size(), 2, flat, "s, 1",
                  "time since the event's start, relative amplitude in [0, 1]");
      }
    }
    f.close();
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw InputError("schedule output", "cannot rename into " + path, "a writable path");
  }
}

ShakingSchedule read_schedule_hdf5(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  {
    FILE* probe = std::fopen(path.c_str(), "rb");
    if (!probe) throw InputError("schedule", "cannot open " + path, "a readable schedule file (CSV or HDF5)");
    std::fclose(probe);
  }
  if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError("schedule", path + " is not an HDF5 file", "an HDF5 schedule");
  ShakingSchedule s;
  std::vector<std::string> names;
  {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0) throw InputError("schedule", "cannot open " + path, "an HDF5 schedule");
    const hid_t root = H5Gopen2(file, "/", H5P_DEFAULT);
    hsize_t idx = 0;
    H5Aiterate2(root, H5_INDEX_NAME, H5_ITER_INC, &idx, collect_attribute, &names);
    H5Gclose(root);
    H5Fclose(file);
  }
  try {
    Hdf5Reader r(path, "schedule");
    s.kind = r.attribute_string("/", "kind");
    s.gravity = r.has("/gravity") ? r.scalar("/gravity") : r.attribute_double("/", "gravity_m_per_s2");
    for (const auto& n : names)
      if (n != "kind" && n != "gravity_m_per_s2" && n != "format") s.attributes[n] = r.attribute_string("/", n);
    std::vector<std::vector<double>> cols(9);
    std::size_t n_events = 0;
    for (int c = 0; c < 9; ++c) {
      std::vector<std::size_t> dims;
      const std::string plain = std::string("/events/") + kColumns[c].name;
      cols[c] = r.dataset(r.has(plain) ? plain : std::string("/events/") + kColumns[c].format1_name, dims);
      if (c == 0) n_events = cols[c].size();
      if (dims.size() != 1 || cols[c].size() != n_events)
        throw InputError("schedule", path + ": /events/" + kColumns[c].name + " has the wrong shape",
                         "1-D datasets of equal length");
    }
    s.events.resize(n_events);
    for (std::size_t i = 0; i < n_events; ++i) {
      ShakingEvent& e = s.events[i];
      e.start = cols[0][i];
      e.duration = cols[1][i];
      e.frequency = cols[2][i];
      e.amplitude = cols[3][i];
      e.gamma = cols[4][i];
      e.bin = static_cast<int>(cols[5][i]);
      e.impact_index = static_cast<long>(cols[6][i]);
      e.energy = cols[7][i];
      e.background = cols[8][i] != 0.0;
    }
    // envelopes: present for some events only
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const bool has_env = H5Lexists(file, "/envelopes", H5P_DEFAULT) > 0;
    std::vector<std::size_t> with_env;
    if (has_env)
      for (std::size_t i = 0; i < n_events; ++i)
        if (H5Lexists(file, ("/envelopes/" + std::to_string(i)).c_str(), H5P_DEFAULT) > 0) with_env.push_back(i);
    H5Fclose(file);
    for (std::size_t i : with_env) {
      std::vector<std::size_t> dims;
      const std::vector<double> flat = r.dataset("/envelopes/" + std::to_string(i), dims);
      if (dims.size() != 2 || dims[1] != 2)
        throw InputError("schedule", path + ": /envelopes/" + std::to_string(i) + " is not n x 2", "n x 2 datasets");
      for (std::size_t k = 0; k < dims[0]; ++k) s.events[i].envelope.emplace_back(flat[2 * k], flat[2 * k + 1]);
    }
  } catch (const RunError& e) {
    throw InputError("schedule", path + ": " + e.what(), "an HDF5 schedule (docs/schedule-format.md)");
  }
  s.validate();
  return s;
}

ShakingSchedule read_schedule(const std::string& path) {
  if (ends_with(path, ".h5") || ends_with(path, ".hdf5")) return read_schedule_hdf5(path);
  if (ends_with(path, ".csv")) return read_schedule_csv(path);
  throw InputError("schedule", "'" + path + "' has an unknown extension", ".h5 | .hdf5 | .csv");
}

void write_schedule(const ShakingSchedule& s, const std::string& path) {
  if (ends_with(path, ".h5") || ends_with(path, ".hdf5")) return write_schedule_hdf5(s, path);
  if (ends_with(path, ".csv")) return write_schedule_csv(s, path);
  throw InputError("schedule output", "'" + path + "' has an unknown extension", ".h5 | .hdf5 | .csv");
}

}  // namespace rubblequake
