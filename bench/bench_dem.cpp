// Throughput of the bin: particle-steps per second of the shaking phase in this process, the
// same LAMMPS input replayed by plain `lmp` (driver overhead), lmp on 2 ranks, the
// softened-contact option (K/10, whose time step is 10^(2/5) = 2.5 times larger), and the same
// shaking by `rubblequake shake` on 1 and 2 ranks (the driver under mpirun; its shaking phase is
// timed by the driver itself, result.json wall_seconds).
//   bench_dem [--grains N] [--shake-seconds T] [--bed DIR] [benchmark options]
//   (N fines, default the laptop bed's 10000; --bed: a settled bed of `shake --prepare-only`,
//   e.g. of the laptop preset, whose box N must match)
// The bed is prepared once (short settling: this measures throughput, not a settled bed).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "rubblequake/core/schedule.h"
#include "rubblequake/dem/bin.h"
#include "rubblequake/dem/lammps.h"
#ifdef RQ_EXE
#include "rubblequake/dem/parameters.h"
#endif

using namespace rubblequake;
using namespace rubblequake::dem;
namespace fs = std::filesystem;

namespace {
long g_fines = 10000;
std::string g_bed;  // --bed DIR: a bed prepared by `rubblequake shake --prepare-only` (laptop preset)
const fs::path root = fs::temp_directory_path() / "rq_bench_dem";

DemParameters params() {
  // The laptop bed at the reference contacts K and the default step (the preset itself, the main
  // job's bin, softens to K/10 and steps at the schedule's wall speed; the rows here measure K, and
  // K/10 as the softened row).
  DemParameters p = reference_shaking(preset("laptop"));
  const double scale = static_cast<double>(g_fines) / 10000.0;
  p.bed.classes[0].count = g_fines;
  p.bed.box_x = p.bed.box_y = 9.0 * std::sqrt(scale);
  p.prep.rotate = false;
  p.prep.max_time = 1.5;
  p.prep.final_relax_time = 1.0;
  p.shake.between_events = "immediate";
  p.shake.budget_time = 0.0;
  return p;
}

const std::string& bed() {
  static std::string dir;
  if (dir.empty() && !g_bed.empty()) dir = g_bed;
  if (dir.empty()) {
    dir = (root / ("bed_" + std::to_string(g_fines))).string();
    if (!fs::exists(fs::path(dir) / "bed.json")) {
      Bin bin(params(), (root / "prep").string());
      bin.prepare();
      bin.save_bed(dir);
    }
  }
  return dir;
}

// The Gamma_3 case for a fixed number of steps' worth of shaking.
ShakingSchedule schedule(double seconds) {
  ShakingSchedule s = paper_gamma3_schedule();
  s.events[0].duration = seconds;
  return s;
}

double shake_seconds = 4.0;
double g_driver_psteps = 0.0;  // particle-steps of BM_Driver/softened:0 (the deck BM_PlainLmp replays)

// The benchmark itself runs as an MPI singleton: its OMPI_/PMIX_ variables must not reach a
// child mpirun.
const std::string clean_env = "for v in $(env | sed -n 's/^\\(OMPI_[^=]*\\|PMIX_[^=]*\\)=.*/\\1/p'); do unset $v; done; ";
std::string mpirun(int ranks) {
  return ranks > 1 ? "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe -np " + std::to_string(ranks) + " "
                   : std::string();
}

void BM_Driver(benchmark::State& st) {
  const bool soft = st.range(0) != 0;
  DemParameters p = params();
  if (soft) p.contact.stiffness_scale = 0.1;
  double psteps = 0.0;
  for (auto _ : st) {
    // Timed like the lmp replay below: the instance, the bed's restart and the shaking.
    const std::string work = (root / (soft ? "drv_soft" : "drv")).string();
    fs::remove_all(work);
    Bin bin(p, work);
    bin.load_bed(bed());
    const ShakeResult r = bin.shake(schedule(shake_seconds));
    st.PauseTiming();
    psteps += static_cast<double>(r.steps) * r.natoms;
    if (!soft) g_driver_psteps = static_cast<double>(r.steps) * r.natoms;
    st.counters["timestep_s"] = r.timestep;
    st.counters["steps"] = static_cast<double>(r.steps);
    bin.write_deck((fs::path(work) / "in.lammps").string());
    st.ResumeTiming();
  }
  st.counters["particle_steps_per_s"] = benchmark::Counter(psteps, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Driver)->Arg(0)->Arg(1)->ArgName("softened")->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

// The deck the driver wrote (read_restart, the same commands, the same runs), by plain lmp.
void BM_PlainLmp(benchmark::State& st) {
  const int ranks = static_cast<int>(st.range(0));
  const std::string work = (root / "drv").string();
  const std::string deck = (fs::path(work) / "in.lammps").string();
  if (!fs::exists(deck)) {
    st.SkipWithError("run BM_Driver first (it writes the deck)");
    return;
  }
  const std::string lmp = RQ_LMP;
  const std::string cmd = clean_env + mpirun(ranks) + lmp + " -in " + deck + " -screen none -log " + (root / "lmp.log").string() + " -nocite";
  // The machine is shared: the children's CPU time (all ranks) is the robust comparison with
  // the driver's CPU time (the "CPU" column of BM_Driver).
  rusage before{}, after{};
  getrusage(RUSAGE_CHILDREN, &before);
  for (auto _ : st) {
    const int rc = std::system((cmd + " >/dev/null 2>&1").c_str());
    if (rc != 0) st.SkipWithError(("lmp failed: " + cmd).c_str());
  }
  getrusage(RUSAGE_CHILDREN, &after);
  auto sec = [](const timeval& t) { return t.tv_sec + 1e-6 * t.tv_usec; };
  st.counters["child_cpu_s"] = sec(after.ru_utime) - sec(before.ru_utime) + sec(after.ru_stime) - sec(before.ru_stime);
  // The same particle-steps as the driver's run whose deck this is (the deck holds its runs).
  st.counters["particle_steps_per_s"] = benchmark::Counter(g_driver_psteps, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlainLmp)->Arg(1)->Arg(2)->ArgName("ranks")->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

#ifdef RQ_EXE
// The same shaking (the bed, the Gamma_3 event of BM_Driver) by `rubblequake shake` on 1 rank
// and under mpirun on 2 ranks.  Timed: the whole command (process start, bed, shaking, the
// output files and figures); shake_wall_s / particle_steps_per_s_shake: the shaking phase alone
// as the driver timed it (result.json wall_seconds, rank 0).
void BM_CliShake(benchmark::State& st) {
  const int ranks = static_cast<int>(st.range(0));
  if (g_fines != 10000) {
    st.SkipWithError("rubblequake shake --preset laptop needs the laptop bed (--grains 10000)");
    return;
  }
  const fs::path sched = root / "schedule.csv";
  write_schedule_csv(schedule(shake_seconds), sched.string());
  // BM_Driver's parameters themselves, printed as the subsection "Regolith bin" (every entry):
  // the laptop preset with the three entries reference_shaking() resets, and no settling after
  // the event (the laptop preset settles, up to 600 s with the wall at rest, where the Gamma_3
  // kick launches grains for minutes).  The bed comes from --bed, so its preparation entries
  // are not used.
  const fs::path prm = root / "cli.prm";
  {
    std::ofstream f(prm);
    print_parameters(f, params());
  }
  const fs::path out = root / ("cli_" + std::to_string(ranks));
  const std::string cmd = clean_env + mpirun(ranks) + RQ_EXE + " shake --preset laptop --bed " + bed() + " --parameters " + prm.string() +
                          " --schedule " + sched.string() + " --checkpoint-interval 0 --out " + out.string() +
                          " --json > " + (root / ("cli_" + std::to_string(ranks) + ".json")).string() + " 2>" +
                          (root / ("cli_" + std::to_string(ranks) + ".err")).string();
  double psteps = 0.0, wall = 0.0;
  for (auto _ : st) {
    st.PauseTiming();
    fs::remove_all(out);
    st.ResumeTiming();
    const int rc = std::system(cmd.c_str());
    st.PauseTiming();
    if (rc != 0) {
      st.SkipWithError(("rubblequake shake failed: " + cmd).c_str());
      break;
    }
    std::ifstream f(out / "result.json");
    const nlohmann::json r = nlohmann::json::parse(f);
    const double natoms = r["grains"]["S"].get<double>() + r["grains"]["M"].get<double>() + r["grains"]["L"].get<double>();
    psteps += r["steps"].get<double>() * natoms;
    wall += r["wall_seconds"].get<double>();
    st.counters["steps"] = r["steps"].get<double>();
    st.counters["ranks_run"] = r["ranks"].get<double>();
    st.ResumeTiming();
  }
  st.counters["shake_wall_s"] = wall;
  st.counters["particle_steps_per_s_shake"] = wall > 0 ? psteps / wall : 0.0;
  st.counters["particle_steps_per_s"] = benchmark::Counter(psteps, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CliShake)->Arg(1)->Arg(2)->ArgName("ranks")->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
#endif
}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (!std::strcmp(argv[i], "--grains")) g_fines = std::atol(argv[i + 1]);
    if (!std::strcmp(argv[i], "--shake-seconds")) shake_seconds = std::atof(argv[i + 1]);
    if (!std::strcmp(argv[i], "--bed")) g_bed = argv[i + 1];
  }
  fs::create_directories(root);
  bed();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
