// The built-in stage 2, loading (run_context.h): the loading model at the patch, saved as
// loading.json (the model's name and volume, and the loading the history reads: "table:FILE" for
// a transfer table computed into the cache from a mesh, `fem-table:`).
#include <algorithm>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "artifacts.h"
#include "run_context.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/history/ellipsoid.h"

namespace fs = std::filesystem;

namespace rubblequake::pipeline {

Stage loading_stage(RunContext& s) {
  s.c = history_config(s.p);
  const fs::path loading_file = s.partial / "loading.json";
  Stage st;
  st.name = "loading";
  st.inputs = [&s] {
    const history::HistoryConfig& c = s.c;
    std::string in = "frequency key = " + s.keys.at("frequency") + "\n" +
                     entries_text(s.entries, {"Body", "Seismic properties", "Cuboid", "Source", "History/Patch", "History/Loading"});
    if (c.loading.rfind("table:", 0) == 0) in += file_inputs("table", c.loading.substr(6));
    if (c.loading.rfind("fem-table:", 0) == 0 && !builtin_ellipsoid_size(c.loading)) in += file_inputs("mesh", c.loading.substr(10));
    return in;
  };
  st.load = [&s, loading_file] {
    history::HistoryConfig& c = s.c;
    if (!fs::exists(loading_file)) return false;
    const auto j = nlohmann::json::parse(read_text(loading_file), nullptr, false);
    if (j.is_discarded() || !j.contains("loading") || !j.contains("model")) return false;
    const std::string loading = j.at("loading").get<std::string>();
    if (loading.rfind("table:", 0) == 0 && !fs::is_regular_file(loading.substr(6))) return false;  // the cache was emptied
    c.loading = loading;
    s.loading_name = j.at("model").get<std::string>();
    s.loading_volume = j.at("volume").get<double>();
    s.cache_note = j.at("cache_note").get<std::string>();
    return true;
  };
  st.run = [&s, loading_file](bool) {
    const RunParameters& p = s.p;
    const RunOptions& o = *s.options;
    history::HistoryConfig& c = s.c;
    if (c.loading.rfind("fem-table:", 0) == 0) {
      bool reused = false;
      std::ostringstream tlog;
      const Vec3 x = history::parse_surface_point("History/Patch", c.patch, history::Ellipsoid::from_full_axes(c.body.axes));
      std::string mesh = c.loading.substr(10);
      std::optional<Vec3> curved;
      if (const auto h = builtin_ellipsoid_size(c.loading)) {
        mesh = cached_ellipsoid_mesh(c.body.axes, *h, p.diffusion_parameters().source_width, x, o.cache, tlog, s.ranks);
        curved = c.body.axes;
      }
      c.loading = "table:" + cached_transfer_table(mesh, p.diffusion_parameters(), x,
                                                      std::max({c.body.axes[0], c.body.axes[1], c.body.axes[2]}), curved,
                                                      o.cache, reused, tlog, s.ranks);
      if (s.root) s.runlog << tlog.str();
      s.cache_note = reused ? "transfer table reused from the cache" : "transfer table computed and cached";
    }
    const auto loading = history::make_loading(c);
    s.loading_name = loading->model_name();
    s.loading_volume = loading->volume();
    if (s.root)
      output::write_file_atomically(loading_file.string(), nlohmann::json{{"loading", c.loading},
                                                                          {"model", s.loading_name},
                                                                          {"volume", s.loading_volume},
                                                                          {"cache_note", s.cache_note}}
                                                                   .dump() + "\n");
  };
  st.discard = [&s] { remove_entries(s.partial, {"loading.json"}, {}); };
  st.finished = [&s](bool reused) {
    if (reused) s.resumed.push_back("loading");
    s.log("loading model " + s.loading_name + " at " + s.c.patch + ", volume " + format_number(s.loading_volume) + " m^3" +
          (s.cache_note.empty() ? "" : "; " + s.cache_note));
  };
  return st;
}

}  // namespace rubblequake::pipeline
