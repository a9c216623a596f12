// The regolith bin: bed preparation, shaking by a schedule, metrics, checkpoints.
#include "rubblequake/dem/bin.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <unordered_map>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/properties.h"
#include "rubblequake/core/schedule_hdf5.h"
#include "rubblequake/dem/lammps.h"
#include "rubblequake/dem/shake_state.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace rubblequake::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kWallLow = -5.0;  // z of the box bottom below the wall (room for its motion), m
constexpr const char* kBedFormat = "rubblequake-bed-1";

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
double sphere_volume(double d) { return kPi / 6.0 * d * d * d; }
// Gamma of an event at the wall, A omega^2 / g, computed as (A omega) omega / g everywhere: the
// quiet rule decides on this value, so it must not change by a rounding (a run resumed across
// such a change could elide an event at the threshold differently).
double wall_gamma(const ShakingEvent& e, double g) {
  const double w = 2 * kPi * e.frequency;
  return e.amplitude * w * w / g;
}

bool is_lammps_restart(const std::string& path) {
  // LAMMPS restart files start with the magic string "LammpS RestartT" and its terminating NUL
  // (16 bytes).  The NUL is checked too: LAMMPS 29Sep2021 compares the 16 bytes it reads with
  // strcmp, which reads past them when the NUL is missing (AddressSanitizer: heap-buffer-overflow
  // in ReadRestart::magic_string), so such a file must not reach LAMMPS.
  std::ifstream in(path, std::ios::binary);
  char buf[16] = {0};
  in.read(buf, 16);
  return in.gcount() == 16 && std::string(buf, 16) == std::string("LammpS RestartT", 16);
}

// One term of the wall displacement in a chunk: amplitude linear from a0 to a1 over the
// chunk, phase 2 pi f (tau0 + s * span), s = elapsed / nsteps.
struct Term {
  double a0, a1, f, tau0;
};

}  // namespace

struct Bin::Impl {
  DemParameters p;
  std::string work;
  int fcomm;
  std::unique_ptr<Lammps> lmp;
  BedDescription bed;
  double dt = 0.0;
  double run_time = 0.0;  // simulated time since the bed was loaded / prepared
  long expected_atoms = 0;
  double gravity = 9.81;
  double wall_z = 0.0;  // wall position at the end of the last run, m
  // The wall of the next runs rests at z = 0 (a settling phase between events): then it is LAMMPS's
  // plane wall (fix wall/gran zplane), which tests each grain's height against the plane, instead
  // of the region wall that moves by v_rqzw (fix wall/gran/region: a region query per grain per
  // step, 23 % of a thrown bed's steps on one rank).  The same contact model and geometry.
  bool wall_at_rest = false;
  bool wall_defined_at_rest = false;  // which of the two the fix rqwall is now
  void define_wall() {
    if (wall_at_rest)
      lmp->command("fix rqwall all wall/gran granular " + contact_args(kscale) + " zplane 0.0 NULL");
    else
      lmp->command("fix rqwall all wall/gran/region granular " + contact_args(kscale) + " region rqwall");
    wall_defined_at_rest = wall_at_rest;
  }
  double kscale = 1.0;  // contact stiffness factor in force now (preparation: Stiffness factor)
  bool have_box = false;

  Impl(const DemParameters& params, std::string dir, int comm) : p(params), work(std::move(dir)), fcomm(comm) {
    p.validate();
    std::error_code ec;
    fs::create_directories(work, ec);
    if (ec) throw InputError("output directory", "cannot create '" + work + "': " + ec.message(), "a writable path");
    lmp = std::make_unique<Lammps>((fs::path(work) / "log.lammps").string(), fcomm);
  }

  std::string file(const std::string& name) const { return (fs::path(work) / name).string(); }
  double fine_mass() const { return sphere_volume(p.bed.classes[0].diameter) * p.bed.density; }

  // ---- set-up --------------------------------------------------------------------------
  void base_settings() {
    lmp->commands(
        "units si\n"
        "atom_style sphere\n"
        "atom_modify map array\n"
        "boundary p p fs\n"
        "comm_modify vel yes\n"
        "newton off\n");
    lmp->command("processors * * 1");  // split x/y only: the bed is flat (docs/dem.md sections 1 and 9: 14.5 s vs 31.1 s on 2 ranks)
  }
  // The box's top follows the highest grain ("fs": fixed bottom below the wall, shrink-wrapped
  // top).  With a fixed top at 2 x box height + 10 m (410 m for the laptop preset) the finest
  // collection of the multi neighbor binning had 61 x 61 x 2767 = 1.0e7 bins that every rebuild
  // swept, 37 % of a laptop run's time (docs/dem.md section 9); the height limit is the driver's
  // own check (check_state), not the LAMMPS box.  A restart carries its boundary (read_restart
  // overrides this command, and change_box refuses a restart with contact history), so beds
  // prepared before this change keep their fixed top and its cost.

  std::string contact_args(double kscale) const { return p.contact.lammps_arguments(kscale); }

  // skin_over_d: the neighbour skin in fine diameters (0.1 while preparing; Shaking/Neighbor skin
  // while shaking, docs/dem.md section 9).  `shaking`: the neighbour bins of the fines' collection
  // are one S-S neighbour cutoff (the largest fine's diameter plus the skin; LAMMPS's default is
  // half of it) and ghosts are communicated per collection (comm_modify mode multi): 23 % faster
  // on a thrown ci bed, 4 % on a packed one, results equal to rounding (docs/dem.md section 9).
  // Preparation keeps LAMMPS's defaults, so prepared beds stay bit for bit what they were.
  void neighbors(double skin_over_d, bool shaking) {
    const double skin = skin_over_d * p.bed.classes[0].diameter;
    lmp->command("neighbor " + num(skin) + " multi");
    if (shaking) {
      const double cutoff = p.bed.classes[0].diameter * (1.0 + p.bed.size_spread) + skin;
      lmp->command("neigh_modify delay 0 every 1 check yes binsize " + num(cutoff));
      lmp->command("comm_modify mode multi");
    } else {
      lmp->command("neigh_modify delay 0 every 1 check yes");
    }
  }
  void interactions(double g, double kscale_now, double timestep, double skin_over_d = 0.1, bool shaking = false) {
    const double kscale = kscale_now;
    this->kscale = kscale_now;
    gravity = g;
    dt = timestep;
    lmp->command("pair_style granular");
    lmp->command("pair_coeff * * " + contact_args(kscale));
    neighbors(skin_over_d, shaking);
    lmp->command("variable rqzw equal 0.0");
    lmp->command("variable rqvw equal 0.0");
    lmp->command("region rqwall plane 0 0 0 0 0 1 side in move NULL NULL v_rqzw units box");
    define_wall();
    lmp->command("fix rqnve all nve/sphere");
    define_gravity(g);
    lmp->command("timestep " + num(timestep));
    lmp->command("thermo_style custom step atoms");
    lmp->command("thermo_modify lost ignore norm no");
    lmp->command("thermo 100000000");
  }

  // Gravity: uniform (fix gravity), or falling off with height above the wall's rest position,
  // g(z) = g (R / (R + z))^2 with R = gravity_radius (a per-atom force, fix addforce of the
  // atom-style variable rqgz; `mass` is the per-atom mass of the spheres).
  double gravity_radius = 0.0;
  void define_gravity(double g) {
    if (gravity_radius > 0) {
      lmp->command("variable rqgz atom \"-mass*" + num(g) + "*(" + num(gravity_radius) + "/(" + num(gravity_radius) +
                   "+z))^2\"");
      lmp->command("fix rqgrav all addforce 0.0 0.0 v_rqgz");
    } else {
      lmp->command("fix rqgrav all gravity " + num(g) + " vector 0 0 -1");
    }
  }
  void change_gravity(double g) {
    gravity = g;
    lmp->command("unfix rqgrav");
    define_gravity(g);
  }
  // The potential energy of mass m at height z in that field (0 at the wall's rest position).
  double potential_of(double m, double z, double g) const { return m * specific_potential(z, g, gravity_radius); }

  void change_contacts(double kscale_now) {
    const double kscale = kscale_now;
    this->kscale = kscale_now;
    lmp->command("pair_coeff * * " + contact_args(kscale));
    lmp->command("unfix rqwall");
    define_wall();
  }

  // Time step: the contact time of two of the smallest fines at speed v over steps_per_contact.
  double auto_timestep(double kscale, double v) const {
    const double d = p.bed.classes[0].diameter * (1.0 - p.bed.size_spread);
    const double m = sphere_volume(d) * p.bed.density;
    return hertz_contact_time(0.5 * m, 0.25 * d, p.contact.hertz_k() * kscale, v) / p.shake.steps_per_contact;
  }

  // ---- checks after every chunk ----------------------------------------------------------
  void check_state(const std::vector<double>& x, const std::vector<double>& r) {
    const long n = static_cast<long>(lmp->natoms());
    if (n < expected_atoms)
      throw RunError("lost " + std::to_string(expected_atoms - n) + " of " + std::to_string(expected_atoms) +
                     " grains (through the wall or the box top at t = " + format_number(run_time) +
                     " s): the time step is too large for the contacts, or the shaking too strong; see " +
                     file("log.lammps"));
    const double top = p.bed.box_height;
    for (size_t i = 0; i < r.size(); ++i)
      if (x[3 * i + 2] + r[i] > top)
        throw RunError("grain " + std::to_string(i + 1) + " was launched beyond the box top (z = " +
                       format_number(x[3 * i + 2]) + " m > box height " + format_number(top) +
                       " m) at t = " + format_number(run_time) + " s; raise 'box height'");
  }

