#pragma once
// Run directories and figures.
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

namespace rubblequake::app {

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

/// Runs gnuplot on `script` (whose set output names the PNG).  Returns false (and prints a
/// warning naming the script) if gnuplot is not available or fails.
bool run_gnuplot(const std::string& script_file);

}  // namespace rubblequake::app
