// The built-in stage 5, shake (run_context.h): member m shaken by group m mod groups, always
// from its saved bed (so that a resumed run and an uninterrupted one start the bin from the same
// restart file).  A single run writes into DIR itself (so its product is not kept in DIR.partial:
// a resume shakes again, from the bin's checkpoint if the stage's key is the same); an ensemble
// member into DIR.partial/member-NN/, which a resume of the same key keeps (a finished member is
// not run again) and which moves into DIR at the end.
#include <mpi.h>

#include <memory>
#include <nlohmann/json.hpp>

#include "run_context.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/core/schedule_hdf5.h"
#include "rubblequake/dem/result_json.h"
#include "rubblequake/dem/series_columns.h"
#include "rubblequake/pipeline/ensemble.h"

namespace fs = std::filesystem;

namespace rubblequake::pipeline {

Stage shake_stage(RunContext& s) {
  Stage st;
  st.name = "shake";
  st.inputs = [&s] {
    return "history key = " + s.keys.at("history") + "\nbed key = " + s.keys.at("bed") + "\npreset = " + s.dem_params.preset +
           "\nranks per member = " + std::to_string(s.ranks.per_member) + "\n" + entries_text(s.entries, {"Regolith bin", "Run"});
  };
  if (s.ensemble) {
    st.load = [&s] {
      for (int m = 0; m < s.n_members; ++m)
        if (!fs::exists(s.partial / member_name(m, s.n_members) / "member.json")) return false;
      return true;
    };
  }
  auto members_resumed = std::make_shared<int>(0);
  st.run = [&s, members_resumed](bool continue_partial) {
    const Ranks& ranks = s.ranks;
    const int n_beds = s.n_beds, n_members = s.n_members;
    const bool ensemble = s.ensemble;
    const fs::path& partial = s.partial;
    const nlohmann::json& hist = s.hist;
    for (const Member& member : Ensemble(s.n_hist, n_beds).members_of_group(ranks.group, ranks.groups)) {
      const int m = member.index, h = member.history, b = member.bed;
      const fs::path mdir = ensemble ? partial / member_name(m, n_members) : fs::path(s.work);
      if (ensemble && continue_partial && fs::exists(mdir / "member.json")) {
        if (ranks.group_rank == 0) ++*members_resumed;  // counted once per member, whatever its ranks
        continue;
      }
      if (ensemble) {
        std::error_code ec;
        fs::create_directories(mdir, ec);
      }
      const Clock::time_point tm = Clock::now();
      std::ofstream member_log;
      if (ensemble && ranks.group_rank == 0) member_log.open((mdir / "run.log").string());
      auto bin_hooks = hooks_for(ensemble ? &member_log : (s.root ? &s.runlog : nullptr),
                                 ensemble ? "bin " + member_name(m, n_members) : std::string("bin"));
      const ShakingSchedule& sch = s.schedules[static_cast<std::size_t>(h)];
      dem::Bin bin(s.bed_parameters(b), mdir.string(), ranks.fortran_comm);
      const dem::BedDescription mbed = bin.load_bed(s.bed_dir(b).string());
      bin.save_bed((mdir / "bed").string());
      bin.dump((mdir / "initial.dump").string());
      const fs::path ckpt = ensemble ? partial / ("bin-" + std::to_string(m)) : partial / "bin";
      if (ranks.group_rank == 0) fs::create_directories(ckpt);
      ranks.group_barrier();
      const bool bin_resume = continue_partial && fs::exists(ckpt / "current" / "state.json");
      if (bin_resume) s.resumed.push_back(ensemble ? "shake " + member_name(m, n_members) + " (checkpoint)" : "shake (checkpoint)");
      const dem::ShakeResult msr = bin.shake(sch, bin_hooks.hooks, ckpt.string(), bin_resume);
      bin_hooks.bar->finish();
      bin.dump((mdir / "final.dump").string());
      bin.write_deck((mdir / "in.lammps").string());
      if (!ensemble) {
        s.sr = msr;
        s.bed = mbed;
      } else if (ranks.group_rank == 0) {
        // The member's own files, then member.json last (its presence marks the member done).
        dem::write_series_csv(msr, (mdir / "metrics.csv").string());
        dem::write_taps_csv(msr, (mdir / "taps.csv").string());
        dem::write_series_hdf5(msr, mbed, (mdir / "metrics.h5").string());
        write_schedule_hdf5(sch, (mdir / "schedule.h5").string());
        write_schedule_csv(sch, (mdir / "schedule.csv").string());
        nlohmann::json series = {{"time", nlohmann::json::array()}, {"zcom_medium", nlohmann::json::array()},
                                 {"zcom_large", nlohmann::json::array()}, {"medium_upper", nlohmann::json::array()},
                                 {"large_upper", nlohmann::json::array()}};
        for (const auto& x : msr.series) {
          series["time"].push_back(x.time);
          series["zcom_medium"].push_back(x.zcom_medium);
          series["zcom_large"].push_back(x.zcom_large);
          series["medium_upper"].push_back(x.medium_upper);
          series["large_upper"].push_back(x.large_upper);
        }
        const dem::Metrics& f = msr.series.front();
        const dem::Metrics& l = msr.series.back();
        // The member's own keys, and the shake result's as dem writes them for a member (read back
        // by stage_outputs with dem::shake_result_from_json).
        nlohmann::json mj = {
            {"member", m}, {"history", h}, {"bed", b},
            {"history_seed", hist["per_history"].is_array() ? hist["per_history"][h]["seed"] : nlohmann::json(nullptr)},
            {"bed_seed", mbed.seed},
            {"impacts_per_bin", hist["per_history"].is_array() ? hist["per_history"][h]["sampled_impacts"] : nlohmann::json(nullptr)},
            {"schedule_events", sch.events.size()}, {"schedule_duration_s", sch.total_duration()},
            {"grains", {{"S", mbed.counts[0]}, {"M", mbed.counts[1]}, {"L", mbed.counts[2]}}},
            {"bed_depth_m", mbed.surface},
            {"boulders_in_upper_layer", {{"M", l.medium_upper}, {"L", l.large_upper}}},
            {"zcom_medium_initial", f.zcom_medium}, {"zcom_medium_final", l.zcom_medium}, {"zcom_large_final", l.zcom_large},
            {"ranks", ranks.per_member}, {"wall_s", seconds_since(tm)}, {"series", series}};
        mj.update(nlohmann::json::parse(dem::shake_result_json(msr, dem::ResultJson::member)));
        output::write_file_atomically((mdir / "member.json").string(), mj.dump() + "\n");
        member_log.close();
      }
      s.after("member");
    }
    ranks.barrier();
  };
  st.discard = [&s] { remove_entries(s.partial, {"bin"}, {"bin-", "member-"}); };
  st.finished = [&s, members_resumed](bool reused) {
    const Ranks& ranks = s.ranks;
    int n = reused ? (ranks.world_rank == 0 ? s.n_members : 0) : *members_resumed;
    if (ranks.mpi && ranks.world_size > 1) MPI_Allreduce(MPI_IN_PLACE, &n, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
    if (n > 0) s.resumed.push_back(std::to_string(n) + " finished member" + (n > 1 ? "s" : ""));
  };
  return st;
}

}  // namespace rubblequake::pipeline
