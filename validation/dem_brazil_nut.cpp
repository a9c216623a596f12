// Brazil-nut validation of the bin: a 0.75 m intruder at the bottom of a bed of 0.25 m fines,
// shaken vertically at Earth gravity, rises to the surface at Gamma = 3 and A = d (fines), and
// does not at Gamma = 0.5.  Earth gravity and 100x stiffer contacts keep the run short (the
// overlap at the base speed A omega = 2.7 m/s stays ~3 % of a fine's radius).  Prints one line
// per case and exits 1 if either expectation fails.
//   dem_brazil_nut [--cycles N] [--work DIR] [--seed N] [--stiffness-scale S] [--rise-only]
// (--stiffness-scale 10 with --rise-only over several seeds: the softened-contact comparison.)
//
// Similarity (--similarity G [--seeds N]): the Gamma = 3 run again at gravity G (the asteroid's
// g_A = 8.5e-5 m/s^2) with every quantity scaled to keep it dimensionally the same, s = G / 9.81:
// gravity x s, contact stiffness x s (a Hertz overlap under a grain's weight, (m g / K)^(2/3),
// unchanged over d), f x sqrt(s), time step and output interval x 1/sqrt(s); lengths, masses,
// restitution and friction as they are.  Both runs start from one bed prepared at Earth g, its
// velocities zeroed: a bed at rest under g and K is at rest under s g and s K.  The low-g run then
// repeats the Earth run to rounding until chaos parts them; its outcome must lie within the
// spread between seeds of the Earth runs.  Exits 1 if it does not.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "rubblequake/core/errors.h"
#include "rubblequake/dem/bin.h"
#include "rubblequake/dem/lammps.h"

using namespace rubblequake;
using namespace rubblequake::dem;

namespace {
double g_scale = 100.0;
DemParameters bed(unsigned seed) {
  DemParameters p = preset("ci");
  p.bed.classes = {{"S", 0.25, 260}, {"M", 0.75, 1}, {"L", 1.5, 0}};
  p.bed.box_x = p.bed.box_y = 1.5;
  p.bed.box_height = 8.0;
  p.bed.seed = seed;
  p.bed.boulders_at_bottom = true;
  p.contact.stiffness_scale = g_scale;
  p.prep.stiffness_factor = 1.0;
  p.prep.rotate = false;  // keep the intruder at the bottom
  p.prep.final_gravity = 9.81;
  p.prep.final_relax_time = 2.0;
  p.shake.gravity = 9.81;
  p.shake.between_events = "immediate";
  p.shake.budget_time = 0.0;
  p.shake.upper_layer = 0.75;  // one intruder diameter
  return p;
}

struct Outcome {
  double z0, z1, rise;
  long upper;
};

// Gamma at A = d of the fines for `cycles` wall cycles at gravity g; f is its frequency.
ShakingSchedule schedule(double gamma, double g, double cycles, double& f) {
  const double amplitude = 0.25;  // A = d of the fines
  f = std::sqrt(gamma * g / amplitude) / (2 * M_PI);
  ShakingSchedule s;
  s.kind = "manual";
  s.gravity = g;
  ShakingEvent e;
  e.frequency = f;
  e.amplitude = amplitude;
  e.gamma = gamma;
  e.duration = cycles / f;
  e.energy = 1.0;
  s.events.push_back(e);
  return s;
}

Outcome run(double gamma, double cycles, const std::string& work, unsigned seed) {
  DemParameters p = bed(seed);
  double f = 0.0;
  const ShakingSchedule s = schedule(gamma, p.shake.gravity, cycles, f);
  const double amplitude = s.events[0].amplitude;
  p.shake.output_interval = 1.0 / f;
  Bin bin(p, work);
  bin.prepare();
  const ShakeResult r = bin.shake(s);
  Outcome o{r.series.front().zcom_medium, r.series.back().zcom_medium, 0.0, r.series.back().medium_upper};
  o.rise = o.z1 - o.z0;
  std::printf("Gamma = %.2f, A = %.2f m, f = %.3f Hz, %.0f cycles, dt = %.3g s, %ld steps: z-COM(intruder)/depth "
              "%.3f -> %.3f (rise %.3f), in the upper layer: %ld, wall %.1f s\n",
              gamma, amplitude, f, cycles, r.timestep, r.steps, o.z0, o.z1, o.rise, o.upper, r.wall_seconds);
  std::printf("  z-COM series:");
  for (const auto& m : r.series) std::printf(" %.3f", m.zcom_medium);
  std::printf("\n");
  return o;
}
}  // namespace

