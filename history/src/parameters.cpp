#include "rubblequake/history/parameters.h"

#include <deal.II/base/parameter_handler.h>

#include <cmath>
#include <sstream>
#include <vector>

#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/core/physical_ranges.h"

namespace rubblequake::history {
namespace {
namespace P = dealii::Patterns;

// The deal.II pattern of a physical range (--print-parameters shows it as "allowed").
std::unique_ptr<P::Double> ranged(const physical::Range& r) { return std::make_unique<P::Double>(r.lo, r.hi); }

std::string num(double v) {
  if (std::isinf(v)) return "inf";
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

struct Entry {
  std::string name, value;
  std::unique_ptr<P::PatternBase> pattern;
  std::string doc;
};

std::vector<Entry> entries() {
  const HistoryConfig d;
  std::vector<Entry> e;
  auto add = [&](const std::string& n, const std::string& v, std::unique_ptr<P::PatternBase> p, const std::string& doc) {
    e.push_back({n, v, std::move(p), doc});
  };
  const double yr = constants::seconds_per_year;
  add("Patch", d.patch, std::make_unique<P::Anything>(),
      "Patch X: X1 | X2 | X3 (ends of the semi-axes a, b, c) or x,y,z in m, body frame (centred, principal axes); "
      "must lie on the ellipsoid.");
  add("Loading", d.loading, std::make_unique<P::Anything>(),
      "Loading model: cuboid (bounding-box cuboid, closed form eq. 2.4), cuboid:equal-volume, or table:FILE "
      "(a transfer table written by rubblequake transfer-table for this patch, body and diffusivity); "
      "fem-table:MESH.msh (the table of that mesh, computed once and cached in runs/cache, or run's --cache) or "
      "fem-table:ellipsoid[:H] (the built-in ellipsoid of Body/Axes meshed at size H, default 40 m).");
  add("Lifetime", num(d.lifetime / yr), ranged(physical::lifetime_years),
      "Lifetime t of eq. 3.15, in YEARS (converted to s internally; 10 Myr for an NEA).");
  add("Collision radius", num(d.collision_radius), ranged(physical::body_length),
      "Mean radius R of eq. 3.15, m (tab:noofimpacts: 0.313 km / 2 for Itokawa).");
  add("Population C_d", num(d.population.c_d), std::make_unique<P::Double>(0),
      "C_d of eq. 3.14, N(>d) = C_d d^-s with d in km.");
  add("Population slope", num(d.population.slope), std::make_unique<P::Double>(0), "s of eq. 3.14.");
  add("Intrinsic collision probability", num(d.population.intrinsic_probability), std::make_unique<P::Double>(0),
      "P_i of eq. 3.15, km^-2 yr^-1 (the paper's unit; NEO-MBO collisions).");
  add("Limits", to_string(d.limits), std::make_unique<P::Selection>("given|computed"),
      "given: the bin edges below; computed: D_min, D_max (and D_c if Source/Width > 0) from the loading model, "
      "the normalisation and Q*.");
  add("Minimum diameter", num(d.bins.d_min), ranged(physical::impactor_diameter), "D_min, m (sec:limits: 0.015).");
  add("Cut diameter", num(d.bins.d_cut), ranged(physical::impactor_diameter), "D_c between bin 1 and bin 2, m (0.1).");
  add("Maximum diameter", num(d.bins.d_max), ranged(physical::impactor_diameter), "D_max, m (1.43).");
  add("Q* velocity law", to_string(d.qstar.law), std::make_unique<P::Selection>("fit-5|fit-3|power-law"),
      "Benz & Asphaug (1999) basalt Q*_D: the 5 km/s fit, the 3 km/s fit, or the power law in v through both "
      "(evaluated at Seismic properties/Impact velocity).");
  add("Q* fraction", num(d.qstar.fraction), std::make_unique<P::Double>(0, 1),
      "Fraction of Q*_D that defines D_max (sec:limits: 1/1000, mass loss within 1 %).");
  add("Paper D_min", num(d.paper_d_min), ranged(physical::impactor_diameter),
      "D_min that defines the paper-implied energy normalisation N (Source/Energy normalisation = paper-implied), m.");
  add("Normalisation factor", num(d.normalisation_factor), std::make_unique<P::Double>(0),
      "If > 0, this N replaces the one of Source/Energy normalisation (e.g. the Itokawa N for another body).");
  add("Size distribution", to_string(d.sizes.distribution), std::make_unique<P::Selection>("exponential|power-law"),
      "Diameters within a bin: the paper's truncated exponential, or the truncated power law of eq. 3.14.");
  add("Exponential rate", num(d.sizes.exponential_rate), std::make_unique<P::Double>(0),
      "Rate k of the truncated exponential, 1/m; 0 = matched: the k whose mean diameter equals the power law's on "
      "that bin.");
  add("Site distribution", to_string(d.sites.distribution), std::make_unique<P::Selection>("uniform-area|grid-vertices"),
      "Impact sites: uniform by area on the ellipsoid (exact), or the paper's random vertices of a surface grid.");
  add("Grid latitudes", std::to_string(d.sites.grid_latitudes), std::make_unique<P::Integer>(2),
      "grid-vertices: n rings of 2n vertices in the parametric angles.");
  add("Counts", d.fixed_counts ? "fixed" : "poisson", std::make_unique<P::Selection>("poisson|fixed"),
      "Impact count per bin: a Poisson draw with mean N_h, or N_h rounded.");
  add("Histories", std::to_string(d.histories), std::make_unique<P::Integer>(1),
      "Number of histories of the ensemble (Gamma_3 is the ensemble mean of the modal Gamma; the paper uses 10).");
  add("Gamma_3 histories", std::to_string(d.gamma3_histories), std::make_unique<P::Integer>(0, 100000),
      "Histories that Gamma_3 (gamma3, gamma3-bin2) averages over: 0 = Histories.  More than Histories samples the "
      "extra histories for their modal Gamma only (the paper's Gamma_3 is a mean over 10 histories; a run shakes a "
      "bin for each of its Histories).");
  add("Seed", std::to_string(d.seed), std::make_unique<P::Integer>(0), "Seed of the ensemble; history k uses a seed derived from it.");
  add("Threads", std::to_string(d.threads), std::make_unique<P::Integer>(1),
      "Threads for the ensemble (the output does not depend on it).");
  add("Duration", to_string(d.load.duration), std::make_unique<P::Selection>("eq-3.16|transient|lift-off|fixed"),
      "Duration model of each impact's shaking (docs/history.md): eq-3.16 literal, transient, lift-off, fixed.");
  add("Gamma min", num(d.load.gamma_min), std::make_unique<P::Double>(0), "Lift-off threshold Gamma_min.");
  add("Fixed duration", num(d.load.fixed_duration), ranged(physical::duration), "Duration of every impact for 'fixed', s.");
  add("Schedule", to_string(d.schedule), std::make_unique<P::Selection>("ee|see|li|all"),
      "Shaking schedule kind: ee (one equivalent event), see (bin 1 as an equivalent background, bin-2 impacts one "
      "by one), li (the bin-2 impacts one by one), all (every impact of both bins as its own event, the paper's "
      "'ideal simulation' of fig:eqsim(a)).");
  add("Gamma eq", to_string(d.gamma_eq), std::make_unique<P::Selection>("gamma1|gamma2|gamma3|gamma3-bin2"),
      "Gamma_eq of EE/SEE equivalent shaking (meanimpact): gamma1 the mean, gamma2 the mid-range, gamma3 the "
      "ensemble mean of the modal Gamma over all impacts, gamma3-bin2 the ensemble mean of the modal Gamma over "
      "the bin-2 impacts (the paper calls Gamma = 100 at D_c's impact point 'the modal value'; docs/history.md).");
  add("Energy reading", to_string(d.reading), std::make_unique<P::Selection>("literal|dissipated"),
      "Reading of eq. 4.22b: literal (sum of int eps_s dt, J s/kg) or dissipated (lambda times that, J/kg).");
  add("Gamma bins per decade", std::to_string(d.gamma_bins_per_decade), std::make_unique<P::Integer>(1),
      "Histogram resolution that defines the modal Gamma (gamma3, gamma3-bin2): log10 bins of width 1/n decades, "
      "and the mode is the centre of the fullest bin.");
  return e;
}
}  // namespace

void declare_parameters(dealii::ParameterHandler& prm) {
  prm.enter_subsection("History");
  for (const auto& e : entries()) prm.declare_entry(e.name, e.value, *e.pattern, e.doc);
  prm.leave_subsection();
}

std::vector<std::pair<std::string, std::string>> entry_values(dealii::ParameterHandler& prm) {
  std::vector<std::pair<std::string, std::string>> v;
  prm.enter_subsection("History");
  for (const auto& e : entries()) v.emplace_back(e.name, prm.get(e.name));
  prm.leave_subsection();
  return v;
}

void set_entry_values(dealii::ParameterHandler& prm, const std::vector<std::pair<std::string, std::string>>& values) {
  prm.enter_subsection("History");
  for (const auto& [name, value] : values) prm.set(name, value);
  prm.leave_subsection();
}

void parse_parameters(dealii::ParameterHandler& prm, HistoryConfig& c) {
  prm.enter_subsection("History");
  c.patch = prm.get("Patch");
  c.loading = prm.get("Loading");
  c.lifetime = prm.get_double("Lifetime") * constants::seconds_per_year;
  c.collision_radius = prm.get_double("Collision radius");
  c.population.c_d = prm.get_double("Population C_d");
  c.population.slope = prm.get_double("Population slope");
  c.population.intrinsic_probability = prm.get_double("Intrinsic collision probability");
  c.limits = parse_limits_choice(prm.get("Limits"));
  c.bins.d_min = prm.get_double("Minimum diameter");
  c.bins.d_cut = prm.get_double("Cut diameter");
  c.bins.d_max = prm.get_double("Maximum diameter");
  c.qstar.law = parse_qstar_law(prm.get("Q* velocity law"));
  c.qstar.fraction = prm.get_double("Q* fraction");
  c.paper_d_min = prm.get_double("Paper D_min");
  c.normalisation_factor = prm.get_double("Normalisation factor");
  c.sizes.distribution = parse_size_distribution(prm.get("Size distribution"));
  c.sizes.exponential_rate = prm.get_double("Exponential rate");
  c.sites.distribution = parse_site_distribution(prm.get("Site distribution"));
  c.sites.grid_latitudes = static_cast<int>(prm.get_integer("Grid latitudes"));
  c.fixed_counts = prm.get("Counts") == "fixed";
  c.histories = static_cast<int>(prm.get_integer("Histories"));
  c.gamma3_histories = static_cast<int>(prm.get_integer("Gamma_3 histories"));
  c.seed = static_cast<std::uint64_t>(prm.get_integer("Seed"));
  c.threads = static_cast<int>(prm.get_integer("Threads"));
  c.load.duration = parse_duration_model(prm.get("Duration"));
  c.load.gamma_min = prm.get_double("Gamma min");
  c.load.fixed_duration = prm.get_double("Fixed duration");
  c.schedule = parse_schedule_kind(prm.get("Schedule"));
  c.gamma_eq = parse_gamma_eq(prm.get("Gamma eq"));
  c.reading = parse_energy_reading(prm.get("Energy reading"));
  c.gamma_bins_per_decade = static_cast<int>(prm.get_integer("Gamma bins per decade"));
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
