// The parts of Bin::shake that keep its state and take its decisions without LAMMPS: the state a
// checkpoint holds, the checkpoint directory, the energy ledger and the at-rest verdict after an
// event.  Each is unit-tested on its own (tests/test_dem_contact.cpp, ShakeParts.*); Bin::shake
// runs LAMMPS around them.
#pragma once

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "rubblequake/core/schedule.h"
#include "rubblequake/dem/bin.h"

namespace rubblequake::dem {

/// The state of a shake in progress: what a resumed run needs besides the bin's restart file.
struct ShakeState {
  size_t event = 0;           ///< index into the foreground events
  double tau = 0.0;           ///< time into that event, s
  bool settling = false;      ///< between events (Between events = settle)
  double settle_time = 0.0;   ///< time spent in the current settling phase, s
  double settle_limit = 0.0;  ///< the current settling phase's limit (the event's flight + margin), s
  double up_speed = 0.0;      ///< the largest upward grain speed at the event's end, m/s
  double rest_surface = -1.0; ///< the bed's surface at rest before the current event, m (-1: not measured)
  double rest_depth = -1.0;   ///< the bed's depth at rest before the current event, m (-1: not measured)
  double landed_at = -1.0;    ///< settle_time since which the bed has been landed (ShakeSpec::landed_hold; -1: not)
  long rest_wall_contacts = -1;  ///< grains touching the wall at rest before the current event (-1: not measured)
  std::vector<Tap> taps;
  long taps_not_at_rest = 0;
  double shaken = 0.0;        ///< schedule time covered, s
  double background_tau = 0.0;
  double run_time = 0.0;      ///< simulated time, s
  double delivered = 0.0;     ///< energy delivered, J/kg (delivered_energy)
  double wall_work = 0.0;     ///< the wall's work on the grains so far, J
  double ke0 = 0.0, pe0 = 0.0, el0 = 0.0, tb0 = 0.0;  ///< the ledger's start: kinetic, potential, elastic, tangential bound
  long steps = 0;
  long chunks = 0;
  double next_checkpoint = 0.0;  ///< run time of the next checkpoint, s
  double next_dump = 0.0;        ///< run time of the next trajectory dump (Dump interval > 0), s
  long dumps = 0;
  std::vector<Metrics> series;
  std::vector<double> event_shaken;  ///< per event of the schedule, s
  std::string stop_reason;
  long escaped[3] = {0, 0, 0};       ///< grains escaped so far, S M L
  long tap_escaped[3] = {0, 0, 0};   ///< of them, since the last tap
  long tap_fast_forwarded = 0;       ///< fines fast-forwarded since the last tap (ShakeSpec::fast_forward_flights)
  bool cloud = false;                ///< the next settling chunk runs at the cloud's step (ShakeSpec::cloud_step_factor)
  long cloud_steps = 0;              ///< steps run at the cloud's step so far
  double cloud_time = 0.0;           ///< simulated time run at it so far, s
  double tap_cloud_time = 0.0;       ///< of it, since the last tap, s
  double escaped_energy = 0.0;       ///< J carried away
  double quenched_energy = 0.0;      ///< J removed bringing held taps to rest (ShakeSpec::quench_held_taps)
  double max_overlap = 0.0;          ///< the largest contact overlap at the samples, m
};

/// The state as the text of a checkpoint's state.json: every double with 17 significant digits,
/// which read back to the same bits, so that a resumed run continues exactly.
std::string shake_state_text(const ShakeState& state);
/// The state of a state.json text (`where` names the file in errors).  InputError("--resume") for a
/// foreign format or a text that is not such a file.  Fields added by later versions (the
/// contact-energy start, escapes, the overlap, the surface at rest) are optional.
ShakeState read_shake_state(const std::string& text, const std::string& where);

/// Whether a periodic action (a checkpoint, a trajectory dump) is due at run time `t`: true when
/// interval > 0 and t has reached `next`, which is then moved past t by whole intervals.
bool periodic_due(double interval, double& next, double t);

/// A checkpoint directory ROOT.  ROOT/current is the last complete checkpoint; a new one is written
/// into ROOT/next and only then takes current's place, so that a run killed while writing keeps
/// the previous checkpoint.
///
/// commit_checkpoint: `write(dir)` writes the checkpoint's files into dir (called on every rank;
/// the directory work is done by `rank0` only).  If `write` throws, ROOT/next is removed, current
/// stays and the exception propagates.  RunError when the rotation itself fails.
void commit_checkpoint(const std::string& root, const std::function<void(const std::string& dir)>& write, bool rank0);
/// The directory of the checkpoint a resumed run reads: ROOT/current, or ROOT/old when a run was
/// killed between the two renames of a commit (current moved away, next not yet in its place);
/// "" when ROOT holds neither.
std::string checkpoint_to_resume(const std::string& root);

/// The energy ledger's parts.
/// delivered_energy: each event's energy in proportion to the time it has been played, at most its
/// duration (J/kg, the schedule's reading); event_shaken[i] the seconds event i has run.
double delivered_energy(const ShakingSchedule& schedule, const std::vector<double>& event_shaken);
/// The wall's work over a chunk of n steps of dt, from the running mean over its n + 1 samples
/// (steps 0..n) of the power weighted by the trapezoidal rule (1/2 at steps 0 and n, 1 between):
/// mean (n + 1) dt, the trapezoidal integral of the power, exact to O(dt^2).
double chunk_work(double weighted_mean_power, long n, double dt);
/// The trapezoidal weight of sample k of n + 1 (k = 0..n), as the LAMMPS variable of the wall's
/// power applies it.
double trapezoid_weight(long k, long n);

/// The bed after an event, as the settling phase sees it (Impl::landing gathers it).
struct LandingCounts {
  double ratio_all = 0.0;    ///< mean kinetic energy per grain / (m_S g d_S), every grain
  double ratio = 0.0;        ///< the same over the grains below `top` (two largest diameters above the surface at rest)
  long aloft = 0;            ///< grains above top
  long aloft_boulders = 0;   ///< of them, M and L
  long natoms = 0;
  double wall_gap = INFINITY;  ///< the lowest grain's gap to the wall (its bottom above the wall's position), m
  double speed_max = 0.0;      ///< the fastest grain's speed, m/s
};
struct SettleVerdict {
  bool settled = false;  ///< the tap can be taken
  double ratio = 0.0;    ///< the KE ratio the verdict rests on
  long aloft = 0;        ///< fines still in flight left to the next event (landed, not at rest)
};
/// Whether the next settling chunk may run at the dilute cloud's larger step
/// (ShakeSpec::cloud_step_factor): the bed's depth more than kCloudDepthFactor times its depth at
/// rest (rest_depth > 0), and its lowest grain's gap to the wall larger than the fastest grain's
/// speed times the chunk's duration plus `clearance` (a fine's diameter), so that no grain can
/// reach the wall, or a bed packing on it, within the chunk.
bool cloud_step(double depth, double rest_depth, double wall_gap, double speed_max, double chunk_time, double clearance);
/// Whether the grains aloft (above top) allow a tap: none, or (landed_fraction > 0) at most that
/// fraction of all grains, fines only.
bool aloft_allowed(const LandingCounts& l, double landed_fraction);
/// The at-rest policy.  At rest: the KE ratio of all grains below `threshold` and no grain aloft
/// (the KE test alone passes a lone grain at its apex, where its speed goes through zero).  Landed
/// (landed_fraction > 0): the grains below top at rest, no boulder aloft, and at most that
/// fraction of all grains, fines only, still higher.
SettleVerdict settle_verdict(const LandingCounts& l, double threshold, double landed_fraction);
/// Whether the bed has landed after an event (ShakeSpec::landed_hold): it rests on the wall again,
/// touching it with at least half as many grains as at rest before the event (a bed in flight,
/// however compact, touches it with none), and its depth is back within kLandedDepthTolerance of
/// its depth at rest (the cloud of a Gamma_3 flight is tens of metres deep).  False without a
/// state at rest to compare with (rest_depth <= 0 or rest_wall_contacts <= 0).
bool bed_landed(long wall_contacts, long rest_wall_contacts, double depth, double rest_depth);
/// The landed hold, one sample at a time: `landed_at` keeps the settle time since which the bed
/// has been landed at every sample (-1: not landed at the last one); a sample not landed resets it,
/// so a bounce restarts the hold.  True once `hold` (> 0) s have passed since.
bool landed_hold_over(double& landed_at, double settle_time, bool landed, double hold);
/// The settling limit after an event: the flight of a grain leaving at up_speed (gravity falling
/// off with height above radius R when R > 0), its bounces of restitution e (at most 0.9) adding
/// up to 1 / (1 - e) times that, plus the margin, s.
double settle_limit(double up_speed, double g, double radius, double restitution, double margin);

/// The contacts' elastic energy from positions x (3 per grain) and radii r: grain-grain pairs,
/// periodic in x and y with periods Lx and Ly (every periodic image of a pair is a contact of its
/// own, as in a box narrower than two diameters), and grains on the wall at wall_z.  Hertz normal
/// springs F = K sqrt(R_eff) delta^(3/2), energy (2/5) F delta; the tangential bound
/// (mu F)^2 / (2 kt) per contact (none when kt <= 0).  A cell list of the fines' size: each pair is
/// found from its larger grain (the lower index of two equal), which searches as many cells as its
/// own diameter spans, so the cost is linear in the grains of a polydisperse bed (the earlier
/// cells of the largest diameter held hundreds of fines each).  `cell` > 0 sets the cell size
/// (the result does not depend on it; 0: twice the largest radius up to 1.5 times the median,
/// the fines' own size in a bed of fines and boulders).
ContactEnergy contact_sums(const std::vector<double>& x, const std::vector<double>& r, double Lx, double Ly,
                           double wall_z, double K, double kt, double mu, double cell = 0.0);

/// A grain in free flight above the bed, moved along that flight to where it would first come
/// within `gap` of another grain (ShakeSpec::fast_forward_flights): over the highest obstacle by
/// descent_time (exact in both fields), then down through the obstacles' heights in steps of a
/// hundredth of its radius, the field taken constant over those last metres and its vertical speed
/// set from the conserved energy at the end.  x, y periodic (box_x, box_y), its spin unchanged.
/// The obstacles are the grains i with obstacle[i] != 0 (positions xs, 3 per grain, radii rs).
/// A grain below the highest obstacle's top plus its reach (a bounce off the bed) is moved only if
/// it is rising, clear of every obstacle where it is and on its way up there (checked in steps of
/// a hundredth of its radius, the field at its height held constant), and its apex is above it.
/// `placed` false: the grain does not come down (unbound), or it is not clear of the obstacles
/// where it is now or on its way up.
struct FreeFlight {
  bool placed = false;
  double x[3] = {0, 0, 0};  ///< where it is placed, wrapped into the box
  double v[3] = {0, 0, 0};  ///< its velocity there
  double time = 0.0;        ///< the flight time skipped, s
};
FreeFlight fast_forward_flight(const double x[3], const double v[3], double radius, const std::vector<double>& xs,
                               const std::vector<double>& rs, const std::vector<char>& obstacle, double box_x,
                               double box_y, double g, double gravity_radius, double gap);

/// The rising rule of Fast-forward flights: a grain at height z (above the wall's rest position)
/// moving up at vz whose free flight's apex is above `top` (finite).
bool rises_past(double z, double vz, double top, double g, double radius);

/// Every grain above `top`, and every grain below it that rises past it (rises_past), moved along
/// its free flight (fast_forward_flight, gap `gap_fraction` of its own radius) onto the bed: the
/// other grains below `top`, those already moved and those that stay where they are (not placed:
/// unbound, touching a grain, or not clear of the obstacles' heights) are the obstacles.  A grain
/// found to stay makes the placement start again with it among the obstacles (earlier placements
/// did not see it), until none is added, so no moved grain is placed within the gap of any other
/// grain where it will be.  Grains in index order; positions x and velocities v 3 per grain, radii
/// r.  `moved[k]` is the index of the grain flights[k] places.
struct FastForwardPlan {
  std::vector<size_t> moved;
  std::vector<FreeFlight> flights;
  long left = 0;          ///< grains above top, or rising past it, that stay (LAMMPS follows them)
  double longest = 0.0;   ///< the longest flight time skipped, s
};
FastForwardPlan fast_forward_all(const std::vector<double>& x, const std::vector<double>& v, const std::vector<double>& r,
                                 double top, double box_x, double box_y, double g, double gravity_radius,
                                 double gap_fraction);

/// The bed measured from its grains (docs/dem.md, section 5): positions x (3 per grain), radii r,
/// types (1 S, 2 M, 3 L), in a box of box_x x box_y whose slices of half a fine's diameter d_fine
/// start at z_low.  The dense part is the slices between the 25 % and 75 % quantiles of the solid
/// volume, its mean solid fraction the core packing; the surface is the first height above it
/// where the solid fraction falls below half the core's, interpolated within that slice and its
/// neighbour below (the weight clamped to the slice: a landing cloud's dense part can end below
/// half its own mean, and an unclamped weight then put the surface metres below the wall); the
/// bottom the same below the dense part, or the wall (wall_z) when the bed rests on it.  M and L
/// within upper_layer of the surface are counted; z-COM is (z - bottom) / depth.
struct BedProfile {
  Metrics metrics;           ///< surface, bottom, depth, zmax, upper-layer counts, z-COM (no times, no KE)
  double core_packing = 0;   ///< the dense part's mean solid fraction
  double bulk_packing = 0;   ///< solid fraction between bottom and surface
};
BedProfile measure_bed(const std::vector<double>& x, const std::vector<double>& r, const std::vector<int>& type,
                       double box_x, double box_y, double d_fine, double upper_layer, double wall_z, double z_low);

}  // namespace rubblequake::dem
