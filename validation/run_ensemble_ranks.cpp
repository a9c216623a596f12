// Wall time of a 2-member `ci` ensemble (Run/Beds = 2, one history) run by `rubblequake run` on
// 1 rank and under mpirun -np 2 (two groups of one rank: one member each), side by side in one
// program, with the ratio, the load average around each run, and a check that the members agree
// bit for bit.  Not a test: a timing on a shared machine (docs/pipeline.md, "Timing").
//   run_ensemble_ranks [--repeat N] [--work DIR] [--small]
// --small uses the tests' bed (150 S, 2 M, 1.6 m box, 2 s) instead of the ci preset's bin.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {
std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
double load1() {
  double l = 0;
  std::ifstream("/proc/loadavg") >> l;
  return l;
}
struct Timed {
  double wall = 0, load_before = 0, load_after = 0;
  nlohmann::json j;
};
Timed run(const std::string& prefix, const fs::path& prm, const fs::path& out) {
  fs::remove_all(out);
  const fs::path o = out.string() + ".json", e = out.string() + ".err";
  const std::string cmd = prefix + RQ_EXE + std::string(" run --preset ci --no-figures --no-bed-cache --json --parameters ") + prm.string() +
                          " --out " + out.string() + " >" + o.string() + " 2>" + e.string();
  Timed t;
  t.load_before = load1();
  const auto t0 = std::chrono::steady_clock::now();
  const int raw = std::system(cmd.c_str());
  t.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t.load_after = load1();
  if (!WIFEXITED(raw) || WEXITSTATUS(raw) != 0) {
    std::fprintf(stderr, "run_ensemble_ranks: '%s' failed:\n%s\n", cmd.c_str(), slurp(e).c_str());
    std::exit(1);
  }
  t.j = nlohmann::json::parse(slurp(o));
  return t;
}
}  // namespace

int main(int argc, char** argv) {
  int repeat = 1;
  bool small = false;
  fs::path work = fs::temp_directory_path() / ("rq_ensemble_ranks_" + std::to_string(::getpid()));
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--work") && i + 1 < argc) work = argv[++i];
    else if (!std::strcmp(argv[i], "--small")) small = true;
    else {
      std::fprintf(stderr, "usage: run_ensemble_ranks [--repeat N] [--work DIR] [--small]\n");
      return 2;
    }
  }
  fs::create_directories(work);
  const fs::path prm = work / "ensemble.prm";
  {
    std::ofstream f(prm);
    f << "subsection History\n set Histories = 1\nend\nsubsection Run\n set Beds = 2\nend\n";
    if (small)
      f << "subsection Regolith bin\n subsection Bed\n  set Fines S count = 150\n  set Medium M count = 2\n"
           "  set Large L count = 0\n  set Box x = 1.6\n  set Box y = 1.6\n  set Box height = 12\n end\n"
           " subsection Shaking\n  set Budget time = 2\n end\nend\n";
  }
  const std::string mpi = std::string("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
                                      "OMPI_MCA_rmaps_base_oversubscribe=1 OMP_NUM_THREADS=1 ") +
                          RQ_MPIEXEC + " " + RQ_MPIEXEC_NUMPROC_FLAG + " 2 ";
  std::printf("2-member ci ensemble (Run/Beds = 2%s), %ld cores online\n", small ? ", the tests' small bed" : "",
              sysconf(_SC_NPROCESSORS_ONLN));
  std::printf("%-6s %-8s %10s %10s %10s %12s %12s\n", "pass", "ranks", "wall_s", "bed_s", "shake_s", "load_before", "load_after");
  std::vector<double> w1, w2;
  bool same = true;
  for (int r = 0; r < repeat; ++r) {
    const Timed a = run("OMP_NUM_THREADS=1 ", prm, work / "np1");
    const Timed b = run(mpi, prm, work / "np2");
    for (const auto* t : {&a, &b})
      std::printf("%-6d %-8s %10.2f %10.2f %10.2f %12.2f %12.2f\n", r, t == &a ? "1" : "2 (2x1)", t->wall,
                  t->j["stage_wall_s"]["bed"].get<double>(), t->j["stage_wall_s"]["shake"].get<double>(), t->load_before,
                  t->load_after);
    w1.push_back(a.wall);
    w2.push_back(b.wall);
    for (int m = 0; m < 2; ++m)
      for (const char* k : {"zcom_medium_final", "bed_depth_m", "steps"})
        same = same && a.j["members"][m][k] == b.j["members"][m][k];
  }
  double s1 = 0, s2 = 0;
  for (double x : w1) s1 += x;
  for (double x : w2) s2 += x;
  std::printf("mean wall: 1 rank %.2f s, 2 ranks %.2f s, speed-up %.2f; members identical on 1 and 2 ranks: %s\n",
              s1 / repeat, s2 / repeat, s1 / s2, same ? "yes" : "NO");
  fs::remove_all(work);
  return same ? 0 : 1;
}
