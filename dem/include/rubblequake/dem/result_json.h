#pragma once
// A shake's result as JSON: the one writer (and reader) of the keys that `shake --json`, run's
// result.json and an ensemble member's member.json take from a ShakeResult (docs/dem.md § 5).
// The text of one JSON object is handed over, so that this header, like dem's others, needs no
// JSON library; the callers parse it into their own objects.
#include <string>

#include "rubblequake/dem/bin.h"

namespace rubblequake::dem {

/// The output a shake's result is written into; each shows its own set of the keys.
enum class ResultJson {
  shake,   ///< `rubblequake shake --json` and its result.json
  run,     ///< `rubblequake run`'s result.json
  member,  ///< an ensemble member's member.json, which the run reads back (shake_result_from_json)
};

/// The keys of `r` that `where` shows, in this order, as the text of one JSON object:
///   events_played, events_elided, energy_elided_fraction (shake, run; energy_elided /
///   energy_total, 0 without energy), energy_elided_J_per_kg (member), gamma_elided_max, speed_elided_max_m_per_s,
///   simulated_time_s, taps (taps_json), taps_not_at_rest, escape_speed_m_per_s,
///   grains_escaped {"S", "M", "L"}, escaped_energy_J, quenched_energy_J (Quench held taps), max_overlap_over_d_s,
/// and for a member also the result keys the run reads back: events_total, boulders_total
/// {"M", "L"}, energy_fraction_delivered, shaken_time_s, stop_reason, steps.
/// `shake --json` and result.json place this object's keys, in order, among their own.
/// Numbers that are not finite are written as null.
std::string shake_result_json(const ShakeResult& r, ResultJson where);

/// The fields of a ShakeResult read back from such an object (the text of member.json or of
/// any object that holds those keys): each key found sets its fields, the others are left as
/// in ShakeResult{}; null reads as NaN.  energy_total is not among the keys (set it from the
/// schedule).  RunError when the text is not a JSON object or a key holds the wrong type.
ShakeResult shake_result_from_json(const std::string& text);

}  // namespace rubblequake::dem
