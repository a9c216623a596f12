#pragma once
// Options of the regolith bin (sec:dem, sec:simbox, tab-gs): the bed, the contact model, the
// preparation and the shaking.  Plain value types with the paper's defaults; SI units throughout.
// docs/dem.md describes every field, the contact-model mapping and the presets.
// No LAMMPS (and no deal.II) here: a code linking rubblequake::dem needs neither's headers.
#include <string>
#include <vector>

namespace rubblequake::dem {

/// One grain class of tab-gs: mean diameter, number of grains.  Diameters are uniform within
/// +-BedSpec::size_spread of the mean.
struct GrainClass {
  std::string name;  ///< "S", "M", "L" (M and L are the boulders whose rise is measured)
  double diameter = 0.0;  ///< mean diameter, m
  long count = 0;
};

struct BedSpec {
  std::vector<GrainClass> classes{{"S", 0.25, 50000}, {"M", 0.75, 50}, {"L", 1.5, 5}};
  double size_spread = 0.10;   ///< relative half-width of the uniform size distribution
  double density = 3200.0;     ///< grain density, kg/m^3 (LL chondrite)
  double box_x = 20.0;         ///< periodic box length along x, m
  double box_y = 20.0;         ///< periodic box length along y, m
  /// Height of the box above the bottom wall, m (a grain above it stops the run).  200 m holds the
  /// flight of the paper's Gamma_3 case at g_A: the wall peaks at A w = 0.070 m/s, surface fines
  /// leave at ~0.17 m/s and rise v^2 / (2 g_A) = 170 m (measured on the laptop bed; 30 m stopped it
  /// at t = 184 s).  The driver's limit: the LAMMPS box's top follows the highest grain.
  double box_height = 200.0;
  double insertion_packing = 0.30;  ///< solid fraction of the random insertion column
  unsigned seed = 12345;       ///< seed of sizes and insertion positions
  /// Insert the M and L boulders in the lowest tenth of the column (a Brazil-nut start)
  /// instead of at random heights like the fines (the paper).
  bool boulders_at_bottom = false;

  double solid_volume() const;  ///< expected solid volume of all grains (mean sizes), m^3
  double max_diameter() const;  ///< largest possible diameter (1 + spread) d_max, m
  long total_count() const;
  void validate() const;        ///< InputError naming the field
};

/// The contact model: Hertzian normal spring with a dashpot, tangential linear spring and
/// dashpot with a Coulomb slider.  LAMMPS: pair_style granular, "hertz K e damping tsuji
/// tangential linear_history k_t x_gamma mu", and the same for the wall (fix wall/gran/region).
struct ContactSpec {
  double kn_linear = 5e4;          ///< the paper's normal stiffness k_n, N/m (linear spring)
  /// How k_n maps onto the Hertz coefficient K (Pa) of F = K a delta, a = sqrt(R_eff delta):
  /// "equal-overlap": K = (5/4) k_n / sqrt(R_ref delta_ref), the Hertz spring that stores the
  /// same energy at the same maximum overlap delta_ref = v_ref sqrt(m_ref / k_n) as the paper's
  /// linear spring in the reference collision (one mean fine against the wall at v_ref);
  /// "literal": K = k_n numerically (5e4 Pa).
  std::string hertz_mapping = "equal-overlap";
  double reference_velocity = 0.07;  ///< v_ref, m/s (A omega of the Gamma_3 EE case)
  double restitution = 0.5;          ///< target normal restitution e (velocity independent); 1: no damping
  double kt_ratio = 2.0 / 7.0;       ///< k_t / k_n (k_t = 2 k_n / 7 as a linear spring, N/m)
  double damping_t_ratio = 0.5;      ///< gamma_t / gamma_n
  double friction_angle = 35.0;      ///< Coulomb friction angle, degrees (mu = tan)
  double stiffness_scale = 1.0;      ///< softened-contact option: K and k_t times this (0.1)

