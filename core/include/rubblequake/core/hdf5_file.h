#pragma once
// A small HDF5 writer for run outputs: 1-D double datasets with "units" and "description"
// attributes, and string or number attributes on the file or a group (every input parameter
// goes there).  The file is created (truncated) on construction and closed by close() or the
// destructor.  RunError on any HDF5 failure.  This header does not include hdf5.h.
#include <memory>
#include <string>
#include <vector>

namespace rubblequake {

class Hdf5File {
 public:
  explicit Hdf5File(const std::string& path);
  ~Hdf5File();
  Hdf5File(const Hdf5File&) = delete;
  Hdf5File& operator=(const Hdf5File&) = delete;

  /// Creates a group (and its parents), e.g. "/parameters/Seismic properties".
  void group(const std::string& path);
  /// Attribute on the object at `object_path` ("/" for the file).
  void attribute(const std::string& object_path, const std::string& name, const std::string& value);
  void attribute(const std::string& object_path, const std::string& name, double value);
  /// A 1-D numeric attribute (a vector parameter such as Body/Axes).
  void attribute(const std::string& object_path, const std::string& name, const std::vector<double>& values);
  /// A scalar dataset of one double with "units" and "description" attributes: how a run's
  /// single numbers are stored, so that the unit is an attribute and the name stays plain
  /// (h5py: f["energy_total"][()] and f["energy_total"].attrs["units"]).
  void scalar(const std::string& path, double value, const std::string& units, const std::string& description);
  /// A 1-D dataset of doubles.
  void dataset(const std::string& path, const std::vector<double>& data, const std::string& units,
               const std::string& description);
  /// A 2-D dataset of doubles, rows x cols, row-major.
  void dataset(const std::string& path, std::size_t rows, std::size_t cols, const std::vector<double>& data,
               const std::string& units, const std::string& description);
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads what Hdf5File wrote.  A missing, unreadable or malformed file, or a missing object, is
/// an InputError naming `parameter` (the user gave the file).
class Hdf5Reader {
 public:
  Hdf5Reader(const std::string& path, std::string parameter = "file");
  ~Hdf5Reader();
  Hdf5Reader(const Hdf5Reader&) = delete;
  Hdf5Reader& operator=(const Hdf5Reader&) = delete;

  /// Whether the file has an object (dataset or group) at `path`.
  bool has(const std::string& path) const;
  /// A dataset of doubles and its dimensions (1 or 2 of them).
  std::vector<double> dataset(const std::string& path, std::vector<std::size_t>& dims) const;
  double attribute_double(const std::string& object_path, const std::string& name) const;
  /// A scalar dataset written by Hdf5File::scalar.
  double scalar(const std::string& path) const;
  std::string attribute_string(const std::string& object_path, const std::string& name) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rubblequake
