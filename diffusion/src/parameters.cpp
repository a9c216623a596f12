// .prm subsections of the diffusion stage (parameters.h).
#include "rubblequake/diffusion/parameters.h"

#include <deal.II/base/parameter_handler.h>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/physical_ranges.h"
#include "rubblequake/core/prm_visit.h"

namespace rubblequake::diffusion {
namespace P = dealii::Patterns;
using dealii::ParameterHandler;

namespace {
// Every entry of subsections "Cuboid", "Source" and "Signal" (this stage's part of it), once
// (rubblequake/core/prm_visit.h): declaring, reading and storing them all walk this list.
template <class D, class F>
void visit(D& d, F& f) {
  f.enter("Cuboid");
  f("Choice", prm::choice(d.cuboid_choice, to_string, parse_cuboid_choice), P::Selection("bounding-box|equal-volume"),
    "Cuboid replacing the ellipsoid in eq. 2.4: bounding-box (L,W,H = the full axes) or "
    "equal-volume (same aspect ratios, the ellipsoid's volume).");
  f.leave();
  f.enter("Source");
  f("Width", d.source_width, prm::ranged(physical::source_width),
    "Standard deviation sigma of the Gaussian source, m (0: the delta source of eq. 2.2).");
  f("Energy normalisation", prm::choice(d.normalisation, to_string, parse_normalisation),
    P::Selection("conserving|paper-implied"),
    "How eps maps to energy: conserving (E_i spread over the cuboid's volume) or "
    "paper-implied (scaled so that D_min = 0.015 m gives Gamma = 1 at the farthest point).");
  f("Surface density", d.surface_density, prm::ranged(physical::density),
    "Local surface density rho_a of eq. 2.5, kg/m^3.");
  f.leave();
  f.enter("Signal");
  f("Fall-off fraction", d.fall_off_fraction, P::Double(0, 1),
    "Fraction of the peak that defines the fall-off time (eq. 3.16: 1e-4).");
  f.leave();
}
}  // namespace

void declare_parameters(ParameterHandler& h) {
  const DiffusionStageParameters d;
  prm::Declare f(h);
  visit(d, f);
}

DiffusionStageParameters parse_parameters(ParameterHandler& h) {
  DiffusionStageParameters p;
  prm::Read f(h);
  visit(p, f);
  require_positive("Source/Surface density", p.surface_density, "kg/m^3");
  if (!(p.fall_off_fraction > 0.0 && p.fall_off_fraction < 1.0))
    throw InputError("Signal/Fall-off fraction", "got " + format_number(p.fall_off_fraction), "(0, 1)");
  return p;
}

void store_parameters(ParameterHandler& h, const DiffusionStageParameters& p) {
  prm::Store f(h);
  visit(p, f);
}

}  // namespace rubblequake::diffusion
