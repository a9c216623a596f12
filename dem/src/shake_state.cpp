// The state of Bin::shake that survives a checkpoint, the checkpoint directory, the energy
// ledger's parts and the at-rest verdict (shake_state.h).  No LAMMPS here.
#include "rubblequake/dem/shake_state.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <limits>
#include <unordered_map>
#include <utility>

#include "rubblequake/core/errors.h"
#include "rubblequake/dem/options.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace rubblequake::dem {

namespace {
constexpr const char* kStateFormat = "rubblequake-shake-state-2";  // 2: taps and the settling limit

// A double as a decimal string that reads back to the same bits.
std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
double number_from_json(const json& j) { return std::stod(j.get<std::string>()); }

json metrics_json(const Metrics& m) {
  return {num(m.time), num(m.run_time), num(m.surface), m.medium_upper, m.large_upper, num(m.zcom_medium),
          num(m.zcom_large), num(m.kinetic), num(m.zmax), num(m.energy_fraction), num(m.bottom), num(m.depth)};
}

Metrics metrics_from(const json& r) {
  Metrics m;
  m.time = number_from_json(r.at(0));
  m.run_time = number_from_json(r.at(1));
  m.surface = number_from_json(r.at(2));
  m.medium_upper = r.at(3);
  m.large_upper = r.at(4);
  m.zcom_medium = number_from_json(r.at(5));
  m.zcom_large = number_from_json(r.at(6));
  m.kinetic = number_from_json(r.at(7));
  m.zmax = number_from_json(r.at(8));
  m.energy_fraction = number_from_json(r.at(9));
  m.bottom = number_from_json(r.at(10));
  m.depth = number_from_json(r.at(11));
  return m;
}

ShakeState from_json(const json& j) {
  if (j.value("format", "") != kStateFormat) throw InputError("--resume", "state.json has a foreign format", kStateFormat);
  ShakeState st;
  st.event = j.at("event");
  st.tau = number_from_json(j.at("tau"));
  st.settling = j.at("settling");
  st.settle_time = number_from_json(j.at("settle_time"));
  st.shaken = number_from_json(j.at("shaken"));
  st.background_tau = number_from_json(j.at("background_tau"));
  st.run_time = number_from_json(j.at("run_time"));
  st.delivered = number_from_json(j.at("delivered"));
  st.wall_work = number_from_json(j.at("wall_work"));
  st.ke0 = number_from_json(j.at("ke0"));
  st.pe0 = number_from_json(j.at("pe0"));
  if (j.contains("el0")) st.el0 = number_from_json(j.at("el0"));  // absent in checkpoints of earlier versions
  if (j.contains("tb0")) st.tb0 = number_from_json(j.at("tb0"));
  st.steps = j.at("steps");
  st.chunks = j.at("chunks");
  st.next_checkpoint = number_from_json(j.at("next_checkpoint"));
  st.next_dump = number_from_json(j.at("next_dump"));
  st.dumps = j.at("dumps");
  for (const auto& v : j.at("event_shaken")) st.event_shaken.push_back(number_from_json(v));
  for (const auto& r : j.at("series")) st.series.push_back(metrics_from(r));
  st.settle_limit = number_from_json(j.at("settle_limit"));
  st.up_speed = number_from_json(j.at("up_speed"));
  if (j.contains("rest_surface")) st.rest_surface = number_from_json(j.at("rest_surface"));
  if (j.contains("rest_depth")) st.rest_depth = number_from_json(j.at("rest_depth"));
  if (j.contains("landed_at")) st.landed_at = number_from_json(j.at("landed_at"));
  if (j.contains("rest_wall_contacts")) st.rest_wall_contacts = j.at("rest_wall_contacts");
  st.taps_not_at_rest = j.at("taps_not_at_rest");
  for (const auto& t : j.at("taps")) {
    Tap tap;
    tap.event = t.at(0);
    tap.gamma = number_from_json(t.at(1));
    tap.time = number_from_json(t.at(2));
    tap.settle_limit = number_from_json(t.at(3));
    tap.up_speed = number_from_json(t.at(4));
    tap.at_rest = t.at(5);
    tap.metrics = metrics_from(t.at(6));
    if (t.size() > 7)
      for (int k = 0; k < 3; ++k) tap.escaped[k] = t.at(7).at(k);
    if (t.size() > 8) tap.aloft = t.at(8);
    if (t.size() > 9) tap.landed = t.at(9);
    if (t.size() > 10) tap.fast_forwarded = t.at(10);
    if (t.size() > 12) {
      tap.quenched = t.at(11);
      tap.quenched_energy = number_from_json(t.at(12));
    }
    if (t.size() > 14) {
      tap.quench_settle = number_from_json(t.at(13));
      tap.quench_settled = t.at(14);
    }
    st.taps.push_back(tap);
  }
  if (j.contains("escaped"))  // absent in checkpoints written before escape was counted
    for (int k = 0; k < 3; ++k) {
      st.escaped[k] = j.at("escaped").at(k);
      st.tap_escaped[k] = j.at("tap_escaped").at(k);
    }
  if (j.contains("escaped_energy")) st.escaped_energy = number_from_json(j.at("escaped_energy"));
  if (j.contains("quenched_energy")) st.quenched_energy = number_from_json(j.at("quenched_energy"));  // Quench held taps
  if (j.contains("max_overlap")) st.max_overlap = number_from_json(j.at("max_overlap"));
  if (j.contains("tap_fast_forwarded")) st.tap_fast_forwarded = j.at("tap_fast_forwarded");
  if (j.contains("cloud")) {  // absent in checkpoints written before Cloud step factor
    st.cloud = j.at("cloud");
    st.cloud_steps = j.at("cloud_steps");
    st.cloud_time = number_from_json(j.at("cloud_time"));
    st.tap_cloud_time = number_from_json(j.at("tap_cloud_time"));
  }
  return st;
}
}  // namespace

