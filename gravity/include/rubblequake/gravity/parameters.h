#pragma once
// The "Gravity" subsection of a .prm parameter file (deal.II ParameterHandler syntax, as in
// ASPECT): this stage declares and parses its own entries.  This header does not include deal.II;
// the implementation is in the separate target rq_gravity_prm, so rubblequake::gravity stays
// deal.II-free.
//
//   subsection Gravity
//     set Model          = constant   # constant | local
//     set Include spin   = true       # Model = local: |g + g_centrifugal| (true) or |g|
//   end
//
// The constant value is not an entry here: Model = constant means Body/Surface gravity (the one
// constant g of the file; the paper's 8.5e-5 m/s^2, sec:slope), which the reader of the whole
// file (pipeline/src/run_parameters.cpp) copies into GravityChoice::constant_value.
// Model = local takes the body (axes FULL lengths, bulk density, spin period) from the Body
// subsection of the same file, via GravityChoice::at(body, point).
#include "rubblequake/gravity/gravity.h"

namespace dealii {
class ParameterHandler;
}

namespace rubblequake::gravity {

struct GravityParameters {
  GravityChoice choice;
};

/// Declares subsection "Gravity" with the defaults of GravityChoice.
void declare_parameters(dealii::ParameterHandler& prm);
/// Reads subsection "Gravity" (constant_value stays GravityChoice's default: the caller sets it
/// from Body/Surface gravity).
GravityParameters parse_parameters(dealii::ParameterHandler& prm);
/// Sets subsection "Gravity" (declared) from p.choice's model and spin.
void store_parameters(dealii::ParameterHandler& prm, const GravityParameters& p);

}  // namespace rubblequake::gravity
