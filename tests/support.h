#pragma once
// What the tests share (one header, so that no test writes its own):
//   run_rubblequake(args)   runs the rubblequake executable (path in RQ_EXE) and captures its exit
//                           status, stdout and stderr: the command-line tests
//   temp_path(name)         a file path of this test process in the temporary directory
//   fresh_dir(name)         an empty directory of this test process (removed first if present)
//   small_bed(...)          a bed of tens to hundreds of grains on the ci preset: the DEM tests
//   listed_entries(text)    the "set" lines of a .prm listing, each with its subsection path
// Paths carry the test program's name and the process id, so that tests that ctest runs in
// parallel (each its own process) never share a file.
#include <sys/wait.h>

#include <csignal>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#if __has_include("rubblequake/dem/options.h")
#include "rubblequake/dem/options.h"
#define RQ_TEST_HAVE_DEM 1
#endif

namespace rq_test {

/// One "set" line of a .prm listing (print_documented style): "A/B/Name", its value and the
/// declared default of the "#   default:" comment before it.
struct Listed {
  std::string path, value, default_value;
};
inline std::vector<Listed> listed_entries(const std::string& text) {
  std::vector<Listed> entries;
  std::vector<std::string> path;
  std::string def;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto a = line.find_first_not_of(' ');
    if (a == std::string::npos) continue;
    const std::string t = line.substr(a);
    if (t.rfind("#   default: ", 0) == 0) {
      def = t.substr(13);
    } else if (t.rfind("subsection ", 0) == 0) {
      path.push_back(t.substr(11));
    } else if (t == "end") {
      path.pop_back();
    } else if (t.rfind("set ", 0) == 0) {
      const auto eq = t.find(" = ");
      std::string where;
      for (const auto& p : path) where += p + "/";
      entries.push_back({where + t.substr(4, eq - 4), t.substr(eq + 3), def});
    }
  }
  return entries;
}

/// TMP/rq_<program>_<pid>_<name>: one process's file (TMP is $TMPDIR or /tmp).
inline std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("rq_" + std::string(program_invocation_short_name) + "_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

/// TMP/rq_<program>_<pid>/<name>, created empty.
inline std::filesystem::path fresh_dir(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path d = fs::temp_directory_path() /
                     ("rq_" + std::string(program_invocation_short_name) + "_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// The small run of the pipeline tests: a .prm in `dir` for the ci preset with a bed of 150 fines
/// and 2 M in 1.6 m x 1.6 m x 12 m and 2 s of shaking (a whole `run` in seconds).
inline std::string small_run_prm(const std::filesystem::path& dir) {
  const std::string f = (dir / "small.prm").string();
  // The SEE schedule (954 events): the chain's tests need no more, and the default `all` schedule
  // of the 10-Myr history (61,569 events) writes a 62 MB schedule.h5 and takes 4 times as long.
  std::ofstream(f) << "subsection History\n set Schedule = see\nend\n"
                      "subsection Regolith bin\n subsection Bed\n  set Fines S count = 150\n  set Medium M count = 2\n"
                      "  set Large L count = 0\n  set Box x = 1.6\n  set Box y = 1.6\n  set Box height = 12\n end\n"
                      " subsection Shaking\n  set Budget time = 2\n end\nend\n";
  return f;
}

struct Result {
  int status;
  std::string out, err;
};

#ifdef RQ_EXE
inline Result run_rubblequake(const std::string& args) {
  namespace fs = std::filesystem;
  static int call = 0;
  const fs::path tmp = fs::temp_directory_path() / ("rq_cli_" + std::to_string(::getpid()) + "_" + std::to_string(call++));
  fs::create_directories(tmp);
  const std::string o = (tmp / "out").string(), e = (tmp / "err").string();
  const int raw = std::system((std::string(RQ_EXE) + " " + args + " >" + o + " 2>" + e).c_str());
  auto slurp = [](const std::string& f) {
    std::ifstream in(f);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  Result r{WIFEXITED(raw) ? WEXITSTATUS(raw) : WIFSIGNALED(raw) ? 128 + WTERMSIG(raw) : -1, slurp(o), slurp(e)};
  fs::remove_all(tmp);
  return r;
}
#endif

#ifdef RQ_TEST_HAVE_DEM
/// A small bed on the ci preset: `fines` S, `medium` M and `large` L grains in a periodic box of
/// side `side` m and height `height` m, prepared until the kinetic energy ratio is below 1e-5,
/// events played one after the other without settling and no time budget (tests shake it
/// for what they need).  240 fines in 2 m x 2 m are a bed about 0.75 m deep at packing 0.6.
inline rubblequake::dem::DemParameters small_bed(long fines, long medium, long large, double side,
                                                 double height = 12.0) {
  rubblequake::dem::DemParameters p = rubblequake::dem::preset("ci");
  p.bed.classes = {{"S", 0.25, fines}, {"M", 0.75, medium}, {"L", 1.5, large}};
  p.bed.box_x = p.bed.box_y = side;
  p.bed.box_height = height;
  p.prep.ke_threshold = 1e-5;
  p.shake.between_events = "immediate";
  p.shake.budget_time = 0.0;
  return p;
}
#endif

}  // namespace rq_test
