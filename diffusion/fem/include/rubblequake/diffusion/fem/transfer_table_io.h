#pragma once
// Saving and loading a TransferTable (HDF5), so that one finite-element solve per patch serves
// any number of later history runs.  Layout: /sites (n x 3, m), /triangles (m x 3, site indices),
// /times (s), /values and /rates (n x samples), attributes patch_x/y/z, source_width,
// diffusivity, damping_rate, n_dofs.  The file is written to a temporary name and renamed.
#include <string>

#include "rubblequake/diffusion/fem/fem_diffusion.h"

namespace rubblequake::diffusion::fem {

void save_transfer_table(const TransferTable& table, const std::string& path);
/// InputError("transfer table", ...) for a missing, corrupt or inconsistent file.
TransferTable load_transfer_table(const std::string& path);

}  // namespace rubblequake::diffusion::fem
