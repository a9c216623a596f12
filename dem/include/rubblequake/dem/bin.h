#pragma once
// The regolith bin of sec:dem / sec:simbox: a bed of tab-gs grains in a box periodic in x and
// y, with a bottom wall at z = 0 and an open top, prepared as in the paper and shaken by a
// ShakingSchedule.  LAMMPS does the dynamics (in this process, see lammps.h); nothing of it
// appears here.  docs/dem.md describes the model, the outputs and every option.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rubblequake/core/properties.h"
#include "rubblequake/core/schedule.h"
#include "rubblequake/dem/options.h"

namespace rubblequake::dem {

class Lammps;

/// What describes a prepared bed (bed.json next to bed.restart).
struct BedDescription {
  long counts[3] = {0, 0, 0};  ///< S, M, L grains actually in the bed
  double box_x = 0, box_y = 0, box_height = 0;
  double surface = 0;          ///< measured bed surface height above the wall, m (= depth)
  double packing_core = 0;     ///< solid fraction in the core of the bed (0.25..0.75 of the depth)
  double packing_bulk = 0;     ///< solid volume below the surface / (A * depth)
  double zcom_medium = 0;      ///< z-COM of M boulders / depth
  double gravity = 0;          ///< g the bed was left at, m/s^2
  double solid_volume = 0;     ///< m^3
  unsigned seed = 0;
  std::string preset;
  double prep_time = 0;        ///< simulated preparation time, s
  long prep_steps = 0;
  /// The KE ratio (mean translational KE per grain / m_S g_A d_S) when the bed was handed over at
  /// g_A: below ShakeSpec::settle_ke_threshold (Bin::prepare fails otherwise); -1 if not recorded.
  double prep_ke_ratio = -1;
};

/// One sample of the segregation metrics.
struct Metrics {
  double time = 0;             ///< schedule time reached (shaking only), s
  double run_time = 0;         ///< simulated time including settling, s
  double surface = 0;          ///< measured bed surface above the mean wall position, m
  double bottom = 0;           ///< measured bed bottom (0 while it rests on the wall), m
  double depth = 0;            ///< surface - bottom, m
  long medium_upper = 0;       ///< M boulders with their centre within upper_layer of the surface
  long large_upper = 0;
  double zcom_medium = 0;      ///< (z-COM of M - bottom) / depth
  double zcom_large = 0;       ///< (z-COM of L - bottom) / depth
  double kinetic = 0;          ///< translational + rotational kinetic energy, J
  double zmax = 0;             ///< highest grain top, m
  double energy_fraction = 0;  ///< fraction of the schedule's energy delivered so far
};

/// Elastic energy stored in the contacts now (docs/dem.md, "Energy bookkeeping").  Normal: the
/// Hertz spring of pair granular / fix wall/gran/region "hertz K ...", F = K sqrt(R_eff) delta^(3/2),
/// stores (2/5) K sqrt(R_eff) delta^(5/2) (R_eff = R_i R_j / (R_i + R_j); against the flat wall
/// R_eff = R_i).  Tangential (linear_history, |k_t xi| <= mu F_n): not tracked by LAMMPS's
/// interface; bounded per contact by (mu F_n)^2 / (2 k_t) with the elastic F_n.
struct ContactEnergy {
  double pairs = 0.0;             ///< grain-grain normal springs, J
  double wall = 0.0;              ///< grain-wall normal springs, J
  double tangential_bound = 0.0;  ///< upper bound of the tangential springs' energy, J
  long pair_contacts = 0, wall_contacts = 0;
  double max_overlap = 0.0;       ///< the largest grain-grain or grain-wall overlap, m
  double total() const { return pairs + wall; }
};

/// The bed after one played event (a "tap"), measured where the bed has come back to rest (or at
/// the settling limit, at_rest false; in "immediate" mode at the event's end).
struct Tap {
  long event = 0;             ///< index of the event in the schedule as played
  double gamma = 0;           ///< Gamma of the event at the wall (the background's added)
  double time = 0;            ///< simulated time at the measurement, s
  double settle_limit = 0;    ///< the settling limit the event's flight gave, s (0 in "immediate")
  double up_speed = 0;        ///< the largest upward grain speed at the event's end, m/s
  bool at_rest = false;       ///< the KE threshold was met before the limit
  /// Taken ShakeSpec::landed_hold after the bed had landed (bed_landed: on the wall again, its
  /// depth back within kLandedDepthTolerance of its depth at rest), before the KE threshold was met:
  /// the outcome of a landed bed, not of one at rest (not counted in taps_not_at_rest).
  bool landed = false;
  long escaped[3] = {0, 0, 0};  ///< S, M, L grains that left the body during this tap (ShakeSpec::escape_speed)
  long aloft = 0;             ///< fines still in flight when the tap was taken (ShakeSpec::landed_fraction; 0: every grain at rest)
  long fast_forwarded = 0;    ///< fines moved along their free flights to the bed before the tap (ShakeSpec::fast_forward_flights)
  /// Brought to rest before it was measured (ShakeSpec::quench_held_taps): a held tap whose grains
  /// below `top` were stopped, and settled, until the KE ratio met the threshold.
  bool quenched = false;
  double quenched_energy = 0;  ///< the kinetic energy so removed at this tap, J
  double quench_settle = 0;    ///< s of free settling after the quench (ShakeSpec::quench_settle; 0: none)
  bool quench_settled = false; ///< that settling met the at-rest rule within ShakeSpec::quench_settle
  Metrics metrics;            ///< z-COM(M)/depth, M and L in the upper layer, depth, ...
};

struct ShakeResult {
  std::vector<Metrics> series;
  std::vector<Tap> taps;        ///< one per played event, at rest: the outcome (the series is in flight too)
  long taps_not_at_rest = 0;    ///< taps whose bed was still moving at its settling limit
  long medium_total = 0, large_total = 0;
  double energy_total = 0;      ///< the schedule's energy, J/kg (as given, before any amplitude cap)
  long events_capped = 0;       ///< foreground events whose amplitude ShakeSpec::amplitude_cap lowered
  double energy_capped = 0;     ///< the schedule's energy with the cap applied, J/kg (= energy_total without one)
  long events_elided = 0;       ///< foreground events below ShakeSpec::quiet_gamma, not simulated
  double energy_elided = 0;     ///< their energy (after the cap), J/kg
  double gamma_elided_max = 0;  ///< the largest Gamma at the wall among them
  double speed_elided_max = 0;  ///< the largest peak wall speed among them, m/s
  double energy_delivered = 0;  ///< energy of the events in proportion to the time they ran, J/kg
  double energy_fraction = 0;
  double shaken_time = 0;       ///< schedule time covered, s
  double run_time = 0;          ///< simulated time, s (shaking + settling)
  long events_done = 0, events_total = 0;
  /// S, M, L grains removed as escaped (above the bed's surface, moving up faster than
  /// escape_speed), and the kinetic + potential energy they carried away, J.
  long escaped[3] = {0, 0, 0};
  double escaped_energy = 0;
  /// Kinetic energy removed by bringing held taps to rest (ShakeSpec::quench_held_taps), J.
  double quenched_energy = 0;
  double escape_speed = 0;      ///< the escape speed used, m/s (0: no removal)
  /// The largest contact overlap at the samples (every output interval), m, and over d_S; a run
  /// above kOverlapWarning logs a warning (too soft for its shaking).
  double max_overlap = 0, max_overlap_over_d = 0;
  std::string stop_reason;      ///< "schedule complete" | "budget time" | "budget taps" | "budget wall" | "plateau"
  double timestep = 0;
  long steps = 0;
  /// Of them, those run at the dilute cloud's step (ShakeSpec::cloud_step_factor times timestep),
  /// and the simulated time they cover, s.
  long cloud_steps = 0;
  double cloud_time = 0;
  long natoms = 0;
  double wall_seconds = 0;
  // Energy bookkeeping over the run, J: the work of the wall on the grains (trapezoidal rule over
  // every step), and the changes of the kinetic (incl. rotation), potential and elastic (normal
  // contact springs) energy; the dissipated energy is their balance.  The tangential springs'
  // energy is left out of the balance; tangential_bound bounds it (the larger of start and end).
  double wall_work = 0, kinetic_change = 0, potential_change = 0, elastic_change = 0;
  double tangential_bound = 0;
  double dissipated() const { return wall_work - kinetic_change - potential_change - elastic_change - escaped_energy - quenched_energy; }
};

/// Largest overlap / d_S a run may reach at its samples without a warning: 5 % of a fine's
/// diameter (the softened-contact studies keep the overlap within a few % of a radius, docs/dem.md § 9).
inline constexpr double kOverlapWarning = 0.05;

struct ShakeProgress {
  long events_done = 0, events_total = 0;
  double schedule_time = 0, schedule_end = 0;  ///< s
  double fraction = 0;                          ///< of the run (time or budget)
  double wall_seconds = 0;
  /// Between events = settle: the bed is being followed to rest after event `events_done`
  /// (1-based); settle_time of at most settle_limit s so far (the schedule time stands still).
  bool settling = false;
  double settle_time = 0, settle_limit = 0;  ///< s
};

struct Hooks {
  std::function<void(const std::string&)> log;            ///< one line per event / phase
  std::function<void(const ShakeProgress&)> progress;
};

class Bin {
 public:
  /// @param work_dir  where LAMMPS writes its log, deck, data and restart files
  Bin(const DemParameters& p, const std::string& work_dir, int fortran_comm = -1);
  ~Bin();
  Bin(const Bin&) = delete;
  Bin& operator=(const Bin&) = delete;

