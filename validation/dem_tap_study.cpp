// Taps at one Gamma, followed to rest, on several beds, for several contact stiffnesses and time
// steps: the softening and time-step studies of the bin (docs/dem.md § 9, "Softening and the time
// step, measured").  Each variant is a stiffness scale s (ContactSpec::stiffness_scale: K and k_t
// times s; the time step follows, as the contact time of two fines over Steps per contact) and a
// time-step factor f (the step times f: Steps per contact over f), and a Cloud step factor c
// (--cloud-step: the flights' dilute clouds at c times the step; the bed is the one prepared for
// s and f, shared with c = 1, so the variants are one trajectory until the first cloud), and the
// quench of held taps on or off (--quench 0,1: Quench held taps, with --landed-hold; the bed shared
// too, one trajectory until the first held tap).  For each variant and each of B
// beds (seeds 12345, 12346, ..., or from --first-seed; or exactly the seeds of --seeds), the bed is
// prepared at rest at g_A with that variant's contacts
// and step, then shaken with T taps: one wall period each at --gamma (A = Gamma g / omega^2),
// `Between events = settle`, so that each tap is followed until the bed is at rest again.  After
// each tap the at-rest z-COM(M)/depth and the M and L boulders in the upper layer are recorded,
// with the run's largest overlap / d_S, its steps and its wall time.
//
// A variant keeps the outcome when, after every tap, its mean z-COM(M)/depth over the beds differs
// from the first variant's (the reference, normally s = 1, f = 1) by at most twice the
// reference's standard deviation between beds.  Each (variant, bed) result is kept in --work
// (result-<variant>-<seed>.txt) and reused by a later call with the same --work, so that a study
// grows by variants without running the reference again, and by beds: two processes (one core
// each) can run `--seeds A` and `--seeds B` into one --work, and `--seeds A,B` then prints the
// table of both from the kept results.  With one seed the table has no spread, and says so.  A variant the bin cannot run (a
// RunError: lost atoms at too large a time step, ...) is reported in its row; the others go on.  Prints a Markdown table per variant and, of the
// variants with f = 1, the softest that keeps the outcome; writes tap_study.csv into --work (one
// row per variant, bed and tap).
//   dem_tap_study [--preset ci|quarter-laptop|laptop] [--beds B] [--first-seed S | --seeds S1,S2,...] [--taps T] [--gamma G]
//                 [--frequency F] [--stiffness s1,s2,...] [--dt-factor f1,f2,...] [--cloud-step c1,c2,...] [--quench 0,1]
//                 [--box-height H] [--gravity-radius R] [--landed-fraction F] [--landed-hold S] [--fast-forward]
//                 [--quench-settle S] [--prep-contacts scaled|reference]
//                 [--work DIR]
// Defaults: ci, 3 beds, 3 taps, Gamma 101.35 (the paper's Gamma_3), f = 0.0197 Hz, stiffness 1,
// dt factor 1, the preset's box height, Gravity radius 0 (uniform g_A: a height-dependent field
// throws fines hundreds of metres up, beyond the presets' boxes; docs/dem.md § 4), Landed fraction
// 0 (each tap waits for every grain; > 0 ends it when the bed has landed), Landed hold 0 (S > 0:
// a tap may be taken S s after the bed has landed), no --fast-forward (Fast-forward flights: the
// last fines in free flight over a bed done are moved to it along their flights), no
// --quench-settle (S > 0: Quench settle time S for the variants with --quench 1, the quenched bed
// then followed freely to rest, at most S s), preparation contacts `scaled`.  Exit status 2 on bad options, before any work.
//
// --prep-contacts: the Earth-gravity settling of the preparation runs on the working contacts
// times Preparation/Stiffness factor (100).  `scaled` (the default, as `rubblequake`) softens them
// with the variant.  `reference` divides the factor by s, so that every variant settles on the
// same contacts (100 K) and step as the reference, and for s < 1 sets Preparation/Switch gravity
// to g s: the working contacts take over where their overlap under the bed's weight is that of K
// at g (at s = 0.01 the working contacts at Earth gravity lose grains through the wall either
// way, docs/dem.md § 9).  A variant's bed then differs from the reference's from the switch on.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "dem_study.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/dem/bin.h"

