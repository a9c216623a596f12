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
  /// Checks the target, removes the temporaries of the same target that a killed run left
  /// (remove_stale_temporaries; one line on stderr names them) and creates the temporary directory.
  explicit RunDirectory(std::string target);
  ~RunDirectory();  ///< removes the temporary directory if commit() was not reached
  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;

  /// Path of a file inside the (temporary) run directory.
  std::string path(const std::string& name) const;
  /// Moves the finished run into place.
  void commit();
  const std::string& target() const { return target_; }
  /// The stale temporaries the constructor removed (names, without the parent directory).
  const std::vector<std::string>& removed_stale() const { return stale_; }

 private:
  std::string target_, tmp_;
  std::vector<std::string> stale_;
  bool committed_ = false;
};

/// Removes the siblings "<target>.tmp-<pid>-<n>" (a RunDirectory's temporary) and
/// "<target>.old-<pid>-<n>" (an earlier run moved aside by commit(); only while the target
/// exists) whose process <pid> no longer runs on this machine: what a run killed before commit() leaves behind.  Those of a live process
/// (another run writing the same target now) are kept; "<target>.partial" (the resume state of
/// `rubblequake run`) is never touched.  Returns the names removed, sorted.
std::vector<std::string> remove_stale_temporaries(const std::string& target);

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
