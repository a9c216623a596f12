// The built-in stage 4, bed (run_context.h): the beds, bed b prepared by group b mod groups
// (seeded Bed/Seed + b).  Prepared beds are cached like transfer tables (docs/pipeline.md,
// "Caches"; artifacts.h): a later run with the same inputs copies the bed instead of preparing it
// again, so that the examples at one preset share their bed and the bin then costs only its
// shaking.  The stage's inputs are those of its beds' preparation (bed_cache_entry, with g_A from
// the history under Gravity/Model = local), so a change of the history or the shaking alone
// keeps the beds.
#include <mpi.h>

#include <nlohmann/json.hpp>

#include "artifacts.h"
#include "run_context.h"
#include "rubblequake/core/errors.h"

namespace fs = std::filesystem;

namespace rubblequake::pipeline {

Stage bed_stage(RunContext& s) {
  // A schedule the bin would refuse (an amplitude beyond the box) is refused before any bed is
  // prepared; DIR.partial is removed with the error.
  for (const ShakingSchedule& sch : s.schedules) dem::require_playable(sch, s.dem_params.shake);
  const fs::path note_file = s.partial / "beds.json";
  Stage st;
  st.name = "bed";
  st.inputs = [&s] {
    std::string in = "Run/Beds = " + std::to_string(s.n_beds) + "\n";
    for (int b = 0; b < s.n_beds; ++b)
      in += "bed " + std::to_string(b) + ": " + bed_cache_entry(s.bed_parameters(b), s.ranks.per_member, s.options->cache).inputs + "\n";
    return in;
  };
  st.load = [&s, note_file] {
    for (int b = 0; b < s.n_beds; ++b)
      if (!fs::exists(s.bed_dir(b) / "bed.json")) return false;
    if (fs::exists(note_file)) {
      const auto j = nlohmann::json::parse(read_text(note_file), nullptr, false);
      if (!j.is_discarded()) s.bed_note = j.value("bed_cache", std::string());
    }
    return true;
  };
  st.run = [&s, note_file](bool continue_partial) {
    const Ranks& ranks = s.ranks;
    const int n_beds = s.n_beds;
    const bool bed_cache = s.options->bed_cache;
    const fs::path cache_dir = s.options->cache;
    int beds_from_cache = 0, beds_prepared = 0;
    bool any_bed_resumed = false;
    for (int b = ranks.group; b < n_beds; b += ranks.groups) {
      if (continue_partial && fs::exists(s.bed_dir(b) / "bed.json")) {
        any_bed_resumed = true;
        continue;
      }
      const BedCacheEntry entry = bed_cache_entry(s.bed_parameters(b), ranks.per_member, cache_dir);
      const int hit = ranks.group_broadcast(bed_cache && ranks.group_rank == 0 && bed_cache_has(entry) ? 1 : 0);
      if (hit) {
        if (ranks.group_rank == 0) copy_bed_files(entry.dir, s.bed_dir(b));
        ranks.group_barrier();
        ++beds_from_cache;
        continue;
      }
      const std::string prep_work = s.ensemble ? (s.partial / ("prep-" + std::to_string(b))).string() : s.work;
      std::ofstream prep_log;
      if (ranks.group_rank == 0 && s.ensemble) {
        fs::create_directories(prep_work);
        prep_log.open((fs::path(prep_work) / "prep.log").string());
      }
      auto bin_hooks = hooks_for(s.ensemble ? &prep_log : (s.root ? &s.runlog : nullptr), "bed " + std::to_string(b));
      dem::Bin prep(s.bed_parameters(b), prep_work, ranks.fortran_comm);
      prep.prepare(bin_hooks.hooks);
      prep.save_bed(s.bed_dir(b).string());
      ++beds_prepared;
      if (bed_cache && ranks.group_rank == 0) bed_cache_store(entry, s.bed_dir(b));
    }
    if (ranks.mpi) {
      int counts[2] = {ranks.group_rank == 0 ? beds_from_cache : 0, ranks.group_rank == 0 ? beds_prepared : 0};
      MPI_Allreduce(MPI_IN_PLACE, counts, 2, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
      beds_from_cache = counts[0];
      beds_prepared = counts[1];
    }
    if (beds_from_cache > 0)
      s.bed_note = (n_beds == 1 ? std::string("bed") : std::to_string(beds_from_cache) + " of " + std::to_string(n_beds) + " beds") +
                   " reused from the cache " + cache_dir.string();
    else if (beds_prepared > 0)
      s.bed_note = bed_cache ? "prepared and cached" : "prepared (--no-bed-cache)";
    ranks.barrier();
    if (continue_partial && ranks.broadcast(any_bed_resumed ? 1 : 0)) s.resumed.push_back(n_beds == 1 ? "bed" : "beds");
    if (s.root) output::write_file_atomically(note_file.string(), nlohmann::json{{"bed_cache", s.bed_note}}.dump() + "\n");
  };
  st.discard = [&s] { remove_entries(s.partial, {"bed", "beds.json"}, {"bed-", "prep-"}); };
  st.finished = [&s](bool reused) {
    if (reused) s.resumed.push_back(s.n_beds == 1 ? "bed" : "beds");
    if (!s.bed_note.empty()) s.log("bed: " + s.bed_note);
  };
  return st;
}

}  // namespace rubblequake::pipeline