  double kinetic_energy() {
    const auto v = lmp->gather("v", 3), w = lmp->gather("omega", 3), m = lmp->gather("rmass", 1),
               r = lmp->gather("radius", 1);
    double e = 0.0;
    for (size_t i = 0; i < m.size(); ++i) {
      const double v2 = v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] + v[3 * i + 2] * v[3 * i + 2];
      const double w2 = w[3 * i] * w[3 * i] + w[3 * i + 1] * w[3 * i + 1] + w[3 * i + 2] * w[3 * i + 2];
      e += 0.5 * m[i] * v2 + 0.5 * 0.4 * m[i] * r[i] * r[i] * w2;
    }
    return e;
  }

  // The bed as landed: the KE ratio (as ke_ratio, translational and rotational) of every grain
  // and of the grains whose centre is at most `top` above the wall, and how many grains are
  // higher (of them, how many are M or L), in one pass over the gathered atoms.  A few fines
  // still on long flights then do not hold a tap open.
  // The bed as the settling phase sees it (settle_verdict): ratio_all equals ke_ratio(g).
  // `rising` (Fast-forward flights): a grain below top moving up fast enough to pass it (its
  // flight's apex above top) counts as aloft too: a fine moved to the bed bounces off it, and
  // the tap waits for that flight as well rather than starting the next event under it.
  // Positions, velocities and radii as landing() gathered them, for fast_forward_aloft in the same
  // chunk (nothing has run in between): one gather of each instead of two.
  struct Gathered {
    std::vector<double> x, v, r;
  };
  LandingCounts landing(double g, double top, bool rising = false, Gathered* keep = nullptr) {
    auto x = lmp->gather("x", 3), v = lmp->gather("v", 3), w = lmp->gather("omega", 3), m = lmp->gather("rmass", 1),
         r = lmp->gather("radius", 1);
    const double r_fine = 0.5 * p.bed.classes[0].diameter * (1.0 + p.bed.size_spread);
    LandingCounts l;
    l.natoms = static_cast<long>(lmp->natoms());
    double e = 0.0, e_all = 0.0, v2_max = 0.0;
    long below = 0;
    for (size_t i = 0; i < m.size(); ++i) {
      const double v2 = v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] + v[3 * i + 2] * v[3 * i + 2];
      const double w2 = w[3 * i] * w[3 * i] + w[3 * i + 1] * w[3 * i + 1] + w[3 * i + 2] * w[3 * i + 2];
      const double ei = 0.5 * m[i] * v2 + 0.5 * 0.4 * m[i] * r[i] * r[i] * w2;
      e_all += ei;  // the same terms in the same order as kinetic_energy(): ratio_all == ke_ratio(g)
      const double zi = x[3 * i + 2], vz = v[3 * i + 2];
      l.wall_gap = std::min(l.wall_gap, zi - r[i] - wall_z);
      v2_max = std::max(v2_max, v2);
      if (zi > top || (rising && rises_past(zi, vz, top, g, gravity_radius))) {
        ++l.aloft;
        if (r[i] > r_fine) ++l.aloft_boulders;
        continue;
      }
      ++below;
      e += ei;
    }
    l.speed_max = std::sqrt(v2_max);  // one root: sqrt is monotonic and correctly rounded, the same value
    const double n = lmp->natoms();  // as ke_ratio writes it, to the last bit
    l.ratio_all = e_all / (n * fine_mass() * g * p.bed.classes[0].diameter);
    l.ratio = below > 0 ? e / (static_cast<double>(below) * fine_mass() * g * p.bed.classes[0].diameter) : INFINITY;
    if (keep) *keep = Gathered{std::move(x), std::move(v), std::move(r)};
    return l;
  }

  // Quench held taps.  A grain in free flight is one on which no contact acts: its force at the
  // last step is its weight alone (to 1e-3 of it; gravity's fix is in the force LAMMPS keeps after
  // a run).  `free_flag` defines the atom-style variable rqqfree, 1 for such a grain.
  void free_flag() {
    const std::string weight = gravity_radius > 0 ? "v_rqgz" : "-mass*" + num(gravity);
    lmp->command("variable rqqfree atom \"abs(fx)+abs(fy)+abs(fz-(" + weight + "))<" + num(1e-3 * gravity) + "*mass\"");
  }
  static std::string below(double top) { return std::isfinite(top) ? "(z<=" + num(top) + ")" : std::string("1"); }
  // Every grain whose centre is at most `top` above the wall and which touches another grain or
  // the wall is stopped, velocity and spin set to zero: the grains in free flight fly on (stopped
  // in the air they would hang there, and read as at rest), and so do the fines above `top`.
  // Returns the kinetic energy so removed, J (as kinetic_energy() counts it).
  double quench(double top) {
    const double before = kinetic_energy();
    free_flag();
    lmp->command("variable rqqstop atom \"" + below(top) + "*(v_rqqfree==0)\"");
    lmp->command("group rqquench variable rqqstop");
    lmp->command("velocity rqquench set 0.0 0.0 0.0 units box");
    lmp->command("set group rqquench omega 0.0 0.0 0.0");
    lmp->command("group rqquench delete");
    return before - kinetic_energy();
  }
  // The held bed as the quench judges it: of the grains at most `top` above the wall, the KE ratio
  // (as ke_ratio, over all grains' count) of those touching a grain or the wall, and how many M or
  // L and how many fines are in free flight (the same test as free_flag, on the gathered forces).
  struct QuenchSurvey {
    double ratio_touching = 0.0;
    long boulders_flying = 0, fines_flying = 0;
  };
  QuenchSurvey quench_survey(double top) {
    const auto x = lmp->gather("x", 3), v = lmp->gather("v", 3), w = lmp->gather("omega", 3), f = lmp->gather("f", 3),
               m = lmp->gather("rmass", 1), r = lmp->gather("radius", 1);
    const double r_fine = 0.5 * p.bed.classes[0].diameter * (1.0 + p.bed.size_spread);
    QuenchSurvey q;
    double e = 0.0;
    for (size_t i = 0; i < m.size(); ++i) {
      const double zi = x[3 * i + 2];
      if (zi > top) continue;
      const double weight = gravity_radius > 0 ? -m[i] * gravity * std::pow(gravity_radius / (gravity_radius + zi), 2)
                                               : -m[i] * gravity;
      const bool flying = std::abs(f[3 * i]) + std::abs(f[3 * i + 1]) + std::abs(f[3 * i + 2] - weight) < 1e-3 * gravity * m[i];
      if (flying) {
        ++(r[i] > r_fine ? q.boulders_flying : q.fines_flying);
        continue;
      }
      const double v2 = v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] + v[3 * i + 2] * v[3 * i + 2];
      const double w2 = w[3 * i] * w[3 * i] + w[3 * i + 1] * w[3 * i + 1] + w[3 * i + 2] * w[3 * i + 2];
      e += 0.5 * m[i] * v2 + 0.5 * 0.4 * m[i] * r[i] * r[i] * w2;
    }
    q.ratio_touching = e / (lmp->natoms() * fine_mass() * gravity * p.bed.classes[0].diameter);
    return q;
  }

  double potential_energy(double g) {
    const auto x = lmp->gather("x", 3), m = lmp->gather("rmass", 1);
    double e = 0.0;
    for (size_t i = 0; i < m.size(); ++i) e += potential_of(m[i], x[3 * i + 2], g);
    return e;
  }

  // Escape: grains above the bed's measured surface moving up with a launch speed above v_esc
  // leave the body (ballistic above the bed, nothing left to stop them).  The launch speed is the
  // speed the grain's free flight has at the surface (dem::launch_speed: its vertical speed with
  // the potential it has gained since, in the bin's field), so a grain is taken at the first look
  // after it leaves, however much it has slowed since, and a fine kicked near a cloud's apex is
  // taken when its energy is that of an escape.  They are deleted (IDs compressed, so that the
  // gathers stay in ID order) and counted by class; `energy` gets the kinetic (with rotation) and
  // potential energy at gravity g they carry away, `mass` their mass.
  struct Escape {
    long counts[3] = {0, 0, 0};
    double energy = 0.0, mass = 0.0;
    long total() const { return counts[0] + counts[1] + counts[2]; }
  };
  Escape remove_escaped(double v_esc, double g) {
    Escape e;
    if (!(v_esc > 0)) return e;
    const auto v = lmp->gather("v", 3), x = lmp->gather("x", 3), r = lmp->gather("radius", 1);
    // A cheap first pass against the lowest grain bottom, which is below the measured surface:
    // the potential gained from there bounds the one gained from the surface.
    double bottom = INFINITY;
    for (size_t i = 0; i < r.size(); ++i) bottom = std::min(bottom, x[3 * i + 2] - r[i]);
    bool any = false;
    for (size_t i = 0; i < r.size() && !any; ++i)
      any = v[3 * i + 2] > 0 && launch_speed(v[3 * i + 2], x[3 * i + 2], bottom, g, gravity_radius) > v_esc;
    if (!any) return e;
    const double surface = measure().surface;
    const auto m = lmp->gather("rmass", 1), w = lmp->gather("omega", 3);
    const auto type = lmp->gather_type();
    std::string ids;
    for (size_t i = 0; i < r.size(); ++i) {
      const double vz = v[3 * i + 2], z = x[3 * i + 2];
      if (!(vz > 0 && z - r[i] > surface && launch_speed(vz, z, surface, g, gravity_radius) > v_esc)) continue;
      ids += " " + std::to_string(i + 1);
      if (type[i] >= 1 && type[i] <= 3) ++e.counts[type[i] - 1];
      const double v2 = v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] + vz * vz;
      const double w2 = w[3 * i] * w[3 * i] + w[3 * i + 1] * w[3 * i + 1] + w[3 * i + 2] * w[3 * i + 2];
      e.energy += 0.5 * m[i] * v2 + 0.2 * m[i] * r[i] * r[i] * w2 + potential_of(m[i], z, g);  // I = (2/5) m r^2
      e.mass += m[i];
    }
    if (ids.empty()) return e;
    lmp->command("group rqescaped id" + ids);
    lmp->command("delete_atoms group rqescaped compress yes");
    lmp->command("group rqescaped delete");
    expected_atoms -= e.total();
    return e;
  }

  // Fast-forward flights: every grain above `top`, or rising past it from below clear of every
  // grain (all fines: the caller checks), moved along its free flight to just above the first
  // grain it would reach (dem::fast_forward_all: the grains below, those already moved and those
  // that stay are the obstacles).  Set with LAMMPS's `set atom`, between runs (each run's set-up
  // re-neighbours).  `moved` of them were placed, `left` stay for LAMMPS, `longest` the longest
  // flight time skipped, s.
  struct FastForward {
    long moved = 0, left = 0;
    double longest = 0.0;
  };
  FastForward fast_forward_aloft(const Gathered& now, double top, double g) {
    const FastForwardPlan plan = fast_forward_all(now.x, now.v, now.r, top, p.bed.box_x, p.bed.box_y, g, gravity_radius, 0.02);
    for (size_t k = 0; k < plan.moved.size(); ++k) {
      const FreeFlight& f = plan.flights[k];
      lmp->command("set atom " + std::to_string(plan.moved[k] + 1) + " x " + num(f.x[0]) + " y " + num(f.x[1]) + " z " +
                   num(f.x[2]) + " vx " + num(f.v[0]) + " vy " + num(f.v[1]) + " vz " + num(f.v[2]));
    }
    return {static_cast<long>(plan.moved.size()), plan.left, plan.longest};
  }

  // Elastic energy of the normal contact springs (Hertz: F = K sqrt(R_eff) delta^(3/2), energy
  // (2/5) K sqrt(R_eff) delta^(5/2)) and a bound of the tangential springs' energy, from the
  // gathered positions (dem::contact_sums: periodic in x and y, the wall at wall_z).
  ContactEnergy contact_energy() {
    const auto x = lmp->gather("x", 3), r = lmp->gather("radius", 1);
    return contact_sums(x, r, p.bed.box_x, p.bed.box_y, wall_z, p.contact.hertz_k() * kscale, p.contact.kt() * kscale,
                        p.contact.friction());
  }

  double ke_ratio(double g) {
    const double n = lmp->natoms();
    return kinetic_energy() / (n * fine_mass() * g * p.bed.classes[0].diameter);
  }

  // The step of the next runs (LAMMPS's `timestep` only when it changes).
  void set_timestep(double t) {
    if (t == dt) return;
    lmp->command("timestep " + num(t));
    dt = t;
  }
  void run_steps(long n) {
    if (n <= 0) return;
    // LAMMPS 29 Sep 2021's fix wall/gran/region converts the tsuji restitution coefficient into
    // its damping prefactor alpha(e) in place at every initialisation (every `run`, and
    // write_restart): after k runs the wall uses alpha^k(x), and its restitution wanders (measured
    // on a static wall: 0.50, 0.60, 0.49, 0.61 after 1..4 runs; 0.29 to 0.55 in the bin).  Pair
    // contacts convert once.  So the wall fix is defined afresh before every run: one conversion,
    // the calibrated e.  (Cost: its tangential history restarts each chunk, and the set-up force
    // of the chunk sees the wall at rest -- docs/dem.md.)  Elastic walls (e = 1) need none.
    if (p.contact.restitution < 1.0 || wall_defined_at_rest != wall_at_rest) {
      lmp->command("unfix rqwall");
      define_wall();
    }
    lmp->command("run " + std::to_string(n));
    run_time += n * dt;
    const auto x = lmp->gather("x", 3), r = lmp->gather("radius", 1);
    check_state(x, r);
  }

  // Settles until the KE ratio is below threshold; returns the simulated time it took.
  double settle(double g, double threshold, double max_time, const Hooks& hooks, const std::string& what,
                bool* reached = nullptr) {
    const long chunk = std::max<long>(1, std::lround(0.05 / dt));
    double t = 0.0;
    bool ok = false;
    double ratio = ke_ratio(g);
    while (t < max_time) {
      run_steps(chunk);
      t += chunk * dt;
      ratio = ke_ratio(g);
      if (ratio < threshold) {
        ok = true;
        break;
      }
    }
    if (hooks.log)
      hooks.log(what + ": " + (ok ? "settled" : "NOT settled (time cap reached)") + " after " + format_number(t) +
                " s, KE/(N m_S g d_S) = " + format_number(ratio) + " (threshold " + format_number(threshold) + ")");
    if (reached) *reached = ok;
    return t;
  }

  // ---- random insertion -------------------------------------------------------------------
  struct Grain {
    int type;
    double d, x, y, z;
  };

  std::vector<Grain> insert() {
    const BedSpec& b = p.bed;
    std::mt19937_64 rng(b.seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    std::vector<Grain> grains;
    for (int c = 0; c < 3; ++c)
      for (long i = 0; i < b.classes[c].count; ++i) {
        const double d = b.classes[c].diameter * (1.0 + b.size_spread * (2.0 * u01(rng) - 1.0));
        grains.push_back({c + 1, d, 0, 0, 0});
      }
    // Largest first (random sequential insertion fills best that way).
    std::stable_sort(grains.begin(), grains.end(), [](const Grain& a, const Grain& c) { return a.d > c.d; });
    double height = b.solid_volume() / (b.box_x * b.box_y * b.insertion_packing) + b.max_diameter();
    const double cell = b.classes[0].diameter * (1.0 + b.size_spread);
    const int nx = std::max(1, static_cast<int>(b.box_x / cell)), ny = std::max(1, static_cast<int>(b.box_y / cell));
    const double cx = b.box_x / nx, cy = b.box_y / ny;
    std::unordered_map<long, std::vector<int>> grid;
    auto key = [&](int i, int j, int k) { return (static_cast<long>(k) * ny + j) * nx + i; };
    const double dmax = b.max_diameter();
    const int reach_xy = static_cast<int>(std::ceil(dmax / std::min(cx, cy))) + 1;
    const int reach_z = static_cast<int>(std::ceil(dmax / cell)) + 1;
    for (size_t g = 0; g < grains.size(); ++g) {
      Grain& gr = grains[g];
      const double r = 0.5 * gr.d;
      bool placed = false;
      for (int attempt = 0; !placed; ++attempt) {
        if (attempt > 0 && attempt % 20000 == 0) height *= 1.1;  // too dense: a taller column
        if (height + 2 * dmax > 0.8 * b.box_height)
          throw InputError("box height", "the insertion column (" + format_number(height) +
                                             " m) does not fit in the box (the bed would be higher than the box)",
                           "a taller box or fewer grains");
        const double zspan = (b.boulders_at_bottom && gr.type > 1) ? std::max(2 * r, 0.1 * height) : height;
        const double x = u01(rng) * b.box_x, y = u01(rng) * b.box_y, z = r + u01(rng) * (zspan - 2 * r);
        const int ci = std::min(nx - 1, static_cast<int>(x / cx)), cj = std::min(ny - 1, static_cast<int>(y / cy)),
                  ck = static_cast<int>(z / cell);
        bool overlap = false;
        for (int dk = -reach_z; dk <= reach_z && !overlap; ++dk)
          for (int dj = -reach_xy; dj <= reach_xy && !overlap; ++dj)
            for (int di = -reach_xy; di <= reach_xy && !overlap; ++di) {
              const int kk = ck + dk;
              if (kk < 0) continue;
              const int ii = ((ci + di) % nx + nx) % nx, jj = ((cj + dj) % ny + ny) % ny;
              const auto it = grid.find(key(ii, jj, kk));
              if (it == grid.end()) continue;
              for (int o : it->second) {
                const Grain& q = grains[o];
                double ddx = x - q.x, ddy = y - q.y;
                ddx -= b.box_x * std::round(ddx / b.box_x);
                ddy -= b.box_y * std::round(ddy / b.box_y);
                const double ddz = z - q.z, rr = 0.5 * (gr.d + q.d) * 1.001;
                if (ddx * ddx + ddy * ddy + ddz * ddz < rr * rr) {
                  overlap = true;
                  break;
                }
              }
            }
        if (overlap) continue;
        gr.x = x;
        gr.y = y;
        gr.z = z;
        grid[key(ci, cj, ck)].push_back(static_cast<int>(g));
        placed = true;
      }
    }
    return grains;
  }

  void write_data(const std::vector<Grain>& grains, const std::string& path) {
    if (lmp->rank() != 0) return;
    std::ofstream out(path);
    out << "rubblequake bed: random insertion (seed " << p.bed.seed << ")\n\n"
        << grains.size() << " atoms\n3 atom types\n\n"
        << "0 " << num(p.bed.box_x) << " xlo xhi\n0 " << num(p.bed.box_y) << " ylo yhi\n"
        << num(kWallLow) << " " << num(2.0 * p.bed.box_height + 10.0)
        << " zlo zhi\n\nAtoms # sphere\n\n";
    for (size_t i = 0; i < grains.size(); ++i) {
      const Grain& g = grains[i];
      out << i + 1 << " " << g.type << " " << num(g.d) << " " << num(p.bed.density) << " " << num(g.x) << " "
          << num(g.y) << " " << num(g.z) << "\n";
    }
    if (!out) throw RunError("cannot write '" + path + "'");
  }

  // ---- metrics ---------------------------------------------------------------------------
  Metrics measure() {
    const auto x = lmp->gather("x", 3), r = lmp->gather("radius", 1);
    const BedProfile bp = measure_bed(x, r, lmp->gather_type(), p.bed.box_x, p.bed.box_y, p.bed.classes[0].diameter,
                                      p.shake.upper_layer, wall_z, kWallLow);
    last_core_packing = bp.core_packing;
    last_bulk_packing = bp.bulk_packing;
    return bp.metrics;
  }
  double last_core_packing = 0.0, last_bulk_packing = 0.0;

  // ---- bed files ------------------------------------------------------------------------
  json bed_json() const {
    json j;
    j["format"] = kBedFormat;
    j["restart"] = "bed.restart";
    j["preset"] = bed.preset;
    j["counts"] = {{"S", bed.counts[0]}, {"M", bed.counts[1]}, {"L", bed.counts[2]}};
    j["box_m"] = {bed.box_x, bed.box_y, bed.box_height};
    j["wall_z_m"] = 0.0;
    j["box_bottom_z_m"] = kWallLow;
    j["surface_m"] = bed.surface;
    j["depth_m"] = bed.surface;
    j["packing_core"] = bed.packing_core;
    j["packing_bulk"] = bed.packing_bulk;
    j["zcom_medium_normalized"] = bed.zcom_medium;
    j["gravity_m_per_s2"] = bed.gravity;
    j["solid_volume_m3"] = bed.solid_volume;
    j["seed"] = bed.seed;
    j["density_kg_per_m3"] = p.bed.density;
    j["size_spread"] = p.bed.size_spread;
    j["diameters_m"] = {p.bed.classes[0].diameter, p.bed.classes[1].diameter, p.bed.classes[2].diameter};
    j["preparation_time_s"] = bed.prep_time;
    j["preparation_steps"] = bed.prep_steps;
    j["preparation_ke_ratio"] = bed.prep_ke_ratio;
    return j;
  }

  void write_text(const std::string& path, const std::string& text) {
    if (lmp->rank() != 0) return;
    const std::string tmp = path + ".tmp";
    {
      std::ofstream out(tmp);
      out << text;
      if (!out) throw RunError("cannot write '" + tmp + "'");
    }
    fs::rename(tmp, path);
  }

  void describe_bed(const Metrics& m) {
    bed.surface = m.depth;
    bed.packing_core = last_core_packing;
    bed.packing_bulk = last_bulk_packing;
    bed.zcom_medium = m.zcom_medium;
  }

  void save_bed(const std::string& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    lmp->command("write_restart " + (fs::path(dir) / "bed.restart").string());
    write_text((fs::path(dir) / "bed.json").string(), bed_json().dump(2) + "\n");
  }

  void count_types() {
    const auto type = lmp->gather_type();
    bed.counts[0] = bed.counts[1] = bed.counts[2] = 0;
    for (int t : type)
      if (t >= 1 && t <= 3) ++bed.counts[t - 1];
  }
};