using namespace rubblequake;
using namespace rubblequake::dem;
namespace fs = std::filesystem;

namespace {

struct Variant {
  double stiffness = 1, dt_factor = 1, cloud = 1;
  bool quench = false;  ///< Quench held taps (--quench): the held taps brought to rest; the bed is shared
  /// The prepared bed's: a Cloud step factor changes only the flights after an event.
  std::string bed_label() const {
    std::ostringstream s;
    s << "s" << stiffness << "-f" << dt_factor;
    return s.str();
  }
  std::string label() const {
    std::ostringstream s;
    s << bed_label();
    if (cloud != 1) s << "-c" << cloud;
    if (quench) s << "-q";
    return s.str();
  }
};

struct BedRun {
  std::vector<double> zcom;   ///< at rest, before the first tap, then after each tap
  std::vector<long> m_upper, l_upper;
  long escaped = 0, steps = 0, taps_not_at_rest = 0;
  double max_overlap_over_d = 0, timestep = 0, wall = 0, run_time = 0;
};

// One bed's result as a line of numbers: zcom, m_upper, l_upper per sample, then the scalars.
void save(const BedRun& r, const fs::path& f) {
  std::ofstream o(f.string() + ".tmp");
  o.precision(17);
  o << r.zcom.size();
  for (std::size_t t = 0; t < r.zcom.size(); ++t) o << " " << r.zcom[t] << " " << r.m_upper[t] << " " << r.l_upper[t];
  o << " " << r.escaped << " " << r.steps << " " << r.taps_not_at_rest << " " << r.max_overlap_over_d << " " << r.timestep
    << " " << r.wall << " " << r.run_time << "\n";
  o.close();
  fs::rename(f.string() + ".tmp", f);
}
bool load(BedRun& r, const fs::path& f, std::size_t samples) {
  std::ifstream in(f);
  std::size_t n = 0;
  if (!(in >> n) || n != samples) return false;
  r.zcom.resize(n);
  r.m_upper.resize(n);
  r.l_upper.resize(n);
  for (std::size_t t = 0; t < n; ++t) in >> r.zcom[t] >> r.m_upper[t] >> r.l_upper[t];
  in >> r.escaped >> r.steps >> r.taps_not_at_rest >> r.max_overlap_over_d >> r.timestep >> r.wall >> r.run_time;
  return static_cast<bool>(in);
}

DemParameters variant_parameters(const std::string& box_name, unsigned seed, const Variant& v, double box_height,
                                 double gravity_radius, double landed_fraction, double landed_hold, bool fast_forward,
                                 bool prep_reference, double quench_settle) {
  DemParameters p = study::box(box_name, seed);
  p.contact.stiffness_scale *= v.stiffness;
  if (prep_reference) {
    p.prep.stiffness_factor /= v.stiffness;
    if (v.stiffness < 1) p.prep.switch_gravity = p.prep.gravity * v.stiffness;
  }
  if (p.shake.timestep > 0)
    p.shake.timestep *= v.dt_factor;
  else
    p.shake.steps_per_contact /= v.dt_factor;
  p.shake.cloud_step_factor = v.cloud;
  p.shake.between_events = "settle";
  if (box_height > 0) p.bed.box_height = box_height;
  p.shake.gravity_radius = gravity_radius;
  p.shake.landed_fraction = landed_fraction;
  p.shake.landed_hold = landed_hold;
  p.shake.fast_forward_flights = fast_forward;
  p.shake.quench_held_taps = v.quench;
  p.shake.quench_settle = v.quench ? quench_settle : 0.0;
  p.validate();
  return p;
}

ShakingSchedule taps(int n, double gamma, double frequency, double g) {
  ShakingSchedule s;
  s.kind = "manual";
  s.gravity = g;
  const double omega = 2 * M_PI * frequency;
  for (int k = 0; k < n; ++k) {
    ShakingEvent e;
    e.start = k / frequency;  // start times only order the events; each is followed to rest
    e.frequency = frequency;
    e.amplitude = gamma * g / (omega * omega);
    e.gamma = gamma;
    e.duration = 1.0 / frequency;
    e.energy = 1.0;
    s.events.push_back(e);
  }
  return s;
}

double parse_double(const std::string& option, const std::string& text, double lo, double hi, const std::string& allowed) {
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(x >= lo && x <= hi)) throw InputError(option, "'" + text + "'", allowed);
  return x;
}

