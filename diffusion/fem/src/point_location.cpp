#include "point_location.h"

#include <deal.II/base/quadrature.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_tools.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "rubblequake/core/errors.h"

namespace rubblequake::diffusion::fem::detail {

using namespace dealii;

PointWeights locate_point(const Triangulation<3>& triangulation, const Mapping<3>& mapping,
                          const DoFHandler<3>& dof_handler, const Point<3>& centroid, const Vec3& point,
                          const std::string& parameter) {
  const Point<3> p(point[0], point[1], point[2]);
  const double h_max = GridTools::maximal_cell_diameter(triangulation);
  std::pair<DoFHandler<3>::active_cell_iterator, Point<3>> found;
  bool ok = false;
  Point<3> q = p;
  for (int attempt = 0; attempt < 40 && !ok; ++attempt) {
    // Moves 0, then 1e-9 h_max growing by x2 up to ~ h_max towards the centroid.
    const double step = attempt == 0 ? 0.0 : 1e-9 * h_max * std::pow(2.0, attempt - 1);
    if (step > 2.0 * h_max) break;
    const Tensor<1, 3> dir = centroid - p;
    q = p + (dir.norm() > 0 ? step / dir.norm() : 0.0) * dir;
    try {
      found = GridTools::find_active_cell_around_point(mapping, dof_handler, q);
      ok = found.first.state() == IteratorState::valid;
    } catch (...) {
      ok = false;
    }
  }
  if (!ok || p.distance(q) > h_max)
    throw InputError(parameter,
                     "point (" + format_number(point[0]) + ", " + format_number(point[1]) + ", " +
                         format_number(point[2]) + ") m is not in the mesh",
                     "a point inside the body or on its surface");
  // deal.II 9.4 accepts a cell when the unit point lies in the unit cube, also for tetrahedra:
  // a point of a curved (or any) tetrahedral mesh can come back in a neighbour cell, its unit
  // point outside the reference tetrahedron (x + y + z > 1) where the cell's map, extrapolated,
  // also reaches it, and the value there is an extrapolation.  Check with the reference cell
  // and, if it fails, take the cell that does contain the point among those near it.
  if (!found.first->reference_cell().contains_point(found.second, 1e-10)) {
    double best = std::numeric_limits<double>::infinity();
    auto best_cell = found;
    for (const auto& cell : dof_handler.active_cell_iterators()) {
      const auto box = cell->bounding_box();
      const double margin = 0.25 * cell->diameter();  // a curved face bulges past its vertices' box
      bool near = true;
      for (int d = 0; d < 3; ++d)
        near = near && q[d] >= box.lower_bound(d) - margin && q[d] <= box.upper_bound(d) + margin;
      if (!near) continue;
      Point<3> u;
      try {
        u = mapping.transform_real_to_unit_cell(cell, q);
      } catch (...) {
        continue;
      }
      if (mapping.transform_unit_to_real_cell(cell, u).distance(q) > 1e-9 * cell->diameter()) continue;
      // How far u lies outside the reference cell (0 inside), in unit coordinates.
      double outside = 0.0;
      if (cell->reference_cell().is_simplex()) {
        outside = std::max(0.0, u[0] + u[1] + u[2] - 1.0);
        for (int d = 0; d < 3; ++d) outside = std::max(outside, -u[d]);
      } else {
        for (int d = 0; d < 3; ++d) outside = std::max({outside, -u[d], u[d] - 1.0});
      }
      if (outside < best) {
        best = outside;
        best_cell = {cell, u};
      }
      if (outside == 0.0) break;
    }
    found = best_cell;
  }
  PointWeights w;
  w.offset = p.distance(q);
  w.owner = found.first->subdomain_id();
  const FiniteElement<3>& fe = dof_handler.get_fe();
  const Quadrature<3> at_point(std::vector<Point<3>>{found.second});
  FEValues<3> fe_values(mapping, fe, at_point, update_values);
  fe_values.reinit(found.first);
  w.dofs.resize(fe.n_dofs_per_cell());
  found.first->get_dof_indices(w.dofs);
  for (unsigned int i = 0; i < fe.n_dofs_per_cell(); ++i) w.weights.push_back(fe_values.shape_value(i, 0));
  return w;
}

}  // namespace rubblequake::diffusion::fem::detail
