// The built-in stage 1, frequency (run_context.h): the seismic frequency f resolved from the
// parameters (Seismic properties/Frequency: a number, Lamb's formula or the FEM mode).  Every
// rank runs it (the modal stage may be collective); rank 0 saves frequency.json in DIR.partial.
#include <nlohmann/json.hpp>
#include <sstream>

#include "run_context.h"
#include "rubblequake/core/errors.h"

namespace fs = std::filesystem;

namespace rubblequake::pipeline {

Stage frequency_stage(RunContext& s) {
  const fs::path freq_file = s.partial / "frequency.json";
  s.frequency_from = s.p.frequency_choice;
  Stage st;
  st.name = "frequency";
  st.inputs = [&s] { return entries_text(s.entries, {"Body", "Seismic properties"}); };
  st.load = [&s, freq_file] {
    RunParameters& p = s.p;
    if (!fs::exists(freq_file)) return false;
    const auto j = nlohmann::json::parse(read_text(freq_file), nullptr, false);
    if (j.is_discarded() || !j.contains("frequency_hz") || !j.contains("choice")) return false;
    p.seismic.frequency = j.at("frequency_hz").get<double>();
    p.frequency_resolved_from = j.at("resolved_from").get<std::string>();
    p.frequency_choice = j.at("choice").get<std::string>();
    s.frequency_from = j.at("from").get<std::string>();
    return true;
  };
  st.run = [&s, freq_file](bool) {
    RunParameters& p = s.p;
    std::ostringstream flog;
    resolve_frequency(p, flog);
    if (s.root && !flog.str().empty()) s.runlog << flog.str();
    if (s.root)
      output::write_file_atomically(freq_file.string(), nlohmann::json{{"frequency_hz", p.seismic.frequency},
                                                                       {"from", s.frequency_from},
                                                                       {"resolved_from", p.frequency_resolved_from},
                                                                       {"choice", p.frequency_choice}}
                                                                .dump() + "\n");
  };
  st.discard = [&s] { remove_entries(s.partial, {"frequency.json"}, {}); };
  st.finished = [&s](bool reused) {
    if (reused) s.resumed.push_back("frequency");
    s.log("frequency f = " + format_number(s.p.seismic.frequency) + " Hz (" + s.frequency_from + ")");
  };
  return st;
}

}  // namespace rubblequake::pipeline