  /// Random insertion, settling under the preparation gravity to the KE threshold, the
  /// rotation about y and resettling, then g_A.  Writes bed.restart, bed.json, bed.data.
  BedDescription prepare(const Hooks& hooks = {});
  /// Reads a bed saved by prepare() or save_bed(): a directory holding bed.json and
  /// bed.restart, or the bed.json itself.  InputError("--bed", ...) if missing or foreign.
  BedDescription load_bed(const std::string& path);
  /// Copies the current bed (restart + description) into dir.
  void save_bed(const std::string& dir);

  /// Measures the metrics now (time fields 0).
  Metrics measure();
  /// The elastic energy in the contacts now, with the wall where the last forces were computed.
  ContactEnergy contact_energy();

  /// Shakes by the schedule.  With checkpoint_dir, writes restart + state there every
  /// ShakeSpec::checkpoint_interval; with resume, continues from the state found there.
  ShakeResult shake(const ShakingSchedule& schedule, const Hooks& hooks = {},
                    const std::string& checkpoint_dir = "", bool resume = false);

  /// Writes an OVITO-readable dump (id type diameter x y z vx vy vz) of the grains now.
  void dump(const std::string& path);
  /// The input deck so far (replayable with `lmp -in`), and the LAMMPS instance.
  void write_deck(const std::string& path);
  Lammps& lammps();
  double timestep() const;
  const BedDescription& bed() const;