std::string shake_state_text(const ShakeState& st) {
  json j;
  j["format"] = kStateFormat;
  j["event"] = st.event;
  j["tau"] = num(st.tau);
  j["settling"] = st.settling;
  j["settle_time"] = num(st.settle_time);
  j["shaken"] = num(st.shaken);
  j["background_tau"] = num(st.background_tau);
  j["run_time"] = num(st.run_time);
  j["delivered"] = num(st.delivered);
  j["wall_work"] = num(st.wall_work);
  j["ke0"] = num(st.ke0);
  j["pe0"] = num(st.pe0);
  j["el0"] = num(st.el0);
  j["tb0"] = num(st.tb0);
  j["steps"] = st.steps;
  j["chunks"] = st.chunks;
  j["next_checkpoint"] = num(st.next_checkpoint);
  j["next_dump"] = num(st.next_dump);
  j["dumps"] = st.dumps;
  json es = json::array();
  for (double v : st.event_shaken) es.push_back(num(v));
  j["event_shaken"] = es;
  json ser = json::array();
  for (const auto& m : st.series) ser.push_back(metrics_json(m));
  j["series"] = ser;
  j["settle_limit"] = num(st.settle_limit);
  j["up_speed"] = num(st.up_speed);
  j["rest_surface"] = num(st.rest_surface);
  j["rest_depth"] = num(st.rest_depth);
  j["landed_at"] = num(st.landed_at);
  j["rest_wall_contacts"] = st.rest_wall_contacts;
  j["taps_not_at_rest"] = st.taps_not_at_rest;
  json taps = json::array();
  for (const Tap& t : st.taps)
    taps.push_back({t.event, num(t.gamma), num(t.time), num(t.settle_limit), num(t.up_speed), t.at_rest,
                    metrics_json(t.metrics), {t.escaped[0], t.escaped[1], t.escaped[2]}, t.aloft, t.landed, t.fast_forwarded,
                    t.quenched, num(t.quenched_energy), num(t.quench_settle), t.quench_settled});
  j["taps"] = taps;
  j["escaped"] = {st.escaped[0], st.escaped[1], st.escaped[2]};
  j["tap_escaped"] = {st.tap_escaped[0], st.tap_escaped[1], st.tap_escaped[2]};
  j["tap_fast_forwarded"] = st.tap_fast_forwarded;
  j["cloud"] = st.cloud;
  j["cloud_steps"] = st.cloud_steps;
  j["cloud_time"] = num(st.cloud_time);
  j["tap_cloud_time"] = num(st.tap_cloud_time);
  j["escaped_energy"] = num(st.escaped_energy);
  j["quenched_energy"] = num(st.quenched_energy);
  j["max_overlap"] = num(st.max_overlap);
  return j.dump() + "\n";
}