// One Gamma = 3 shake of the bed in bed_dir, at gravity g with the system scaled by s = g / 9.81.
struct Shaken {
  std::vector<double> zcom;  // z-COM(intruder)/depth once per wall cycle
  double rise = 0, work_per_weight = 0, wall = 0, dt = 0;
  long upper = 0, steps = 0;
};
Shaken shake_scaled(unsigned seed, const std::string& bed_dir, const std::string& work, double g, double dt_earth,
                    double cycles, double perturbation = 0.0) {
  const double s = g / 9.81;
  DemParameters p = bed(seed);
  p.shake.gravity = g;
  p.prep.gravity *= s;
  p.prep.final_gravity *= s;
  p.contact.stiffness_scale *= s * (1.0 + perturbation);
  p.shake.timestep = dt_earth / std::sqrt(s);
  double f = 0.0;
  const ShakingSchedule sched = schedule(3.0, g, cycles, f);
  p.shake.output_interval = 1.0 / f;
  Bin bin(p, work);
  bin.load_bed(bed_dir);
  bin.lammps().command("velocity all set 0 0 0 units box");  // at rest in either system
  bin.lammps().command("set group all omega 0 0 0");
  const ShakeResult r = bin.shake(sched);
  Shaken o;
  for (const auto& m : r.series) o.zcom.push_back(m.zcom_medium);
  // The outcome: z-COM over the last quarter of the cycles, less the start (one sample a cycle, at
  // the same phase of the wall, averaged over the flights' scatter).
  const size_t n = o.zcom.size(), from = n - std::max<size_t>(1, (n - 1) / 4);
  double late = 0.0;
  for (size_t i = from; i < n; ++i) late += o.zcom[i];
  o.rise = late / static_cast<double>(n - from) - o.zcom.front();
  o.upper = r.series.back().medium_upper;
  double mass = 0.0;
  for (double m : bin.lammps().gather("rmass", 1)) mass += m;
  o.work_per_weight = r.wall_work / (mass * g * 0.25);  // the wall's work over m g d_S: the same in both systems
  o.steps = r.steps;
  o.dt = r.timestep;
  o.wall = r.wall_seconds;
  return o;
}

