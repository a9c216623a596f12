#pragma once
// Runs the rubblequake executable (path in RQ_EXE) with arguments and captures its exit status,
// stdout and stderr: the shared helper of the command-line tests.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace rq_test {

struct Result {
  int status;
  std::string out, err;
};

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
  Result r{WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(o), slurp(e)};
  fs::remove_all(tmp);
  return r;
}

}  // namespace rq_test