ShakeState read_shake_state(const std::string& text, const std::string& where) {
  try {
    return from_json(json::parse(text));
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError("--resume", "cannot read '" + where + "': " + e.what(), "a state.json written by rubblequake");
  }
}

bool periodic_due(double interval, double& next, double t) {
  if (!(interval > 0) || t + 1e-12 < next) return false;
  while (next <= t + 1e-12) next += interval;
  return true;
}

void commit_checkpoint(const std::string& root_dir, const std::function<void(const std::string& dir)>& write, bool rank0) {
  const fs::path root(root_dir), cur = root / "current", nxt = root / "next", old = root / "old";
  std::error_code ec;
  if (rank0) {
    fs::remove_all(nxt, ec);
    fs::create_directories(nxt, ec);
    if (ec) throw RunError("cannot create the checkpoint directory '" + nxt.string() + "': " + ec.message());
  }
  try {
    write(nxt.string());
  } catch (...) {
    if (rank0) fs::remove_all(nxt, ec);  // the previous checkpoint stays current
    throw;
  }
  if (!rank0) return;
  fs::remove_all(old, ec);
  ec.clear();
  if (fs::exists(cur)) fs::rename(cur, old, ec);
  if (!ec) fs::rename(nxt, cur, ec);
  if (ec) throw RunError("cannot complete the checkpoint in '" + root_dir + "': " + ec.message());
  fs::remove_all(old, ec);
}

std::string checkpoint_to_resume(const std::string& root_dir) {
  const fs::path root(root_dir);
  for (const char* d : {"current", "old"})
    if (fs::exists(root / d / "state.json")) return (root / d).string();
  return "";
}

double delivered_energy(const ShakingSchedule& schedule, const std::vector<double>& event_shaken) {
  double e = 0.0;
  for (size_t i = 0; i < schedule.events.size() && i < event_shaken.size(); ++i) {
    const auto& ev = schedule.events[i];
    e += ev.energy * std::min(1.0, event_shaken[i] / ev.duration);
  }
  return e;
}

double chunk_work(double weighted_mean_power, long n, double dt) {
  return weighted_mean_power * static_cast<double>(n + 1) * dt;
}

double trapezoid_weight(long k, long n) { return 1.0 - 0.5 * (k == 0) - 0.5 * (k == n); }

bool aloft_allowed(const LandingCounts& l, double landed_fraction) {
  return l.aloft == 0 ||
         (l.aloft_boulders == 0 && static_cast<double>(l.aloft) <= landed_fraction * static_cast<double>(l.natoms));
}

SettleVerdict settle_verdict(const LandingCounts& l, double threshold, double landed_fraction) {
  SettleVerdict v;
  v.ratio = l.ratio_all;
  if (l.ratio_all < threshold && l.aloft == 0) {
    v.settled = true;
    return v;
  }
  if (l.aloft > 0 && l.ratio < threshold && aloft_allowed(l, landed_fraction)) {
    v.settled = true;
    v.ratio = l.ratio;
    v.aloft = l.aloft;
  }
  return v;
}

bool bed_landed(long wall_contacts, long rest_wall_contacts, double depth, double rest_depth) {
  if (rest_depth <= 0 || rest_wall_contacts <= 0) return false;
  // Within the tolerance on both sides: while a cloud lands, the surface measure (measure_bed,
  // the solid fraction falling below half the core's) read far below the bed's before its
  // interpolation was clamped (0.80 m against 1.76 m at rest on a laptop bed 2,945 s after a
  // Gamma_3 event, z-COM(M)/depth 8), and an upper bound alone took that for a landed bed.
  return 2 * wall_contacts >= rest_wall_contacts && std::fabs(depth - rest_depth) <= kLandedDepthTolerance * rest_depth;
}

bool cloud_step(double depth, double rest_depth, double wall_gap, double speed_max, double chunk_time, double clearance) {
  return rest_depth > 0 && depth > kCloudDepthFactor * rest_depth && wall_gap > speed_max * chunk_time + clearance;
}

bool landed_hold_over(double& landed_at, double settle_time, bool landed, double hold) {
  if (!landed || hold <= 0) {
    landed_at = -1.0;
    return false;
  }
  if (landed_at < 0) landed_at = settle_time;
  return settle_time - landed_at >= hold;
}

double settle_limit(double up_speed, double g, double radius, double restitution, double margin) {
  const double e = std::min(0.9, restitution);
  return ballistic_flight_time(up_speed, g, radius) / (1.0 - e) + margin;
}

