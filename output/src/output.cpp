#include "rubblequake/output/output.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

#include "rubblequake/core/errors.h"

namespace fs = std::filesystem;

namespace rubblequake::output {

namespace {
std::string unique_suffix() {
  std::random_device rd;
  return std::to_string(::getpid()) + "-" + std::to_string(rd() % 1000000);
}
}  // namespace

RunDirectory::RunDirectory(std::string target) : target_(std::move(target)) {
  if (target_.empty()) throw InputError("output directory", "is empty", "a directory path");
  while (target_.size() > 1 && target_.back() == '/') target_.pop_back();
  std::error_code ec;
  if (fs::exists(target_, ec)) {
    if (!fs::is_directory(target_) || !fs::exists(fs::path(target_) / "summary.md"))
      throw InputError("output directory", "'" + target_ + "' exists and is not an earlier rubblequake run",
                       "a new path, or a rubblequake run directory to replace");
  }
  const fs::path parent = fs::absolute(target_).parent_path();
  fs::create_directories(parent, ec);
  if (ec) throw InputError("output directory", "cannot create '" + parent.string() + "': " + ec.message(), "a writable path");
  tmp_ = target_ + ".tmp-" + unique_suffix();
  fs::create_directory(tmp_, ec);
  if (ec) throw InputError("output directory", "cannot create '" + tmp_ + "': " + ec.message(), "a writable path");
}

RunDirectory::~RunDirectory() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(tmp_, ec);
  }
}

std::string RunDirectory::path(const std::string& name) const { return (fs::path(tmp_) / name).string(); }

void RunDirectory::commit() {
  std::error_code ec;
  std::string old;
  if (fs::exists(target_)) {
    old = target_ + ".old-" + unique_suffix();
    fs::rename(target_, old, ec);
    if (ec) throw RunError("cannot move the earlier run '" + target_ + "' aside: " + ec.message());
  }
  fs::rename(tmp_, target_, ec);
  if (ec) throw RunError("cannot move the finished run into '" + target_ + "': " + ec.message());
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

void write_file_atomically(const std::string& file, const std::string& content) {
  const std::string tmp = file + ".tmp-" + unique_suffix();
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw RunError("cannot write '" + tmp + "'");
    out << content;
    if (!out.flush()) throw RunError("cannot write '" + tmp + "'");
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw RunError("cannot rename into '" + file + "'");
  }
}

void write_csv(const std::string& file, const std::vector<std::string>& comments, const std::vector<std::string>& header,
               const std::vector<std::vector<double>>& columns) {
  std::ostringstream out;
  out.precision(12);
  for (const auto& c : comments) out << "# " << c << "\n";
  for (std::size_t i = 0; i < header.size(); ++i) out << (i ? "," : "") << header[i];
  out << "\n";
  const std::size_t rows = columns.empty() ? 0 : columns.front().size();
  for (const auto& c : columns)
    if (c.size() != rows) throw RunError("write_csv: columns of different lengths for '" + file + "'");
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < columns.size(); ++c) out << (c ? "," : "") << columns[c][r];
    out << "\n";
  }
  write_file_atomically(file, out.str());
}

namespace {
// The files a gnuplot script names in "set output '...'" (relative to the script's directory).
std::vector<fs::path> gnuplot_outputs(const std::string& script_file) {
  std::vector<fs::path> out;
  std::ifstream in(script_file);
  const fs::path dir = fs::path(script_file).parent_path();
  std::string line;
  while (std::getline(in, line)) {
    const auto k = line.find("set output");
    if (k == std::string::npos) continue;
    const auto q0 = line.find_first_of("'\"", k);
    if (q0 == std::string::npos) continue;
    const auto q1 = line.find(line[q0], q0 + 1);
    if (q1 == std::string::npos) continue;
    const fs::path f = line.substr(q0 + 1, q1 - q0 - 1);
    out.push_back(f.is_absolute() ? f : dir / f);
  }
  return out;
}
}  // namespace

bool run_gnuplot(const std::string& script_file) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    std::cerr << "rubblequake: warning: gnuplot not found; the figure script is kept as " << script_file
              << " (run 'gnuplot " << fs::path(script_file).filename().string() << "' in the run directory)\n";
    return false;
  }
  const fs::path dir = fs::path(script_file).parent_path();
  // gnuplot's messages go to a log beside the script, never to stdout (which may carry --json).
  const std::string name = fs::path(script_file).filename().string();
  const std::string cmd = "cd '" + (dir.empty() ? std::string(".") : dir.string()) + "' && gnuplot '" + name + "' >'" +
                          name + ".log' 2>&1";
  const bool ran = std::system(cmd.c_str()) == 0;
  // A failed gnuplot leaves the PNG it opened empty or partly written: no figure is better than
  // a broken one.  An empty PNG after a successful run is removed as well.
  bool empty = false;
  for (const auto& f : gnuplot_outputs(script_file)) {
    std::error_code ec;
    const bool exists = fs::exists(f, ec);
    const bool zero = exists && fs::file_size(f, ec) == 0;
    if (exists && (!ran || zero)) fs::remove(f, ec);
    empty = empty || zero || (ran && !exists);
  }
  if (!ran || empty) {
    std::cerr << "rubblequake: warning: gnuplot failed on " << script_file << " (see " << script_file
              << ".log); no figure written\n";
    return false;
  }
  return true;
}

}  // namespace rubblequake::output
