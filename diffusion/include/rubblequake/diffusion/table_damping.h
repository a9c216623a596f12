#pragma once
// A transfer table carried to another damping rate lambda = 2 pi f / Q, so that one
// finite-element solve serves every seismic frequency (and Q) at the same diffusivity, source
// width and mesh.  The solver integrates the undamped field phi and records eps = e^{-lambda t}
// phi and d eps/dt = e^{-lambda t} (d phi/dt - lambda phi) (fem_diffusion.h, docs/fem-diffusion.md
// section 2), and phi does not depend on lambda.  So, with d = lambda' - lambda,
//   eps'(t) = eps(t) e^{-d t},   d eps'/dt = e^{-d t} d eps/dt - d eps'(t),
// exactly (to round-off), sample by sample: the table a new solve at lambda' would give.
#include "rubblequake/diffusion/transfer_table.h"

namespace rubblequake::diffusion {

/// The table with damping_rate = `damping_rate` (1/s, >= 0 and finite; InputError("damping rate",
/// ...) otherwise); sites, triangles, times and every other field unchanged.
TransferTable with_damping_rate(const TransferTable& table, double damping_rate);

}  // namespace rubblequake::diffusion