FreeFlight fast_forward_flight(const double x[3], const double v[3], double radius, const std::vector<double>& xs,
                               const std::vector<double>& rs, const std::vector<char>& obstacle, double box_x,
                               double box_y, double g, double gravity_radius, double gap) {
  FreeFlight f;
  auto wrap = [](double d, double L) { return d - L * std::round(d / L); };
  const size_t n = rs.size();
  // The highest obstacle's top (the wall at its rest position, z = 0, at least).
  double top = 0.0;
  for (size_t j = 0; j < n; ++j)
    if (obstacle[j]) top = std::max(top, xs[3 * j + 2] + rs[j]);
  const double z_hi = top + radius + gap;
  // Among the obstacles' heights: only a grain rising clear of them to above z_hi is moved (its way
  // up checked below); any other is left to LAMMPS.
  const bool riser = !(x[2] >= z_hi);
  if (riser && !(v[2] > 0)) return f;
  // Over the highest obstacle: the flight's own time and the energy's speed (both exact).
  const double t1 = descent_time(x[2], v[2], z_hi, g, gravity_radius);
  if (!std::isfinite(t1)) return f;  // unbound, or (a riser) its apex below z_hi
  const double u = launch_speed(v[2], x[2], z_hi, g, gravity_radius);
  const double x1 = x[0] + v[0] * t1, y1 = x[1] + v[1] * t1;
  // Down through the obstacles' heights: the field constant over these last metres.
  const double gl = gravity_radius > 0 ? g * std::pow(gravity_radius / (gravity_radius + z_hi), 2) : g;
  const double floor_z = radius + gap;  // the wall
  const double t_max = (-u + std::sqrt(u * u + 2.0 * gl * (z_hi - floor_z))) / gl;
  // A riser's way up to z_hi, in the field at its height (held constant over those metres).
  const double gl0 = gravity_radius > 0 ? g * std::pow(gravity_radius / (gravity_radius + x[2]), 2) : g;
  const double disc_up = v[2] * v[2] - 2.0 * gl0 * (z_hi - x[2]);
  const double t_up = riser ? (disc_up > 0 ? (v[2] - std::sqrt(disc_up)) / gl0 : v[2] / gl0) : 0.0;
  const double vh = std::hypot(v[0], v[1]), reach_h = vh * std::max(t_max, t_up);
  // the distance from obstacle j to a horizontal path segment from (px, py) along (sx, sy)
  auto off_path = [&](size_t j, double px, double py, double sx, double sy) {
    const double dx = wrap(xs[3 * j] - px, box_x), dy = wrap(xs[3 * j + 1] - py, box_y), len2 = sx * sx + sy * sy;
    const double s = len2 > 0 ? std::clamp((dx * sx + dy * sy) / len2, 0.0, 1.0) : 0.0;
    return std::hypot(dx - s * sx, dy - s * sy);
  };
  std::vector<size_t> cand;
  for (size_t j = 0; j < n; ++j) {
    if (!obstacle[j]) continue;
    const double reach = radius + rs[j] + gap;
    if (reach_h < 0.25 * std::min(box_x, box_y) && off_path(j, x1, y1, v[0] * t_max, v[1] * t_max) > reach &&
        (!riser || off_path(j, x[0], x[1], v[0] * t_up, v[1] * t_up) > reach))
      continue;
    cand.push_back(j);
  }
  auto clear_at = [&](double px, double py, double pz) {
    if (pz < floor_z) return false;
    for (size_t j : cand) {
      const double dx = wrap(xs[3 * j] - px, box_x), dy = wrap(xs[3 * j + 1] - py, box_y), dz = xs[3 * j + 2] - pz;
      const double reach = radius + rs[j] + gap;
      if (dx * dx + dy * dy + dz * dz < reach * reach) return false;
    }
    return true;
  };
  if (riser) {  // clear where it is and on its way up to z_hi, or left to LAMMPS
    const double h_up = 0.01 * radius / std::hypot(vh, v[2]);
    for (long k = 0;; ++k) {
      const double tk = std::min(t_up, static_cast<double>(k) * h_up);
      if (!clear_at(x[0] + v[0] * tk, x[1] + v[1] * tk, x[2] + v[2] * tk - 0.5 * gl0 * tk * tk)) return f;
      if (tk >= t_up) break;
    }
  }
  const double vmax = std::sqrt(u * u + vh * vh + 2.0 * gl * (z_hi - floor_z));
  const double h = 0.01 * radius / vmax;
  double tau = 0.0;
  for (long k = 1;; ++k) {
    const double tk = std::min(t_max, static_cast<double>(k) * h);
    if (!clear_at(x1 + v[0] * tk, y1 + v[1] * tk, z_hi - u * tk - 0.5 * gl * tk * tk)) break;
    tau = tk;
    if (tk >= t_max) break;
  }
  const double zp = z_hi - u * tau - 0.5 * gl * tau * tau;
  f.placed = true;
  f.x[0] = x1 + v[0] * tau;
  f.x[1] = y1 + v[1] * tau;
  f.x[0] -= box_x * std::floor(f.x[0] / box_x);
  f.x[1] -= box_y * std::floor(f.x[1] / box_y);
  f.x[2] = zp;
  f.v[0] = v[0];
  f.v[1] = v[1];
  f.v[2] = -launch_speed(v[2], x[2], zp, g, gravity_radius);
  f.time = t1 + tau;
  return f;
}

