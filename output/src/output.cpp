#include "rubblequake/output/output.h"

#include <signal.h>
#include <sys/types.h>
#include <unistd.h>

#include <cerrno>

#include <algorithm>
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
// The process id in a name "<target>.tmp-<pid>-<n>" or "<target>.old-<pid>-<n>", or -1.
long owner_pid(const std::string& name, const std::string& stem) {
  for (const char* kind : {".tmp-", ".old-"}) {
    const std::string prefix = stem + kind;
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    const auto dash = rest.find('-');
    if (dash == 0 || dash == std::string::npos) return -1;
    const std::string pid = rest.substr(0, dash), n = rest.substr(dash + 1);
    if (pid.find_first_not_of("0123456789") != std::string::npos || n.empty() ||
        n.find_first_not_of("0123456789") != std::string::npos)
      return -1;
    return std::stol(pid);
  }
  return -1;
}
bool process_alive(long pid) {
  if (pid == static_cast<long>(::getpid())) return true;  // another RunDirectory of this process
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}
}  // namespace

std::vector<std::string> remove_stale_temporaries(const std::string& target_in) {
  std::string target = target_in;
  while (target.size() > 1 && target.back() == '/') target.pop_back();
  std::vector<std::string> removed;
  const fs::path t(target);
  const fs::path parent = t.has_parent_path() ? t.parent_path() : fs::path(".");
  const std::string stem = t.filename().string();
  std::error_code ec;
  if (stem.empty() || !fs::is_directory(parent, ec)) return removed;
  std::vector<fs::path> stale;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string name = e.path().filename().string();
    const long pid = owner_pid(name, stem);
    if (pid <= 0 || process_alive(pid)) continue;
    // An earlier run moved aside is stale only once the target holds its successor (a kill
    // between commit()'s two renames leaves the earlier run there alone: kept).
    if (name.rfind(stem + ".old-", 0) == 0 && !fs::exists(t, ec)) continue;
    stale.push_back(e.path());
  }
  std::sort(stale.begin(), stale.end());
  for (const auto& p : stale) {
    fs::remove_all(p, ec);
    if (!ec) removed.push_back(p.filename().string());
  }
  return removed;
}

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
  stale_ = remove_stale_temporaries(target_);
  if (!stale_.empty())
    std::cerr << "rubblequake: removed " << stale_.size() << " stale temporary director"
              << (stale_.size() == 1 ? "y" : "ies") << " of '" << target_ << "' left by an interrupted run ("
              << stale_.front() << (stale_.size() > 1 ? ", ..." : "") << ")\n";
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