// ---- public ---------------------------------------------------------------------------------
Bin::Bin(const DemParameters& p, const std::string& work_dir, int fortran_comm)
    : impl_(std::make_unique<Impl>(p, work_dir, fortran_comm)) {}
Bin::~Bin() = default;
Lammps& Bin::lammps() { return *impl_->lmp; }
double Bin::timestep() const { return impl_->dt; }
const BedDescription& Bin::bed() const { return impl_->bed; }
double Bin::ke_ratio(double g) { return impl_->ke_ratio(g); }
Metrics Bin::measure() { return impl_->measure(); }
ContactEnergy Bin::contact_energy() { return impl_->contact_energy(); }
void Bin::write_deck(const std::string& path) { impl_->lmp->write_deck(path); }
void Bin::save_bed(const std::string& dir) { impl_->save_bed(dir); }

void Bin::dump(const std::string& path) {
  impl_->lmp->command("write_dump all custom " + path + " id type diameter x y z vx vy vz modify sort id");
}

BedDescription Bin::prepare(const Hooks& hooks) {
  Impl& s = *impl_;
  if (s.have_box) throw RunError("the bin already holds a bed");
  const DemParameters& p = s.p;
  const auto grains = s.insert();
  s.write_data(grains, s.file("bed.data"));
  s.expected_atoms = static_cast<long>(grains.size());
  s.base_settings();
  s.lmp->command("read_data " + s.file("bed.data"));
  s.have_box = true;
  // Preparation contacts are stiffer (stack: Earth-gravity grains falling a bed depth overlap by
  // a large part of a radius with the working contacts).  Landing speed from the column height.
  double ztop = 0.0;
  for (const auto& g : grains) ztop = std::max(ztop, g.z);
  const double vland = std::sqrt(2.0 * p.prep.gravity * std::max(ztop, 0.1));
  const double dt_prep = p.shake.timestep > 0 ? p.shake.timestep : s.auto_timestep(p.prep.stiffness_factor, vland);
  s.interactions(p.prep.gravity, p.prep.stiffness_factor, dt_prep);
  if (hooks.log)
    hooks.log("prepare: " + std::to_string(grains.size()) + " grains inserted in a " + format_number(ztop) +
              " m column; settling at g = " + format_number(p.prep.gravity) + " m/s^2, contacts x" +
              format_number(p.prep.stiffness_factor) + ", dt = " + format_number(dt_prep) + " s");
  const long step0 = s.lmp->timestep();
  s.settle(p.prep.gravity, p.prep.ke_threshold, p.prep.max_time, hooks, "prepare: first settling");
  if (p.prep.rotate) {
    // The randomising rotation: the box turned upside down about a line parallel to y through
    // the middle of the bed (x -> Lx - x, z -> z_top - z + r_max), then resettled.
    const auto x = s.lmp->gather("x", 3), r = s.lmp->gather("radius", 1);
    double zlo = 1e30, zhi = -1e30;
    for (size_t i = 0; i < r.size(); ++i) {
      zlo = std::min(zlo, x[3 * i + 2] - r[i]);
      zhi = std::max(zhi, x[3 * i + 2] + r[i]);
    }
    const double zc = 0.5 * (zlo + zhi) + 0.02 * p.bed.classes[0].diameter;
    s.lmp->command("displace_atoms all rotate " + num(0.5 * p.bed.box_x) + " " + num(0.5 * p.bed.box_y) + " " +
                   num(zc) + " 0 1 0 180 units box");
    s.lmp->command("velocity all set 0 0 0 units box");
    s.lmp->command("set group all omega 0 0 0");
    s.settle(p.prep.gravity, p.prep.ke_threshold, p.prep.max_time, hooks, "prepare: resettling after the rotation");
  }
  // Working contacts, then gravity lowered to g_A in steps of a factor 10.  The bed holds the
  // elastic energy of its contacts; released at once at g_A it would launch the top of the bed
  // (measured: 0.2 J in a 150-grain bed, 3 times N m_S g_A d_S).  At each step the released
  // energy is small against m g d of the new g (it scales as g^(5/3)), and the bed is quenched:
  // run one contact time, zero all velocities, repeat until the kinetic energy gained in a
  // contact time is below the threshold (KE ratio at that step's g).
  // With Preparation/Switch gravity > 0 the first steps down (g above it) stay on the settling
  // contacts and their step; the working contacts take over at the first step at or below it.
  const double dt_work = p.shake.timestep > 0 ? p.shake.timestep : s.auto_timestep(1.0, p.contact.reference_velocity);
  auto to_working_contacts = [&]() {
    s.change_contacts(1.0);
    s.lmp->command("timestep " + num(dt_work));
    s.dt = dt_work;
  };
  bool working = !(p.prep.switch_gravity > 0 && p.prep.switch_gravity < p.prep.gravity);
  if (working) to_working_contacts();
  {
    const long chunk = std::max<long>(1, std::lround(p.shake.steps_per_contact));
    double t = 0.0, ratio = 0.0;
    int quenches = 0, stages = 0, settling_stages = 0;
    bool capped = false;
    double g = p.prep.gravity, g_switched = g;
    while (true) {
      if (!working && g <= p.prep.switch_gravity * (1 + 1e-12)) {
        to_working_contacts();
        working = true;
        g_switched = g;
      }
      if (!working) ++settling_stages;
      s.change_gravity(g);
      ++stages;
      // A few quenches drain the elastic energy released by the lower g; then the bed settles
      // freely (zeroing velocities all along would keep loose grains from ever landing).
      for (int q = 0; q < 4; ++q) {
        s.lmp->command("velocity all set 0 0 0 units box");
        s.lmp->command("set group all omega 0 0 0");
        s.run_steps(chunk);
        t += chunk * s.dt;
        ++quenches;
      }
      ratio = s.ke_ratio(g);
      while (ratio > p.shake.settle_ke_threshold && t < p.prep.final_relax_time) {
        s.run_steps(chunk);
        t += chunk * s.dt;
        ratio = s.ke_ratio(g);
      }
      capped = capped || ratio > p.shake.settle_ke_threshold;
      if (std::getenv("RQ_DEM_DEBUG")) std::fprintf(stderr, "stage g=%g t=%g quenches=%d ratio=%g\n", g, t, quenches, ratio);
      if (g <= p.prep.final_gravity) break;
      g = std::max(p.prep.final_gravity, 0.1 * g);
    }
    if (hooks.log)
      hooks.log("prepare: " +
                (settling_stages > 0 ? "the first " + std::to_string(settling_stages) +
                                           " gravity steps on the settling contacts, the working contacts from g = " +
                                           format_number(g_switched) + " m/s^2 (Switch gravity " +
                                           format_number(p.prep.switch_gravity) + "); "
                                     : std::string("working contacts, ")) +
                "gravity lowered to " + format_number(p.prep.final_gravity) + " m/s^2 in " +
                std::to_string(stages) + " steps with " + std::to_string(quenches) + " quenches over " +
                format_number(t) + " s, last KE ratio " + format_number(ratio) +
                (capped ? " (time cap 'final relax time' reached in an earlier step)" : ""));
    // A bed is handed over at rest at g_A, or not at all: a bed still moving would move its
    // grains in an unshaken control, and no quiet threshold could be measured against it.
    if (ratio > p.shake.settle_ke_threshold)
      throw RunError("the bed is not at rest at g_A = " + format_number(p.prep.final_gravity) + " m/s^2 after " +
                     format_number(t) + " s (Regolith bin/Preparation/Final relax time): KE ratio " + format_number(ratio) +
                     " above Regolith bin/Shaking/Settle KE threshold " + format_number(p.shake.settle_ke_threshold) +
                     "; raise Final relax time");
    s.bed.prep_ke_ratio = ratio;
    s.lmp->command("velocity all set 0 0 0 units box");
    s.lmp->command("set group all omega 0 0 0");
  }
  s.bed.prep_steps = s.lmp->timestep() - step0;
  s.bed.prep_time = s.run_time;
  s.count_types();
  s.bed.box_x = p.bed.box_x;
  s.bed.box_y = p.bed.box_y;
  s.bed.box_height = p.bed.box_height;
  s.bed.gravity = p.prep.final_gravity;
  s.bed.seed = p.bed.seed;
  s.bed.preset = p.preset;
  double v = 0.0;
  for (double rr : s.lmp->gather("radius", 1)) v += 4.0 / 3.0 * kPi * rr * rr * rr;
  s.bed.solid_volume = v;
  const Metrics m = s.measure();
  s.describe_bed(m);
  if (hooks.log)
    hooks.log("prepare: bed depth " + format_number(m.surface) + " m, packing " + format_number(s.bed.packing_core) +
              " (core) / " + format_number(s.bed.packing_bulk) + " (bulk), z-COM(M)/depth " +
              format_number(m.zcom_medium));
  s.save_bed(s.work);
  s.run_time = 0.0;
  return s.bed;
}

