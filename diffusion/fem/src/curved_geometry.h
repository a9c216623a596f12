#pragma once
// Quadratic geometry for a tetrahedral mesh of an ellipsoid (FemOptions::curved_axes;
// private to diffusion_fem).  docs/fem-diffusion.md, section 4.
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/vector.h>

#include <memory>

#include "rubblequake/core/vec3.h"

namespace rubblequake::diffusion::fem::detail {

/// The positions of the P2 nodes of every cell as a vector field (FESystem(FE_SimplexP(2), 3)),
/// with the edge-midpoint nodes of boundary faces moved onto the ellipsoid with these full axis
/// lengths A, B, C (m, as FemOptions::curved_axes).
/// The mapping it makes refers to dofs and positions: keep the CurvedGeometry alive (declare it
/// before the mapping).
struct CurvedGeometry {
  std::unique_ptr<dealii::FESystem<3>> fe;
  dealii::DoFHandler<3> dofs;
  dealii::Vector<double> positions;

  /// Builds the positions on `triangulation`.  InputError("curved-axes", ...) if a boundary
  /// vertex is off the ellipsoid by more than 1e-3 in x^2/a^2 + y^2/b^2 + z^2/c^2 = 1
  /// (a = A/2, b = B/2, c = C/2).
  void build(const dealii::Triangulation<3>& triangulation, const Vec3& axes);
  /// MappingFEField over the positions.
  std::unique_ptr<dealii::Mapping<3>> mapping() const;
};

}  // namespace rubblequake::diffusion::fem::detail
