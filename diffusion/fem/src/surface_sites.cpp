#include "surface_sites.h"

#include <deal.II/grid/reference_cell.h>

#include <map>

#include "rubblequake/core/errors.h"

namespace rubblequake::diffusion::fem::detail {

using namespace dealii;

namespace {

// The unit-cell point of the average of the cell's vertices with global indices `globals`
// (the midpoint of an edge, or the centre of a quadrilateral face, in reference coordinates).
Point<3> unit_point_of(const DoFHandler<3>::active_cell_iterator& cell, const std::vector<unsigned int>& globals) {
  Point<3> u;
  for (const unsigned int g : globals) {
    bool found = false;
    for (const unsigned int v : cell->vertex_indices())
      if (cell->vertex_index(v) == g) {
        u += cell->reference_cell().template vertex<3>(v);
        found = true;
        break;
      }
    if (!found) throw RunError("surface sites: a face vertex is not a vertex of its cell");
  }
  return u / static_cast<double>(globals.size());
}

}  // namespace

FemSurface extract_surface(const DoFHandler<3>& dof_handler, const Mapping<3>& mapping,
                           std::vector<types::global_dof_index>& site_dofs) {
  FemSurface surface;
  site_dofs.clear();
  const auto& fe = dof_handler.get_fe();
  // P2 / Q2: one DoF on every line (its midpoint) and, for Q2, one in every quadrilateral.
  const bool quadratic = fe.degree == 2 && fe.n_dofs_per_line() == 1;
  std::map<types::global_dof_index, std::size_t> site_of_dof;
  // The boundary vertices first (in the order the cells meet them), so that a quadratic table's
  // vertex sites are those of the linear table on the same mesh.
  std::vector<std::vector<std::size_t>> face_corners;
  for (const auto& cell : dof_handler.active_cell_iterators())
    for (const unsigned int f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary()) continue;
      const auto face = cell->face(f);
      std::vector<std::size_t> corner;
      for (const unsigned int v : face->vertex_indices()) {
        const types::global_dof_index dof = face->vertex_dof_index(v, 0);
        auto it = site_of_dof.find(dof);
        if (it == site_of_dof.end()) {
          it = site_of_dof.emplace(dof, site_dofs.size()).first;
          site_dofs.push_back(dof);
          const Point<3> x = face->vertex(v);
          surface.sites.push_back({x[0], x[1], x[2]});
        }
        corner.push_back(it->second);
      }
      if (corner.size() == 3) {
        surface.triangles.push_back({corner[0], corner[1], corner[2]});
      } else if (corner.size() == 4) {  // deal.II quadrilateral vertex order 0 1 / 2 3
        surface.triangles.push_back({corner[0], corner[1], corner[3]});
        surface.triangles.push_back({corner[0], corner[3], corner[2]});
      }
    }
  if (!quadratic) return surface;

  // Then the midpoint nodes: the DoF of each boundary edge's midpoint (and, for a
  // quadrilateral, of its centre, the midpoint of the diagonal that splits it), found by the
  // element's unit support points and placed where the mapping puts them.
  const std::vector<Point<3>>& support = fe.get_unit_support_points();
  if (support.size() != fe.n_dofs_per_cell()) throw RunError("surface sites: the element has no unit support points");
  std::vector<types::global_dof_index> cell_dofs(fe.n_dofs_per_cell());
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    bool boundary = false;
    for (const unsigned int f : cell->face_indices()) boundary = boundary || cell->face(f)->at_boundary();
    if (!boundary) continue;
    cell->get_dof_indices(cell_dofs);
    for (const unsigned int f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary()) continue;
      const auto face = cell->face(f);
      // The site of the node at the average of the unit points of face vertices `local`.
      auto node = [&](const std::vector<unsigned int>& local) -> std::size_t {
        std::vector<unsigned int> globals;
        for (const unsigned int v : local) globals.push_back(face->vertex_index(v));
        const Point<3> u = unit_point_of(cell, globals);
        for (unsigned int i = 0; i < support.size(); ++i)
          if (support[i].distance(u) < 1e-10) {
            const types::global_dof_index dof = cell_dofs[i];
            auto it = site_of_dof.find(dof);
            if (it == site_of_dof.end()) {
              it = site_of_dof.emplace(dof, site_dofs.size()).first;
              site_dofs.push_back(dof);
              const Point<3> x = mapping.transform_unit_to_real_cell(cell, u);
              surface.sites.push_back({x[0], x[1], x[2]});
            }
            return it->second;
          }
        throw RunError("surface sites: no degree of freedom at the midpoint of a boundary edge");
      };
      if (face->n_vertices() == 3) {
        surface.edge_sites.push_back({node({0, 1}), node({1, 2}), node({2, 0})});
      } else {  // the split of the vertex loop above: (0, 1, 3) and (0, 3, 2); 0-3 is the diagonal
        surface.edge_sites.push_back({node({0, 1}), node({1, 3}), node({0, 1, 2, 3})});
        surface.edge_sites.push_back({node({0, 1, 2, 3}), node({3, 2}), node({2, 0})});
      }
    }
  }
  return surface;
}

}  // namespace rubblequake::diffusion::fem::detail
