// rubblequake run — the whole pipeline in one process (docs/pipeline.md): option parsing and one
// call of rubblequake::pipeline::run (rubblequake/pipeline/pipeline.h), which holds the stages,
// the caches, the ensemble's rank groups, resume and the reports.
#include <csignal>
#include <cstdio>
#include <iostream>

#include "cli.h"
#include "rubblequake/pipeline/pipeline.h"

namespace rubblequake::app {
namespace {

// --kill-after STAGE: the library's stop option (RunOptions::after_stage) with a hook that kills
// the process (SIGKILL: no cleanup, as a kill by the machine would) right after that stage's result
// is saved.  The command-line tests of resume and of stale temporaries use it.
void kill_after(const std::string& wanted, const std::string& stage) {
  if (stage != wanted) return;
  std::fprintf(stderr, "rubblequake: --kill-after %s: killing this process here (test hook)\n", wanted.c_str());
  std::fflush(stderr);
  std::raise(SIGKILL);
}

int run_pipeline(const std::vector<std::string>& args) {
  Options o("run",
            "run [--parameters FILE.prm] [--preset ci|laptop|paper] --out DIR [--resume] [--ranks-per-member N]\n"
            "    [--no-figures] [--json]",
            "The whole pipeline (docs/pipeline.md): the seismic frequency (Seismic properties/Frequency\n"
            "choice), the loading model at the patch (History/Loading: the cuboid in closed form or a\n"
            "transfer table), the collision history and its shaking schedule (subsection History), the\n"
            "regolith bin shaken by that schedule in LAMMPS (subsection Regolith bin, defaults from\n"
            "--preset), and the segregation metrics.  Without a parameter file: the paper's Itokawa case.\n"
            "Writes summary.md, result.json, run.h5 (every parameter as an attribute), schedule.h5/.csv,\n"
            "metrics.csv/.h5, LAMMPS dumps (OVITO), in.lammps, PNG figures and parameters.prm into DIR,\n"
            "which appears only once the run is complete.  Each stage's result is kept in DIR.partial as it\n"
            "finishes; --resume continues an interrupted run from there (the bin from its last checkpoint).\n"
            "An ensemble (History/Histories > 1 or Run/Beds > 1) shakes a bin for every (history, bed)\n"
            "member, each in DIR/member-NN/, with a member table (members.csv) and the spread across\n"
            "members; under mpirun the ranks are split into groups of --ranks-per-member that run whole\n"
            "members, with a result that does not depend on the number of ranks.\n"
            "SI units, except History/Lifetime, which the file gives in years (converted to s).");
  o.value("parameters", "FILE", "parameter file (.prm): the stages' subsections and 'Regolith bin'")
      .value("preset", "NAME", "ci | laptop | paper: the defaults of subsection Regolith bin", "laptop")
      .value("out", "DIR", "run directory (overrides Output/Directory)")
      .value("cache", "DIR", "cache of prepared beds and of the transfer tables of History/Loading = fem-table:MESH", "runs/cache")
      .value("ranks-per-member", "N", "under mpirun: ranks of each group (one LAMMPS instance per member)", "1")
      .flag("resume", "continue the interrupted run of the same parameters from DIR.partial")
      .flag("no-bed-cache", "prepare the bed even if the cache holds one of the same inputs, and do not cache it")
      .flag("no-figures", "do not draw PNG figures")
      .flag("json", "print one JSON object on stdout")
      .value("kill-after", "STAGE",
             "test hook: the process kills itself (SIGKILL) right after that stage's result is saved (frequency, "
             "loading, history, bed, member, shake or an added stage), leaving DIR.partial as a kill would");
  if (!o.parse(args, std::cout)) return 0;

  pipeline::RunOptions r;
  if (o.given("parameters")) r.parameters_file = o.str("parameters");
  r.preset = o.str("preset");
  if (o.given("out")) r.out = o.str("out");
  r.cache = o.str("cache");
  r.ranks_per_member = static_cast<int>(o.integer("ranks-per-member", 1, 1 << 20));
  r.resume = o.is_set("resume");
  r.bed_cache = !o.is_set("no-bed-cache");
  r.figures = !o.is_set("no-figures");
  if (o.given("kill-after")) r.after_stage = [wanted = o.str("kill-after")](const std::string& s) { kill_after(wanted, s); };
  const pipeline::RunOutcome outcome = pipeline::run(r);
  if (outcome.result_json.empty()) return 0;  // not rank 0: rank 0 reports
  std::cout << (o.is_set("json") ? outcome.result_json : outcome.line) << "\n";
  return 0;
}

}  // namespace

RQ_REGISTER_SUBCOMMAND("run", "the whole pipeline: frequency, loading, history, schedule, bin, metrics (docs/pipeline.md)",
                       run_pipeline);

}  // namespace rubblequake::app