namespace {
// The checks of a bed directory that need no LAMMPS: bed.json of our format, a LAMMPS restart.
json read_bed_json(const std::string& path, fs::path& restart) {
  fs::path dir = fs::path(path);
  if (fs::is_regular_file(dir) && dir.filename() == "bed.json") dir = dir.parent_path();
  const fs::path desc = dir / "bed.json";
  if (!fs::exists(desc))
    throw InputError("--bed", "'" + path + "' holds no bed.json", "a bed directory written by 'rubblequake shake'");
  json j;
  try {
    std::ifstream in(desc);
    j = json::parse(in);
  } catch (const std::exception& e) {
    throw InputError("--bed", "'" + desc.string() + "' is not a bed description (" + e.what() + ")",
                     "a bed.json written by rubblequake");
  }
  if (!j.is_object() || j.value("format", "") != kBedFormat)
    throw InputError("--bed", "'" + desc.string() + "' is not a rubblequake bed (format tag missing)",
                     std::string("format ") + kBedFormat);
  restart = dir / j.value("restart", "bed.restart");
  if (!fs::exists(restart))
    throw InputError("--bed", "restart file '" + restart.string() + "' is missing", "bed.restart next to bed.json");
  if (!is_lammps_restart(restart.string()))
    throw InputError("--bed", "'" + restart.string() + "' is not a LAMMPS restart file", "a restart written by rubblequake");
  return j;
}
}  // namespace

void check_bed_files(const std::string& path) {
  fs::path restart;
  read_bed_json(path, restart);
}

BedDescription Bin::load_bed(const std::string& path) {
  Impl& s = *impl_;
  if (s.have_box) throw RunError("the bin already holds a bed");
  fs::path restart;
  const json j = read_bed_json(path, restart);
  const fs::path desc = restart.parent_path() / "bed.json";
  try {
    s.bed.counts[0] = j.at("counts").at("S");
    s.bed.counts[1] = j.at("counts").at("M");
    s.bed.counts[2] = j.at("counts").at("L");
    const auto box = j.at("box_m");
    s.bed.box_x = box.at(0);
    s.bed.box_y = box.at(1);
    s.bed.box_height = box.at(2);
    s.bed.surface = j.at("surface_m");
    s.bed.packing_core = j.at("packing_core");
    s.bed.packing_bulk = j.at("packing_bulk");
    // null where the bed has no M grain (its z-COM(M) is NaN); absent in the oldest beds
    const auto zm = j.find("zcom_medium_normalized");
    s.bed.zcom_medium = zm == j.end() ? 0.0 : zm->is_null() ? std::numeric_limits<double>::quiet_NaN() : zm->get<double>();
    s.bed.gravity = j.at("gravity_m_per_s2");
    s.bed.solid_volume = j.at("solid_volume_m3");
    s.bed.seed = j.at("seed");
    s.bed.preset = j.value("preset", "");
    s.bed.prep_time = j.value("preparation_time_s", 0.0);
    s.bed.prep_steps = j.value("preparation_steps", 0L);
    s.bed.prep_ke_ratio = j.value("preparation_ke_ratio", -1.0);
  } catch (const std::exception& e) {
    throw InputError("--bed", "'" + desc.string() + "' lacks a field (" + e.what() + ")", "a complete bed.json");
  }
  // The bin's box is the bed's; the parameters must not contradict it.
  auto& b = s.p.bed;
  if (std::abs(b.box_x - s.bed.box_x) > 1e-9 || std::abs(b.box_y - s.bed.box_y) > 1e-9)
    throw InputError("--bed", "its box (" + format_number(s.bed.box_x) + " x " + format_number(s.bed.box_y) +
                                  " m) differs from the preset's / parameters' (" + format_number(b.box_x) + " x " +
                                  format_number(b.box_y) + " m)",
                     "the same preset as the bed, or a bed prepared with these parameters");
  b.box_height = s.bed.box_height;
  s.expected_atoms = s.bed.counts[0] + s.bed.counts[1] + s.bed.counts[2];
  s.base_settings();
  s.lmp->command("read_restart " + restart.string());
  s.have_box = true;
  if (static_cast<long>(s.lmp->natoms()) != s.expected_atoms)
    throw InputError("--bed", "restart holds " + std::to_string(static_cast<long>(s.lmp->natoms())) +
                                  " grains, bed.json " + std::to_string(s.expected_atoms),
                     "a restart and description written together");
  const double dt_work = s.p.shake.timestep > 0 ? s.p.shake.timestep : s.auto_timestep(1.0, s.p.contact.reference_velocity);
  s.interactions(s.p.shake.gravity, 1.0, dt_work, s.p.shake.neighbor_skin, true);
  return s.bed;
}