bool rises_past(double z, double vz, double top, double g, double radius) {
  return vz > 0 && std::isfinite(top) && ballistic_apex(launch_speed(vz, z, 0.0, g, radius), g, radius) > top;
}

FastForwardPlan fast_forward_all(const std::vector<double>& x, const std::vector<double>& v, const std::vector<double>& r,
                                 double top, double box_x, double box_y, double g, double gravity_radius,
                                 double gap_fraction) {
  const size_t n = r.size();
  std::vector<char> stays(n, 0);
  for (;;) {
    FastForwardPlan plan;
    std::vector<double> xs = x;
    std::vector<char> obstacle(n, 1);
    for (size_t i = 0; i < n; ++i)
      if ((x[3 * i + 2] > top || rises_past(x[3 * i + 2], v[3 * i + 2], top, g, gravity_radius)) && !stays[i])
        obstacle[i] = 0;
    bool grew = false;
    for (size_t i = 0; i < n && !grew; ++i) {
      if (obstacle[i]) continue;
      const FreeFlight f = fast_forward_flight(&x[3 * i], &v[3 * i], r[i], xs, r, obstacle, box_x, box_y, g,
                                               gravity_radius, gap_fraction * r[i]);
      if (!f.placed) {
        stays[i] = 1;  // it stays where it is: an obstacle for every placement, earlier ones too
        grew = true;
        continue;
      }
      for (int k = 0; k < 3; ++k) xs[3 * i + k] = f.x[k];
      obstacle[i] = 1;
      plan.moved.push_back(i);
      plan.flights.push_back(f);
      plan.longest = std::max(plan.longest, f.time);
    }
    if (grew) continue;
    for (size_t i = 0; i < n; ++i) plan.left += stays[i];
    return plan;
  }
}

}  // namespace rubblequake::dem