double mean(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m += x;
  return m / static_cast<double>(v.size());
}
double sdev(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

// The similarity check over `seeds` beds (seeds first_seed, first_seed + 1, ...).
int similarity(double g, int seeds, unsigned first_seed, double cycles, const std::string& work) {
  std::vector<double> rise_e, rise_a;
  bool early_ok = true;
  std::printf("similarity: Gamma = 3, A = d_S, %.0f cycles at g = 9.81 and at g = %.4g m/s^2 (s = %.4g), %d beds\n",
              cycles, g, g / 9.81, seeds);
  std::printf("| seed | dt Earth / low g (s) | steps | z-COM/depth: Earth, start -> last quarter | low g | first cycle "
              "differing by > 1e-6 | largest difference | wall work / (m g d_S): Earth, low g |\n"
              "|---|---|---|---|---|---|---|---|\n");
  for (int k = 0; k < seeds; ++k) {
    const unsigned seed = first_seed + static_cast<unsigned>(k);
    const std::string dir = work + "/seed-" + std::to_string(seed);
    DemParameters p = bed(seed);
    double dt = 0.0;
    {
      Bin prep(p, dir + "/prep");
      prep.prepare();
      prep.save_bed(dir + "/bed");
      dt = prep.timestep();
    }
    const Shaken e = shake_scaled(seed, dir + "/bed", dir + "/earth", 9.81, dt, cycles);
    const Shaken a = shake_scaled(seed, dir + "/bed", dir + "/low-g", g, dt, cycles);
    // The chaos control: the Earth run again with the contacts stiffer by 1e-12 (a difference of
    // the size of rounding): how soon do two runs that should be the same part by themselves?
    const Shaken c = shake_scaled(seed, dir + "/bed", dir + "/control", 9.81, dt, cycles, 1e-12);
    auto parting = [](const Shaken& x, const Shaken& y, double& largest) {
      size_t first = x.zcom.size();
      largest = 0.0;
      for (size_t i = 0; i < std::min(x.zcom.size(), y.zcom.size()); ++i) {
        const double d = std::abs(x.zcom[i] - y.zcom[i]);
        if (d > 1e-6 && first == x.zcom.size()) first = i;
        largest = std::max(largest, d);
      }
      return first;
    };
    double largest = 0.0, largest_c = 0.0;
    const size_t first = parting(e, a, largest), first_c = parting(e, c, largest_c);
    if (first < 2) early_ok = false;  // the first wall cycle must repeat to rounding
    std::printf("  after the first cycle: z-COM/depth differs by %.3g (low g), %.3g (control)\n",
                std::abs(e.zcom.at(1) - a.zcom.at(1)), std::abs(e.zcom.at(1) - c.zcom.at(1)));
    auto cycle_text = [&](size_t i) { return i < e.zcom.size() ? std::to_string(i) : std::string("none"); };
    std::printf("| %u | %.4g / %.4g | %ld / %ld | %.3f -> %.3f | %.3f -> %.3f | %s (control %s) | %.3g (control %.3g) | "
                "%.6g, %.6g |\n",
                seed, e.dt, a.dt, e.steps, a.steps, e.zcom.front(), e.zcom.front() + e.rise, a.zcom.front(),
                a.zcom.front() + a.rise, cycle_text(first).c_str(), cycle_text(first_c).c_str(), largest, largest_c,
                e.work_per_weight, a.work_per_weight);
    std::printf("  Earth z-COM per cycle:");
    for (double z : e.zcom) std::printf(" %.3f", z);
    std::printf("\n  low-g z-COM per cycle:");
    for (double z : a.zcom) std::printf(" %.3f", z);
    std::printf("\n");
    rise_e.push_back(e.rise);
    rise_a.push_back(a.rise);
  }
  const double me = mean(rise_e), ma = mean(rise_a), se = sdev(rise_e);
  std::printf("rise of z-COM/depth: Earth %.3f +- %.3f, low g %.3f +- %.3f (mean +- sample sd over %d beds); "
              "difference of the means %.3f\n",
              me, se, ma, sdev(rise_a), seeds, ma - me);
  // Within the spread between seeds: the means differ by less than twice the Earth runs' standard
  // deviation.
  // (With one bed there is no spread: only the repeat of the first cycle is checked, the test's case.)
  const bool ok = early_ok && (seeds < 2 || std::abs(ma - me) <= 2.0 * se);
  std::printf("%s\n", ok ? "PASS: the low-gravity run repeats the Earth run within the spread between beds"
                         : "FAIL: the scaled run departs from the Earth run");
  return ok ? 0 : 1;
}

int main(int argc, char** argv) {
  double cycles = 40;
  double similarity_g = 0.0;
  int seeds = 3;
  unsigned seed = 3;
  std::string work = (std::filesystem::temp_directory_path() / "rq_dem_brazil_nut").string();
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--cycles")) cycles = std::atof(argv[i + 1]);
    if (!std::strcmp(argv[i], "--work")) work = argv[i + 1];
    if (!std::strcmp(argv[i], "--seed")) seed = static_cast<unsigned>(std::atoi(argv[i + 1]));
    if (!std::strcmp(argv[i], "--stiffness-scale")) g_scale = std::atof(argv[i + 1]);
    if (!std::strcmp(argv[i], "--similarity")) similarity_g = std::atof(argv[i + 1]);
    if (!std::strcmp(argv[i], "--seeds")) seeds = std::atoi(argv[i + 1]);
  }
  if (similarity_g != 0.0) {
    if (!(similarity_g > 0.0) || similarity_g > 9.81 || seeds < 1) {
      std::fprintf(stderr, "dem_brazil_nut: error: --similarity G needs 0 < G <= 9.81 m/s^2 and --seeds N >= 1\n");
      return 2;
    }
    try {
      return similarity(similarity_g, seeds, seed, cycles, work);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "dem_brazil_nut: error: %s\n", e.what());
      return 2;
    }
  }
  bool rise_only = false;
  for (int i = 1; i < argc; ++i) rise_only = rise_only || !std::strcmp(argv[i], "--rise-only");
  try {
    const Outcome shaken = run(3.0, cycles, work + "/gamma3", seed);
    if (rise_only) return 0;  // the softened-contact comparison runs Gamma = 3 only
    const Outcome calm = run(0.5, std::min(cycles, 10.0), work + "/gamma05", seed);
    // Expectations (issue 9): at Gamma = 3 the intruder reaches the upper layer, at Gamma < 1
    // it stays where it was (the base never lets go of the bed: |rise| < 0.05 of the depth).
    const bool ok = shaken.upper == 1 && shaken.rise > 0.2 && std::abs(calm.rise) < 0.05;
    std::printf("%s\n", ok ? "PASS: the intruder rises at Gamma = 3 and stays at Gamma = 0.5"
                           : "FAIL: Brazil-nut expectation not met");
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dem_brazil_nut: error: %s\n", e.what());
    return 2;
  }
}