// ---- shaking ------------------------------------------------------------------------------
ShakeResult Bin::shake(const ShakingSchedule& given, const Hooks& hooks, const std::string& checkpoint_dir,
                       bool resume) {
  Impl& s = *impl_;
  const DemParameters& p = s.p;
  if (!s.have_box) throw RunError("shake: no bed (prepare or load one first)");
  require_playable(given, p.shake);  // the schedule as given, then the wall inside the box
  long events_capped = 0;
  Elision elided;
  const ShakingSchedule schedule = played_schedule(given, p.shake, events_capped, elided);
  const auto wall_start = std::chrono::steady_clock::now();
  auto wall_elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };
  // Foreground events in order; background events superimposed (SEE).  A schedule of
  // background events only is played as foreground.
  std::vector<size_t> fg, bg;
  for (size_t i = 0; i < schedule.events.size(); ++i)
    (schedule.events[i].background ? bg : fg).push_back(i);
  if (fg.empty()) std::swap(fg, bg);
  if (!p.shake.background) bg.clear();
  double vwall = 0.0, fmax = 0.0;  // vwall: the wall's peak speed
  for (size_t i : fg) {
    double a = schedule.events[i].amplitude;
    for (size_t b : bg) a += schedule.events[b].amplitude;
    vwall = std::max(vwall, 2 * kPi * schedule.events[i].frequency * a);
    fmax = std::max(fmax, schedule.events[i].frequency);
  }
  for (size_t b : bg) fmax = std::max(fmax, schedule.events[b].frequency);
  if (!(fmax > 0))  // every event elided: the output interval of the schedule as given
    for (const ShakingEvent& e : given.events) fmax = std::max(fmax, e.frequency);
  // The speed the automatic step resolves: the wall's, at least Timestep speed (0: v_ref).
  const double v_floor = p.shake.timestep_speed > 0 ? p.shake.timestep_speed : p.contact.reference_velocity;
  const double vmax = std::max(v_floor, vwall);
  // A grain leaving the wall at v rises v^2 / (2 g); surface fines leave at up to ~2.4 times the
  // wall's peak speed (measured on the laptop bed at Gamma_3: 0.17 m/s against 0.070 m/s).  Say so
  // before the run rather than stopping it at "launched beyond the box top" hours later.
  const double apex_uniform = ballistic_apex(2.5 * vwall, p.shake.gravity, 0.0);
  const double gravity_radius = p.shake.resolved_gravity_radius(apex_uniform);
  const double apex = ballistic_apex(2.5 * vwall, p.shake.gravity, gravity_radius);
  if (hooks.log && apex > p.bed.box_height)
    hooks.log("warning: the strongest event moves the wall at up to " + format_number(vwall) +
              " m/s; grains thrown at 2.5 times that rise " + format_number(apex) + " m at g = " +
              format_number(p.shake.gravity) + " m/s^2" +
              (gravity_radius > 0 ? " falling off with height (R = " + format_number(gravity_radius) + " m)" : "") +
              ", above the box height " + format_number(p.bed.box_height) +
              " m: a long run may stop with 'launched beyond the box top' (raise 'Box height')");
  static_assert(max_wall_amplitude <= 0.8 * -kWallLow, "the wall must stay inside the box bottom");
  if (hooks.log && elided.events > 0)
    hooks.log("quiet events: " + std::to_string(elided.events) + " of " + std::to_string(given.events.size()) +
              " elided, " + quiet_rule(p.shake) + " (largest Gamma " + format_number(elided.gamma_max) +
              ", largest wall speed " + format_number(elided.speed_max) + " m/s, " + format_number(elided.energy) +
              " J/kg); " + std::to_string(fg.size()) + " to play");
  if (hooks.log && events_capped > 0)
    hooks.log("amplitude cap " + format_number(p.shake.amplitude_cap) + " m: " + std::to_string(events_capped) +
              " of " + std::to_string(fg.size()) + " events capped; the schedule's energy " +
              format_number(given.total_energy()) + " J/kg becomes " + format_number(schedule.total_energy()) + " J/kg");
  const double dt = p.shake.timestep > 0 ? p.shake.timestep : s.auto_timestep(1.0, vmax);
  s.dt = dt;
  s.lmp->command("timestep " + num(dt));
  if (hooks.log && p.shake.timestep <= 0 && p.shake.timestep_speed > 0)
    hooks.log("time step " + format_number(dt) + " s: contacts resolved at " + format_number(vmax) +
              " m/s (the wall's largest speed " + format_number(vwall) + " m/s, at least Timestep speed " +
              format_number(p.shake.timestep_speed) + " m/s; at Reference velocity " +
              format_number(p.contact.reference_velocity) + " m/s it would be " +
              format_number(s.auto_timestep(1.0, std::max(p.contact.reference_velocity, vwall))) + " s)");
  s.neighbors(p.shake.neighbor_skin, true);  // also after an in-process preparation, which keeps LAMMPS's defaults
  if (std::abs(s.gravity - p.shake.gravity) > 0 || gravity_radius != s.gravity_radius) {
    s.gravity_radius = gravity_radius;
    s.change_gravity(p.shake.gravity);
  }
  if (hooks.log && gravity_radius > 0)
    hooks.log("gravity falls off with height: g (R / (R + z))^2 with R = " + format_number(gravity_radius) +
              " m (the strongest event's estimated apex " + format_number(apex_uniform) + " m under uniform g, " +
              format_number(apex) + " m under this field)");
  const double out_dt = p.shake.output_interval > 0 ? p.shake.output_interval : 0.125 / fmax;
  const long out_steps = std::max<long>(1, std::lround(out_dt / dt));

  // The bed's weight, for the wall's power (its mass falls as grains escape; recomputed then).
  double total_mass = 0.0;
  for (double m : s.lmp->gather("rmass", 1)) total_mass += m;
  double mg = total_mass * p.shake.gravity;
  const double v_esc = p.shake.removal_speed(gravity_radius);
  if (hooks.log && v_esc < p.shake.resolved_escape_speed())
    hooks.log("escape: grains faster than " + format_number(v_esc) + " m/s, the escape speed sqrt(2 g R) of the field " +
              "falling off with height, leave the bin (the body's escape speed " +
              format_number(p.shake.resolved_escape_speed()) + " m/s is higher; such grains would never return)");

  ShakeState st;
  if (resume) {
    if (checkpoint_dir.empty()) throw InputError("--resume", "no checkpoint directory", "a directory");
    const std::string dir = checkpoint_to_resume(checkpoint_dir);  // current, or old after a kill mid-commit
    if (dir.empty()) throw InputError("--resume", "'" + checkpoint_dir + "' holds no checkpoint (current/state.json)", "a checkpoint directory of an interrupted run");
    const fs::path sp = fs::path(dir) / "state.json";
    std::ifstream in(sp);
    std::stringstream text;
    text << in.rdbuf();
    st = read_shake_state(text.str(), sp.string());
    if (st.event_shaken.size() != schedule.events.size())
      throw InputError("--resume", "the checkpoint belongs to a schedule of " + std::to_string(st.event_shaken.size()) +
                                       " events, not " + std::to_string(schedule.events.size()), "the same schedule");
    // The bin (restart) of the checkpoint replaces the loaded bed.
    s.lmp->command("clear");
    s.base_settings();
    const std::string rst = (fs::path(dir) / "bin.restart").string();
    if (!is_lammps_restart(rst)) throw InputError("--resume", "'" + rst + "' is not a LAMMPS restart", "a checkpoint of rubblequake");
    s.lmp->command("read_restart " + rst);
    s.interactions(p.shake.gravity, 1.0, dt, p.shake.neighbor_skin, true);
    s.run_time = st.run_time;
    s.expected_atoms -= st.escaped[0] + st.escaped[1] + st.escaped[2];  // they left before the checkpoint
    if (hooks.log) hooks.log("resume: event " + std::to_string(st.event) + " of " + std::to_string(fg.size()) +
                             ", schedule time " + format_number(st.shaken) + " s");
  } else {
    st.event_shaken.assign(schedule.events.size(), 0.0);
    st.ke0 = s.kinetic_energy();
    st.pe0 = s.potential_energy(p.shake.gravity);
    const ContactEnergy c0 = s.contact_energy();
    st.el0 = c0.total();
    st.tb0 = c0.tangential_bound;
    Metrics m0 = s.measure();
    m0.kinetic = st.ke0;
    st.series.push_back(m0);
    st.rest_surface = m0.surface;
    st.rest_depth = m0.depth;
    st.rest_wall_contacts = c0.wall_contacts;
    st.next_checkpoint = p.shake.checkpoint_interval;
  }

  // The energy fraction is against the schedule as given: a cap shows as energy not delivered.
  const double total_energy = given.total_energy();
  auto delivered_now = [&] { return delivered_energy(schedule, st.event_shaken); };
  // The wall program (shake_length, taper_length, wall_amplitude below).
  auto amp = [&](const ShakingEvent& ev, double tau) {
    return wall_amplitude(ev, tau, p.shake.follow_envelope, p.shake.duration_rounding);
  };

  auto set_wall = [&](const std::vector<Term>& terms, long nsteps) {
    s.wall_z = 0.0;
    for (const auto& t : terms) s.wall_z += t.a1 * std::sin(2 * kPi * t.f * (t.tau0 + nsteps * dt));
    if (terms.empty()) {
      s.lmp->command("variable rqzw equal 0.0");
      s.lmp->command("variable rqvw equal 0.0");
      return;
    }
    const double span = nsteps * dt;
    std::string z, v;
    for (const auto& t : terms) {
      const std::string sfrac = "(elapsed/" + std::to_string(nsteps) + ")";
      const std::string a = "(" + num(t.a0) + "+" + num(t.a1 - t.a0) + "*" + sfrac + ")";
      const std::string ph = "(2*PI*" + num(t.f) + "*(" + num(t.tau0) + "+" + num(span) + "*" + sfrac + "))";
      z += (z.empty() ? "" : "+") + a + "*sin" + ph;
      v += (v.empty() ? "" : "+") + std::string("(") + num((t.a1 - t.a0) / span) + "*sin" + ph + "+" + a + "*2*PI*" +
           num(t.f) + "*cos" + ph + ")";
    }
    s.lmp->command("variable rqzw equal \"" + z + "\"");
    s.lmp->command("variable rqvw equal \"" + v + "\"");
  };

  auto run_chunk = [&](long nsteps, bool moving) {
    s.wall_at_rest = !moving;  // set_wall({}, 1): z = 0 for the whole chunk
    if (moving) {
      // The wall's power F_w v_w at every step of the chunk, with the trapezoidal rule's weights
      // (1/2 at the set-up step 0 and at the last step N, 1 between): fix ave/time's running
      // mean over the N + 1 samples times (N + 1) dt is the chunk's work to O(dt^2).
      // The wall's force is the grains' total force less their weight: m g (uniform), or the sum
      // of the height-dependent gravity forces (compute rqgw of v_rqgz, negative).
      std::string weight = "+" + num(mg);
      if (gravity_radius > 0) {
        s.lmp->command("compute rqgw all reduce sum v_rqgz");
        weight = "-c_rqgw";
      }
      s.lmp->command("variable rqpw equal \"(fcm(all,z)" + weight + ")*v_rqvw*(1-0.5*(elapsed==0)-0.5*(elapsed==" +
                     std::to_string(nsteps) + "))\"");
      s.lmp->command("fix rqwork all ave/time 1 1 1 v_rqpw ave running");
    }
    s.run_steps(nsteps);
    if (moving) {
      st.wall_work += chunk_work(s.lmp->evaluate("f_rqwork"), nsteps, dt);
      s.lmp->command("unfix rqwork");
      if (gravity_radius > 0) s.lmp->command("uncompute rqgw");
    }
    st.steps += nsteps;
    st.run_time = s.run_time;
    ++st.chunks;
    const Impl::Escape e = s.remove_escaped(v_esc, p.shake.gravity);
    if (e.total() > 0) {
      for (int k = 0; k < 3; ++k) {
        st.escaped[k] += e.counts[k];
        st.tap_escaped[k] += e.counts[k];
      }
      st.escaped_energy += e.energy;
      double mass = 0.0;
      for (double m : s.lmp->gather("rmass", 1)) mass += m;
      mg = mass * p.shake.gravity;
      if (hooks.log)
        hooks.log("escape: " + std::to_string(e.counts[0]) + " S, " + std::to_string(e.counts[1]) + " M, " +
                  std::to_string(e.counts[2]) + " L left the body (launched upward faster than " + format_number(v_esc) +
                  " m/s above the bed) at t = " + format_number(st.run_time) + " s");
    }
  };

  long wall_contacts = 0;  // grains touching the wall at the last sample (the landed hold)
  auto record = [&] {
    const ContactEnergy c = s.contact_energy();
    st.max_overlap = std::max(st.max_overlap, c.max_overlap);
    wall_contacts = c.wall_contacts;
    Metrics m = s.measure();
    m.time = st.shaken;
    m.run_time = st.run_time;
    m.kinetic = s.kinetic_energy();
    st.delivered = delivered_now();
    m.energy_fraction = total_energy > 0 ? st.delivered / total_energy : 0.0;
    st.series.push_back(m);
  };

  auto checkpoint = [&] {
    if (checkpoint_dir.empty() || !periodic_due(p.shake.checkpoint_interval, st.next_checkpoint, st.run_time)) return;
    commit_checkpoint(
        checkpoint_dir,
        [&](const std::string& dir) {
          s.lmp->command("write_restart " + (fs::path(dir) / "bin.restart").string());
          s.write_text((fs::path(dir) / "state.json").string(), shake_state_text(st));
        },
        s.lmp->rank() == 0);
    // Continue from the checkpoint just written, exactly as a resumed run does, so that a run
    // killed and resumed ends in the same state as one that was not.
    s.lmp->command("clear");
    s.base_settings();
    s.lmp->command("read_restart " + (fs::path(checkpoint_dir) / "current" / "bin.restart").string());
    s.interactions(p.shake.gravity, 1.0, dt, p.shake.neighbor_skin, true);
  };

  // Dump interval: a LAMMPS dump (OVITO reads it) every so many seconds of simulated time, into
  // WORK/dumps/, numbered in order; the first at the start.
  auto trajectory_dump = [&] {
    if (!periodic_due(p.shake.dump_interval, st.next_dump, st.run_time)) return;
    const fs::path dir = fs::path(s.work) / "dumps";
    std::error_code ec;
    if (s.lmp->rank() == 0) fs::create_directories(dir, ec);
    char name[32];
    std::snprintf(name, sizeof name, "dump-%06ld.dump", st.dumps++);
    s.lmp->command("write_dump all custom " + (dir / name).string() + " id type diameter x y z vx vy vz modify sort id");
  };
  if (!resume) trajectory_dump();

  // The progress over the schedule time to shake (or the budget), also while settling: the events
  // to play as they are played (shake_length: rounded to half periods, so a 2 s event at
  // 0.0197 Hz is shaken for 25.4 s), not as given, or the bar stands at 100 % long before the end.
  double play_total = 0.0;
  for (size_t i : fg) play_total += shake_length(schedule.events[i], p.shake.duration_rounding);
  auto report_progress = [&] {
    if (!hooks.progress) return;
    const double end = p.shake.budget_time > 0 ? std::min(p.shake.budget_time, play_total) : play_total;
    ShakeProgress pr{static_cast<long>(st.event), static_cast<long>(fg.size()), st.shaken, end,
                     end > 0 ? std::min(1.0, st.shaken / end) : 0.0, wall_elapsed()};
    pr.settling = st.settling;
    pr.settle_time = st.settling ? st.settle_time : 0.0;
    pr.settle_limit = st.settling ? st.settle_limit : 0.0;
    hooks.progress(pr);
  };
  auto stop_for_budget = [&]() -> bool {
    st.stop_reason = stop_reason(p.shake, st.taps, st.series, st.shaken, wall_elapsed());
    return !st.stop_reason.empty();
  };

  // Gamma of a foreground event at the wall, the background's added (as elide_quiet measures it).
  auto gamma_at_wall = [&](const ShakingEvent& ev) {
    double sum = wall_gamma(ev, p.shake.gravity);
    for (size_t b : bg) sum += wall_gamma(schedule.events[b], p.shake.gravity);
    return sum;
  };
  // The bed after an event: a tap, measured now.
  // `quench`: the tap as the quench of a held tap left it (Quench held taps, Quench settle time: its
  // quench fields); every other field is measured here.
  auto record_tap = [&](const ShakingEvent& ev, bool at_rest, long aloft, bool landed, const Tap& quench = Tap{}) {
    Tap t = quench;
    t.aloft = aloft;
    t.landed = landed && !at_rest;
    t.fast_forwarded = st.tap_fast_forwarded;
    st.tap_fast_forwarded = 0;
    t.event = static_cast<long>(fg[st.event]);
    t.gamma = gamma_at_wall(ev);
    t.time = st.run_time;
    t.settle_limit = st.settle_limit;
    t.up_speed = st.up_speed;
    t.at_rest = at_rest;
    for (int k = 0; k < 3; ++k) {
      t.escaped[k] = st.tap_escaped[k];
      st.tap_escaped[k] = 0;
    }
    t.metrics = s.measure();
    t.metrics.time = st.shaken;
    t.metrics.run_time = st.run_time;
    t.metrics.kinetic = s.kinetic_energy();
    t.metrics.energy_fraction = total_energy > 0 ? delivered_now() / total_energy : 0.0;
    st.taps.push_back(t);
    st.rest_surface = t.metrics.surface;
    st.rest_depth = t.metrics.depth;
    st.rest_wall_contacts = wall_contacts;  // a settling tap follows its chunk's record(): the contacts now
    if (!at_rest && !t.landed) ++st.taps_not_at_rest;
  };
  // The largest upward grain speed now (0 if every grain falls or rests).
  auto largest_up_speed = [&] {
    double v = 0.0;
    const auto vel = s.lmp->gather("v", 3);
    for (size_t i = 2; i < vel.size(); i += 3) v = std::max(v, vel[i]);  // the wall is at rest at an event's end
    return v;
  };
  double largest_diameter = 0.0;  // of the classes in the bed: "aloft" is two of them above its surface
  for (const auto& c : p.bed.classes)
    if (c.count > 0) largest_diameter = std::max(largest_diameter, c.diameter * (1.0 + p.bed.size_spread));

  const long max_chunk = out_steps;
  for (;;) {
    if (st.event >= fg.size()) {
      st.stop_reason = "schedule complete";
      break;
    }
    const ShakingEvent& ev = schedule.events[fg[st.event]];
    const double len = shake_length(ev, p.shake.duration_rounding), taper = taper_length(ev, p.shake.duration_rounding);
    if (st.settling) {
      set_wall({}, 1);
      // Cloud step factor: a dilute cloud clear of the wall (decided after the last chunk) runs at
      // the larger step, over the same sample interval in time.
      const double factor = st.cloud ? p.shake.cloud_step_factor : 1.0;
      s.set_timestep(dt * factor);
      const long n = st.cloud ? std::max<long>(1, std::lround(max_chunk / factor)) : max_chunk;
      run_chunk(n, false);
      st.settle_time += n * s.dt;
      if (st.cloud) {
        st.cloud_steps += n;
        st.cloud_time += n * s.dt;
        st.tap_cloud_time += n * s.dt;
      }
      // At rest: the KE ratio below the threshold and no grain higher than two of the largest grains' diameters above
      // the bed's surface before the event (the KE test alone passes a lone grain at its apex).
      // The bed has landed (Landed fraction > 0): the grains below that height at rest, and at most
      // that fraction of all grains, fines only, still higher.
      const double top = st.rest_surface > 0 ? st.rest_surface + 2.0 * largest_diameter : INFINITY;
      Impl::Gathered gathered;  // filled where Fast-forward flights may use it
      const LandingCounts landing =
          s.landing(p.shake.gravity, top, p.shake.fast_forward_flights, p.shake.fast_forward_flights ? &gathered : nullptr);
      const SettleVerdict verdict = settle_verdict(landing, p.shake.settle_ke_threshold, p.shake.landed_fraction);
      const bool settled = verdict.settled;
      double ratio = verdict.ratio;  // the quench of a held tap updates it
      long aloft = verdict.aloft;
      // The landed hold: the bed landed (bed_landed: on the wall again, its depth back within
      // kLandedDepthTolerance of its depth at rest) at every sample of the last Landed hold s.  The
      // chunk's sample is taken first (it does not depend on the tap): the hold reads its depth and
      // wall contacts.
      record();
      // It relaxes the KE threshold only: the grains aloft are held to the at-rest rule (none, or
      // Landed fraction of fines).
      const bool hold_over = !settled && p.shake.landed_hold > 0 &&
                             landed_hold_over(st.landed_at, st.settle_time,
                                              bed_landed(wall_contacts, st.rest_wall_contacts, st.series.back().depth, st.rest_depth),
                                              p.shake.landed_hold);
      const bool held = hold_over && aloft_allowed(landing, p.shake.landed_fraction);
      if (held) aloft = landing.aloft;
      // Fast-forward flights: the bed below done (at rest below top, or landed for the hold) and
      // only fines aloft: they are moved to the bed along their flights and land in the next chunk,
      // which takes the tap.
      bool forwarded = false;
      if (p.shake.fast_forward_flights && landing.aloft > 0 && landing.aloft_boulders == 0 &&
          (landing.ratio < p.shake.settle_ke_threshold || hold_over) && st.settle_time < st.settle_limit) {
        const Impl::FastForward ff = s.fast_forward_aloft(gathered, top, p.shake.gravity);
        if (ff.moved > 0) {
          forwarded = true;
          st.tap_fast_forwarded += ff.moved;
          if (hooks.log)
            hooks.log("settle after event " + std::to_string(st.event + 1) + ": " + std::to_string(ff.moved) +
                      " fine" + (ff.moved == 1 ? "" : "s") + " in free flight above the bed moved along " +
                      (ff.moved == 1 ? "its flight" : "their flights") + " to it (up to " + format_number(ff.longest) +
                      " s of flight skipped" + (ff.left > 0 ? ", " + std::to_string(ff.left) + " left to LAMMPS" : "") +
                      ") after " + format_number(st.settle_time) + " s");
        }
      }
      if (!forwarded && (settled || held || st.settle_time >= st.settle_limit)) {
        // Quench held taps: the held bed brought to rest before it is measured (the next impact
        // comes years later).
        Tap q;  // what the quench (and the settling after it) did: its four fields
        if (held && p.shake.quench_held_taps) {
          // Every contact time the grains below top that touch another or the wall are stopped:
          // the bed is held where it is (its elastic energy drained, as the preparation drains its
          // beds), while a grain in free flight (a fine in a bounce, an M caught mid-bounce) flies
          // on until it lands, and is stopped there.  Until no grain below top flies and the
          // touching grains' KE ratio meets the threshold, checked every fourth stop; at most
          // kQuenchTime s.
          const double ratio_held = ratio, time_held = st.settle_time;
          const long contact_steps = std::max<long>(1, std::lround(p.shake.steps_per_contact));
          int stops = 0;
          Impl::QuenchSurvey survey;  // the bed below top: the touching grains' KE, the grains in free flight
          bool sampled = false;       // the series has a sample of the bed as it is now
          s.set_timestep(dt);
          double next_sample = st.settle_time + max_chunk * dt;
          for (;;) {
            q.quenched_energy += s.quench(top);
            run_chunk(contact_steps, false);
            st.settle_time += contact_steps * s.dt;
            sampled = false;
            if (++stops % 4 != 0) continue;
            survey = s.quench_survey(top);
            if (survey.ratio_touching < p.shake.settle_ke_threshold && survey.boulders_flying == 0 && survey.fines_flying == 0) {
              q.quenched = true;
              break;
            }
            if (st.settle_time - time_held >= kQuenchTime) break;
            if (st.settle_time >= next_sample) {  // the series keeps its sample interval
              record();
              sampled = true;
              next_sample += max_chunk * dt;
              report_progress();
            }
          }
          {
            const LandingCounts lq = s.landing(p.shake.gravity, top);
            ratio = settle_verdict(lq, p.shake.settle_ke_threshold, p.shake.landed_fraction).ratio;
            aloft = lq.aloft;
          }
          const double ratio_quenched = ratio;  // of all grains, as the quench left them
          // Quench settle time: then the bed followed freely, a sample interval at a time, until it
          // meets the at-rest rule: the fines stopped where they first touched roll into the hollows.
          const double time_quenched = st.settle_time;
          if (p.shake.quench_settle > 0) {
            LandingCounts lf;
            for (;;) {
              run_chunk(max_chunk, false);
              st.settle_time += max_chunk * s.dt;
              record();
              sampled = true;
              report_progress();
              lf = s.landing(p.shake.gravity, top);
              if (settle_verdict(lf, p.shake.settle_ke_threshold, 0.0).settled) {
                q.quench_settled = true;
                break;
              }
              if (st.settle_time - time_quenched >= p.shake.quench_settle) break;
            }
            q.quench_settle = st.settle_time - time_quenched;
            ratio = settle_verdict(lf, p.shake.settle_ke_threshold, p.shake.landed_fraction).ratio;
            aloft = lf.aloft;
          }
          if (!sampled) record();  // the tap's sample (its wall contacts, for the next landing)
          st.quenched_energy += q.quenched_energy;
          if (hooks.log)
            hooks.log("settle after event " + std::to_string(st.event + 1) + ": the held bed " +
                      (q.quenched ? std::string("brought to rest") : std::string("NOT brought to rest")) +
                      " (Quench held taps): KE ratio " + format_number(ratio_held) + " -> " + format_number(survey.ratio_touching) +
                      " of the grains in contact (" + format_number(ratio_quenched) + " of all)" +
                      " in " + std::to_string(stops) + " stops and " + format_number(time_quenched - time_held) + " s, " +
                      format_number(q.quenched_energy) + " J removed" +
                      (survey.boulders_flying + survey.fines_flying > 0
                           ? ", " + std::to_string(survey.boulders_flying) + " M or L and " + std::to_string(survey.fines_flying) +
                                 " fines still in flight below top after " + format_number(kQuenchTime) + " s"
                           : std::string()));
          if (hooks.log && p.shake.quench_settle > 0)
            hooks.log("settle after event " + std::to_string(st.event + 1) + ": after the quench the bed settled freely for " +
                      format_number(q.quench_settle) + " s (Quench settle time): " +
                      (q.quench_settled ? std::string("at rest") : "NOT at rest after " + format_number(p.shake.quench_settle) + " s") +
                      ", KE ratio " + format_number(ratio) + (aloft > 0 ? ", " + std::to_string(aloft) + " fines aloft" : std::string()));
        }
        if (hooks.log)
          hooks.log("settle after event " + std::to_string(st.event + 1) + ": " +
                    (settled ? (aloft > 0 ? "the bed has landed (" + std::to_string(aloft) + " fines still aloft)"
                                          : std::string("at rest"))
                     : held ? "landed " + format_number(st.settle_time - st.landed_at) +
                                  " s ago (on the wall, its depth back within " + format_number(100 * kLandedDepthTolerance) +
                                  " % of its depth at rest), taken before the KE threshold"
                            : "STILL MOVING at the settling limit (the event's flight + margin)") +
                    " after " + format_number(st.settle_time) + " s of " + format_number(st.settle_limit) +
                    " s allowed (KE ratio " + format_number(ratio) + ", largest upward speed at the event's end " +
                    format_number(st.up_speed) + " m/s" +
                    (st.tap_cloud_time > 0 ? "; " + format_number(st.tap_cloud_time) + " s of it a dilute cloud at " +
                                                 format_number(p.shake.cloud_step_factor) + " times the step"
                                           : std::string()) +
                    ")");
        st.tap_cloud_time = 0.0;
        record_tap(ev, settled, aloft, held, q);
        st.settling = false;
        st.settle_time = 0.0;
        st.landed_at = -1.0;
        ++st.event;
        st.tau = 0.0;
      }
      // The next chunk's step: the cloud's where the bed is still settling as a dilute cloud clear
      // of the wall (the fines just moved by Fast-forward flights land in the next chunk: not).
      st.cloud = st.settling && !forwarded && p.shake.cloud_step_factor > 1.0 &&
                 cloud_step(st.series.back().depth, st.rest_depth, landing.wall_gap, landing.speed_max, max_chunk * dt,
                            p.bed.classes[0].diameter);
      trajectory_dump();
      checkpoint();
      report_progress();  // settling: the schedule time shaken stays where the event left it
      // The wall-clock budget is a safety limit: it holds during a flight too (the tap is then
      // not recorded; the log and the stop reason say so).
      if (st.settling && p.shake.budget_wall > 0 && wall_elapsed() >= p.shake.budget_wall) {
        if (hooks.log)
          hooks.log("budget wall reached while the bed settles after event " + std::to_string(st.event + 1) +
                    " (" + format_number(st.settle_time) + " s of " + format_number(st.settle_limit) + " s): no tap recorded");
        st.stop_reason = "budget wall";
        break;
      }
      continue;
    }
    if (stop_for_budget()) break;
    s.set_timestep(dt);  // the wall moves: the event's step
    // The next boundary: the output interval, the taper start, the event end, the budget.
    double t_end = std::min(len, st.tau + out_steps * dt);
    if (st.tau < len - taper - 1e-12) t_end = std::min(t_end, len - taper);
    if (p.shake.budget_time > 0) t_end = std::min(t_end, st.tau + (p.shake.budget_time - st.shaken));
    long n = std::max<long>(1, std::lround((t_end - st.tau) / dt));
    const double span = n * dt;
    std::vector<Term> terms;
    terms.push_back({amp(ev, st.tau), amp(ev, st.tau + span), ev.frequency, st.tau});
    for (size_t b : bg) {
      const ShakingEvent& be = schedule.events[b];
      const double bt = st.background_tau;
      if (bt >= be.duration) continue;
      // In "settle" mode the background follows each event's ramp-down too (the wall rests
      // between events); in "immediate" mode it runs on.
      double f0 = 1.0, f1 = 1.0;
      if (p.shake.between_events == "settle" || st.event + 1 == fg.size()) {
        if (st.tau > len - taper) f0 = std::max(0.0, (len - st.tau) / taper);
        if (st.tau + span > len - taper) f1 = std::max(0.0, (len - st.tau - span) / taper);
      }
      terms.push_back({be.amplitude * f0, be.amplitude * f1, be.frequency, bt});
    }
    set_wall(terms, n);
    run_chunk(n, true);
    st.tau += span;
    st.shaken += span;
    st.background_tau += span;
    st.event_shaken[fg[st.event]] += span;
    for (size_t b : bg) st.event_shaken[b] += span;
    const bool event_done = st.tau >= len - 0.5 * dt;
    if (event_done) {
      if (hooks.log)
        hooks.log("event " + std::to_string(st.event + 1) + "/" + std::to_string(fg.size()) + ": f = " +
                  format_number(ev.frequency) + " Hz, A = " + format_number(ev.amplitude) + " m, Gamma = " +
                  format_number(wall_gamma(ev, p.shake.gravity)) + ", " +
                  format_number(len) + " s shaken (of " + format_number(ev.duration) + " s)");
      if (p.shake.between_events == "settle") {
        // The settling limit from this event's flight: a grain leaving at v_up lands after
        // 2 v_up / g, its bounces of restitution e add up to 1/(1 - e) times that.
        st.up_speed = largest_up_speed();
        st.settle_limit = settle_limit(st.up_speed, p.shake.gravity, gravity_radius, p.contact.restitution, p.shake.settle_margin);
        st.settling = true;
        st.settle_time = 0.0;
        st.cloud = false;  // the bed leaves the wall during the first chunks
      } else {
        st.up_speed = 0.0;
        st.settle_limit = 0.0;
        record_tap(ev, false, 0, false);  // "immediate": the next event starts at once, the bed as it is
        ++st.event;
        st.tau = 0.0;
      }
    }
    record();
    trajectory_dump();
    checkpoint();
    report_progress();
  }
  // The contacts' energy with the wall where the last forces were computed (the end of the last
  // chunk: its rest position unless a budget stopped an event midway), before it is reset.
  const ContactEnergy c_end = s.contact_energy();
  s.set_timestep(dt);
  set_wall({}, 1);
  s.wall_at_rest = false;  // the next runs (a preparation, another shake) start with the region wall

  ShakeResult r;
  r.series = st.series;
  r.taps = st.taps;
  r.taps_not_at_rest = st.taps_not_at_rest;
  r.energy_total = total_energy;
  r.events_capped = events_capped;
  r.energy_capped = schedule.total_energy() + elided.energy;
  r.events_elided = elided.events;
  r.energy_elided = elided.energy;
  r.gamma_elided_max = elided.gamma_max;
  r.speed_elided_max = elided.speed_max;
  r.energy_delivered = delivered_now();
  r.energy_fraction = total_energy > 0 ? r.energy_delivered / total_energy : 0.0;
  r.shaken_time = st.shaken;
  r.run_time = st.run_time;
  r.events_total = static_cast<long>(fg.size()) + elided.events;  // as given, the elided ones included
  r.events_done = static_cast<long>(std::min(st.event, fg.size()));
  r.stop_reason = st.stop_reason;
  for (int k = 0; k < 3; ++k) r.escaped[k] = st.escaped[k];
  r.escaped_energy = st.escaped_energy;
  r.quenched_energy = st.quenched_energy;
  r.escape_speed = v_esc;
  r.max_overlap = st.max_overlap;
  r.max_overlap_over_d = st.max_overlap / p.bed.classes[0].diameter;
  if (hooks.log && r.max_overlap_over_d > kOverlapWarning)
    hooks.log("warning: the largest contact overlap at the samples was " + format_number(r.max_overlap_over_d) +
              " of a fine's diameter, above " + format_number(kOverlapWarning) +
              ": the contacts are too soft for this shaking (raise Contact/Stiffness scale or lower the time step)");
  r.timestep = dt;
  r.steps = st.steps;
  r.cloud_steps = st.cloud_steps;
  r.cloud_time = st.cloud_time;
  r.natoms = static_cast<long>(s.lmp->natoms());
  r.wall_seconds = wall_elapsed();
  r.wall_work = st.wall_work;
  r.kinetic_change = s.kinetic_energy() - st.ke0;
  r.potential_change = s.potential_energy(p.shake.gravity) - st.pe0;
  r.elastic_change = c_end.total() - st.el0;
  r.tangential_bound = std::max(st.tb0, c_end.tangential_bound);
  for (int t : s.lmp->gather_type()) {
    if (t == 2) ++r.medium_total;
    if (t == 3) ++r.large_total;
  }
  if (hooks.log)
    hooks.log("shake: stopped (" + r.stop_reason + ") after " + format_number(r.shaken_time) + " s of shaking, " +
              std::to_string(r.steps) + " steps" +
              (r.cloud_steps > 0 ? " (" + std::to_string(r.cloud_steps) + " of them a dilute cloud's, at " +
                                       format_number(p.shake.cloud_step_factor) + " times the step, over " +
                                       format_number(r.cloud_time) + " s)"
                                 : std::string()) +
              "; energy delivered " + format_number(r.energy_fraction) +
              " of the schedule's");
  return r;
}

