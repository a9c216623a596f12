// The quiet threshold of the bin (docs/dem.md § 4, "Quiet events"): the largest Gamma at the wall
// whose shaking cannot be told from no shaking at all.  Each of B beds, prepared at rest at g_A,
// is shaken at each Gamma of a list for N cycles of one event (f = 0.0197 Hz unless --frequency)
// and, as a control, for the same time with amplitude 0 (the same program, the wall still).  For
// each run, against the bed before it:
//   * the largest grain displacement / d_S and the mean displacement (m), minimum image in x, y;
//   * the fraction of the bed's contacts broken at the end: a contact is a pair whose surfaces are
//     closer than kGap (r_i + r_j), 1e-3 of the diameter sum (0.25 mm for two fines, far above the
//     overlaps of a bed at rest at g_A), and it is broken when that gap is exceeded at the end;
//   * the change of z-COM(M)/depth.
// A Gamma is distinguishable from the control when, for some measure, its mean over the beds
// exceeds the control's mean by more than 2 standard deviations between beds (or by more than 10 %
// of the control's mean where the beds agree closer than that).  One-sided: shaking adds motion,
// and a shaken bed that moved less than the control is the spread between runs, not a signal.  Prints a Markdown table and the largest
// such Gamma below the first distinguishable one, with its peak wall speed Gamma g / (2 pi f), the
// measure of `Quiet speed`; writes quiet_threshold.csv into --work.
//   dem_quiet_threshold [--preset ci|quarter-laptop] [--beds B] [--gammas 0.1,0.3,0.5,0.8]
//                       [--cycles N] [--frequency F] [--work DIR]
// `quarter-laptop` is the box of the issue: the laptop bed's depth on a quarter of its area
// (2,500 S, 3 M, 1 L in 4.5 m x 4.5 m).  Exit status 2 on bad options.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "rubblequake/core/errors.h"
#include "rubblequake/dem/bin.h"
#include "rubblequake/dem/lammps.h"
#include "dem_study.h"

using namespace rubblequake;
using namespace rubblequake::dem;
namespace fs = std::filesystem;

namespace {

DemParameters bed_parameters(const std::string& preset_name, unsigned seed) {
  if (preset_name == "laptop") throw InputError("--preset", "'laptop'", "ci | quarter-laptop");
  DemParameters p = study::box(preset_name, seed);
  p.shake.between_events = "immediate";  // the event alone: no settling after it
  return p;
}

struct Snapshot {
  std::vector<double> x, r;
  std::vector<int> type;
  Metrics m;
};
Snapshot snapshot(Bin& bin) {
  Snapshot s;
  s.x = bin.lammps().gather("x", 3);
  s.r = bin.lammps().gather("radius", 1);
  s.type = bin.lammps().gather_type();
  s.m = bin.measure();
  return s;
}

// Minimum-image difference in a periodic direction of length L.
double periodic(double d, double L) { return d - L * std::round(d / L); }

// Contacts: pairs whose centres are closer than (1 + kGap) times the sum of their radii (a cell
// list of the largest diameter keeps this O(N)).
constexpr double kGap = 1e-3;
std::vector<std::pair<int, int>> contacts(const Snapshot& s, double Lx, double Ly) {
  const int n = static_cast<int>(s.r.size());
  double rmax = 0.0;
  for (double r : s.r) rmax = std::max(rmax, r);
  const double cell = 2.0 * (1.0 + kGap) * rmax;
  const int nx = std::max(1, static_cast<int>(Lx / cell)), ny = std::max(1, static_cast<int>(Ly / cell));
  double zmax = 0.0;
  for (int i = 0; i < n; ++i) zmax = std::max(zmax, s.x[3 * i + 2]);
  const int nz = std::max(1, static_cast<int>(zmax / cell) + 1);
  std::vector<std::vector<int>> cells(static_cast<std::size_t>(nx * ny * nz));
  auto index = [&](int i, int& cx, int& cy, int& cz) {
    double x = s.x[3 * i] - Lx * std::floor(s.x[3 * i] / Lx), y = s.x[3 * i + 1] - Ly * std::floor(s.x[3 * i + 1] / Ly);
    cx = std::min(nx - 1, static_cast<int>(x / Lx * nx));
    cy = std::min(ny - 1, static_cast<int>(y / Ly * ny));
    cz = std::clamp(static_cast<int>(s.x[3 * i + 2] / cell), 0, nz - 1);
  };
  for (int i = 0; i < n; ++i) {
    int cx, cy, cz;
    index(i, cx, cy, cz);
    cells[static_cast<std::size_t>((cz * ny + cy) * nx + cx)].push_back(i);
  }
  std::vector<std::pair<int, int>> out;
  for (int i = 0; i < n; ++i) {
    int cx, cy, cz;
    index(i, cx, cy, cz);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int z = cz + dz;
          if (z < 0 || z >= nz) continue;
          const int x = (cx + dx + nx) % nx, y = (cy + dy + ny) % ny;
          for (int j : cells[static_cast<std::size_t>((z * ny + y) * nx + x)]) {
            if (j <= i) continue;
            const double ddx = periodic(s.x[3 * i] - s.x[3 * j], Lx), ddy = periodic(s.x[3 * i + 1] - s.x[3 * j + 1], Ly),
                         ddz = s.x[3 * i + 2] - s.x[3 * j + 2];
            const double rr = (1.0 + kGap) * (s.r[i] + s.r[j]);
            if (ddx * ddx + ddy * ddy + ddz * ddz < rr * rr) out.emplace_back(i, j);
          }
        }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());  // small boxes: a cell seen twice
  return out;
}

