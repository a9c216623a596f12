// The ensemble as a library type (ensemble.h): members, their rank groups, their results read
// back from member.json, and the spread across them.
#include "rubblequake/pipeline/ensemble.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <stdexcept>

#include "members.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/dem/result_json.h"

namespace rubblequake::pipeline {

namespace fs = std::filesystem;

Ensemble::Ensemble(int histories, int beds) : histories_(histories), beds_(beds) {
  if (histories < 1) throw InputError("History/Histories", std::to_string(histories), ">= 1");
  if (beds < 1) throw InputError("Run/Beds", std::to_string(beds), ">= 1");
}

Member Ensemble::member(int m) const {
  if (m < 0 || m >= size())
    throw std::out_of_range("member " + std::to_string(m) + " of an ensemble of " + std::to_string(size()));
  return Member{m, m / beds_, m % beds_};
}

std::vector<Member> Ensemble::members_of_group(int group, int groups) const {
  if (groups < 1 || group < 0 || group >= groups)
    throw std::invalid_argument("group " + std::to_string(group) + " of " + std::to_string(groups));
  std::vector<Member> out;
  for (int m = group; m < size(); m += groups) out.push_back(member(m));
  return out;
}

std::string Ensemble::directory_name(int m) const {
  const int width = std::max(2, static_cast<int>(std::to_string(size() - 1).size()));
  const std::string n = std::to_string(m);
  return "member-" + std::string(static_cast<std::size_t>(std::max(0, width - static_cast<int>(n.size()))), '0') + n;
}

namespace {
double num_of(const nlohmann::json& j) { return j.is_null() ? std::nan("") : j.get<double>(); }

Spread spread(const std::vector<double>& v) {
  Spread s;
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  if (v.size() < 2) return s;
  double q = 0.0;
  for (double x : v) q += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(q / static_cast<double>(v.size() - 1));
  return s;
}
}  // namespace

MemberResult member_result_from_json(const nlohmann::json& j, const std::string& where) {
  try {
    MemberResult r;
    r.member = Member{j.at("member").get<int>(), j.at("history").get<int>(), j.at("bed").get<int>()};
    r.history_seed = j.at("history_seed").is_null() ? -1 : j.at("history_seed").get<long>();
    r.bed_seed = j.at("bed_seed").get<long>();
    const auto& g = j.at("grains");
    r.grains = {g.at("S").get<long>(), g.at("M").get<long>(), g.at("L").get<long>()};
    r.bed_depth_m = num_of(j.at("bed_depth_m"));
    r.zcom_medium_initial = num_of(j.at("zcom_medium_initial"));
    r.zcom_medium_final = num_of(j.at("zcom_medium_final"));
    r.zcom_large_final = num_of(j.at("zcom_large_final"));
    r.medium_upper = j.at("boulders_in_upper_layer").at("M").get<long>();
    r.large_upper = j.at("boulders_in_upper_layer").at("L").get<long>();
    r.wall_s = num_of(j.at("wall_s"));
    r.shake = dem::shake_result_from_json(j.dump());
    const auto& s = j.at("series");
    r.series.time = s.at("time").get<std::vector<double>>();
    for (const auto& x : s.at("zcom_medium")) r.series.zcom_medium.push_back(num_of(x));
    for (const auto& x : s.at("zcom_large")) r.series.zcom_large.push_back(num_of(x));
    r.series.medium_upper = s.at("medium_upper").get<std::vector<long>>();
    r.series.large_upper = s.at("large_upper").get<std::vector<long>>();
    // The first and the last sample (ensemble_sentence reads the start's counts from the first).
    dem::Metrics a, z;
    a.zcom_medium = r.zcom_medium_initial;
    if (!r.series.medium_upper.empty()) a.medium_upper = r.series.medium_upper.front();
    if (!r.series.large_upper.empty()) a.large_upper = r.series.large_upper.front();
    z.zcom_medium = r.zcom_medium_final;
    z.zcom_large = r.zcom_large_final;
    z.medium_upper = r.medium_upper;
    z.large_upper = r.large_upper;
    r.shake.series = {a, z};
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw RunError("'" + where + "' is not a member's result: " + e.what());
  }
}

EnsembleSpread spread_of(const std::vector<MemberResult>& members) {
  std::vector<double> m_upper, l_upper, z_end, z_change, energy;
  for (const MemberResult& r : members) {
    m_upper.push_back(static_cast<double>(r.medium_upper));
    l_upper.push_back(static_cast<double>(r.large_upper));
    z_end.push_back(r.zcom_medium_final);
    z_change.push_back(r.zcom_medium_final - r.zcom_medium_initial);
    energy.push_back(r.shake.energy_fraction);
  }
  return EnsembleSpread{spread(m_upper), spread(l_upper), spread(z_end), spread(z_change), spread(energy)};
}

std::string ensemble_sentence(const std::vector<MemberResult>& members, const std::string& schedule_kind, int histories,
                              int beds, double gravity) {
  const auto n = static_cast<long>(members.size());
  if (n == 0) return "The ensemble has no members.";
  auto f = [](double v) { return format_number(v); };
  auto pm = [&](const Spread& v, const char* fmt) {
    char b[96];
    std::snprintf(b, sizeof b, fmt, v.mean, v.std);
    return std::string(b);
  };
  long complete = 0, escaped = 0, not_at_rest = 0;
  double gmax = 0.0;
  int thrown = -1;  // of the loudest tap (dem::tap_threw_bed)
  std::vector<long> events;
  std::map<std::string, long> stops;
  std::vector<double> m0, l0;
  for (const MemberResult& m : members) {
    const dem::ShakeResult& r = m.shake;
    if (r.stop_reason == "schedule complete") ++complete;
    else ++stops[r.stop_reason];
    for (const dem::Tap& t : r.taps)
      if (t.gamma > gmax) {
        gmax = t.gamma;
        thrown = dem::tap_threw_bed(t, gravity);
      }
    escaped += r.escaped[0] + r.escaped[1] + r.escaped[2];
    not_at_rest += r.taps_not_at_rest;
    events.push_back(r.events_done);
    m0.push_back(r.series.empty() ? NAN : static_cast<double>(r.series.front().medium_upper));
    l0.push_back(r.series.empty() ? NAN : static_cast<double>(r.series.front().large_upper));
  }
  const EnsembleSpread es = spread_of(members);
  std::ostringstream s;
  s << (complete == n ? (n == 1 ? "The member" : n == 2 ? "Both members" : "All " + std::to_string(n) + " members")
                      : std::to_string(complete) + " of " + std::to_string(n) + " members")
    << " (" << histories << " histor" << (histories == 1 ? "y" : "ies") << " x " << beds << " bed" << (beds == 1 ? "" : "s")
    << ") played the whole " << schedule_kind << " schedule";
  const auto [lo, hi] = std::minmax_element(events.begin(), events.end());
  s << " (" << (*lo == *hi ? std::to_string(*lo) : std::to_string(*lo) + "-" + std::to_string(*hi)) << " events played"
    << (members.front().shake.events_elided > 0 ? ", the quiet ones elided" : "") << ")";
  for (const auto& [why, k] : stops) s << "; " << k << " stopped at the " << why;
  if (gmax <= 0.0)
    s << "; no event was played to a tap";
  else if (gmax < 1.0)
    s << "; at Gamma <= " << f(gmax) << " the wall never accelerates faster than gravity, so the beds stayed on it";
  else
    s << "; " << dem::loudest_event_clause(gmax, thrown);
  const double dz = es.zcom_m_change.mean;
  s << ", and z-COM(M)/depth " << (dz > 0.01 ? "rose by " : dz < -0.01 ? "sank by " : "showed no measurable change, ")
    << pm(es.zcom_m_change, "%+.3f +- %.3f") << " (mean +- std across members) to " << pm(es.zcom_m_end, "%.3f +- %.3f")
    << ", with M " << pm(spread(m0), "%.1f +- %.1f") << " -> " << pm(es.m_upper, "%.1f +- %.1f") << " and L "
    << pm(spread(l0), "%.1f +- %.1f") << " -> " << pm(es.l_upper, "%.1f +- %.1f") << " in the upper layer";
  if (not_at_rest > 0) s << "; " << not_at_rest << " taps were still moving at their settling limit";
  if (escaped > 0) s << "; " << escaped << " grain" << (escaped == 1 ? "" : "s") << " left the body";
  s << ".";
  return s.str();
}

std::vector<MemberResult> read_members(const std::string& run_dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(run_dir, ec))
    if (e.is_directory() && e.path().filename().string().rfind("member-", 0) == 0) files.push_back(e.path() / "member.json");
  if (ec) throw RunError("'" + run_dir + "': " + ec.message());
  if (files.empty()) throw RunError("'" + run_dir + "' holds no member-NN/member.json (not an ensemble run's directory)");
  std::sort(files.begin(), files.end());  // zero-padded names: member order
  std::vector<MemberResult> out;
  for (const fs::path& f : files) {
    std::ifstream in(f);
    if (!in) throw RunError("'" + f.string() + "' is missing");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded()) throw RunError("'" + f.string() + "' is not JSON");
    out.push_back(member_result_from_json(j, f.string()));
    if (out.back().member.index != static_cast<int>(out.size()) - 1)
      throw RunError("'" + f.string() + "' holds member " + std::to_string(out.back().member.index) + ", not " +
                     std::to_string(out.size() - 1));
  }
  return out;
}

}  // namespace rubblequake::pipeline