double shake_length(const ShakingEvent& ev, const std::string& rounding) {
  if (rounding == "exact") return ev.duration;
  const double half = 0.5 / ev.frequency;
  return std::max(half, std::round(ev.duration / half) * half);
}

double taper_length(const ShakingEvent& ev, const std::string& rounding) {
  return std::min(0.25 / ev.frequency, 0.25 * shake_length(ev, rounding));
}

double wall_amplitude(const ShakingEvent& ev, double tau, bool follow_envelope, const std::string& rounding) {
  const double len = shake_length(ev, rounding), taper = taper_length(ev, rounding);
  double a = ev.amplitude * (follow_envelope && !ev.envelope.empty() ? ev.envelope_at(std::min(tau, ev.duration * (1 - 1e-12))) : 1.0);
  if (tau > len - taper) a *= std::max(0.0, (len - tau) / taper);
  return a;
}

ShakingSchedule round_durations(const ShakingSchedule& schedule, const ShakeSpec& shake) {
  if (shake.duration_rounding != "energy") return schedule;
  ShakingSchedule out = schedule;
  for (ShakingEvent& e : out.events) {
    if (e.background) continue;
    const double played = shake_length(e, "half periods");
    const double k = std::sqrt(e.duration / played);
    e.amplitude *= k;
    e.gamma *= k;
    e.duration = played;
  }
  return out;
}