namespace rubblequake::dem {

ContactEnergy contact_sums(const std::vector<double>& x, const std::vector<double>& r, double Lx, double Ly,
                           double wall_z, double K, double kt, double mu, double cell) {
  ContactEnergy e;
  const size_t n = r.size();
  if (n == 0) return e;
  auto add = [&](double reff, double delta, double& sum) {
    e.max_overlap = std::max(e.max_overlap, delta);
    const double f = K * std::sqrt(reff) * std::pow(delta, 1.5);
    sum += 0.4 * f * delta;
    if (kt > 0) e.tangential_bound += mu * mu * f * f / (2.0 * kt);
  };
  double zmin = INFINITY;
  for (size_t i = 0; i < n; ++i) {
    zmin = std::min(zmin, x[3 * i + 2]);
    const double dw = r[i] - (x[3 * i + 2] - wall_z);
    if (dw > 0) {
      add(r[i], dw, e.wall);
      ++e.wall_contacts;
    }
  }
  if (!(cell > 0)) {
    // Twice the largest radius of the bulk (the radii up to 1.5 times the median): the fines'
    // cells hold one or two fines each, and a fine searches the 27 cells around its own.
    std::vector<double> sorted(r);
    std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
    const double median = sorted[n / 2];
    for (double ri : r)
      if (ri <= 1.5 * median) cell = std::max(cell, 2.0 * ri);
    if (!(cell > 0)) cell = 1.0;  // every radius zero: no contact, any cell
  }
  const int nx = std::max(1, static_cast<int>(Lx / cell)), ny = std::max(1, static_cast<int>(Ly / cell));
  const double wx = Lx / nx, wy = Ly / ny;
  auto wrap = [](double v, double L) { return v - L * std::floor(v / L); };
  std::vector<int> ci(n), cj(n), ck(n);
  std::vector<long> key(n);
  for (size_t i = 0; i < n; ++i) {
    ci[i] = std::min(nx - 1, static_cast<int>(wrap(x[3 * i], Lx) / wx));
    cj[i] = std::min(ny - 1, static_cast<int>(wrap(x[3 * i + 1], Ly) / wy));
    ck[i] = static_cast<int>((x[3 * i + 2] - zmin) / cell);
    key[i] = (static_cast<long>(ck[i]) * ny + cj[i]) * nx + ci[i];
  }
  // The grains in order of their cell, and each occupied cell's range in that order.
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return key[a] < key[b] || (key[a] == key[b] && a < b); });
  std::unordered_map<long, std::pair<size_t, size_t>> cells;
  cells.reserve(n);
  for (size_t b = 0; b < n;) {
    size_t end = b;
    while (end < n && key[order[end]] == key[order[b]]) ++end;
    cells.emplace(key[order[b]], std::make_pair(b, end));
    b = end;
  }
  std::vector<int> is, js;
  for (size_t i = 0; i < n; ++i) {
    // A partner j no larger than i is closer than 2 r_i: within ceil(2 r_i / w) cells each way,
    // each cell once (a box of fewer cells wraps onto itself).
    const int mx = static_cast<int>(std::ceil(2.0 * r[i] / wx)), my = static_cast<int>(std::ceil(2.0 * r[i] / wy)),
              mz = static_cast<int>(std::ceil(2.0 * r[i] / cell));
    is.clear();
    js.clear();
    for (int d = -mx; d <= mx && static_cast<int>(is.size()) < nx; ++d) {
      const int a = ((ci[i] + d) % nx + nx) % nx;
      if (std::find(is.begin(), is.end(), a) == is.end()) is.push_back(a);
    }
    for (int d = -my; d <= my && static_cast<int>(js.size()) < ny; ++d) {
      const int b = ((cj[i] + d) % ny + ny) % ny;
      if (std::find(js.begin(), js.end(), b) == js.end()) js.push_back(b);
    }
    for (int kk = std::max(0, ck[i] - mz); kk <= ck[i] + mz; ++kk)
      for (int jj : js)
        for (int ii : is) {
          const auto it = cells.find((static_cast<long>(kk) * ny + jj) * nx + ii);
          if (it == cells.end()) continue;
          for (size_t q = it->second.first; q < it->second.second; ++q) {
            const size_t j = order[q];
            if (!(r[j] < r[i] || (r[j] == r[i] && j > i))) continue;  // the pair is found from its larger grain
            const double rr = r[i] + r[j];
            const double dz = x[3 * j + 2] - x[3 * i + 2];
            if (std::abs(dz) >= rr) continue;
            double dx = x[3 * j] - x[3 * i], dy = x[3 * j + 1] - x[3 * i + 1];
            dx -= Lx * std::round(dx / Lx);
            dy -= Ly * std::round(dy / Ly);
            for (int ix = -1; ix <= 1; ++ix) {
              const double ex = dx + ix * Lx;
              if (std::abs(ex) >= rr) continue;
              for (int iy = -1; iy <= 1; ++iy) {
                const double ey = dy + iy * Ly;
                const double dist2 = ex * ex + ey * ey + dz * dz;
                if (dist2 >= rr * rr) continue;
                add(r[i] * r[j] / rr, rr - std::sqrt(dist2), e.pairs);
                ++e.pair_contacts;
              }
            }
          }
        }
  }
  return e;
}

namespace {
// Solid volume of a sphere (centre zc, radius r) between heights a and b.
double slice_volume(double zc, double r, double a, double b) {
  const double lo = std::max(a, zc - r), hi = std::min(b, zc + r);
  if (hi <= lo) return 0.0;
  auto F = [&](double z) {
    const double u = z - zc;
    return r * r * u - u * u * u / 3.0;
  };
  return M_PI * (F(hi) - F(lo));
}
}  // namespace