// --seeds: comma-separated distinct bed seeds 0 ... 2147483647, in the order given.
std::vector<unsigned> seed_list(const std::string& option, const std::string& text) {
  const std::string allowed = "comma-separated distinct integers 0 ... 2147483647 (bed seeds)";
  std::vector<unsigned> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const bool digits = !item.empty() && item.size() <= 10 &&
                        std::all_of(item.begin(), item.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (!digits || std::stoll(item) > 2147483647LL) throw InputError(option, "'" + text + "'", allowed);
    const auto s = static_cast<unsigned>(std::stoll(item));
    if (std::find(v.begin(), v.end(), s) != v.end()) throw InputError(option, "'" + text + "' repeats " + item, allowed);
    v.push_back(s);
  }
  if (v.empty() || text.back() == ',') throw InputError(option, "'" + text + "'", allowed);
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::string box_name = "ci", work = "tap_study";
    int beds = 3, ntaps = 3;
    unsigned first_seed = 12345u;  // beds first_seed, first_seed + 1, ... (a second process can take the later beds)
    double gamma = 101.35, frequency = 0.0197, box_height = 0, gravity_radius = 0, landed_fraction = 0, landed_hold = 0, quench_settle = 0;
    bool fast_forward = false;
    bool prep_reference = false, beds_given = false, first_given = false;
    std::vector<unsigned> seeds;  // --seeds; otherwise first_seed, first_seed + 1, ... (--beds of them)
    std::vector<double> stiffness = {1.0}, dt_factors = {1.0}, clouds = {1.0};
    std::vector<bool> quenches = {false};
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw InputError(a, "needs a value", "see the header of dem_tap_study.cpp");
        return argv[++i];
      };
      if (a == "--preset") box_name = value();
      else if (a == "--first-seed") {
        first_seed = static_cast<unsigned>(parse_double(a, value(), 0, 2147483647, "a bed seed >= 0"));
        first_given = true;
      } else if (a == "--beds") {
        beds = static_cast<int>(parse_double(a, value(), 2, 50,
                                             "an integer 2 ... 50 (the spread needs two; one bed: --seeds S)"));
        beds_given = true;
      } else if (a == "--seeds") seeds = seed_list(a, value());
      else if (a == "--taps") ntaps = static_cast<int>(parse_double(a, value(), 1, 1000, "an integer 1 ... 1000"));
      else if (a == "--gamma") gamma = parse_double(a, value(), 1e-3, 1e4, "1e-3 ... 1e4");
      else if (a == "--frequency") frequency = parse_double(a, value(), 1e-4, 100, "1e-4 ... 100 Hz");
      else if (a == "--stiffness") stiffness = study::positive_list(a, value());
      else if (a == "--dt-factor") dt_factors = study::positive_list(a, value());
      else if (a == "--cloud-step") clouds = study::positive_list(a, value());
      else if (a == "--quench") {
        quenches.clear();
        std::stringstream list(value());
        for (std::string item; std::getline(list, item, ',');) {
          if (item != "0" && item != "1") throw InputError(a, "'" + item + "'", "0 (off), 1 (on) or 0,1 (both, paired on one bed)");
          quenches.push_back(item == "1");
        }
        if (quenches.empty()) throw InputError(a, "an empty list", "0 (off), 1 (on) or 0,1 (both, paired on one bed)");
      }
      else if (a == "--box-height") box_height = parse_double(a, value(), 1, 1e5, "1 ... 1e5 m");
      else if (a == "--gravity-radius") gravity_radius = parse_double(a, value(), -1, 1e7, "-1 (auto), 0 (uniform) or R > 0 m");
      else if (a == "--landed-fraction") landed_fraction = parse_double(a, value(), 0, 0.1, "0 ... 0.1");
      else if (a == "--landed-hold") landed_hold = parse_double(a, value(), 0, 1e7, "0 ... 1e7 s");
      else if (a == "--fast-forward") fast_forward = true;
      else if (a == "--quench-settle") quench_settle = parse_double(a, value(), 0, 1e5, "0 ... 1e5 s");
      else if (a == "--work") work = value();
      else if (a == "--prep-contacts") {
        const std::string m = value();
        if (m != "scaled" && m != "reference") throw InputError(a, "'" + m + "'", "scaled, reference");
        prep_reference = m == "reference";
      }
      else
        throw InputError(a, "unknown option",
                         "--preset --beds --first-seed --seeds --taps --gamma --frequency --stiffness --dt-factor --cloud-step --quench "
                         "--box-height --gravity-radius --landed-fraction --landed-hold --fast-forward --quench-settle --prep-contacts --work");
    }
    if (!seeds.empty() && (beds_given || first_given))
      throw InputError("--seeds", "given with " + std::string(beds_given ? "--beds" : "--first-seed"),
                       "either --seeds S1,S2,... or --beds B [--first-seed S]");
    if (seeds.empty())
      for (int b = 0; b < beds; ++b) seeds.push_back(first_seed + static_cast<unsigned>(b));
    beds = static_cast<int>(seeds.size());
    first_seed = seeds.front();
    std::vector<Variant> variants;
    for (double s : stiffness)
      for (double f : dt_factors)
        for (double c : clouds)
          for (bool q : quenches) variants.push_back({s, f, c, q});
    // Every variant's parameters checked before any work (a stiffness or step out of range).
    if (quench_settle > 0 && std::find(quenches.begin(), quenches.end(), true) == quenches.end())
      throw InputError("--quench-settle", "given without --quench 1", "with --quench 1 or 0,1 (it settles the quenched taps)");
    for (const auto& v : variants) variant_parameters(box_name, first_seed, v, box_height, gravity_radius, landed_fraction, landed_hold,
                                                         fast_forward, prep_reference, quench_settle);
    fs::create_directories(work);
    {  // one study per --work: its kept results hold for these settings only
      std::ostringstream settings;
      settings.precision(17);
      settings << "preset " << box_name << " taps " << ntaps << " gamma " << gamma << " frequency " << frequency
               << " box_height " << box_height << " gravity_radius " << gravity_radius
               << (landed_fraction > 0 ? " landed_fraction " + std::to_string(landed_fraction) : std::string())
               << (landed_hold > 0 ? " landed_hold " + std::to_string(landed_hold) : std::string())
               << (fast_forward ? " fast_forward" : "")
               << (quench_settle > 0 ? " quench_settle " + std::to_string(quench_settle) : std::string())
               << (prep_reference ? " prep_contacts reference" : "") << "\n";
      const fs::path f = fs::path(work) / "study.txt";
      std::string kept;
      if (std::ifstream in(f); in) std::getline(in, kept);
      if (!kept.empty() && kept + "\n" != settings.str())
        throw InputError("--work", "'" + work + "' holds a study of other settings (" + kept + ")",
                         "a new directory, or the same --preset --taps --gamma --frequency --box-height --gravity-radius "
                         "--landed-fraction --landed-hold --fast-forward --quench-settle --prep-contacts");
      std::ofstream(f) << settings.str();
    }

    const auto t_start = std::chrono::steady_clock::now();
    std::vector<std::vector<BedRun>> runs(variants.size());
    std::vector<std::string> failed(variants.size());  // why a variant has no result (its first failure)
    for (std::size_t k = 0; k < variants.size(); ++k) {
      const Variant& v = variants[k];
      for (int b = 0; b < beds && failed[k].empty(); ++b) try {
        const unsigned seed = seeds[static_cast<std::size_t>(b)];
        const DemParameters p = variant_parameters(box_name, seed, v, box_height, gravity_radius, landed_fraction, landed_hold,
                                                  fast_forward, prep_reference, quench_settle);
        const std::string tag = v.label() + "-" + std::to_string(seed);
        const fs::path bed_dir = fs::path(work) / ("bed-" + v.bed_label() + "-" + std::to_string(seed));
        const fs::path result = fs::path(work) / ("result-" + tag + ".txt");
        {
          BedRun kept;
          if (load(kept, result, static_cast<std::size_t>(ntaps) + 1)) {
            std::fprintf(stderr, "%s bed %u: kept from %s\n", v.label().c_str(), seed, result.string().c_str());
            runs[k].push_back(kept);
            continue;
          }
        }
        if (!fs::exists(bed_dir / "bed.json")) {
          Bin prep(p, (fs::path(work) / ("prep-" + tag)).string());
          const BedDescription d = prep.prepare();
          prep.save_bed(bed_dir.string());
          std::fprintf(stderr, "%s bed %u: %ld S, %ld M, %ld L, depth %.4g m, at rest (KE ratio %.3g)\n", v.label().c_str(),
                       seed, d.counts[0], d.counts[1], d.counts[2], d.surface, d.prep_ke_ratio);
        }
        Bin bin(p, (fs::path(work) / ("run-" + tag)).string());
        bin.load_bed(bed_dir.string());
        BedRun r;
        const Metrics before = bin.measure();
        r.zcom.push_back(before.zcom_medium);
        r.m_upper.push_back(before.medium_upper);
        r.l_upper.push_back(before.large_upper);
        Hooks hooks;
        hooks.log = [&](const std::string& line) { std::fprintf(stderr, "%s bed %u: %s\n", v.label().c_str(), seed, line.c_str()); };
        const ShakeResult s = bin.shake(taps(ntaps, gamma, frequency, p.shake.gravity), hooks);
        for (const Tap& t : s.taps) {
          r.zcom.push_back(t.metrics.zcom_medium);
          r.m_upper.push_back(t.metrics.medium_upper);
          r.l_upper.push_back(t.metrics.large_upper);
        }
        r.escaped = s.escaped[0] + s.escaped[1] + s.escaped[2];
        r.steps = s.steps;
        r.taps_not_at_rest = s.taps_not_at_rest;
        r.max_overlap_over_d = s.max_overlap_over_d;
        r.timestep = s.timestep;
        r.wall = s.wall_seconds;
        r.run_time = s.run_time;
        std::fprintf(stderr, "%s bed %u: z-COM(M)/depth %.4g -> %.4g after %zu taps, %ld steps of %.4g s, %.0f s wall\n",
                     v.label().c_str(), seed, r.zcom.front(), r.zcom.back(), s.taps.size(), r.steps, r.timestep, r.wall);
        save(r, result);
        runs[k].push_back(r);
      } catch (const RunError& e) {
        // A variant the bin cannot run (lost atoms at too large a step, ...) is a result of the
        // study: reported in its row, and the other variants go on.
        failed[k] = "bed " + std::to_string(seeds[static_cast<std::size_t>(b)]) + ": " + e.what();
        std::fprintf(stderr, "%s failed: %s\n", v.label().c_str(), failed[k].c_str());
      }
    }
    if (!failed.empty() && !failed[0].empty()) throw RunError("the reference variant failed: " + failed[0]);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

    std::ofstream csv(fs::path(work) / "tap_study.csv");
    std::string seed_text;
    for (unsigned sd : seeds) seed_text += (seed_text.empty() ? "" : ",") + std::to_string(sd);
    csv << "# dem_tap_study --preset " << box_name << " --seeds " << seed_text << " --taps " << ntaps << " --gamma " << gamma
        << " --frequency " << frequency << " --gravity-radius " << gravity_radius << " --landed-fraction "
        << landed_fraction << " --landed-hold " << landed_hold << (fast_forward ? " --fast-forward" : "")
        << (quench_settle > 0 ? " --quench-settle " + std::to_string(quench_settle) : std::string()) << " --prep-contacts " << (prep_reference ? "reference" : "scaled") << "\n"
        << "stiffness_scale,dt_factor,bed_seed,tap,zcom_medium,medium_upper,large_upper,timestep_s,steps,wall_s,"
           "max_overlap_over_d_s,escaped,taps_not_at_rest,cloud_step,quench\n";
    // zcom over beds after tap t (0 = before the first)
    auto zcoms = [&](std::size_t k, std::size_t t) {
      std::vector<double> z;
      for (const auto& r : runs[k])
        if (t < r.zcom.size()) z.push_back(r.zcom[t]);
      return z;
    };
    std::printf("| stiffness scale | dt factor | cloud step | quench | time step (s) | steps per tap | wall per tap (s) | largest overlap / d_S |");
    for (int t = 0; t <= ntaps; ++t) std::printf(t == 0 ? " z-COM(M)/depth at rest |" : " after tap %d |", t);
    std::printf(" M, L in the upper layer after the last tap | escaped | keeps the outcome? |\n|---|---|---|---|---|---|---|---|");
    for (int t = 0; t <= ntaps; ++t) std::printf("---|");
    std::printf("---|---|---|\n");
    double softest = 0;
    for (std::size_t k = 0; k < variants.size(); ++k) {
      const Variant& v = variants[k];
      if (!failed[k].empty()) {
        std::printf("| %.4g | %.4g | %.4g | %s | failed: %s |\n", v.stiffness, v.dt_factor, v.cloud, v.quench ? "on" : "off",
                    failed[k].c_str());
        continue;
      }
      double steps = 0, wall_v = 0, dt = 0, overlap = 0, m_last = 0, l_last = 0;
      long escaped = 0, not_at_rest = 0;
      for (const auto& r : runs[k]) {
        steps += static_cast<double>(r.steps) / (ntaps * beds);
        wall_v += r.wall / (ntaps * beds);
        dt = r.timestep;
        overlap = std::max(overlap, r.max_overlap_over_d);
        m_last += static_cast<double>(r.m_upper.back()) / beds;
        l_last += static_cast<double>(r.l_upper.back()) / beds;
        escaped += r.escaped;
        not_at_rest += r.taps_not_at_rest;
        for (std::size_t t = 0; t < r.zcom.size(); ++t)
          csv << v.stiffness << "," << v.dt_factor << "," << seeds[static_cast<std::size_t>(&r - runs[k].data())] << "," << t << "," << r.zcom[t]
              << "," << r.m_upper[t] << "," << r.l_upper[t] << "," << r.timestep << "," << r.steps << "," << r.wall << ","
              << r.max_overlap_over_d << "," << r.escaped << "," << r.taps_not_at_rest << "," << v.cloud << "," << v.quench << "\n";
      }
      bool keeps = beds > 1;  // one bed has no spread to compare against
      std::string worst = beds > 1 ? "" : "one bed: no spread";
      for (int t = 1; t <= ntaps && beds > 1; ++t) {
        const double d = study::mean(zcoms(k, t)) - study::mean(zcoms(0, t));
        const double band = 2 * study::sdev(zcoms(0, t));
        if (std::fabs(d) > band) {
          keeps = false;
          char b[96];
          std::snprintf(b, sizeof b, "no: tap %d off by %+.3g (band %.2g)", t, d, band);
          if (worst.empty()) worst = b;
        }
      }
      if (k > 0 && keeps && v.dt_factor == 1.0 && v.cloud == 1.0 && !v.quench && (softest == 0 || v.stiffness < softest)) softest = v.stiffness;
      std::printf("| %.4g | %.4g | %.4g | %s | %.4g | %.4g | %.1f | %.3g |", v.stiffness, v.dt_factor, v.cloud, v.quench ? "on" : "off", dt,
                  steps, wall_v, overlap);
      for (int t = 0; t <= ntaps; ++t) std::printf(" %.3f +- %.3f |", study::mean(zcoms(k, t)), study::sdev(zcoms(k, t)));
      std::printf(" %.2g, %.2g | %ld | %s |\n", m_last, l_last, escaped,
                  k == 0 ? "reference" : keeps ? "yes" : worst.c_str());
      if (not_at_rest > 0) std::printf("(variant %s: %ld taps ended at their settling limit, not at rest)\n", v.label().c_str(), not_at_rest);
    }
    std::printf("\n%d bed%s (seeds %s) of the '%s' box, %d taps of one period at Gamma = %.5g, f = %.4g Hz, Gravity radius %.4g; "
                "%.0f s wall in all.\n",
                beds, beds > 1 ? "s" : "", seed_text.c_str(), box_name.c_str(), ntaps, gamma, frequency, gravity_radius, wall);
    if (beds < 2)
      std::printf("One bed gives no spread: run the other beds into the same --work (--seeds B), then call again with "
                  "--seeds of all of them.\n");
    else if (variants.size() > 1 && variants[0].dt_factor == 1.0) {
      if (softest > 0)
        std::printf("Softest stiffness scale (dt factor 1) that keeps the outcome of %.4g: %.4g\n", variants[0].stiffness, softest);
      else
        std::printf("No softer stiffness scale (dt factor 1) keeps the outcome of %.4g\n", variants[0].stiffness);
    }
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "dem_tap_study: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dem_tap_study: error: %s\n", e.what());
    return 1;
  }
}
