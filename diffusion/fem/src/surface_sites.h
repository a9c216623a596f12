#pragma once
// The surface sites of the transfer table and of FemDiffusion::surface() (private to
// diffusion_fem).
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/mapping.h>

#include <vector>

#include "rubblequake/diffusion/fem/fem_diffusion.h"

namespace rubblequake::diffusion::fem::detail {

/// The mesh vertices on the boundary (their values are DoF values of the Lagrange elements:
/// site_dofs[i] is site i's DoF) and the boundary faces as triangles (quadrilaterals split in
/// two); for degree-2 elements also the midpoint nodes of the boundary edges (and the centre
/// nodes of quadrilateral faces, the midpoints of their splitting diagonals), after every
/// vertex, at the positions `mapping` gives them, named per triangle in edge_sites.  Every rank
/// of a shared triangulation holds every cell and walks them in the same order, so all ranks
/// build the same list.
FemSurface extract_surface(const dealii::DoFHandler<3>& dof_handler, const dealii::Mapping<3>& mapping,
                           std::vector<dealii::types::global_dof_index>& site_dofs);

}  // namespace rubblequake::diffusion::fem::detail