BedProfile measure_bed(const std::vector<double>& x, const std::vector<double>& r, const std::vector<int>& type,
                       double box_x, double box_y, double d_fine, double upper_layer, double wall_z, double z_low) {
  BedProfile out;
  Metrics& m = out.metrics;
  const double area = box_x * box_y;
  double zmax = 0.0;
  for (size_t i = 0; i < r.size(); ++i) zmax = std::max(zmax, x[3 * i + 2] + r[i]);
  m.zmax = zmax;
  const double dz = 0.5 * d_fine;
  const int nslices = static_cast<int>(std::ceil((zmax - z_low) / dz)) + 1;
  std::vector<double> solid(nslices, 0.0);
  for (size_t i = 0; i < r.size(); ++i) {
    const double zc = x[3 * i + 2];
    const int k0 = std::max(0, static_cast<int>((zc - r[i] - z_low) / dz));
    const int k1 = std::min(nslices - 1, static_cast<int>((zc + r[i] - z_low) / dz));
    for (int k = k0; k <= k1; ++k) solid[k] += slice_volume(zc, r[i], z_low + k * dz, z_low + (k + 1) * dz);
  }
  auto phi = [&](int k) { return solid[k] / (area * dz); };
  auto zc_of = [&](int k) { return z_low + (k + 0.5) * dz; };
  // The dense part of the bed: slices between the 25 % and 75 % quantiles of the solid volume
  // (robust also while the bed is in flight); its mean solid fraction is the core packing.
  std::vector<double> cum(nslices + 1, 0.0);
  for (int k = 0; k < nslices; ++k) cum[k + 1] = cum[k] + solid[k];
  const double total = cum[nslices];
  int q25 = 0, q75 = nslices - 1;
  while (q25 < nslices - 1 && cum[q25 + 1] < 0.25 * total) ++q25;
  while (q75 > 0 && cum[q75] > 0.75 * total) --q75;
  if (q75 < q25) q75 = q25;
  double sum = 0.0;
  for (int k = q25; k <= q75; ++k) sum += phi(k);
  const double core = sum / (q75 - q25 + 1);
  // Surface: first height above the 75 % quantile where the solid fraction falls below half
  // the core's; bottom: the same below the 25 % quantile (0, the wall's mean position, when
  // the bed rests on it).
  double surface = zmax;
  for (int k = q75 + 1; k < nslices; ++k)
    if (phi(k) < 0.5 * core) {
      const double p0 = phi(k - 1), p1 = phi(k), target = 0.5 * core;
      const double w = p0 > p1 ? std::clamp((p0 - target) / (p0 - p1), 0.0, 1.0) : 0.0;
      surface = zc_of(k - 1) + w * dz;
      break;
    }
  double bottom = 0.0;
  for (int k = q25 - 1; k >= 0; --k)
    if (phi(k) < 0.5 * core) {
      const double p0 = phi(k + 1), p1 = phi(k), target = 0.5 * core;
      const double w = p0 > p1 ? std::clamp((p0 - target) / (p0 - p1), 0.0, 1.0) : 0.0;
      bottom = zc_of(k + 1) - w * dz;
      break;
    }
  // Resting on the wall (or no gap found below the dense part): the bottom is the wall.
  if (bottom < wall_z + d_fine) bottom = wall_z;
  m.bottom = bottom;
  m.surface = surface;
  double zm = 0.0, zl = 0.0;
  long nm = 0, nl = 0;
  for (size_t i = 0; i < r.size(); ++i) {
    const double z = x[3 * i + 2];
    const bool upper = z > surface - upper_layer;
    if (type[i] == 2) {
      zm += z;
      ++nm;
      if (upper) ++m.medium_upper;
    } else if (type[i] == 3) {
      zl += z;
      ++nl;
      if (upper) ++m.large_upper;
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double depth = surface - bottom;
  m.depth = depth;
  m.zcom_medium = nm ? (zm / nm - bottom) / depth : nan;
  m.zcom_large = nl ? (zl / nl - bottom) / depth : nan;
  // Bulk packing below the surface, for the bed description.
  double below = 0.0;
  for (int k = 0; k < nslices; ++k)
    if (zc_of(k) < surface && zc_of(k) > bottom) below += solid[k];
  out.core_packing = core;
  out.bulk_packing = depth > 0 ? below / (area * depth) : 0.0;
  return out;
}

}  // namespace rubblequake::dem
