#include "rubblequake/gravity/parameters.h"

#include <deal.II/base/parameter_handler.h>

#include "rubblequake/core/prm_visit.h"

namespace rubblequake::gravity {
namespace {
namespace P = dealii::Patterns;

std::string model_name(GravityModel m) { return m == GravityModel::Local ? "local" : "constant"; }
GravityModel parse_model(const std::string& name) { return name == "local" ? GravityModel::Local : GravityModel::Constant; }

// Every entry of subsection "Gravity", once (rubblequake/core/prm_visit.h): declaring, reading
// and storing it all walk this list.
template <class D, class F>
void visit(D& d, F& f) {
  f.enter("Gravity");
  f("Model", prm::choice(d.choice.model, model_name, parse_model), P::Selection("constant|local"),
    "Gravity g at the patch for Gamma = a/g, A and D_min (rubblequake history) and for the receiver's "
    "Gamma (rubblequake run): constant (Body/Surface gravity everywhere, as the paper) or local "
    "(|g_eff| of the homogeneous ellipsoid of subsection Body at the surface point, closed form; "
    "docs/gravity.md).");
  f("Include spin", d.choice.include_spin, P::Bool(),
    "Model = local: include the centrifugal acceleration of the spin about z (|g + g_c|), or not (|g|).");
  f.leave();
}
}  // namespace

void declare_parameters(dealii::ParameterHandler& prm) {
  const GravityParameters d;
  prm::Declare f(prm);
  visit(d, f);
}

GravityParameters parse_parameters(dealii::ParameterHandler& prm) {
  GravityParameters out;
  prm::Read f(prm);
  visit(out, f);
  return out;
}

void store_parameters(dealii::ParameterHandler& prm, const GravityParameters& p) {
  prm::Store f(prm);
  visit(p, f);
}

}  // namespace rubblequake::gravity
