// .prm subsections of the diffusion stage (parameters.h).
#include "rubblequake/diffusion/parameters.h"

#include <deal.II/base/parameter_handler.h>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/parameters.h"
#include "rubblequake/core/physical_ranges.h"

namespace rubblequake::diffusion {
namespace P = dealii::Patterns;
using dealii::ParameterHandler;

void declare_parameters(ParameterHandler& h) {
  const DiffusionStageParameters d;
  h.enter_subsection("Cuboid");
  h.declare_entry("Choice", to_string(d.cuboid_choice), P::Selection("bounding-box|equal-volume"),
                  "Cuboid replacing the ellipsoid in eq. 2.4: bounding-box (L,W,H = the full axes) or "
                  "equal-volume (same aspect ratios, the ellipsoid's volume).");
  h.leave_subsection();
  h.enter_subsection("Source");
  h.declare_entry("Width", prm::number(d.source_width), P::Double(physical::source_width.lo, physical::source_width.hi),
                  "Standard deviation sigma of the Gaussian source, m (0: the delta source of eq. 2.2).");
  h.declare_entry("Energy normalisation", to_string(d.normalisation), P::Selection("conserving|paper-implied"),
                  "How eps maps to energy: conserving (E_i spread over the cuboid's volume) or "
                  "paper-implied (scaled so that D_min = 0.015 m gives Gamma = 1 at the farthest point).");
  h.declare_entry("Surface density", prm::number(d.surface_density), P::Double(physical::density.lo, physical::density.hi),
                  "Local surface density rho_a of eq. 2.5, kg/m^3.");
  h.leave_subsection();
  h.enter_subsection("Signal");
  h.declare_entry("Fall-off fraction", prm::number(d.fall_off_fraction), P::Double(0, 1),
                  "Fraction of the peak that defines the fall-off time (eq. 3.16: 1e-4).");
  h.leave_subsection();
}

DiffusionStageParameters parse_parameters(ParameterHandler& h) {
  DiffusionStageParameters p;
  h.enter_subsection("Cuboid");
  p.cuboid_choice = parse_cuboid_choice(h.get("Choice"));
  h.leave_subsection();
  h.enter_subsection("Source");
  p.source_width = h.get_double("Width");
  p.normalisation = parse_normalisation(h.get("Energy normalisation"));
  p.surface_density = h.get_double("Surface density");
  h.leave_subsection();
  h.enter_subsection("Signal");
  p.fall_off_fraction = h.get_double("Fall-off fraction");
  h.leave_subsection();
  require_positive("Source/Surface density", p.surface_density, "kg/m^3");
  if (!(p.fall_off_fraction > 0.0 && p.fall_off_fraction < 1.0))
    throw InputError("Signal/Fall-off fraction", "got " + format_number(p.fall_off_fraction), "(0, 1)");
  return p;
}

void store_parameters(ParameterHandler& h, const DiffusionStageParameters& p) {
  h.enter_subsection("Cuboid");
  h.set("Choice", to_string(p.cuboid_choice));
  h.leave_subsection();
  h.enter_subsection("Source");
  h.set("Width", prm::number(p.source_width));
  h.set("Energy normalisation", to_string(p.normalisation));
  h.set("Surface density", prm::number(p.surface_density));
  h.leave_subsection();
  h.enter_subsection("Signal");
  h.set("Fall-off fraction", prm::number(p.fall_off_fraction));
  h.leave_subsection();
}

}  // namespace rubblequake::diffusion
