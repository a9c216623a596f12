#pragma once
// The HDF5 form of a shaking schedule (docs/schedule-format.md) and reading a schedule by its
// file extension.  In the HDF5 helper target rq_hdf5io; this header does not include hdf5.h.
#include <string>

#include "rubblequake/core/schedule.h"

namespace rubblequake {

/// /events/<column> (one 1-D dataset per CSV column, with a "units" attribute), envelopes as
/// /envelopes/<event index> (n x 2), and "format", "kind", the scalar dataset /gravity (m/s^2; format 1 files: the attribute gravity_m_per_s2) and every
/// attribute of the schedule as attributes of "/".  Validates first; writes to a temporary name
/// and renames, so no partial file is left behind.  InputError("schedule output") if the path
/// cannot be written.
void write_schedule_hdf5(const ShakingSchedule& schedule, const std::string& path);
/// InputError("schedule", ...) for a missing, non-HDF5 or malformed file.
ShakingSchedule read_schedule_hdf5(const std::string& path);
/// .h5 / .hdf5 -> read_schedule_hdf5, .csv -> read_schedule_csv; InputError otherwise.
ShakingSchedule read_schedule(const std::string& path);
/// The same dispatch for writing.
void write_schedule(const ShakingSchedule& schedule, const std::string& path);

}  // namespace rubblequake