  double hertz_k() const;            ///< K, Pa, after the mapping and the scale
  double kt() const;                 ///< k_t, N/m, after the scale
  double friction() const;           ///< mu = tan(friction angle)
  /// The value passed as the second coefficient of "hertz K x damping tsuji" for restitution e
  /// in this LAMMPS version (29 Sep 2021 lacks a factor sqrt(2) of later versions): the root
  /// of the tsuji polynomial alpha(x) = sqrt(2) alpha(e), see docs/dem.md.
  static double tsuji_input(double e);
  /// The LAMMPS arguments of the model (pair_coeff and fix wall/gran/region), K and k_t times
  /// kscale: "hertz K x damping tsuji tangential linear_history k_t x_gamma,t mu".
  std::string lammps_arguments(double kscale = 1.0) const;
  void validate() const;
};

struct PreparationSpec {
  double gravity = 9.81;            ///< g while settling (the paper: Earth's), m/s^2
  /// K for settling is K times this factor: Earth-gravity grains fall about a bed depth and
  /// would overlap by a large part of a radius with the working contacts (lost atoms).
  double stiffness_factor = 100.0;
  /// Settled when the mean translational kinetic energy per grain < threshold * m_S g d_S
  /// (m_S, d_S: a mean fine; g the gravity of that phase).
  double ke_threshold = 1e-6;
  double max_time = 20.0;           ///< simulated settling time cap per phase, s (error past it)
  bool rotate = true;               ///< the randomising rotation about y and the resettling
  double final_gravity = 8.5e-5;    ///< g_A switched on at the end, m/s^2
  /// Cap of the quenched descent to g_A with the working contacts, s: the descent ends when the bed
  /// is at rest (KE ratio below ShakeSpec::settle_ke_threshold), and a bed still moving at the cap
  /// is refused (Bin::prepare fails).  The ci bed needs 41 s.
  double final_relax_time = 600.0;
  /// Gravity at which the working contacts take over, m/s^2 (0: the preparation gravity, at once).
  /// Above it the gravity is lowered in steps of a factor 10 on the settling contacts.  With the
  /// working contacts at Earth gravity a bed overlaps by (m g / K)^(2/3): at K/100 the time step of
  /// the soft contacts cannot follow that load and grains are lost through the wall (docs/dem.md
  /// § 9); switching at g x Stiffness scale keeps the overlap at the switch that of K at g.
  double switch_gravity = 0.0;
  void validate() const;
};

/// Largest wall amplitude (events plus background) the bin can play, m: 0.8 of the 5 m room
/// between the wall's rest position and the box bottom.
inline constexpr double max_wall_amplitude = 4.0;

/// The bed has landed after an event when its depth is back within this fraction of its depth at
/// rest before the event (ShakeSpec::landed_hold).  In flight at Gamma_3 the cloud is tens of
/// metres deep against ~1-3 m at rest; a tap dilates a bed at rest by a few per cent.
inline constexpr double kLandedDepthTolerance = 0.10;

/// The bed is a dilute cloud after an event when its depth is more than this many times its depth
/// at rest before the event (ShakeSpec::cloud_step_factor): its mean solid fraction a third of the
/// bed's or less, its collisions few and binary.
inline constexpr double kCloudDepthFactor = 3.0;

/// A held tap is brought to rest (ShakeSpec::quench_held_taps) in at most this much simulated
/// time, s: the longest free flight below `top` (two of the largest diameters, 3 m of the presets'
/// L boulder, above the surface) lasts 2 sqrt(2 * 3 m / g_A) = 531 s.  A bed with a grain still
/// in flight below `top`, or above the KE threshold, is then measured as it is and the log says so.
inline constexpr double kQuenchTime = 600.0;

struct ShakeSpec {
  double gravity = 8.5e-5;              ///< g_A at the patch, m/s^2
  /// Largest amplitude an event is played with, m (0: none: a schedule whose events plus
  /// background exceed max_wall_amplitude is refused).  With a cap, each foreground event's
  /// amplitude is min(A, cap - the background's), at its own frequency and duration (so its
  /// Gamma and energy drop); ShakeResult counts the events capped and the energy removed.
  double amplitude_cap = 0.0;
  /// Events whose Gamma at the wall (A (2 pi f)^2 / g at this bin's g, the background's added)
  /// is below this are elided: not simulated, counted (number, energy, largest Gamma elided) in
  /// ShakeResult (0: none elided).  Applied after the amplitude cap.  docs/dem.md § 4.
  double quiet_gamma = 0.0;
  /// Events whose peak wall speed (A 2 pi f, the background's sum_b A_b 2 pi f_b added) is below
  /// this are elided as well, m/s (0: no such test).  Under energy conservation an impact drives
  /// the wall at the same speed whatever f, while its Gamma grows with f: at a stiff interior's
  /// 2.5 Hz the bed leaves the wall at Gamma = 39 and still cannot be told from an unshaken one
  /// (docs/dem.md § 4, "Quiet at any frequency").  An event is quiet where either test says so.
  double quiet_speed = 0.0;
  /// Grains above the bed's surface moving up faster than this leave the body: they are removed
  /// from the bin and counted by class, per tap and in total (ShakeResult::escaped), m/s.  0: no
  /// removal; < 0 (the default, "auto"): `rubblequake run` takes the local escape speed of the
  /// gravity stage at the patch (gravity::escape_speed), other callers sqrt(2 g R) with g this
  /// spec's gravity and R = 160 m, the equal-volume radius of the paper's body (0.165 m/s at g_A).
  double escape_speed = -1.0;
  /// Gravity falling off with height above the patch: g(z) = g (R / (R + z))^2 with z the height
  /// above the wall's rest position and R this radius, m (a per-atom force; the potential energy
  /// of the ledger is m g R z / (R + z)).  0: uniform g.  < 0 (the default, "auto"): R from the
  /// gravity stage in `rubblequake run` (-2 g / (dg/dh) along the patch's normal), 160 m (the
  /// paper's body's equal-volume radius) elsewhere, and applied only when the strongest event's
  /// estimated apex, (2.5 A omega)^2 / (2 g), exceeds height_gravity_fraction R.
  double gravity_radius = -1.0;
  double height_gravity_fraction = 0.01;
  /// The R that "auto" uses, m (0: 160 m); `rubblequake run` sets it from the gravity stage.
  double auto_gravity_radius = 0.0;
  std::string between_events = "settle";  ///< "settle" (to the KE threshold) or "immediate" (the paper)
  double settle_ke_threshold = 1e-4;    ///< as PreparationSpec::ke_threshold, at g_A
  /// Settling after an event ("settle") lasts until the KE ratio is below settle_ke_threshold, at
  /// most the event's flight, (2 v_up / g) / (1 - e) with v_up the largest upward grain speed at
  /// the event's end and e the contact restitution (the bounces of a ball of restitution e last
  /// 1/(1 - e) times its first flight; e taken <= 0.9), plus this margin, s.  A bed still moving at
  /// the limit is logged and counted (ShakeResult::taps_not_at_rest).
  double settle_margin = 600.0;
  /// A tap may end when the bed has landed rather than when its last grain has: the grains within
  /// two diameters of the bed's largest grains above its surface before the event are at rest (settle_ke_threshold)
  /// and at most this fraction of all grains, fines only, is still higher, in flight.  Those
  /// fines fly on into the next event and land there; Tap::aloft counts them.  0: every grain at
  /// rest (a fine near the escape speed can then hold a tap open for 1e5 s under height gravity).
  /// The escape count with it stays within the realisations of the hold alone (docs/dem.md
  /// section 9, "Fast-forwarding the last flights"; first taken, across two realisations, to raise it).
  double landed_fraction = 0.0;
  /// A tap may also be taken this long after the bed has landed, before the KE threshold is met:
  /// landed (bed_landed, shake_state.h) is the bed on the wall again with at least half its resting
  /// wall contacts and its depth back within kLandedDepthTolerance of its depth at rest, at every
  /// sample of the hold.  After a Gamma_3 flight of the `laptop` bed the outcome is
  /// within 0.006 of its at-rest value 900 s after landing, while the KE threshold takes another
  /// ~2,000 s of packed steps (docs/dem.md section 9).  Tap::landed marks such a tap.  0: off, s.
  double landed_hold = 0.0;
  /// A tap the landed hold takes is brought to rest before it is measured and before the next
  /// event.  Impacts come years apart, so the bed the next one finds is at rest; a held tap is not:
  /// at Gamma_3 on `ci` its KE ratio is 0.1-1, most of it fines bouncing up to ~1 m over the surface
  /// (the fast-forwarded fines land at ~0.16 m/s), and now and then an M caught mid-bounce.  Every
  /// contact time (Steps per contact steps) each grain at most `top` above the wall (two of the
  /// bed's largest diameters over its surface before the event) that touches another grain or the
  /// wall is stopped, velocity and spin set to zero: the bed is held where it is while a grain in
  /// free flight flies on until it lands, and is stopped there (stopped in the air it would hang
  /// there).  Until no grain below `top` is in free flight and the KE ratio of the touching ones is
  /// below settle_ke_threshold (at most kQuenchTime s).  The kinetic energy so removed is
  /// ShakeResult::quenched_energy (taken out of the dissipation); Tap::quenched marks the tap.  Only
  /// with landed_hold > 0; docs/dem.md section 9, "Bringing a held tap to rest".
  bool quench_held_taps = false;
  /// After the quench, the bed is followed freely (nothing stopped), a sample interval at a time,
  /// until it is at rest by the at-rest rule (KE ratio of all grains below settle_ke_threshold,
  /// nothing aloft), at most this long.  The quench stops each fine where it first touches, perched
  /// on the grain it landed on; settling lets those fines roll into the hollows, as the ~2,000 s
  /// more of a tap followed to rest would, and the next throw finds the surface it would.  On three
  /// `ci` beds the quench alone left about five times the escape count at rest (docs/dem.md section
  /// 9, "Settling after the quench").  Tap::quench_settle is the time it took (the log says whether
  /// the rule was met; the tap stays a landed one).  Only with quench_held_taps; 0: off, s.
  double quench_settle = 0.0;
  /// Fines in free flight over a bed that is otherwise done (the grains below `top` at rest, or
  /// landed for landed_hold) are moved along their flights to just above the grain they would first
  /// come to (fast_forward_flights in shake_state.h: exact in the bin's field), and land there in the
  /// next chunk, instead of the packed bed being simulated for the rest of their flights (after a
  /// Gamma_3 tap of the `laptop` bed 360-560 s past the hold, 1 ms a step on 2 ranks) or their being left aloft
  /// for the next event (landed_fraction).  Only fines, only above `top`, each flight out of contact;
  /// the bed below does not creep meanwhile.  With it a grain below `top` rising fast enough to pass
  /// it counts as aloft too (a moved fine bounces off the bed): the tap waits for that flight, and
  /// moves it in its turn.  Tap::fast_forwarded counts the moves.
  bool fast_forward_flights = false;
  /// While the bed is a dilute cloud after an event, the settling runs with this multiple of the
  /// time step (1: off; at most 4).  A cloud here (cloud_step in shake_state.h): its depth more than
  /// kCloudDepthFactor times its depth at rest, and its lowest grain further above the wall than the
  /// fastest grain moves in a sample interval plus a fine's diameter, so no grain can meet the wall
  /// or the packed bed at the larger step; each sample interval keeps its length in time.  The
  /// cloud's fines collide at up to their launch speed (0.17 m/s at Gamma_3), where the step of
  /// factor 1 resolves a contact with about 21 steps, 2 with about 10.  ShakeResult::cloud_steps
  /// counts the steps so run; docs/dem.md section 9 measures what it gives and what it moves.
  double cloud_step_factor = 1.0;
  long budget_taps = 0;                 ///< stop after this many played events (0: none)
  bool follow_envelope = false;         ///< use each event's envelope A(t) ~ sqrt(eps(t)) if it has one
  /// How an event of duration D is played (docs/dem.md § 4, "Duration"; the wall always ends at
  /// rest, its amplitude ramped to 0 over the last quarter period, at most a quarter of the
  /// shaking): "half periods" (the default): for D rounded to whole half periods, at least one,
  /// at the event's amplitude, so an event shorter than half a period is played longer than it
  /// lasts and with more energy than it carries; "exact": for D itself, the paper as written;
  /// "energy": for whole half periods (at least one) at the amplitude A sqrt(D / D') that
  /// delivers the event's energy (its Gamma scaled alike).
  std::string duration_rounding = "half periods";
  /// The LAMMPS neighbour skin while shaking, in fine diameters d_S (lists rebuilt when a grain
  /// has moved half of it; the preparation keeps 0.1).  Only the cost changes, and the results
  /// at the level of rounding (the order of the force sums); docs/dem.md § 9 measures it.
  double neighbor_skin = 0.1;
  bool background = true;               ///< superimpose background events (SEE) on the others
  double budget_time = 0.0;             ///< stop after this much simulated shaking, s (0: none)
  double budget_wall = 0.0;             ///< stop after this much wall-clock time, s (0: none)
  /// Stop when the z-COM of M (normalised) changed by less than plateau_tolerance over the
  /// last plateau_window s of shaking (0: off).
  double plateau_window = 0.0;
  double plateau_tolerance = 0.01;
  /// Stop when the at-rest z-COM of M over the last plateau_taps taps spans less than
  /// plateau_tolerance (0: off; at least 2): the plateau of the outcome, not of the flight.
  long plateau_taps = 0;
  /// Upper-layer thickness below the measured surface, m: one M diameter (paper and laptop; ci
  /// 0.3 m).  The paper's "top 3 m" would hold the whole 1.8 m bed (docs/dem.md).
  double upper_layer = 0.75;
  double output_interval = 0.0;         ///< metrics every this many s (0: 1/8 of the shortest period)
  double checkpoint_interval = 0.0;     ///< restart + state every this many s of run time (0: none)
  double dump_interval = 0.0;           ///< LAMMPS dumps (OVITO) into WORK/dumps/ every this many s of simulated time (0: none; the run writes initial and final dumps anyway)
  double timestep = 0.0;                ///< s (0: contact time of two small fines / steps_per_contact)
  double steps_per_contact = 25.0;
  /// The speed at which the automatic shaking step (timestep = 0) resolves a contact, m/s: the
  /// step is the contact time of two of the smallest fines at the schedule's largest wall speed,
  /// at least this speed, over steps_per_contact.  0 (the default): ContactSpec::reference_velocity
  /// (0.07 m/s, the Gamma_3 case), so that every schedule below it shakes at the Gamma_3 step.  A
  /// schedule whose wall moves far slower (the `all` schedule at X2: 6.5e-3 m/s at its loudest
  /// event) may ask for its own speed; the contact time grows as v^(-1/5).  Preparation does not
  /// read it (its steps come from the landing speed and reference_velocity).
  double timestep_speed = 0.0;
  /// The escape speed the bin uses, m/s: escape_speed, or the auto value (sqrt(2 g R), R the
  /// equal-volume radius of the default Body) when it is negative; 0 = no removal.
  double resolved_escape_speed() const;
  /// The radius R of the height-dependent gravity the bin uses for a schedule whose strongest
  /// event's estimated apex is `apex` m: gravity_radius if > 0; for auto, 160 m when apex >
  /// height_gravity_fraction * 160 m; 0 (uniform) otherwise.
  double resolved_gravity_radius(double apex) const;
  /// The speed above which the bin removes a grain as escaped, in a field of radius
  /// `gravity_radius` (0: uniform): resolved_escape_speed(), but at most sqrt(2 g R), the escape
  /// speed of the field g (R / (R + z))^2 itself.  A grain faster than that never comes back in
  /// the simulated field, whatever the body's potential says (the two differ: the field is the
  /// gravity stage's local fit, -2 g / (dg/dh); the escape speed its potential, sqrt(2 |Phi_eff|)),
  /// so it is removed rather than followed upward forever.  0 stays 0 (no removal).
  double removal_speed(double gravity_radius) const;
  void validate() const;
};

struct DemParameters {
  std::string preset = "paper";
  BedSpec bed;
  ContactSpec contact;
  PreparationSpec prep;
  ShakeSpec shake;
  void validate() const;
};

/// "paper" (tab-gs as is), "laptop" (1 L, 10 M, 10000 S in 9 m x 9 m: the volume fractions and
/// the bed depth of tab-gs), "ci" (1 L, 4 M, 600 S in 3 m x 3 m).  InputError otherwise.
DemParameters preset(const std::string& name);

/// `p` with the shortcuts of the main job's bin undone: the reference contacts K (`Stiffness
/// scale` 1), nothing elided (`Quiet gamma` and `Quiet speed` 0) and the default step (`Timestep speed` 0); the rest
/// as it is.  The studies and benchmarks measure their variants (softer contacts, thresholds,
/// steps) against it, so that `--stiffness 0.1` means K/10 whatever the preset's own defaults
/// (the `laptop` preset softens to K/10, elides below Gamma = 0.3 or a wall speed of 2e-4 m/s and
/// steps at the schedule's wall speed).  docs/dem.md section 9.
DemParameters reference_shaking(DemParameters p);

/// Every input of Bin::prepare as one line of text (17 significant digits): the preset's name
/// (bed.json records it), the whole BedSpec,
/// ContactSpec and PreparationSpec, and the three ShakeSpec fields preparation reads (timestep,
/// steps_per_contact, settle_ke_threshold).  Two parameter sets prepare the same bed on the same
/// number of ranks exactly when their lines are equal; the rest of ShakeSpec does not enter.
/// `rubblequake run` keys its cache of prepared beds by it (docs/pipeline.md).
std::string preparation_inputs(const DemParameters& p);

/// A grain leaving the wall upward at v under gravity g at the wall: its apex above the wall and
/// the time until it is back, s.  R = 0: uniform g (v^2 / 2g, 2 v / g).  R > 0: g (R / (R + z))^2,
/// the radial Kepler orbit of GM = g R^2 (apex v^2 R / (2 g R - v^2); flight 2 sqrt(a^3 / GM)
/// (pi - eta0 + sin eta0) with a = 1 / (2/R - v^2 / (g R^2)), cos eta0 = 1 - R/a); at or above
/// sqrt(2 g R) the grain does not come back (infinity).  The flight time is descent_time(0, v, 0).
double ballistic_apex(double v, double g, double radius);
double ballistic_flight_time(double v, double g, double radius);

/// The time a free flight takes from height z0 (above the wall's rest position), moving up at vz0
/// (negative: down), to height z1 on its way down, in the bin's field: uniform g (radius 0) or
/// g (R / (R + z))^2, the radial Kepler orbit of GM = g R^2, whose phase psi runs over [0, 2 pi]
/// with r = a (1 - cos psi) and t = sqrt(a^3 / GM) (psi - sin psi).  Infinity when the flight
/// never comes down to z1 from above (it stays below z1, or it is unbound).
double descent_time(double z0, double vz0, double z1, double g, double radius);

/// The speed a grain at height z (above the wall's rest position) moving vertically at vz had,
/// or will have, at height `surface` on the same free flight: sqrt(vz^2 + 2 (Phi(z) - Phi(surface)))
/// with Phi(z) = g z (radius 0: uniform g) or g R z / (R + z) (g (R / (R + z))^2), both conserved
/// along a flight.  The bin removes a grain as escaped when it moves up above the bed and this
/// launch speed exceeds the escape speed: the speed it left the bed with, not the speed it has
/// slowed to by the time the bin looks (a fine kicked near a cloud's apex carries the energy of a
/// launch it never had off the bed).  Under g (R / (R + z))^2 with surface 0 it is exact: the
/// launch speed exceeds sqrt(2 g R) exactly when the grain is unbound.
double launch_speed(double vz, double z, double surface, double g, double radius);
/// Phi(z) above: the potential per unit mass at height z, 0 at the wall's rest position (the
/// energy ledger's potential, Bin's, is m Phi).
double specific_potential(double z, double g, double radius);

/// Hertz contact time of two spheres (reduced mass m, radius R_eff) at impact speed v without
/// damping: t_c = 2.868 (m^2 / (R E*^2 v))^(1/5), E* = 3 K / 4.
double hertz_contact_time(double m_eff, double r_eff, double hertz_k, double v);

}  // namespace rubblequake::dem
