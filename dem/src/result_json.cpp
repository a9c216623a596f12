// A shake's result as JSON (result_json.h): one table of keys, each with the outputs that show
// it, its writer and its reader.
#include "rubblequake/dem/result_json.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "rubblequake/core/errors.h"

namespace rubblequake::dem {

namespace {
using ojson = nlohmann::ordered_json;

enum : unsigned { kShake = 1u, kRun = 2u, kMember = 4u, kAll = kShake | kRun | kMember };

unsigned bit(ResultJson where) {
  switch (where) {
    case ResultJson::shake: return kShake;
    case ResultJson::run: return kRun;
    case ResultJson::member: return kMember;
  }
  return 0u;
}

ojson num(double v) { return std::isfinite(v) ? ojson(v) : ojson(nullptr); }
double num_of(const ojson& j) { return j.is_null() ? std::nan("") : j.get<double>(); }

ojson counts_sml(const long (&n)[3]) { return ojson{{"S", n[0]}, {"M", n[1]}, {"L", n[2]}}; }
void read_sml(const ojson& j, long (&n)[3]) {
  for (int k = 0; k < 3; ++k) n[k] = j.at(std::string(1, "SML"[k])).get<long>();
}

// The one writer of a tap's keys (taps_json, shake --json, result.json, member.json) and its reader.
ojson tap_json(const Tap& t) {
  return ojson{{"event", t.event},
               {"gamma", num(t.gamma)},
               {"time_s", num(t.time)},
               {"at_rest", t.at_rest},
               {"landed", t.landed},
               {"settle_limit_s", num(t.settle_limit)},
               {"up_speed_m_per_s", num(t.up_speed)},
               {"zcom_medium", num(t.metrics.zcom_medium)},
               {"depth_m", num(t.metrics.depth)},
               {"upper_layer", {{"M", t.metrics.medium_upper}, {"L", t.metrics.large_upper}}},
               {"escaped", counts_sml(t.escaped)},
               {"aloft", t.aloft},
               {"fast_forwarded", t.fast_forwarded},
               {"quenched", t.quenched},
               {"quenched_energy_J", num(t.quenched_energy)},
               {"quench_settle_s", num(t.quench_settle)},
               {"quench_settled", t.quench_settled}};
}

ojson taps_array(const std::vector<Tap>& taps) {
  ojson a = ojson::array();
  for (const Tap& t : taps) a.push_back(tap_json(t));
  return a;
}

Tap tap_of(const ojson& t) {
  Tap a;
  a.event = t.at("event").get<long>();
  a.gamma = num_of(t.at("gamma"));
  a.time = num_of(t.at("time_s"));
  a.at_rest = t.at("at_rest").get<bool>();
  a.landed = t.value("landed", false);
  a.settle_limit = num_of(t.at("settle_limit_s"));
  a.up_speed = num_of(t.at("up_speed_m_per_s"));
  a.metrics.zcom_medium = num_of(t.at("zcom_medium"));
  a.metrics.depth = num_of(t.at("depth_m"));
  a.metrics.medium_upper = t.at("upper_layer").at("M").get<long>();
  a.metrics.large_upper = t.at("upper_layer").at("L").get<long>();
  if (t.contains("escaped")) read_sml(t.at("escaped"), a.escaped);
  a.aloft = t.value("aloft", 0L);
  a.fast_forwarded = t.value("fast_forwarded", 0L);
  a.quenched = t.value("quenched", false);
  if (t.contains("quenched_energy_J")) a.quenched_energy = num_of(t.at("quenched_energy_J"));
  if (t.contains("quench_settle_s")) a.quench_settle = num_of(t.at("quench_settle_s"));
  a.quench_settled = t.value("quench_settled", false);
  return a;
}

struct Key {
  const char* name;
  unsigned where;                               // the outputs that show it
  ojson (*write)(const ShakeResult&);
  void (*read)(const ojson&, ShakeResult&);     // nullptr: derived, not read back
};

// In the order of the outputs (result_json.h).
const std::vector<Key> kKeys = {
    {"events_played", kAll, [](const ShakeResult& r) { return ojson(r.events_done); },
     [](const ojson& j, ShakeResult& r) { r.events_done = j.get<long>(); }},
    {"events_elided", kAll, [](const ShakeResult& r) { return ojson(r.events_elided); },
     [](const ojson& j, ShakeResult& r) { r.events_elided = j.get<long>(); }},
    {"energy_elided_fraction", kShake | kRun,
     [](const ShakeResult& r) { return num(r.energy_total > 0 ? r.energy_elided / r.energy_total : 0.0); }, nullptr},
    {"energy_elided_J_per_kg", kMember, [](const ShakeResult& r) { return num(r.energy_elided); },
     [](const ojson& j, ShakeResult& r) { r.energy_elided = num_of(j); }},
    {"gamma_elided_max", kAll, [](const ShakeResult& r) { return num(r.gamma_elided_max); },
     [](const ojson& j, ShakeResult& r) { r.gamma_elided_max = num_of(j); }},
    {"speed_elided_max_m_per_s", kAll, [](const ShakeResult& r) { return num(r.speed_elided_max); },
     [](const ojson& j, ShakeResult& r) { r.speed_elided_max = num_of(j); }},
    {"simulated_time_s", kAll, [](const ShakeResult& r) { return num(r.run_time); },
     [](const ojson& j, ShakeResult& r) { r.run_time = num_of(j); }},
    {"taps", kAll, [](const ShakeResult& r) { return taps_array(r.taps); },
     [](const ojson& j, ShakeResult& r) {
       r.taps.clear();
       for (const ojson& t : j) r.taps.push_back(tap_of(t));
     }},
    {"taps_not_at_rest", kAll, [](const ShakeResult& r) { return ojson(r.taps_not_at_rest); },
     [](const ojson& j, ShakeResult& r) { r.taps_not_at_rest = j.get<long>(); }},
    {"escape_speed_m_per_s", kAll, [](const ShakeResult& r) { return num(r.escape_speed); },
     [](const ojson& j, ShakeResult& r) { r.escape_speed = num_of(j); }},
    {"grains_escaped", kAll, [](const ShakeResult& r) { return counts_sml(r.escaped); },
     [](const ojson& j, ShakeResult& r) { read_sml(j, r.escaped); }},
    {"escaped_energy_J", kAll, [](const ShakeResult& r) { return num(r.escaped_energy); },
     [](const ojson& j, ShakeResult& r) { r.escaped_energy = num_of(j); }},
    {"quenched_energy_J", kAll, [](const ShakeResult& r) { return num(r.quenched_energy); },
     [](const ojson& j, ShakeResult& r) { r.quenched_energy = num_of(j); }},
    {"max_overlap_over_d_s", kAll, [](const ShakeResult& r) { return num(r.max_overlap_over_d); },
     [](const ojson& j, ShakeResult& r) { r.max_overlap_over_d = num_of(j); }},
    // what a member records besides (shake --json and result.json place these among their own keys)
    {"events_total", kMember, [](const ShakeResult& r) { return ojson(r.events_total); },
     [](const ojson& j, ShakeResult& r) { r.events_total = j.get<long>(); }},
    {"boulders_total", kMember, [](const ShakeResult& r) { return ojson{{"M", r.medium_total}, {"L", r.large_total}}; },
     [](const ojson& j, ShakeResult& r) {
       r.medium_total = j.at("M").get<long>();
       r.large_total = j.at("L").get<long>();
     }},
    {"energy_fraction_delivered", kMember, [](const ShakeResult& r) { return num(r.energy_fraction); },
     [](const ojson& j, ShakeResult& r) { r.energy_fraction = num_of(j); }},
    {"shaken_time_s", kMember, [](const ShakeResult& r) { return num(r.shaken_time); },
     [](const ojson& j, ShakeResult& r) { r.shaken_time = num_of(j); }},
    {"stop_reason", kMember, [](const ShakeResult& r) { return ojson(r.stop_reason); },
     [](const ojson& j, ShakeResult& r) { r.stop_reason = j.get<std::string>(); }},
    {"steps", kMember, [](const ShakeResult& r) { return ojson(r.steps); },
     [](const ojson& j, ShakeResult& r) { r.steps = j.get<long>(); }},
    {"cloud_steps", kMember, [](const ShakeResult& r) { return ojson(r.cloud_steps); },
     [](const ojson& j, ShakeResult& r) { r.cloud_steps = j.get<long>(); }},
    {"cloud_time_s", kMember, [](const ShakeResult& r) { return num(r.cloud_time); },
     [](const ojson& j, ShakeResult& r) { r.cloud_time = num_of(j); }},
};
}  // namespace

std::string shake_result_json(const ShakeResult& r, ResultJson where) {
  const unsigned b = bit(where);
  ojson j = ojson::object();
  for (const Key& k : kKeys)
    if (k.where & b) j[k.name] = k.write(r);
  return j.dump();
}

ShakeResult shake_result_from_json(const std::string& text) {
  ShakeResult r;
  const char* key = "";
  try {
    const ojson j = ojson::parse(text);
    if (!j.is_object()) throw RunError("a shake result is a JSON object, got: " + text.substr(0, 40));
    for (const Key& k : kKeys) {
      key = k.name;
      if (k.read && j.contains(k.name)) k.read(j.at(k.name), r);
    }
  } catch (const nlohmann::json::exception& e) {
    throw RunError(std::string("cannot read a shake result") + (*key ? std::string(" (key '") + key + "')" : "") + ": " +
                   e.what());
  }
  return r;
}

std::string taps_json(const std::vector<Tap>& taps) { return taps_array(taps).dump(); }

}  // namespace rubblequake::dem