struct Measures {
  double max_disp_over_ds = 0, mean_disp = 0, broken = 0, dzcom = 0;
};

Measures compare(const Snapshot& a, const Snapshot& b, double Lx, double Ly, double d_s) {
  Measures m;
  const std::size_t n = a.r.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = periodic(b.x[3 * i] - a.x[3 * i], Lx), dy = periodic(b.x[3 * i + 1] - a.x[3 * i + 1], Ly),
                 dz = b.x[3 * i + 2] - a.x[3 * i + 2];
    const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
    m.max_disp_over_ds = std::max(m.max_disp_over_ds, d / d_s);
    m.mean_disp += d / static_cast<double>(n);
  }
  const auto ca = contacts(a, Lx, Ly), cb = contacts(b, Lx, Ly);
  std::size_t kept = 0;
  for (const auto& c : ca) kept += std::binary_search(cb.begin(), cb.end(), c) ? 1 : 0;
  m.broken = ca.empty() ? 0.0 : 1.0 - static_cast<double>(kept) / static_cast<double>(ca.size());
  m.dzcom = b.m.zcom_medium - a.m.zcom_medium;
  return m;
}

using study::mean;
using study::sdev;
std::vector<double> parse_list(const std::string& text) {
  std::vector<double> v = study::positive_list("--gammas", text);
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::string preset_name = "ci", work = "quiet_threshold";
    int beds = 3;
    double cycles = 10, frequency = 0.0197;
    std::vector<double> gammas = {0.1, 0.3, 0.5, 0.8};
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw InputError(a, "needs a value", "see the header of dem_quiet_threshold.cpp");
        return argv[++i];
      };
      if (a == "--preset") preset_name = value();
      else if (a == "--beds") beds = std::atoi(value().c_str());
      else if (a == "--gammas") gammas = parse_list(value());
      else if (a == "--cycles") cycles = std::atof(value().c_str());
      else if (a == "--frequency") frequency = std::atof(value().c_str());
      else if (a == "--work") work = value();
      else throw InputError(a, "unknown option", "--preset --beds --gammas --cycles --frequency --work");
    }
    if (beds < 2 || beds > 50) throw InputError("--beds", std::to_string(beds), "2 ... 50 (the spread needs two)");
    if (!(cycles >= 1 && cycles <= 1e4)) throw InputError("--cycles", std::to_string(cycles), "1 ... 1e4");
    if (!(frequency > 0 && frequency <= 100)) throw InputError("--frequency", std::to_string(frequency), "(0, 100] Hz");
    bed_parameters(preset_name, 1);  // the preset's name checked before any work
    fs::create_directories(work);

    std::vector<double> levels = {0.0};
    levels.insert(levels.end(), gammas.begin(), gammas.end());
    // measures[level][bed]
    std::vector<std::vector<Measures>> measures(levels.size());
    const auto t_start = std::chrono::steady_clock::now();
    long steps_total = 0;
    for (int b = 0; b < beds; ++b) {
      const unsigned seed = 12345u + static_cast<unsigned>(b);
      const DemParameters p = bed_parameters(preset_name, seed);
      const fs::path bed_dir = fs::path(work) / ("bed-" + std::to_string(seed));
      if (!fs::exists(bed_dir / "bed.json")) {
        Bin prep(p, (fs::path(work) / ("prep-" + std::to_string(seed))).string());
        const BedDescription d = prep.prepare();
        prep.save_bed(bed_dir.string());
        std::fprintf(stderr, "bed %u: %ld S, %ld M, %ld L, depth %.4g m, at rest (KE ratio %.3g)\n", seed, d.counts[0],
                     d.counts[1], d.counts[2], d.surface, d.prep_ke_ratio);
      }
      for (std::size_t k = 0; k < levels.size(); ++k) {
        const double gamma = levels[k];
        Bin bin(p, (fs::path(work) / ("run-" + std::to_string(seed) + "-" + std::to_string(k))).string());
        bin.load_bed(bed_dir.string());
        const Snapshot before = snapshot(bin);
        ShakingSchedule s;
        s.kind = "manual";
        s.gravity = p.shake.gravity;
        ShakingEvent e;
        e.frequency = frequency;
        const double omega = 2 * M_PI * frequency;
        e.amplitude = gamma * p.shake.gravity / (omega * omega);
        e.gamma = gamma;
        e.duration = cycles / frequency;
        s.events = {e};
        const ShakeResult r = bin.shake(s);
        steps_total += r.steps;
        const Snapshot after = snapshot(bin);
        measures[k].push_back(compare(before, after, p.bed.box_x, p.bed.box_y, p.bed.classes[0].diameter));
        const Measures& m = measures[k].back();
        std::fprintf(stderr, "bed %u Gamma %.3g: max disp %.4g d_S, mean %.4g m, contacts broken %.4g, dz-COM(M) %+.4g (%ld steps)\n",
                     seed, gamma, m.max_disp_over_ds, m.mean_disp, m.broken, m.dzcom, r.steps);
      }
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

    auto column = [&](std::size_t k, double Measures::*f) {
      std::vector<double> v;
      for (const auto& m : measures[k]) v.push_back(m.*f);
      return v;
    };
    double Measures::*fields[4] = {&Measures::max_disp_over_ds, &Measures::mean_disp, &Measures::broken, &Measures::dzcom};
    const char* names[4] = {"largest displacement / d_S", "mean displacement (m)", "contacts broken", "change of z-COM(M)/depth"};
    std::ofstream csv(fs::path(work) / "quiet_threshold.csv");
    csv << "# dem_quiet_threshold --preset " << preset_name << " --beds " << beds << " --cycles " << cycles << " --frequency "
        << frequency << "\n# per row: one Gamma (0 = the control), the mean and sample std over the beds\n"
        << "gamma,max_disp_ds_mean,max_disp_ds_std,mean_disp_m_mean,mean_disp_m_std,broken_mean,broken_std,dzcom_mean,dzcom_std,"
           "distinguishable\n";
    // The peak wall speed of each Gamma, A omega = Gamma g / omega: under energy conservation the
    // measure of an impact that does not change with f (docs/dem.md § 4, "Quiet at any frequency").
    const double g_bin = bed_parameters(preset_name, 12345u).shake.gravity;
    auto speed_of = [&](double gamma) { return gamma * g_bin / (2 * M_PI * frequency); };
    std::printf("| Gamma | peak wall speed (m/s) | largest displacement / d_S | mean displacement (m) | contacts broken | "
                "change of z-COM(M)/depth | told from the control? |\n|---|---|---|---|---|---|---|\n");
    double quiet = 0.0;
    bool below_all = true;
    for (std::size_t k = 0; k < levels.size(); ++k) {
      bool distinct = false;
      std::string which;
      if (k > 0)
        for (int f = 0; f < 4; ++f) {
          const auto c = column(0, fields[f]), v = column(k, fields[f]);
          const double band = std::max(2.0 * sdev(c), 0.1 * std::fabs(mean(c)));
          if (mean(v) - mean(c) > band) {
            distinct = true;
            which += (which.empty() ? "" : ", ") + std::string(names[f]);
          }
        }
      if (k > 0 && !distinct && below_all) quiet = levels[k];
      if (distinct) below_all = false;
      std::printf("| %s | %.3g |", k == 0 ? "0 (control)" : (std::to_string(levels[k]).substr(0, 5)).c_str(),
                  speed_of(levels[k]));
      csv << levels[k];
      for (int f = 0; f < 4; ++f) {
        const auto v = column(k, fields[f]);
        std::printf(" %.3g +- %.2g |", mean(v), sdev(v));
        csv << "," << mean(v) << "," << sdev(v);
      }
      std::printf(" %s |\n", k == 0 ? "—" : distinct ? ("yes: " + which).c_str() : "no");
      csv << "," << (distinct ? 1 : 0) << "\n";
    }
    std::printf("\n%d beds of the '%s' box, %.3g cycles at f = %.4g Hz (%.4g s each); %ld steps in %.0f s wall.\n", beds,
                preset_name.c_str(), cycles, frequency, cycles / frequency, steps_total, wall);
    if (quiet > 0)
      std::printf("Largest Gamma indistinguishable from the control, below every distinguishable one: %.3g "
                  "(a peak wall speed of %.3g m/s at g = %.3g m/s^2)\n",
                  quiet, speed_of(quiet), g_bin);
    else
      std::printf("Every Gamma tried is distinguishable from the control: the quiet threshold is below %.3g\n", gammas.front());
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "dem_quiet_threshold: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dem_quiet_threshold: error: %s\n", e.what());
    return 1;
  }
}
