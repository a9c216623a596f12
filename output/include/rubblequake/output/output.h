#pragma once
// rubblequake::output — writing a run's files, shared by the command line (app/) and the
// validation programs (validation/): run directories that appear only when complete, files
// written atomically, CSV tables, and PNG figures drawn by gnuplot.  HDF5 files are written with
// Hdf5File (rubblequake/core/hdf5_file.h, target rq_hdf5io, which this library links).
//
// RunDirectory: every file of a run is written into a temporary sibling directory which is
// renamed into place only when the run has completed, so a failed run leaves nothing
// half-written.  An existing directory is replaced only if it is an earlier rubblequake run
// (it holds summary.md); anything else is an InputError.
//
// Figures are drawn with gnuplot (pngcairo) from the CSV files; where gnuplot is missing the
// script is kept beside the data and a warning says how to draw it later.
#include <string>
#include <vector>

namespace rubblequake::output {

class RunDirectory {
 public:
  /// Checks the target and creates the temporary directory.
  explicit RunDirectory(std::string target);
  ~RunDirectory();  ///< removes the temporary directory if commit() was not reached
  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;

  /// Path of a file inside the (temporary) run directory.
  std::string path(const std::string& name) const;
  /// Moves the finished run into place.
  void commit();
  const std::string& target() const { return target_; }

 private:
  std::string target_, tmp_;
  bool committed_ = false;
};

/// Writes `content` to `file` via a temporary name and a rename.
void write_file_atomically(const std::string& file, const std::string& content);

/// A CSV table: optional "# ..." comment lines, a header row, then rows of numbers written with
/// 12 significant digits; written atomically.
void write_csv(const std::string& file, const std::vector<std::string>& comments, const std::vector<std::string>& header,
               const std::vector<std::vector<double>>& columns);

/// Runs gnuplot on `script` (whose set output names the PNG).  Returns false (and prints a
/// warning naming the script) if gnuplot is not available or fails.  A failed gnuplot leaves no
/// PNG: the files named by the script's "set output" are removed (and so is an empty one).
bool run_gnuplot(const std::string& script_file);

}  // namespace rubblequake::output
