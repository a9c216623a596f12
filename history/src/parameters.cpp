#include "rubblequake/history/parameters.h"

#include <deal.II/base/parameter_handler.h>

#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/core/physical_ranges.h"
#include "rubblequake/core/prm_visit.h"

namespace rubblequake::history {
namespace {
namespace P = dealii::Patterns;
using prm::choice;
using prm::ranged;

// This subsection's numbers have always been written with 12 significant digits ("10000000",
// not "1e+07"); the walkers keep that form and add digits only where 12 do not read back.
constexpr int kDigits = 12;

std::string counts_name(bool fixed) { return fixed ? "fixed" : "poisson"; }
bool parse_counts(const std::string& name) { return name == "fixed"; }

// Every entry of subsection "History", once (rubblequake/core/prm_visit.h): its name, the field
// of HistoryConfig, its pattern and documentation.  Declaring, reading, storing and listing the
// subsection all walk this list.
template <class D, class F>
void visit(D& d, F& f) {
  f("Patch", d.patch, P::Anything(),
    "Patch X: X1 | X2 | X3 (ends of the semi-axes a, b, c) or x,y,z in m, body frame (centred, principal axes); "
    "must lie on the ellipsoid.");
  f("Loading", d.loading, P::Anything(),
    "Loading model: cuboid (bounding-box cuboid, closed form eq. 2.4), cuboid:equal-volume, or table:FILE "
    "(a transfer table written by rubblequake transfer-table for this patch, body and diffusivity); "
    "fem-table:MESH.msh (the table of that mesh, computed once and cached in runs/cache, or run's --cache) or "
    "fem-table:ellipsoid[:H] (the built-in ellipsoid of Body/Axes meshed at size H, default 40 m).");
  f("Lifetime", prm::in_units(d.lifetime, constants::seconds_per_year), ranged(physical::lifetime_years),
    "Lifetime t of eq. 3.15, in YEARS (converted to s internally; 10 Myr for an NEA).");
  f("Collision radius", d.collision_radius, ranged(physical::body_length),
    "Mean radius R of eq. 3.15, m (tab:noofimpacts: 0.313 km / 2 for Itokawa).");
  f("Population C_d", d.population.c_d, P::Double(0), "C_d of eq. 3.14, N(>d) = C_d d^-s with d in km.");
  f("Population slope", d.population.slope, P::Double(0), "s of eq. 3.14.");
  f("Intrinsic collision probability", d.population.intrinsic_probability, P::Double(0),
    "P_i of eq. 3.15, km^-2 yr^-1 (the paper's unit; NEO-MBO collisions).");
  f("Limits", choice(d.limits, to_string, parse_limits_choice), P::Selection("given|computed"),
    "given: the bin edges below; computed: D_min, D_max (and D_c if Source/Width > 0) from the loading model, "
    "the normalisation and Q*.");
  f("Minimum diameter", d.bins.d_min, ranged(physical::impactor_diameter), "D_min, m (sec:limits: 0.015).");
  f("Cut diameter", d.bins.d_cut, ranged(physical::impactor_diameter), "D_c between bin 1 and bin 2, m (0.1).");
  f("Maximum diameter", d.bins.d_max, ranged(physical::impactor_diameter), "D_max, m (1.43).");
  f("Q* velocity law", choice(d.qstar.law, to_string, parse_qstar_law), P::Selection("fit-5|fit-3|power-law"),
    "Benz & Asphaug (1999) basalt Q*_D: the 5 km/s fit, the 3 km/s fit, or the power law in v through both "
    "(evaluated at Seismic properties/Impact velocity).");
  f("Q* fraction", d.qstar.fraction, P::Double(0, 1),
    "Fraction of Q*_D that defines D_max (sec:limits: 1/1000, mass loss within 1 %).");
  f("Paper D_min", d.paper_d_min, ranged(physical::impactor_diameter),
    "D_min that defines the paper-implied energy normalisation N (Source/Energy normalisation = paper-implied), m.");
  f("Normalisation factor", d.normalisation_factor, P::Double(0),
    "If > 0, this N replaces the one of Source/Energy normalisation (e.g. the Itokawa N for another body).");
  f("Size distribution", choice(d.sizes.distribution, to_string, parse_size_distribution),
    P::Selection("exponential|power-law"),
    "Diameters within a bin: the paper's truncated exponential, or the truncated power law of eq. 3.14.");
  f("Exponential rate", d.sizes.exponential_rate, P::Double(0),
    "Rate k of the truncated exponential, 1/m; 0 = matched: the k whose mean diameter equals the power law's on "
    "that bin.");
  f("Site distribution", choice(d.sites.distribution, to_string, parse_site_distribution),
    P::Selection("uniform-area|grid-vertices"),
    "Impact sites: uniform by area on the ellipsoid (exact), or the paper's random vertices of a surface grid.");
  f("Grid latitudes", d.sites.grid_latitudes, P::Integer(2),
    "grid-vertices: n rings of 2n vertices in the parametric angles.");
  f("Counts", choice(d.fixed_counts, counts_name, parse_counts), P::Selection("poisson|fixed"),
    "Impact count per bin: a Poisson draw with mean N_h, or N_h rounded.");
  f("Histories", d.histories, P::Integer(1),
    "Number of histories of the ensemble (Gamma_3 is the ensemble mean of the modal Gamma; the paper uses 10).");
  f("Gamma_3 histories", d.gamma3_histories, P::Integer(0, 100000),
    "Histories that Gamma_3 (gamma3, gamma3-bin2) averages over: 0 = Histories.  More than Histories samples the "
    "extra histories for their modal Gamma only (the paper's Gamma_3 is a mean over 10 histories; a run shakes a "
    "bin for each of its Histories).");
  f("Seed", d.seed, P::Integer(0), "Seed of the ensemble; history k uses a seed derived from it.");
  f("Threads", d.threads, P::Integer(1), "Threads for the ensemble (the output does not depend on it).");
  f("Duration", choice(d.load.duration, to_string, parse_duration_model),
    P::Selection("eq-3.16|transient|lift-off|fixed"),
    "Duration model of each impact's shaking (docs/history.md): eq-3.16 literal, transient, lift-off, fixed.");
  f("Gamma min", d.load.gamma_min, P::Double(0), "Lift-off threshold Gamma_min.");
  f("Fixed duration", d.load.fixed_duration, ranged(physical::duration), "Duration of every impact for 'fixed', s.");
  f("Schedule", choice(d.schedule, to_string, parse_schedule_kind), P::Selection("ee|see|li|all"),
    "Shaking schedule kind: ee (one equivalent event), see (bin 1 as an equivalent background, bin-2 impacts one "
    "by one), li (the bin-2 impacts one by one), all (every impact of both bins as its own event, the paper's "
    "'ideal simulation' of fig:eqsim(a)).");
  f("Gamma eq", choice(d.gamma_eq, to_string, parse_gamma_eq), P::Selection("gamma1|gamma2|gamma3|gamma3-bin2"),
    "Gamma_eq of EE/SEE equivalent shaking (meanimpact): gamma1 the mean, gamma2 the mid-range, gamma3 the "
    "ensemble mean of the modal Gamma over all impacts, gamma3-bin2 the ensemble mean of the modal Gamma over "
    "the bin-2 impacts (the paper calls Gamma = 100 at D_c's impact point 'the modal value'; docs/history.md).");
  f("Energy reading", choice(d.reading, to_string, parse_energy_reading), P::Selection("literal|dissipated"),
    "Reading of eq. 4.22b: literal (sum of int eps_s dt, J s/kg) or dissipated (lambda times that, J/kg).");
  f("Gamma bins per decade", d.gamma_bins_per_decade, P::Integer(1),
    "Histogram resolution that defines the modal Gamma (gamma3, gamma3-bin2): log10 bins of width 1/n decades, "
    "and the mode is the centre of the fullest bin.");
}

// The handler's text of every entry, as (name, text), in the list's order.
struct Texts : prm::Walker {
  using prm::Walker::Walker;
  std::vector<std::pair<std::string, std::string>> values;
  template <class T>
  void operator()(const std::string& name, const T&, const P::PatternBase&, const std::string&) {
    values.emplace_back(name, prm.get(name));
  }
};
}  // namespace

void declare_parameters(dealii::ParameterHandler& prm) {
  const HistoryConfig d;
  prm::Declare f(prm, kDigits);
  prm.enter_subsection("History");
  visit(d, f);
  prm.leave_subsection();
}

std::vector<std::pair<std::string, std::string>> entry_values(dealii::ParameterHandler& prm) {
  const HistoryConfig d;
  Texts f(prm);
  prm.enter_subsection("History");
  visit(d, f);
  prm.leave_subsection();
  return f.values;
}

void set_entry_values(dealii::ParameterHandler& prm, const std::vector<std::pair<std::string, std::string>>& values) {
  prm.enter_subsection("History");
  for (const auto& [name, value] : values) prm.set(name, value);
  prm.leave_subsection();
}

void store_parameters(dealii::ParameterHandler& prm, const HistoryConfig& c) {
  prm::Store f(prm, kDigits);
  prm.enter_subsection("History");
  visit(c, f);
  prm.leave_subsection();
}

void parse_parameters(dealii::ParameterHandler& prm, HistoryConfig& c) {
  prm::Read f(prm);
  prm.enter_subsection("History");
  visit(c, f);
  prm.leave_subsection();
  // The entries' own names in the errors (the patterns refuse a file's values outside these).
  physical::require("Lifetime", c.lifetime / constants::seconds_per_year, physical::lifetime_years);
  physical::require("Collision radius", c.collision_radius, physical::body_length);
  physical::require("Minimum diameter", c.bins.d_min, physical::impactor_diameter);
  physical::require("Cut diameter", c.bins.d_cut, physical::impactor_diameter);
  physical::require("Maximum diameter", c.bins.d_max, physical::impactor_diameter);
  physical::require("Paper D_min", c.paper_d_min, physical::impactor_diameter);
  physical::require("Fixed duration", c.load.fixed_duration, physical::duration);
}

}  // namespace rubblequake::history