double program_energy_ratio(const ShakingSchedule& played, const ShakeSpec& shake) {
  bool any_foreground = false;
  for (const ShakingEvent& e : played.events) any_foreground = any_foreground || !e.background;
  double carried = 0.0, programmed = 0.0;
  for (const ShakingEvent& e : played.events) {
    if (e.background && any_foreground) continue;
    carried += e.energy;
    programmed += e.energy * shake_length(e, shake.duration_rounding) / e.duration;
  }
  return carried > 0 ? programmed / carried : 1.0;
}

ShakingSchedule played_schedule(const ShakingSchedule& schedule, const ShakeSpec& shake, long& capped,
                                Elision& elided) {
  return elide_quiet(cap_amplitudes(round_durations(schedule, shake), shake, capped), shake, elided);
}

std::string stop_reason(const ShakeSpec& spec, const std::vector<Tap>& taps, const std::vector<Metrics>& series,
                        double shaken, double wall_seconds) {
  if (spec.budget_taps > 0 && static_cast<long>(taps.size()) >= spec.budget_taps) return "budget taps";
  if (spec.plateau_taps >= 2 && static_cast<long>(taps.size()) >= spec.plateau_taps) {
    double lo = INFINITY, hi = -INFINITY;
    for (auto t = taps.end() - spec.plateau_taps; t != taps.end(); ++t) {
      lo = std::min(lo, t->metrics.zcom_medium);
      hi = std::max(hi, t->metrics.zcom_medium);
    }
    if (std::isfinite(lo) && hi - lo < spec.plateau_tolerance) return "plateau of the taps";
  }
  if (spec.budget_time > 0 && shaken >= spec.budget_time - 1e-9) return "budget time";
  if (spec.budget_wall > 0 && wall_seconds >= spec.budget_wall) return "budget wall";
  if (spec.plateau_window > 0 && shaken >= spec.plateau_window && series.size() > 2) {
    const Metrics& now = series.back();
    const Metrics* past = &series.front();
    for (const auto& m : series)
      if (m.time <= now.time - spec.plateau_window) past = &m;
    if (std::isfinite(now.zcom_medium) && std::abs(now.zcom_medium - past->zcom_medium) < spec.plateau_tolerance)
      return "plateau";
  }
  return "";
}

ShakingSchedule cap_amplitudes(const ShakingSchedule& schedule, const ShakeSpec& shake, long& capped) {
  capped = 0;
  if (!(shake.amplitude_cap > 0)) return schedule;
  ShakingSchedule out = schedule;
  // The background superimposed on every foreground event (SEE), unless it is played alone.
  bool any_foreground = false;
  double background = 0.0;
  for (const ShakingEvent& e : out.events) {
    any_foreground = any_foreground || !e.background;
    if (e.background && shake.background) background += e.amplitude;
  }
  if (!any_foreground) background = 0.0;
  const double room = shake.amplitude_cap - background;
  if (!(room > 0))
    throw InputError("amplitude cap",
                     format_number(shake.amplitude_cap) + " m leaves no room above the background's " +
                         format_number(background) + " m",
                     "> " + format_number(background) + " m (and <= " + format_number(max_wall_amplitude) + " m)");
  for (ShakingEvent& e : out.events) {
    if (e.background && any_foreground) continue;
    if (e.amplitude <= room) continue;
    const double k = room / e.amplitude;
    e.amplitude = room;
    e.gamma *= k;
    e.energy *= k * k;
    ++capped;
  }
  return out;
}

void require_playable(const ShakingSchedule& given, const ShakeSpec& shake) {
  given.validate();
  long capped = 0;
  Elision elided;
  const ShakingSchedule schedule = played_schedule(given, shake, capped, elided);
  double background = 0.0;
  bool any_foreground = false;
  for (const ShakingEvent& e : schedule.events) {
    any_foreground = any_foreground || !e.background;
    if (e.background && shake.background) background += e.amplitude;
  }
  double amax = 0.0;
  for (const ShakingEvent& e : schedule.events)
    amax = std::max(amax, any_foreground ? (e.background ? 0.0 : e.amplitude + background) : e.amplitude);
  if (amax > max_wall_amplitude * (1 + 1e-12))
    throw InputError("schedule",
                     "amplitude " + format_number(amax) +
                         " m (events plus background) moves the wall below the box bottom (Shaking/Amplitude cap plays "
                         "such events capped)",
                     "<= " + format_number(max_wall_amplitude) + " m");
}

