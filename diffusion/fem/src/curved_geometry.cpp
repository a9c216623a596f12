// Quadratic geometry: the positions of the P2 nodes of every cell, first on the straight-sided
// tetrahedra, then, for the nodes on boundary faces that are not vertices, moved radially (in
// the scaled coordinates x/a, y/b, z/c) onto the ellipsoid x^2/a^2 + y^2/b^2 + z^2/c^2 = 1.  The
// second pass runs after the first over all cells, so a node shared by cells gets the same
// (projected) position in all of them and the geometry stays conforming.  Gmsh's boundary
// vertices are on the surface already (checked to 1e-3).  A quadratic surface interpolant is
// O(h^3) off the surface instead of the facets' O(h^2): on the ellipsoid (1, 0.6, 0.45) at
// h = 0.2 the volume deficit falls from 3.6e-2 to 1.5e-4.
#include "curved_geometry.h"

#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/fe/mapping_fe_field.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "rubblequake/core/errors.h"

namespace rubblequake::diffusion::fem::detail {

using namespace dealii;

namespace {
// Largest |r - 1| of a boundary vertex, r^2 = x^2/a^2 + y^2/b^2 + z^2/c^2.
constexpr double kCurvedSurfaceTolerance = 1e-3;

double scaled_radius(const Point<3>& x, const Vec3& semi_axes) {
  return std::sqrt(std::pow(x[0] / semi_axes[0], 2) + std::pow(x[1] / semi_axes[1], 2) +
                   std::pow(x[2] / semi_axes[2], 2));
}
}  // namespace

void CurvedGeometry::build(const Triangulation<3>& triangulation, const Vec3& axes) {
  // The one place where the full lengths of FemOptions::curved_axes become semi-axes (halving
  // is exact in floating point).
  const Vec3 semi_axes{0.5 * axes[0], 0.5 * axes[1], 0.5 * axes[2]};
  fe = std::make_unique<FESystem<3>>(FE_SimplexP<3>(2), 3);
  dofs.reinit(triangulation);
  dofs.distribute_dofs(*fe);
  positions.reinit(dofs.n_dofs());
  const MappingFE<3> affine(FE_SimplexP<3>(1));
  const std::vector<Point<3>>& unit = fe->get_unit_support_points();
  const unsigned int n = fe->n_dofs_per_cell();
  std::vector<types::global_dof_index> indices(n);
  for (const auto& cell : dofs.active_cell_iterators()) {
    cell->get_dof_indices(indices);
    for (unsigned int i = 0; i < n; ++i)
      positions[indices[i]] = affine.transform_unit_to_real_cell(cell, unit[i])[fe->system_to_component_index(i).first];
  }
  // The mesh must be of this ellipsoid: axes off by 0.1 % or more, or a mesh of another
  // body, are rejected rather than bent onto the wrong surface.
  double worst = 0.0;
  for (const auto& cell : dofs.active_cell_iterators())
    for (const unsigned int f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary()) continue;
      for (const unsigned int v : cell->face(f)->vertex_indices())
        worst = std::max(worst, std::abs(scaled_radius(cell->face(f)->vertex(v), semi_axes) - 1.0));
    }
  if (!(worst <= kCurvedSurfaceTolerance))
    throw InputError("curved-axes",
                     "the mesh boundary is not on the ellipsoid with these axes (a boundary vertex is off by " +
                         format_number(worst) + " in x^2/a^2 + y^2/b^2 + z^2/c^2 = 1, a = A/2, ...)",
                     "the full axis lengths of the meshed ellipsoid, centred at the origin (to 1e-3)");
  for (const auto& cell : dofs.active_cell_iterators()) {
    cell->get_dof_indices(indices);
    for (const unsigned int f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary()) continue;
      // The cell vertex opposite face f: a point is on the face iff its barycentric coordinate
      // for that vertex is 0 (reference vertices 0, e_x, e_y, e_z).
      unsigned int opposite = 0;
      for (const unsigned int v : cell->vertex_indices()) {
        bool on_face = false;
        for (const unsigned int w : cell->face(f)->vertex_indices())
          on_face = on_face || cell->face(f)->vertex_index(w) == cell->vertex_index(v);
        if (!on_face) opposite = v;
      }
      for (unsigned int i = 0; i < n; ++i) {
        const Point<3>& u = unit[i];
        const double bary[4] = {1.0 - u[0] - u[1] - u[2], u[0], u[1], u[2]};
        if (std::abs(bary[opposite]) > 1e-12) continue;
        int ones = 0;
        for (double b : bary) ones += std::abs(b - 1.0) < 1e-12;
        if (ones == 1) continue;  // a vertex: keep Gmsh's position
        const Point<3> x = affine.transform_unit_to_real_cell(cell, u);
        positions[indices[i]] = x[fe->system_to_component_index(i).first] / scaled_radius(x, semi_axes);
      }
    }
  }
}

std::unique_ptr<Mapping<3>> CurvedGeometry::mapping() const {
  return std::make_unique<MappingFEField<3, 3, Vector<double>>>(dofs, positions);
}

}  // namespace rubblequake::diffusion::fem::detail
