// The "Regolith bin" subsection of the parameter file.
#include "rubblequake/dem/parameters.h"

#include <deal.II/base/parameter_handler.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/parameters.h"
#include "rubblequake/core/physical_ranges.h"

namespace rubblequake::dem {

namespace {
namespace P = dealii::Patterns;
// The shortest text that reads back to exactly v: a run's parameters.prm repeats the run.
std::string num(double v) { return prm::number(v); }
// The deal.II pattern of a physical range (--print-parameters shows it as "allowed").
P::Double ranged(const physical::Range& r) { return P::Double(r.lo, r.hi); }
const char* kClass[3] = {"Fines S", "Medium M", "Large L"};
}  // namespace

void declare_parameters(dealii::ParameterHandler& prm, const DemParameters& d) {
  prm.enter_subsection("Regolith bin");
  {
    prm.enter_subsection("Bed");
    for (int c = 0; c < 3; ++c) {
      prm.declare_entry(std::string(kClass[c]) + " diameter", num(d.bed.classes[c].diameter), ranged(physical::grain_diameter),
                        "Mean diameter of the class, m (tab-gs: 0.25, 0.75, 1.5).");
      prm.declare_entry(std::string(kClass[c]) + " count", std::to_string(d.bed.classes[c].count), P::Integer(0),
                        "Number of grains of the class (tab-gs: 50000, 50, 5).");
    }
    prm.declare_entry("Size spread", num(d.bed.size_spread), P::Double(0, 0.5),
                      "Diameters uniform within +- this fraction of the mean (tab-gs: 0.1).");
    prm.declare_entry("Density", num(d.bed.density), ranged(physical::density), "Grain density, kg/m^3 (3200).");
    prm.declare_entry("Box x", num(d.bed.box_x), ranged(physical::bin_length), "Periodic box length along x, m (20).");
    prm.declare_entry("Box y", num(d.bed.box_y), ranged(physical::bin_length), "Periodic box length along y, m (20).");
    prm.declare_entry("Box height", num(d.bed.box_height), ranged(physical::bin_length),
                      "Height above the wall a grain may reach, m (paper: 50); beyond it the run fails.");
    prm.declare_entry("Insertion packing", num(d.bed.insertion_packing), P::Double(0.01, 0.4),
                      "Solid fraction of the random insertion column.");
    prm.declare_entry("Seed", std::to_string(d.bed.seed), P::Integer(0), "Seed of sizes and positions.");
    prm.leave_subsection();
  }
  {
    prm.enter_subsection("Contacts");
    prm.declare_entry("Normal stiffness", num(d.contact.kn_linear), P::Double(0),
                      "The paper's k_n as a linear spring, N/m (5e4).");
    prm.declare_entry("Hertz mapping", d.contact.hertz_mapping, P::Selection("equal-overlap|literal"),
                      "k_n -> Hertz K: equal-overlap (same energy at the same maximum overlap in the reference "
                      "collision) or literal (K = k_n in Pa).");
    prm.declare_entry("Reference velocity", num(d.contact.reference_velocity), ranged(physical::speed),
                      "Impact speed of the reference collision of the mapping, m/s (0.07 = A omega of Gamma_3).");
    prm.declare_entry("Restitution", num(d.contact.restitution), P::Double(0.16, 1.0),
                      "Normal coefficient of restitution e (0.5), every pair and the wall; 0.16 to 0.99 "
                      "(tsuji damping), or 1 (elastic: no damping).");
    prm.declare_entry("Tangential stiffness ratio", num(d.contact.kt_ratio), P::Double(0),
                      "k_t / k_n (2/7).");
    prm.declare_entry("Tangential damping ratio", num(d.contact.damping_t_ratio), P::Double(0),
                      "gamma_t / gamma_n (1/2).");
    prm.declare_entry("Friction angle", num(d.contact.friction_angle), P::Double(0, 89),
                      "Coulomb friction angle, degrees (35).");
    prm.declare_entry("Stiffness scale", num(d.contact.stiffness_scale), P::Double(0),
                      "Softened-contact option: K and k_t times this (0.1 = k_n/10).");
    prm.leave_subsection();
  }
  {
    prm.enter_subsection("Preparation");
    prm.declare_entry("Gravity", num(d.prep.gravity), ranged(physical::bin_gravity), "g while settling, m/s^2 (Earth: 9.81).");
    prm.declare_entry("Stiffness factor", num(d.prep.stiffness_factor), P::Double(0),
                      "Contacts stiffened by this factor while settling under the preparation gravity.");
    prm.declare_entry("KE threshold", num(d.prep.ke_threshold), P::Double(0),
                      "Settled when the mean kinetic energy per grain < this * m_S g d_S.");
    prm.declare_entry("Max time", num(d.prep.max_time), ranged(physical::duration), "Cap of one settling phase, s.");
    prm.declare_entry("Rotate", d.prep.rotate ? "true" : "false", P::Bool(),
                      "The randomising rotation about y and the resettling.");
    prm.declare_entry("Final gravity", num(d.prep.final_gravity), ranged(physical::bin_gravity), "g_A left on the bed, m/s^2.");
    prm.declare_entry("Final relax time", num(d.prep.final_relax_time), ranged(physical::duration),
                      "Cap of the stepwise descent to g_A with the working contacts, s. A bed whose KE ratio is still above "
                      "Shaking/Settle KE threshold at the cap is refused: the preparation fails and says so.");
    prm.leave_subsection();
  }
  {
    prm.enter_subsection("Shaking");
    prm.declare_entry("Gravity", num(d.shake.gravity), ranged(physical::bin_gravity), "g_A at the patch, m/s^2 (8.5e-5).");
    prm.declare_entry("Between events", d.shake.between_events, P::Selection("settle|immediate"),
                      "settle: to the KE threshold before the next event; immediate: as in the paper.");
    prm.declare_entry("Settle KE threshold", num(d.shake.settle_ke_threshold), P::Double(0),
                      "As the preparation's, at g_A.");
    prm.declare_entry("Settle margin", num(d.shake.settle_margin), ranged(physical::duration),
                      "Settling after an event (Between events = settle) lasts until the KE ratio is below Settle KE "
                      "threshold, at most the event's flight (2 v_up / g) / (1 - e) (v_up the largest upward grain "
                      "speed at the event's end, e the restitution, at most 0.9) plus this margin, s.  A bed still "
                      "moving then is logged and counted as a tap not at rest.");
    prm.declare_entry("Plateau taps", std::to_string(d.shake.plateau_taps), P::Integer(0),
                      "Stop when z-COM(M)/depth measured at rest after each of the last N taps spans less than "
                      "Plateau tolerance (0: off; N >= 2).  The plateau of the outcome: Plateau window looks at the "
                      "series, in flight too.");
    prm.declare_entry("Budget taps", std::to_string(d.shake.budget_taps), P::Integer(0),
                      "Stop after this many played events (taps); 0: none.");
    prm.declare_entry("Follow envelope", d.shake.follow_envelope ? "true" : "false", P::Bool(),
                      "Amplitude A(t) ~ sqrt(eps(t)) from each event's envelope, where it has one.");
    prm.declare_entry("Background", d.shake.background ? "true" : "false", P::Bool(),
                      "Superimpose background (SEE) events on the others.");
    prm.declare_entry("Amplitude cap", num(d.shake.amplitude_cap), P::Double(0, max_wall_amplitude),
                      "Largest amplitude an event is played with, m (0: none; a schedule beyond the box's 4 m is "
                      "then refused). Capped events keep their frequency and duration; the run reports how many "
                      "and the energy removed.");
    prm.declare_entry("Quiet gamma", num(d.shake.quiet_gamma), P::Double(0, 1e3),
                      "Events whose Gamma at the wall (background included, at this bin's g) is below this are "
                      "elided: not simulated, but counted (number, energy, largest Gamma elided) in the log, "
                      "summary.md and the JSON.  0: none elided.  Applied after the amplitude cap.");
    prm.declare_entry("Escape speed", num(d.shake.escape_speed), P::Double(-1, 1e4),
                      "Grains above the bed's surface moving up faster than this leave the body: removed from the "
                      "bin and counted by class per tap and in total (grains_escaped), m/s.  0: none removed; "
                      "-1 (auto): rubblequake run takes the local escape speed at the patch from the gravity stage "
                      "(sqrt(2 |Phi_eff|) under Gravity/Model = local, sqrt(2 g R) of the equal-volume sphere "
                      "under constant); shake takes sqrt(2 g R) with this bin's Gravity and R = 160 m.");
    prm.declare_entry("Gravity radius", num(d.shake.gravity_radius), P::Double(-1, 1e7),
                      "Gravity falling off with height: g(z) = Gravity (R / (R + z))^2 above the wall, R this "
                      "radius, m.  0: uniform.  -1 (auto): R from the gravity stage in rubblequake run "
                      "(-2 g / (dg/dh) along the patch's normal; 160 m elsewhere), applied only when the strongest "
                      "event's estimated apex exceeds Height gravity fraction x R.");
    prm.declare_entry("Height gravity fraction", num(d.shake.height_gravity_fraction), P::Double(0, 1),
                      "With Gravity radius = -1: the height-dependent gravity is on when the strongest event's "
                      "estimated apex, (2.5 A omega)^2 / (2 g), exceeds this fraction of R.");
    prm.declare_entry("Budget time", num(d.shake.budget_time), ranged(physical::duration),
                      "Stop after this much schedule time shaken, s (0: none).");
    prm.declare_entry("Budget wall", num(d.shake.budget_wall), ranged(physical::duration),
                      "Stop after this much wall-clock time, s (0: none).");
    prm.declare_entry("Plateau window", num(d.shake.plateau_window), ranged(physical::duration),
                      "Stop when z-COM(M) changed by less than the tolerance over this window, s (0: off).");
    prm.declare_entry("Plateau tolerance", num(d.shake.plateau_tolerance), P::Double(0), "See Plateau window.");
    prm.declare_entry("Upper layer", num(d.shake.upper_layer), ranged(physical::bin_length),
                      "Upper-layer thickness below the measured surface, m.");
    prm.declare_entry("Output interval", num(d.shake.output_interval), ranged(physical::duration),
                      "Metrics every this many s (0: 1/8 of the shortest period).");
    prm.declare_entry("Checkpoint interval", num(d.shake.checkpoint_interval), ranged(physical::duration),
                      "Restart + state every this many s of simulated time (0: none).");
    prm.declare_entry("Dump interval", num(d.shake.dump_interval), ranged(physical::duration),
                      "A trajectory dump (LAMMPS custom: id type diameter x y z vx vy vz, which OVITO reads) every "
                      "this many s of simulated time, shaking and settling, into dumps/ of the run directory "
                      "(dump-000000.dump at the start, then in order); 0: none (initial.dump and final.dump are always "
                      "written).");
    prm.declare_entry("Timestep", num(d.shake.timestep), ranged(physical::duration),
                      "s (0: contact time of two small fines / steps per contact).");
    prm.declare_entry("Steps per contact", num(d.shake.steps_per_contact), P::Double(5, 1e4), "See Timestep.");
    prm.leave_subsection();
  }
  prm.leave_subsection();
}

DemParameters parse_parameters(dealii::ParameterHandler& prm, const DemParameters& d) {
  DemParameters p = d;
  prm.enter_subsection("Regolith bin");
  prm.enter_subsection("Bed");
  for (int c = 0; c < 3; ++c) {
    p.bed.classes[c].diameter = prm.get_double(std::string(kClass[c]) + " diameter");
    p.bed.classes[c].count = prm.get_integer(std::string(kClass[c]) + " count");
  }
  p.bed.size_spread = prm.get_double("Size spread");
  p.bed.density = prm.get_double("Density");
  p.bed.box_x = prm.get_double("Box x");
  p.bed.box_y = prm.get_double("Box y");
  p.bed.box_height = prm.get_double("Box height");
  p.bed.insertion_packing = prm.get_double("Insertion packing");
  p.bed.seed = static_cast<unsigned>(prm.get_integer("Seed"));
  prm.leave_subsection();
  prm.enter_subsection("Contacts");
  p.contact.kn_linear = prm.get_double("Normal stiffness");
  p.contact.hertz_mapping = prm.get("Hertz mapping");
  p.contact.reference_velocity = prm.get_double("Reference velocity");
  p.contact.restitution = prm.get_double("Restitution");
  p.contact.kt_ratio = prm.get_double("Tangential stiffness ratio");
  p.contact.damping_t_ratio = prm.get_double("Tangential damping ratio");
  p.contact.friction_angle = prm.get_double("Friction angle");
  p.contact.stiffness_scale = prm.get_double("Stiffness scale");
  prm.leave_subsection();
  prm.enter_subsection("Preparation");
  p.prep.gravity = prm.get_double("Gravity");
  p.prep.stiffness_factor = prm.get_double("Stiffness factor");
  p.prep.ke_threshold = prm.get_double("KE threshold");
  p.prep.max_time = prm.get_double("Max time");
  p.prep.rotate = prm.get_bool("Rotate");
  p.prep.final_gravity = prm.get_double("Final gravity");
  p.prep.final_relax_time = prm.get_double("Final relax time");
  prm.leave_subsection();
  prm.enter_subsection("Shaking");
  p.shake.gravity = prm.get_double("Gravity");
  p.shake.between_events = prm.get("Between events");
  p.shake.settle_ke_threshold = prm.get_double("Settle KE threshold");
  p.shake.settle_margin = prm.get_double("Settle margin");
  p.shake.budget_taps = prm.get_integer("Budget taps");
  p.shake.plateau_taps = prm.get_integer("Plateau taps");
  p.shake.follow_envelope = prm.get_bool("Follow envelope");
  p.shake.background = prm.get_bool("Background");
  p.shake.amplitude_cap = prm.get_double("Amplitude cap");
  p.shake.quiet_gamma = prm.get_double("Quiet gamma");
  p.shake.escape_speed = prm.get_double("Escape speed");
  p.shake.gravity_radius = prm.get_double("Gravity radius");
  p.shake.height_gravity_fraction = prm.get_double("Height gravity fraction");
  p.shake.budget_time = prm.get_double("Budget time");
  p.shake.budget_wall = prm.get_double("Budget wall");
  p.shake.plateau_window = prm.get_double("Plateau window");
  p.shake.plateau_tolerance = prm.get_double("Plateau tolerance");
  p.shake.upper_layer = prm.get_double("Upper layer");
  p.shake.output_interval = prm.get_double("Output interval");
  p.shake.checkpoint_interval = prm.get_double("Checkpoint interval");
  p.shake.dump_interval = prm.get_double("Dump interval");
  p.shake.timestep = prm.get_double("Timestep");
  p.shake.steps_per_contact = prm.get_double("Steps per contact");
  prm.leave_subsection();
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
    std::string what = e.what();
    // deal.II's messages span several lines; keep the informative one.
    std::string line;
    std::istringstream s(what);
    std::string best;
    while (std::getline(s, line))
      if (line.find("Line") != std::string::npos || line.find("entry") != std::string::npos ||
          line.find("pattern") != std::string::npos)
        best += (best.empty() ? "" : " ") + line.substr(line.find_first_not_of(" \t") == std::string::npos ? 0 : line.find_first_not_of(" \t"));
    throw InputError("--parameters", "'" + file + "': " + (best.empty() ? std::string("malformed") : best),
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
  // The values as a handler declared with them prints them; reading that text into `prm` sets
  // every entry without naming any a second time.
  dealii::ParameterHandler values;
  declare_parameters(values, p);
  std::ostringstream text;
  values.print_parameters(text, dealii::ParameterHandler::PRM);
  prm.parse_input_from_string(text.str());
}

}  // namespace rubblequake::dem
