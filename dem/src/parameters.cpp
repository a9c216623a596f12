// The "Regolith bin" subsection of the parameter file.
#include "rubblequake/dem/parameters.h"

#include <deal.II/base/parameter_handler.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/parameters.h"
#include "rubblequake/core/physical_ranges.h"
#include "rubblequake/core/prm_visit.h"

namespace rubblequake::dem {

namespace {
namespace P = dealii::Patterns;
using prm::ranged;
const char* kClass[3] = {"Fines S", "Medium M", "Large L"};
// Preparation/Switch gravity: 0 (the working contacts at once) or a bin gravity.
constexpr physical::Range kSwitchGravity{0.0, 100.0, "m/s^2", "0 (at the preparation gravity) or up to 10 Earth g"};

// Every entry of subsection "Regolith bin", once: its name, the field it is read into and
// printed from, its pattern and documentation.  f.enter(S) / f.leave() open and close a
// subsection; f(name, field, pattern, doc) is one entry.  Declaring, reading and storing the
// subsection all walk this list with the walkers of rubblequake/core/prm_visit.h, which write
// doubles with prm::number (so a run's parameters.prm reads back bit for bit).
template <class D, class F>
void visit(D& d, F& f) {
  {
    f.enter("Bed");
    for (int c = 0; c < 3; ++c) {
      f(std::string(kClass[c]) + " diameter", d.bed.classes[c].diameter, ranged(physical::grain_diameter),
        "Mean diameter of the class, m (tab-gs: 0.25, 0.75, 1.5).");
      f(std::string(kClass[c]) + " count", d.bed.classes[c].count, P::Integer(0),
        "Number of grains of the class (tab-gs: 50000, 50, 5).");
    }
    f("Size spread", d.bed.size_spread, P::Double(0, 0.5),
        "Diameters uniform within +- this fraction of the mean (tab-gs: 0.1).");
    f("Density", d.bed.density, ranged(physical::density), "Grain density, kg/m^3 (3200).");
    f("Box x", d.bed.box_x, ranged(physical::bin_length), "Periodic box length along x, m (20).");
    f("Box y", d.bed.box_y, ranged(physical::bin_length), "Periodic box length along y, m (20).");
    f("Box height", d.bed.box_height, ranged(physical::bin_length),
        "Height above the wall a grain may reach, m (paper: 50); beyond it the run fails.");
    f("Insertion packing", d.bed.insertion_packing, P::Double(0.01, 0.4),
        "Solid fraction of the random insertion column.");
    f("Seed", d.bed.seed, P::Integer(0), "Seed of sizes and positions.");
    f.leave();
  }
  {
    f.enter("Contacts");
    f("Normal stiffness", d.contact.kn_linear, P::Double(0),
        "The paper's k_n as a linear spring, N/m (5e4).");
    f("Hertz mapping", d.contact.hertz_mapping, P::Selection("equal-overlap|literal"),
        "k_n -> Hertz K: equal-overlap (same energy at the same maximum overlap in the reference "
        "collision) or literal (K = k_n in Pa).");
    f("Reference velocity", d.contact.reference_velocity, ranged(physical::speed),
        "Impact speed of the reference collision of the mapping, m/s (0.07 = A omega of Gamma_3).");
    f("Restitution", d.contact.restitution, P::Double(0.16, 1.0),
        "Normal coefficient of restitution e (0.5), every pair and the wall; 0.16 to 0.99 "
        "(tsuji damping), or 1 (elastic: no damping).");
    f("Tangential stiffness ratio", d.contact.kt_ratio, P::Double(0),
        "k_t / k_n (2/7).");
    f("Tangential damping ratio", d.contact.damping_t_ratio, P::Double(0),
        "gamma_t / gamma_n (1/2).");
    f("Friction angle", d.contact.friction_angle, P::Double(0, 89),
        "Coulomb friction angle, degrees (35).");
    f("Stiffness scale", d.contact.stiffness_scale, P::Double(0),
        "Softened-contact option: K and k_t times this (0.1 = k_n/10).");
    f.leave();
  }
  {
    f.enter("Preparation");
    f("Gravity", d.prep.gravity, ranged(physical::bin_gravity), "g while settling, m/s^2 (Earth: 9.81).");
    f("Stiffness factor", d.prep.stiffness_factor, P::Double(0),
        "Contacts stiffened by this factor while settling under the preparation gravity.");
    f("KE threshold", d.prep.ke_threshold, P::Double(0),
        "Settled when the mean kinetic energy per grain < this * m_S g d_S.");
    f("Max time", d.prep.max_time, ranged(physical::duration), "Cap of one settling phase, s.");
    f("Rotate", d.prep.rotate, P::Bool(),
        "The randomising rotation about y and the resettling.");
    f("Final gravity", d.prep.final_gravity, ranged(physical::bin_gravity), "g_A left on the bed, m/s^2.");
    f("Final relax time", d.prep.final_relax_time, ranged(physical::duration),
        "Cap of the stepwise descent to g_A with the working contacts, s. A bed whose KE ratio is still above "
        "Shaking/Settle KE threshold at the cap is refused: the preparation fails and says so.");
    f("Switch gravity", d.prep.switch_gravity, ranged(kSwitchGravity),
        "Gravity at which the working contacts take over, m/s^2 (0: at the preparation gravity). Above it the "
        "gravity is lowered in steps of 10 on the settling contacts; softened contacts (Contacts/Stiffness scale "
        "0.01) need it, e.g. the preparation gravity times the scale.");
    f.leave();
  }
  {
    f.enter("Shaking");
    f("Gravity", d.shake.gravity, ranged(physical::bin_gravity), "g_A at the patch, m/s^2 (8.5e-5).");
    f("Between events", d.shake.between_events, P::Selection("settle|immediate"),
        "settle: to the KE threshold before the next event; immediate: as in the paper.");
    f("Settle KE threshold", d.shake.settle_ke_threshold, P::Double(0),
        "As the preparation's, at g_A.");
    f("Settle margin", d.shake.settle_margin, ranged(physical::duration),
        "Settling after an event (Between events = settle) lasts until the KE ratio is below Settle KE "
        "threshold, at most the event's flight (2 v_up / g) / (1 - e) (v_up the largest upward grain "
        "speed at the event's end, e the restitution, at most 0.9) plus this margin, s.  A bed still "
        "moving then is logged and counted as a tap not at rest.");
    f("Landed fraction", d.shake.landed_fraction, P::Double(0, 0.1),
        "A tap ends when the bed has landed: the grains within two largest-grain diameters above its surface before "
        "the event at rest, and at most this fraction of all grains (fines only) still in flight above; "
        "they land during the next event (taps[].aloft counts them); Fast-forward flights lands them first.  "
        "0: every grain at rest.");
    f("Landed hold", d.shake.landed_hold, P::Double(0, 1e7),
        "A tap may also be taken this long after the bed has landed (on the wall with half its resting wall "
        "contacts, its depth back within 10 % of its depth at rest), before Settle KE threshold is met; taps[].landed marks it.  "
        "0: off, s.");
    f("Quench held taps", d.shake.quench_held_taps, P::Bool(),
        "Bring a tap Landed hold takes to rest before it is measured and before the next event (impacts come years "
        "apart): every contact time, each grain within two largest-grain diameters above the bed's surface before the "
        "event that touches another or the wall is stopped (velocity and spin zero), while a grain in free flight flies "
        "on until it lands and is stopped there; until no grain there is in flight and the touching grains' KE ratio "
        "is below Settle KE threshold, at most 600 s.  Without it the next event throws fines still bouncing, and a "
        "boulder may be measured mid-bounce.  quenched_energy_J counts the kinetic energy removed, taps[].quenched "
        "marks the tap.  Needs Landed hold > 0.");
    f("Quench settle time", d.shake.quench_settle, P::Double(0, 1e5),
        "After Quench held taps has stopped the bed, follow it freely (nothing stopped) until it is at rest by the "
        "at-rest rule (KE ratio below Settle KE threshold, nothing aloft), at most this long: the fines the quench "
        "stopped where they first touched roll into the hollows, as they would in a tap followed to rest.  "
        "taps[].quench_settle_s is the time it took (the log says whether it met the rule).  Needs Quench held taps.  "
        "0: off, s.");
    f("Fast-forward flights", d.shake.fast_forward_flights, P::Bool(),
        "When the bed below is done (at rest, or landed for Landed hold) and only fines are still in free flight "
        "above it, move them along their flights (exact in the bin's field) to just above the grain each would first "
        "reach, where they land in the next chunk, instead of simulating the packed bed for the rest of their flights; "
        "a grain rising fast enough to pass two largest-grain diameters above the surface then counts as aloft too "
        "(a moved fine bounces off the bed).  taps[].fast_forwarded counts the moves.  The bed does not creep meanwhile.");
    f("Cloud step factor", d.shake.cloud_step_factor, P::Double(1, 4),
        "While the bed is a dilute cloud after an event (its depth more than 3 times its depth at rest, its lowest "
        "grain further above the wall than the fastest grain moves in a sample interval plus a fine's diameter), "
        "settle with this multiple of the time step (1 to 4; 1: off).  The cloud's fines collide at up to their "
        "launch speed; each sample interval keeps its length in time.  cloud_steps counts the steps so run.");
    f("Plateau taps", d.shake.plateau_taps, P::Integer(0),
        "Stop when z-COM(M)/depth measured at rest after each of the last N taps spans less than "
        "Plateau tolerance (0: off; N >= 2).  The plateau of the outcome: Plateau window looks at the "
        "series, in flight too.");
    f("Budget taps", d.shake.budget_taps, P::Integer(0),
        "Stop after this many played events (taps); 0: none.");
    f("Follow envelope", d.shake.follow_envelope, P::Bool(),
        "Amplitude A(t) ~ sqrt(eps(t)) from each event's envelope, where it has one.");
    f("Duration rounding", d.shake.duration_rounding, P::Selection("half periods|exact|energy"),
        "How an event of duration D is played (the wall ends at rest, ramped to 0 over the last quarter "
        "period): half periods: D rounded to whole half periods (at least one) at the event's amplitude; "
        "exact: D itself (the paper as written); energy: whole half periods at A sqrt(D / D'), the "
        "event's energy delivered.");
    f("Neighbor skin", d.shake.neighbor_skin, P::Double(0.01, 2),
        "The LAMMPS neighbour skin while shaking, in fine diameters (0.01 to 2; the preparation keeps "
        "0.1): the cost of the neighbour lists against their rebuilds; the results change at the level "
        "of rounding only.");
    f("Background", d.shake.background, P::Bool(),
        "Superimpose background (SEE) events on the others.");
    f("Amplitude cap", d.shake.amplitude_cap, P::Double(0, max_wall_amplitude),
        "Largest amplitude an event is played with, m (0: none; a schedule beyond the box's 4 m is "
        "then refused). Capped events keep their frequency and duration; the run reports how many "
        "and the energy removed.");
    f("Quiet gamma", d.shake.quiet_gamma, P::Double(0, 1e3),
        "Events whose Gamma at the wall (background included, at this bin's g) is below this are "
        "elided: not simulated, but counted (number, energy, largest Gamma elided) in the log, "
        "summary.md and the JSON.  0: none elided.  Applied after the amplitude cap.");
    f("Quiet speed", d.shake.quiet_speed, P::Double(0, 10),
        "Events whose peak wall speed (A 2 pi f, background included) is below this are elided too, "
        "m/s; an event is quiet where either this or Quiet gamma says so.  An impact drives the wall "
        "at the same speed whatever f, while its Gamma grows with f: at 2.5 Hz the bed leaves the wall "
        "at Gamma = 39 and cannot be told from an unshaken one (docs/dem.md section 4, \"Quiet at any "
        "frequency\").  0: no such test.");
    f("Escape speed", prm::auto_or(d.shake.escape_speed, 0, 1e4), P::Anything(),
        "Grains above the bed's surface moving up faster than this leave the body: removed from the "
        "bin and counted by class per tap and in total (grains_escaped), m/s.  0: none removed; "
        "auto: rubblequake run takes the local escape speed at the patch from the gravity stage "
        "(sqrt(2 |Phi_eff|) under Gravity/Model = local, sqrt(2 g R) of the equal-volume sphere "
        "under constant); shake takes sqrt(2 g R) with this bin's Gravity and R = 160 m.");
    f("Gravity radius", prm::auto_or(d.shake.gravity_radius, 0, 1e7), P::Anything(),
        "Gravity falling off with height: g(z) = Gravity (R / (R + z))^2 above the wall, R this "
        "radius, m (0 to 1e7).  0: uniform.  auto: R from the gravity stage in rubblequake run "
        "(-2 g / (dg/dh) along the patch's normal; 160 m elsewhere), applied only when the strongest "
        "event's estimated apex exceeds Height gravity fraction x R.");
    f("Height gravity fraction", d.shake.height_gravity_fraction, P::Double(0, 1),
        "With Gravity radius = auto: the height-dependent gravity is on when the strongest event's "
        "estimated apex, (2.5 A omega)^2 / (2 g), exceeds this fraction of R.");
    f("Budget time", d.shake.budget_time, ranged(physical::duration),
        "Stop after this much schedule time shaken, s (0: none).");
    f("Budget wall", d.shake.budget_wall, ranged(physical::duration),
        "Stop after this much wall-clock time, s (0: none).");
    f("Plateau window", d.shake.plateau_window, ranged(physical::duration),
        "Stop when z-COM(M) changed by less than the tolerance over this window, s (0: off).");
    f("Plateau tolerance", d.shake.plateau_tolerance, P::Double(0), "See Plateau window.");
    f("Upper layer", d.shake.upper_layer, ranged(physical::bin_length),
        "Upper-layer thickness below the measured surface, m.");
    f("Output interval", d.shake.output_interval, ranged(physical::duration),
        "Metrics every this many s (0: 1/8 of the shortest period).");
    f("Checkpoint interval", d.shake.checkpoint_interval, ranged(physical::duration),
        "Restart + state every this many s of simulated time (0: none).");
    f("Dump interval", d.shake.dump_interval, ranged(physical::duration),
        "A trajectory dump (LAMMPS custom: id type diameter x y z vx vy vz, which OVITO reads) every "
        "this many s of simulated time, shaking and settling, into dumps/ of the run directory "
        "(dump-000000.dump at the start, then in order); 0: none (initial.dump and final.dump are always "
        "written).");
    f("Timestep", d.shake.timestep, ranged(physical::duration),
        "s (0: contact time of two small fines / steps per contact).");
    f("Steps per contact", d.shake.steps_per_contact, P::Double(5, 1e4), "See Timestep.");
    f("Timestep speed", d.shake.timestep_speed, P::Double(0, 1e3),
        "m/s: with Timestep = 0, the shaking step resolves a contact of two small fines at the "
        "schedule's largest wall speed, at least this speed (0: Contacts/Reference velocity, 0.07 m/s, "
        "the Gamma_3 case); the contact time grows as v^(-1/5). Preparation does not read it.");
    f.leave();
  }
}

}  // namespace

void declare_parameters(dealii::ParameterHandler& prm, const DemParameters& d) {
  prm::Declare f(prm);
  prm.enter_subsection("Regolith bin");
  visit(d, f);
  prm.leave_subsection();
}

DemParameters parse_parameters(dealii::ParameterHandler& prm, const DemParameters& d) {
  DemParameters p = d;
  prm::Read f(prm);
  prm.enter_subsection("Regolith bin");
  visit(p, f);
  prm.leave_subsection();
  p.validate();
  return p;
}

DemParameters read_parameters_file(const std::string& file, const DemParameters& defaults) {
  dealii::ParameterHandler prm;
  declare_parameters(prm, defaults);
  std::ifstream in(file);
  if (!in) throw InputError("--parameters", "cannot read '" + file + "'", "a readable .prm file");
  try {
    prm.parse_input(in, file);
  } catch (const std::exception& e) {
    throw prm::parse_error(e.what(), file, "--parameters",
                           "entries of subsection 'Regolith bin' (rubblequake shake --print-parameters)");
  }
  return parse_parameters(prm, defaults);
}

void print_parameters(std::ostream& out, const DemParameters& defaults) {
  dealii::ParameterHandler prm;
  declare_parameters(prm, defaults);
  rubblequake::prm::print_documented(prm, out);
}

void store_parameters(dealii::ParameterHandler& prm, const DemParameters& p) {
  prm::Store f(prm);
  prm.enter_subsection("Regolith bin");
  visit(p, f);
  prm.leave_subsection();
}

}  // namespace rubblequake::dem