  /// Mean kinetic energy per grain / (m_S g d_S) (the settling criterion), with g given.
  double ke_ratio(double g);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ---- the parts of Bin::shake that need no LAMMPS (each unit-tested in test_dem_contact) ----

/// The wall program of one event (ShakeSpec::duration_rounding): it shakes for its duration
/// rounded to whole half periods (at least one: "half periods", "energy"), or for its duration
/// itself ("exact"), ...
double shake_length(const ShakingEvent& event, const std::string& rounding = "half periods");
/// ... and over the last quarter period (at most a quarter of the shaking) the amplitude ramps
/// linearly to 0, so that the wall never jumps back.
double taper_length(const ShakingEvent& event, const std::string& rounding = "half periods");
/// The wall's amplitude tau s into the event: A (times the envelope e(tau) when follow_envelope
/// and the event has one), times the ramp over the taper.
double wall_amplitude(const ShakingEvent& event, double tau, bool follow_envelope,
                      const std::string& rounding = "half periods");
/// The schedule with its durations as ShakeSpec::duration_rounding plays them.  "energy": each
/// foreground event lasts its duration rounded to whole half periods (at least one), D', at the
/// amplitude A sqrt(D / D') (Gamma alike), so that A^2 D, and the event's energy, are kept.
/// "half periods" and "exact": the schedule unchanged (the wall program rounds or not).
ShakingSchedule round_durations(const ShakingSchedule& schedule, const ShakeSpec& shake);

/// The stop policy: the stop the spec's budgets and plateaus call for after `taps` taps, `shaken`
/// s of schedule time and `wall_seconds` of wall time, with the metrics `series` sampled so far
/// ("" for none).  In order: "budget taps", "plateau of the taps" (the at-rest z-COM(M) of the
/// last plateau_taps taps spans less than plateau_tolerance), "budget time", "budget wall",
/// "plateau" (z-COM(M) changed by less than plateau_tolerance over the last plateau_window s).
std::string stop_reason(const ShakeSpec& spec, const std::vector<Tap>& taps, const std::vector<Metrics>& series,
                        double shaken, double wall_seconds);

/// The schedule as the bin plays it under shake.amplitude_cap (> 0): each foreground event's
/// amplitude lowered to cap minus the background's (SEE background events superimposed on it),
/// its Gamma and energy scaled with it (energy ~ A^2), frequency and duration kept; `capped`
/// counts the events lowered.  Without a cap, the schedule unchanged.  InputError("amplitude cap")
/// when the background alone reaches the cap.
ShakingSchedule cap_amplitudes(const ShakingSchedule& schedule, const ShakeSpec& shake, long& capped);

/// The taps as a JSON array (text): one object per played event with, in this order, "event",
/// "gamma", "time_s", "at_rest", "landed", "settle_limit_s", "up_speed_m_per_s", "zcom_medium", "depth_m",
/// "upper_layer" ({"M": n, "L": n}), "escaped" ({"S", "M", "L"}) and "aloft" (not finite: null):
/// the keys of shake --json, run's result.json and member.json (docs/dem.md § 5), written by the
/// one tap writer of result_json.cpp.
std::string taps_json(const std::vector<Tap>& taps);

/// The energy the wall program plays over the energy the events carry, for the foreground
/// events of `played` (played_schedule's result): sum E_i L_i / D_i over sum E_i, with L_i
/// shake_length (the program keeps the amplitude, so energy goes as the time shaken).  1 under
/// "exact" and "energy"; above 1 under "half periods" when events shorter than half a period are
/// stretched to one (below 1 when they are cut).  1 for a schedule with no energy.
double program_energy_ratio(const ShakingSchedule& played, const ShakeSpec& shake);

/// The schedule as the bin plays it: round_durations, then cap_amplitudes, then elide_quiet
/// (below), with what the cap and the elision removed.
struct Elision;
ShakingSchedule played_schedule(const ShakingSchedule& schedule, const ShakeSpec& shake, long& capped,
                                Elision& elided);

/// Throws InputError("schedule") when the bin would refuse the schedule: after the amplitude cap
/// and quiet elision, an event's amplitude plus the background's moves the wall beyond
/// max_wall_amplitude (or a cap leaves no room above the background).  Bin::shake checks the
/// same; `shake` and `run` call it before the bed is prepared, so that nothing is left behind.
void require_playable(const ShakingSchedule& schedule, const ShakeSpec& shake);

/// Whether a tap's event threw the bed off the wall, from what the bin measured at the event's
/// end (Tap::up_speed, taken in "settle" mode): 1 if the bed's fastest grain was then still moving
/// up fast enough to rise by more than kThrownRiseFraction of the bed's depth at the tap,
/// up_speed^2 / (2 g) > 0.01 depth; 0 if not; -1 if not measured ("immediate": no settling, no
/// up_speed).  Gamma >= 1 alone does not say it: an event far shorter than a period (`Duration
/// rounding = exact` with a fast diffusion, K_s = 0.5 km^2/s: 0.1 s against 50.8 s) takes the
/// wall beyond g for too short a time to launch anything (measured: 3.5e-5 m/s at Gamma = 9.5,
/// against 1.3e-2 m/s when the same impact is played for half a period; a bed riding the wall
/// creeps at 6e-5-1e-4 m/s, a rise of 2e-5-5e-5 of its depth at g_A).
inline constexpr double kThrownRiseFraction = 0.01;
int tap_threw_bed(const Tap& t, double gravity);
/// The summaries' clause on a loudest played event of gmax >= 1 (dem::outcome_sentence and
/// pipeline::ensemble_sentence), from tap_threw_bed's `thrown`: "the loudest event (Gamma = G at
/// the wall) threw the bed off it" (1), "... reached Gamma = G at the wall but did not throw the
/// bed" (0; with " (its fastest grain moved up at V m/s at the event's end)" where up_speed >= 0),
/// "... accelerated the wall faster than gravity" (-1: not measured).
std::string loudest_event_clause(double gmax, int thrown, double up_speed = -1.0);

/// One sentence for a newcomer, the first line of summary.md: what happened in the bin and why
/// (whether the schedule was complete or where it stopped, whether the wall ever out-accelerated
/// gravity, and what the boulders did).  `schedule` is the one given to Bin::shake.
std::string outcome_sentence(const ShakeResult& r, const ShakingSchedule& schedule, const ShakeSpec& shake);
/// How the taps ended, for a report's taps line: ", N of them STILL MOVING at their settling limit"
/// and ", N of them taken once the bed had been landed for at least H s (Landed hold), ..." where
/// there are such; "" else.
std::string tap_endings_note(const ShakeResult& r, const ShakeSpec& shake);

/// What elide_quiet removed.
struct Elision {
  long events = 0;
  double energy = 0.0;     ///< J/kg, in the schedule's energy reading
  double gamma_max = 0.0;  ///< the largest Gamma at the wall elided
  double speed_max = 0.0;  ///< the largest peak wall speed elided, m/s
};
/// The schedule less its quiet events: each foreground event whose Gamma at the wall, A (2 pi
/// f)^2 / g at the bin's g (shake.gravity) plus the background's sum_b A_b (2 pi f_b)^2 / g, is
/// below shake.quiet_gamma, or whose peak wall speed, A 2 pi f plus the background's
/// sum_b A_b 2 pi f_b, is below shake.quiet_speed (each test off at 0).  The background stays
/// while any foreground event is played; with none left it is elided too where it is quiet
/// itself.  The schedule unchanged when both thresholds are 0.
ShakingSchedule elide_quiet(const ShakingSchedule& schedule, const ShakeSpec& shake, Elision& elided);
/// The rule elide_quiet applies, for reports: "Gamma at the wall below 0.3", "peak wall speed
/// below 0.0002 m/s", or both joined by "or"; "" where neither threshold is set.
std::string quiet_rule(const ShakeSpec& shake);

/// The paper's Gamma_3 EE case (meanimpact): Gamma = 101.35 at the default f (SeismicProperties,
/// 0.0197 Hz) and g_A (Body::surface_gravity, 8.5e-5 m/s^2), A = Gamma g /
/// omega^2 = 0.562 m (A/d = 2.25), duration 26.15 years, energy 4 pi^2 A^2 f^3 Delta t.
ShakingSchedule paper_gamma3_schedule(double g = Body{}.surface_gravity);

/// A bed and schedule file that the program can read: the one place where a schedule file is
/// read (CSV now; HDF5 once the history stage provides read_schedule()).
ShakingSchedule read_schedule_file(const std::string& path);

/// The checks of Bin::load_bed that need no LAMMPS (bed.json of this format, a LAMMPS restart
/// beside it): InputError("--bed", ...).
void check_bed_files(const std::string& path);

/// The metrics time series as CSV (one row per sample) and HDF5 (one dataset per column under
/// /series, with units; the run's totals as attributes of /).  Both written atomically.
void write_series_csv(const ShakeResult& r, const std::string& path);
void write_series_hdf5(const ShakeResult& r, const BedDescription& bed, const std::string& path);

}  // namespace rubblequake::dem