std::string tap_endings_note(const ShakeResult& r, const ShakeSpec& shake) {
  if (shake.between_events != "settle") return "";
  std::string s;
  if (r.taps_not_at_rest > 0) s += ", " + std::to_string(r.taps_not_at_rest) + " of them STILL MOVING at their settling limit";
  const auto landed = std::count_if(r.taps.begin(), r.taps.end(), [](const Tap& t) { return t.landed; });
  if (landed > 0)
    s += ", " + std::to_string(landed) + " of them taken once the bed had been landed for at least " +
         format_number(shake.landed_hold) + " s (Landed hold), before the KE threshold";
  const auto quenched = std::count_if(r.taps.begin(), r.taps.end(), [](const Tap& t) { return t.quenched; });
  if (quenched > 0)
    s += std::string(quenched == landed ? " and" : ", " + std::to_string(quenched) + " of these") +
         " brought to rest by stopping the bed's grains (Quench held taps)";
  const auto settled_after = std::count_if(r.taps.begin(), r.taps.end(), [](const Tap& t) { return t.quench_settle > 0; });
  const auto settled_ok = std::count_if(r.taps.begin(), r.taps.end(), [](const Tap& t) { return t.quench_settled; });
  if (settled_after > 0)
    s += ", then followed freely (Quench settle time): " + std::to_string(settled_ok) + " of " + std::to_string(settled_after) +
         " at rest within " + format_number(shake.quench_settle) + " s";
  long forwarded = 0;
  for (const Tap& t : r.taps) forwarded += t.fast_forwarded;
  if (forwarded > 0)
    s += "; " + std::to_string(forwarded) + " fine" + (forwarded == 1 ? "" : "s") +
         " in free flight over a bed done moved along " + (forwarded == 1 ? "its flight" : "their flights") +
         " to it (Fast-forward flights)";
  return s;
}

int tap_threw_bed(const Tap& t, double gravity) {
  if (t.settle_limit <= 0 || !(gravity > 0) || !(t.metrics.depth > 0)) return -1;  // "immediate": not measured
  return t.up_speed * t.up_speed / (2 * gravity) > kThrownRiseFraction * t.metrics.depth ? 1 : 0;
}

std::string loudest_event_clause(double gmax, int thrown, double up_speed) {
  const std::string g = format_number(gmax);
  if (thrown == 1) return "the loudest event (Gamma = " + g + " at the wall) threw the bed off it";
  if (thrown == 0)
    return "the loudest event reached Gamma = " + g + " at the wall but did not throw the bed" +
           (up_speed >= 0 ? " (its fastest grain moved up at " + format_number(up_speed) + " m/s at the event's end)" : "");
  return "the loudest event (Gamma = " + g + " at the wall) accelerated the wall faster than gravity";
}

std::string outcome_sentence(const ShakeResult& r, const ShakingSchedule& schedule, const ShakeSpec& shake) {
  std::ostringstream s;
  auto f = [](double v) { return format_number(v); };
  // The loudest event played: its tap's Gamma, or (stopped within the first event) the schedule's.
  // The loudest event played: the taps' Gammas and, for a run stopped within an event, that
  // event's (the background's added), as the bin played them (after cap and elision).
  double gmax = 0.0;
  for (const Tap& t : r.taps) gmax = std::max(gmax, t.gamma);
  if (r.stop_reason != "schedule complete") {
    long capped = 0;
    Elision e;
    const ShakingSchedule played = played_schedule(schedule, shake, capped, e);
    auto g = [&](const ShakingEvent& ev) { return wall_gamma(ev, shake.gravity); };
    double g_bg = 0.0;
    std::vector<const ShakingEvent*> fg;
    for (const ShakingEvent& ev : played.events) {
      if (ev.background && shake.background) g_bg += g(ev);
      if (!ev.background) fg.push_back(&ev);
    }
    if (fg.empty()) {
      gmax = std::max(gmax, g_bg);
    } else if (r.events_done < static_cast<long>(fg.size())) {
      gmax = std::max(gmax, g(*fg[static_cast<std::size_t>(r.events_done)]) + g_bg);
    }
  }
  // Every event below Quiet gamma: nothing was shaken, and the sentence says why in those terms
  // (EE at Gamma_1 or Gamma_3 of one history under the laptop preset's 0.3).
  if (r.stop_reason == "schedule complete" && r.events_done == 0 && r.events_elided > 0 && r.taps.empty()) {
    s << "No event of the " << schedule.kind << " schedule was played: its " << r.events_elided << " event"
      << (r.events_elided == 1 ? " reaches" : "s reach at most") << " Gamma = " << f(r.gamma_elided_max)
      << " at the wall";
    if (shake.quiet_speed > 0)
      s << " and a peak wall speed of " << f(r.speed_elided_max) << " m/s, each below "
        << (shake.quiet_gamma > 0 ? "Quiet gamma " + f(shake.quiet_gamma) + " or " : "") << "Quiet speed "
        << f(shake.quiet_speed) << " m/s";
    else
      s << ", below Quiet gamma " << f(shake.quiet_gamma);
    s << " (what cannot move a grain measurably, docs/dem.md section 4), so the bed was not shaken";
    if (!r.series.empty())
      s << " (z-COM(M)/depth " << f(r.series.front().zcom_medium) << ", M " << r.series.front().medium_upper << ", L "
        << r.series.front().large_upper << " in the upper layer)";
    s << ".";
    return s.str();
  }
  if (r.stop_reason == "schedule complete")
    s << "The whole " << schedule.kind << " schedule was played (" << r.events_done << " event"
      << (r.events_done == 1 ? "" : "s") << (r.events_elided > 0 ? ", " + std::to_string(r.events_elided) + " quiet ones elided" : "")
      << ")";
  else
    s << "The run stopped at its " << r.stop_reason << " after " << f(r.shaken_time) << " s of a "
      << f(schedule.total_duration()) << " s " << schedule.kind << " schedule (" << f(r.energy_fraction)
      << " of its energy, " << r.events_done << " of " << r.events_total << " events)";
  const Tap* loudest = nullptr;
  for (const Tap& t : r.taps)
    if (!loudest || t.gamma > loudest->gamma) loudest = &t;
  const int thrown = loudest && loudest->gamma >= gmax ? tap_threw_bed(*loudest, shake.gravity) : -1;
  if (gmax < 1.0)
    s << "; at Gamma <= " << f(gmax) << " the wall never accelerates faster than gravity, so the bed stayed on it";
  else
    s << "; " << loudest_event_clause(gmax, thrown, thrown == 0 ? loudest->up_speed : -1.0);
  if (r.series.empty()) return s.str() + ".";
  const Metrics& a = r.series.front();
  const bool outcome_tap = !r.taps.empty() && (r.taps.back().at_rest || r.taps.back().landed);
  const Metrics& z = outcome_tap ? r.taps.back().metrics : r.series.back();
  const double dz = z.zcom_medium - a.zcom_medium;
  s << ", and ";
  if (z.medium_upper > a.medium_upper || z.large_upper > a.large_upper)
    s << "boulders rose into the upper layer (M " << a.medium_upper << " -> " << z.medium_upper << ", L " << a.large_upper
      << " -> " << z.large_upper << "; z-COM(M)/depth " << f(a.zcom_medium) << " -> " << f(z.zcom_medium) << ")";
  else if (z.medium_upper < a.medium_upper || z.large_upper < a.large_upper)
    s << "boulders left the upper layer (M " << a.medium_upper << " -> " << z.medium_upper << ", L " << a.large_upper
      << " -> " << z.large_upper << "; z-COM(M)/depth " << f(a.zcom_medium) << " -> " << f(z.zcom_medium) << ")";
  else if (std::abs(dz) < 0.01)
    s << "no boulder moved measurably (z-COM(M)/depth " << f(a.zcom_medium) << " -> " << f(z.zcom_medium) << ")";
  else
    s << "the M boulders' height changed (z-COM(M)/depth " << f(a.zcom_medium) << " -> " << f(z.zcom_medium)
      << ") with the upper-layer counts unchanged";
  s << (!r.taps.empty() && !outcome_tap && shake.between_events == "settle" ? ", measured with the bed still moving"
        : !r.taps.empty() && r.taps.back().landed
            ? ", measured at least " + f(shake.landed_hold) + " s after the bed landed" +
                  (r.taps.back().quenched ? std::string(" and brought to rest") : std::string())
                                                  : "");
  const long escaped = r.escaped[0] + r.escaped[1] + r.escaped[2];
  if (escaped > 0)
    s << "; " << escaped << " grain" << (escaped == 1 ? "" : "s") << " (S " << r.escaped[0] << ", M " << r.escaped[1] << ", L "
      << r.escaped[2] << ") left the body faster than its escape speed " << f(r.escape_speed) << " m/s";
  s << ".";
  return s.str();
}


ShakingSchedule elide_quiet(const ShakingSchedule& schedule, const ShakeSpec& shake, Elision& elided) {
  elided = Elision{};
  const bool by_gamma = shake.quiet_gamma > 0, by_speed = shake.quiet_speed > 0;
  if (!by_gamma && !by_speed) return schedule;
  auto speed_of = [](const ShakingEvent& e) { return e.amplitude * (2 * kPi * e.frequency); };
  auto gamma_of = [&](const ShakingEvent& e) { return wall_gamma(e, shake.gravity); };
  auto quiet = [&](double gamma, double speed) {
    return (by_gamma && gamma < shake.quiet_gamma) || (by_speed && speed < shake.quiet_speed);
  };
  auto elide = [&](const ShakingEvent& e, double gamma, double speed) {
    ++elided.events;
    elided.energy += e.energy;
    elided.gamma_max = std::max(elided.gamma_max, gamma);
    elided.speed_max = std::max(elided.speed_max, speed);
  };
  double gamma_bg = 0.0, speed_bg = 0.0;
  bool any_foreground = false;
  for (const ShakingEvent& e : schedule.events) {
    if (e.background && shake.background) {
      gamma_bg += gamma_of(e);
      speed_bg += speed_of(e);
    }
    any_foreground = any_foreground || !e.background;
  }
  ShakingSchedule out = schedule;
  out.events.clear();
  std::vector<const ShakingEvent*> backgrounds;
  for (const ShakingEvent& e : schedule.events) {
    if (e.background && any_foreground) {
      backgrounds.push_back(&e);
      continue;
    }
    const double g = gamma_of(e) + (any_foreground ? gamma_bg : 0.0);
    const double v = speed_of(e) + (any_foreground ? speed_bg : 0.0);
    if (quiet(g, v))
      elide(e, g, v);
    else
      out.events.push_back(e);
  }
  // The background is superimposed on the events played; with none played it is an event of
  // its own, elided where it is quiet alone.
  const bool played = !out.events.empty();
  for (const ShakingEvent* b : backgrounds) {
    const double g = gamma_of(*b), v = speed_of(*b);
    if (played || !quiet(g, v))
      out.events.push_back(*b);
    else
      elide(*b, g, v);
  }
  std::stable_sort(out.events.begin(), out.events.end(),
                   [](const ShakingEvent& a, const ShakingEvent& b) { return a.start < b.start; });
  out.attributes["quiet_gamma"] = format_number(shake.quiet_gamma);
  if (by_speed) out.attributes["quiet_speed"] = format_number(shake.quiet_speed);
  out.attributes["events_elided"] = std::to_string(elided.events);
  return out;
}

std::string quiet_rule(const ShakeSpec& shake) {
  std::string s;
  if (shake.quiet_gamma > 0) s = "Gamma at the wall below " + format_number(shake.quiet_gamma);
  if (shake.quiet_speed > 0)
    s += (s.empty() ? "" : " or ") + std::string("peak wall speed below ") + format_number(shake.quiet_speed) + " m/s";
  return s;
}

ShakingSchedule paper_gamma3_schedule(double g) {
  ShakingSchedule s;
  s.kind = "ee";
  s.gravity = g;
  ShakingEvent e;
  e.frequency = SeismicProperties{}.frequency;  // the one default of f (tab:properties, eq. 2.14)
  e.gamma = 101.35;
  const double w = 2 * kPi * e.frequency;
  e.amplitude = e.gamma * g / (w * w);
  e.duration = 26.15 * 365.25 * 86400.0;
  e.energy = 4 * kPi * kPi * e.amplitude * e.amplitude * std::pow(e.frequency, 3) * e.duration;
  s.events.push_back(e);
  s.attributes["source"] = "paper meanimpact, Gamma_3 = 101.35, Delta t_E = 26.15 yr";
  return s;
}

ShakingSchedule read_schedule_file(const std::string& path) {
  if (!fs::exists(path))
    throw InputError("--schedule", "'" + path + "' does not exist", "a schedule file (.csv, .h5)");
  // The one place a schedule file is read: CSV or HDF5 by extension (docs/schedule-format.md).
  ShakingSchedule s = read_schedule(path);
  s.validate();
  return s;
}

}  // namespace rubblequake::dem
