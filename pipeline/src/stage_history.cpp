// The built-in stage 3, history (run_context.h): the collision histories and their shaking
// schedules.  Every rank computes them, deterministically from the seeds; rank 0 saves them
// (history.json; history k's schedule in schedule.h5 for k = 0, schedule-k.h5 after).
#include <nlohmann/json.hpp>

#include "run_context.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/core/schedule_hdf5.h"

namespace fs = std::filesystem;

namespace rubblequake::pipeline {

Stage history_stage(RunContext& s) {
  const fs::path hist_file = s.partial / "history.json";
  s.schedules.assign(static_cast<std::size_t>(s.n_hist), ShakingSchedule{});
  Stage st;
  st.name = "history";
  st.inputs = [&s] {
    return "loading key = " + s.keys.at("loading") + "\n" +
           entries_text(s.entries, {"Body", "Seismic properties", "Impactor", "Gravity", "Cuboid", "Source", "Signal", "History"});
  };
  st.load = [&s, hist_file] {
    const int n_hist = s.n_hist;
    bool have_saved = fs::exists(hist_file);
    for (int k = 0; k < n_hist && have_saved; ++k) have_saved = fs::exists(s.sched_file(k));
    if (!have_saved) return false;
    for (int k = 0; k < n_hist; ++k) s.schedules[k] = read_schedule_hdf5(s.sched_file(k).string());
    s.hist = nlohmann::json::parse(read_text(hist_file));
    return true;
  };
  st.run = [&s, hist_file](bool) {
    const history::HistoryConfig& c = s.c;
    const int n_hist = s.n_hist;
    auto& schedules = s.schedules;
    nlohmann::json& hist = s.hist;
    const history::HistoryResult r = history::run_history(c);
    if (r.no_impacts)
      throw RunError("no impactor sizes between D_min = " + format_number(r.bins.d_min) + " m and D_max = " +
                     format_number(r.bins.d_max) + " m: the history is empty");
    const auto& t = r.ensemble[0].totals;
    nlohmann::json per_history = nlohmann::json::array();
    for (const auto& e : r.ensemble)
      per_history.push_back({{"seed", e.seed}, {"sampled_impacts", {e.totals.impacts[0], e.totals.impacts[1]}}});
    hist = {{"d_min_m", r.bins.d_min},
            {"d_cut_m", r.bins.d_cut},
            {"d_max_m", r.bins.d_max},
            {"expected_impacts", {r.populations.expected[0], r.populations.expected[1]}},
            {"sampled_impacts", {t.impacts[0], t.impacts[1]}},
            {"normalisation_factor", r.normalisation_factor},
            {"gamma1", r.gamma1},
            {"gamma2", r.gamma2},
            {"gamma3", r.gamma3},
            {"gamma3_bin2", r.gamma3_bin2},
            {"gamma_eq", r.gamma_eq},
            {"gamma_eq_choice", history::to_string(c.gamma_eq)},
            {"schedule_kind", r.schedule.kind},
            {"histories", c.histories},
            {"seed", c.seed},
            {"per_history", per_history}};
    for (int k = 0; k < n_hist; ++k) schedules[k] = history::member_schedule(c, r, k);
    if (s.root) {
      for (int k = 0; k < n_hist; ++k) {
        const std::string tmp = s.sched_file(k).string() + ".tmp";
        write_schedule_hdf5(schedules[k], tmp);
        fs::rename(tmp, s.sched_file(k));
      }
      output::write_file_atomically(hist_file.string(), hist.dump() + "\n");
    }
  };
  st.discard = [&s] { remove_entries(s.partial, {"history.json", "schedule.h5"}, {"schedule-"}); };
  st.finished = [&s](bool reused) {
    if (reused) s.resumed.push_back("history");
    const nlohmann::json& hist = s.hist;
    for (const auto& sch : s.schedules) sch.validate();
    const ShakingSchedule& schedule = s.schedules[0];
    // The bin's g_A follows the one gravity choice (docs/gravity.md): under Gravity/Model = local
    // it is the effective gravity at the patch, the g the schedule's Gamma was computed with.
    if (s.p.gravity.model == gravity::GravityModel::Local) {
      s.dem_params.shake.gravity = schedule.gravity;
      s.dem_params.prep.final_gravity = schedule.gravity;
    }
    s.log("history: impacts " + std::to_string(hist["sampled_impacts"][0].get<long>()) + " (bin 1), " +
          std::to_string(hist["sampled_impacts"][1].get<long>()) + " (bin 2); Gamma_eq = " +
          format_number(hist["gamma_eq"].get<double>()) + "; schedule " + schedule.kind + ", " +
          std::to_string(schedule.events.size()) + " events, " + format_number(schedule.total_duration()) + " s" +
          (s.n_hist > 1 ? " (history 0 of " + std::to_string(s.n_hist) + ")" : ""));
    s.ranks.barrier();
  };
  return st;
}

}  // namespace rubblequake::pipeline
