#include "rubblequake/meshes/meshes.h"

#include <gmsh.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <unistd.h>
#include <unordered_map>
#include <vector>

#include "gmsh_session.h"
#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/core/physical_ranges.h"

namespace rubblequake::meshes {

Shape parse_shape(const std::string& name) {
  if (name == "cuboid") return Shape::Cuboid;
  if (name == "ellipsoid") return Shape::Ellipsoid;
  if (name == "sphere") return Shape::Sphere;
  throw InputError("shape", "unknown shape '" + name + "'", "cuboid, ellipsoid or sphere");
}

std::string to_string(Shape shape) {
  switch (shape) {
    case Shape::Cuboid: return "cuboid";
    case Shape::Ellipsoid: return "ellipsoid";
    case Shape::Sphere: return "sphere";
  }
  return "?";
}

namespace {
// The one place where the full lengths of MeshSpec::axes become what Gmsh is given: the
// semi-axes a = A/2, b = B/2, c = C/2 of an ellipsoid, the radius D/2 of a sphere (halving is
// exact in floating point).
Vec3 semi_axes(const MeshSpec& spec) {
  if (spec.shape == Shape::Sphere) return {0.5 * spec.axes[0], 0.5 * spec.axes[0], 0.5 * spec.axes[0]};
  return {0.5 * spec.axes[0], 0.5 * spec.axes[1], 0.5 * spec.axes[2]};
}
}  // namespace

double MeshSpec::exact_volume() const {
  const double four_thirds_pi = 4.0 / 3.0 * constants::pi;
  const Vec3 s = semi_axes(*this);
  switch (shape) {
    case Shape::Cuboid: return axes[0] * axes[1] * axes[2];
    case Shape::Ellipsoid: return four_thirds_pi * s[0] * s[1] * s[2];  // = pi/6 A B C
    case Shape::Sphere: return four_thirds_pi * s[0] * s[0] * s[0];     // = pi/6 D^3
  }
  return 0.0;
}

namespace {
double smallest_extent(const MeshSpec& spec) {
  if (spec.shape == Shape::Sphere) return spec.axes[0];
  return std::min({spec.axes[0], spec.axes[1], spec.axes[2]});
}
}  // namespace

void MeshSpec::validate() const {
  // Named as the `mesh` options: --dims L,W,H, --axes A,B,C (full lengths), --radius R = D/2.
  if (shape == Shape::Sphere)
    physical::require("radius", semi_axes(*this)[0], physical::domain_length);
  else
    for (int i = 0; i < 3; ++i) physical::require(shape == Shape::Cuboid ? "dims" : "axes", axes[i], physical::domain_length);
  require_positive("size", size, "m");
  // A mesh with fewer than ~2 elements across its thinnest direction cannot represent the
  // body; a size below 1e-4 of the thinnest extent would need > 1e12 elements.
  const double d = smallest_extent(*this);
  if (size > d)
    throw InputError("size", "got " + format_number(size) + " m, larger than the body's thinnest extent " +
                                 format_number(d) + " m",
                     "0 < size <= " + format_number(d) + " m");
  if (size < 1e-4 * d)
    throw InputError("size", "got " + format_number(size) + " m: the mesh would have > 1e12 elements",
                     ">= " + format_number(1e-4 * d) + " m");
  if (refinement) {
    const LocalRefinement& r = *refinement;
    require_positive("refine-size", r.size, "m");
    if (r.size > size)
      throw InputError("refine-size", "got " + format_number(r.size) + " m, larger than size " + format_number(size) + " m",
                       "0 < refine-size <= size");
    if (r.size < 1e-4 * d)
      throw InputError("refine-size", "got " + format_number(r.size) + " m, too small for this body",
                       ">= " + format_number(1e-4 * d) + " m");
    require_non_negative("refine-radius", r.radius, "m");
    require_non_negative("refine-grading", r.grading_length, "m");
    for (double c : r.centre)
      if (!std::isfinite(c)) throw InputError("refine-near", "coordinates must be finite", "x,y,z in m");
  }
}

namespace {

// Tetrahedra per h^3 that Gmsh's Delaunay mesher makes, and the peak memory of Gmsh and of the
// P2 FEM solve (transfer table), measured on the default 535 x 294 x 209 m ellipsoid
// (docs/meshes.md, "Size limits"): 4.79, 4.58 and 4.48 tetrahedra per h^3 at h = 20, 10, 5 m;
// peak RSS 198, 220 and 517 MB (about 200 MB of libraries, then ~520 bytes per tetrahedron);
// the transfer-table solve on the 20 m mesh (10,296 tetrahedra, 15,900 DoFs) 220 MB, ~3 kB per
// tetrahedron above the libraries, taken as 10 kB for the direct solver's fill-in on larger
// meshes.
constexpr double kTetrahedraPerCubicSize = 4.6;
constexpr double kBaseBytes = 2.0e8;
constexpr double kMeshBytesPerTetrahedron = 600.0;
constexpr double kFemBytesPerTetrahedron = 1.0e4;

bool inside(const MeshSpec& spec, const Vec3& x) {
  const Vec3 s = semi_axes(spec);
  switch (spec.shape) {
    case Shape::Cuboid:
      return x[0] >= 0 && x[1] >= 0 && x[2] >= 0 && x[0] <= spec.axes[0] && x[1] <= spec.axes[1] && x[2] <= spec.axes[2];
    case Shape::Ellipsoid:
      return (x[0] / s[0]) * (x[0] / s[0]) + (x[1] / s[1]) * (x[1] / s[1]) + (x[2] / s[2]) * (x[2] / s[2]) <= 1.0;
    case Shape::Sphere:
      return x[0] * x[0] + x[1] * x[1] + x[2] * x[2] <= s[0] * s[0];
  }
  return false;
}

std::string gib(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g GiB", bytes / 1073741824.0);
  return buf;
}
}  // namespace

MeshCost estimate_cost(const MeshSpec& spec) {
  const double h = spec.size;
  // The integral of 1/h(x)^3 over the body: V/h^3 everywhere, plus what the refinement adds in
  // spherical shells around its centre, each weighted by the fraction of the shell inside the
  // body (256 Fibonacci directions; 400 midpoint shells out to radius + grading length).
  double integral = spec.exact_volume() / (h * h * h);
  if (spec.refinement) {
    const LocalRefinement& r = *spec.refinement;
    const double h0 = r.size;
    const double radius = r.radius > 0.0 ? r.radius : 4.0 * h0;
    const double grading = r.grading_length > 0.0 ? r.grading_length : std::max(4.0 * (h - h0), 1e-12 * h);
    const int n_dir = 256, n_shell = 400;
    std::vector<Vec3> dirs(n_dir);
    const double golden = constants::pi * (3.0 - std::sqrt(5.0));
    for (int k = 0; k < n_dir; ++k) {
      const double z = 1.0 - 2.0 * (k + 0.5) / n_dir, rho = std::sqrt(1.0 - z * z);
      dirs[k] = {rho * std::cos(golden * k), rho * std::sin(golden * k), z};
    }
    const double outer = radius + grading, ds = outer / n_shell;
    for (int i = 0; i < n_shell; ++i) {
      const double s = (i + 0.5) * ds;
      const double hs = s <= radius ? h0 : h0 + (h - h0) * (s - radius) / grading;
      int in = 0;
      for (const Vec3& u : dirs)
        if (inside(spec, {r.centre[0] + s * u[0], r.centre[1] + s * u[1], r.centre[2] + s * u[2]})) ++in;
      integral += 4.0 * constants::pi * s * s * ds * (static_cast<double>(in) / n_dir) * (1.0 / (hs * hs * hs) - 1.0 / (h * h * h));
    }
  }
  MeshCost c;
  c.tetrahedra = kTetrahedraPerCubicSize * integral;
  c.mesh_bytes = kBaseBytes + kMeshBytesPerTetrahedron * c.tetrahedra;
  c.fem_bytes = kBaseBytes + kFemBytesPerTetrahedron * c.tetrahedra;
  return c;
}

double physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : INFINITY;
}

void require_fits_in_memory(const MeshSpec& spec, const std::string& parameter, bool fem_solve) {
  const MeshCost c = estimate_cost(spec);
  const double need = fem_solve ? std::max(c.mesh_bytes, c.fem_bytes) : c.mesh_bytes;
  const double have = physical_memory_bytes();
  if (need > have)
    throw InputError(parameter,
                     "size " + format_number(spec.size) + " m" +
                         (spec.refinement ? " (" + format_number(spec.refinement->size) + " m near the refinement centre)" : "") +
                         " gives about " + format_number(c.tetrahedra) + " tetrahedra, which need about " + gib(need) +
                         (fem_solve ? " to mesh and solve" : " to mesh") + "; this machine has " + gib(have),
                     "a mesh that fits in memory: a larger size (the element count grows as 1/size^3)");
}

namespace {

// Reads the current Gmsh model's mesh into a MeshInfo: counts elements by dimension and type,
// sums the volumes of the linear tetrahedra (det J / 6) and finds the smallest one.
MeshInfo collect_info(const std::string& path) {
  MeshInfo info;
  info.path = path;
  std::vector<std::size_t> node_tags;
  std::vector<double> coords, parametric;
  gmsh::model::mesh::getNodes(node_tags, coords, parametric, -1, -1, false, false);
  info.n_nodes = node_tags.size();
  std::unordered_map<std::size_t, std::size_t> index;
  index.reserve(node_tags.size());
  for (std::size_t i = 0; i < node_tags.size(); ++i) index[node_tags[i]] = i;
  if (!node_tags.empty()) {
    info.bbox_min = {coords[0], coords[1], coords[2]};
    info.bbox_max = info.bbox_min;
    for (std::size_t i = 0; i < node_tags.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        info.bbox_min[k] = std::min(info.bbox_min[k], coords[3 * i + k]);
        info.bbox_max[k] = std::max(info.bbox_max[k], coords[3 * i + k]);
      }
  }
  for (int dim = 3; dim >= 0 && info.dimension == 0; --dim) {
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> element_tags, element_nodes;
    gmsh::model::mesh::getElements(types, element_tags, element_nodes, dim, -1);
    std::size_t count = 0;
    for (const auto& tags : element_tags) count += tags.size();
    if (count > 0) info.dimension = dim;
    if (dim != 3) continue;
    info.min_tet_volume = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < types.size(); ++k) {
      const std::size_t n = element_tags[k].size();
      if (types[k] == 4) {  // 4-node tetrahedron
        info.n_tetrahedra += n;
        const auto& nodes = element_nodes[k];
        for (std::size_t e = 0; e < n; ++e) {
          double p[4][3];
          for (int v = 0; v < 4; ++v) {
            const auto it = index.find(nodes[4 * e + v]);
            if (it == index.end()) throw RunError("mesh element refers to an unknown node");
            for (int c = 0; c < 3; ++c) p[v][c] = coords[3 * it->second + c];
          }
          double a[3], b[3], c[3];
          for (int i = 0; i < 3; ++i) {
            a[i] = p[1][i] - p[0][i];
            b[i] = p[2][i] - p[0][i];
            c[i] = p[3][i] - p[0][i];
          }
          const double det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                             a[2] * (b[0] * c[1] - b[1] * c[0]);
          info.volume += std::abs(det) / 6.0;
          info.min_tet_volume = std::min(info.min_tet_volume, det / 6.0);
        }
      } else if (types[k] == 5) {
        info.n_hexahedra += n;
      } else {
        info.n_other_volume += n;
      }
    }
    if (info.n_tetrahedra == 0) info.min_tet_volume = 0.0;
  }
  return info;
}

}  // namespace

namespace {
// The element size comes from one background field only: h everywhere, or a Threshold on the
// distance to the refinement centre (h0 inside r, linear growth to h over g).
void set_size_field(double h, const std::optional<LocalRefinement>& refinement) {
  gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
  gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
  gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
  gmsh::option::setNumber("Mesh.MeshSizeMax", h);
  gmsh::option::setNumber("Mesh.MeshSizeMin", refinement ? refinement->size : h);
  int field = 0;
  if (refinement) {
    const LocalRefinement& r = *refinement;
    const double radius = r.radius > 0.0 ? r.radius : 4.0 * r.size;
    const double grading = r.grading_length > 0.0 ? r.grading_length : std::max(4.0 * (h - r.size), 1e-12 * h);
    std::ostringstream f;
    f.precision(17);
    f << "Sqrt((x-(" << r.centre[0] << "))^2+(y-(" << r.centre[1] << "))^2+(z-(" << r.centre[2] << "))^2)";
    const int distance = gmsh::model::mesh::field::add("MathEval");
    gmsh::model::mesh::field::setString(distance, "F", f.str());
    field = gmsh::model::mesh::field::add("Threshold");
    gmsh::model::mesh::field::setNumber(field, "InField", distance);
    gmsh::model::mesh::field::setNumber(field, "SizeMin", r.size);
    gmsh::model::mesh::field::setNumber(field, "SizeMax", h);
    gmsh::model::mesh::field::setNumber(field, "DistMin", radius);
    gmsh::model::mesh::field::setNumber(field, "DistMax", radius + grading);
  } else {
    std::ostringstream f;
    f.precision(17);
    f << h;
    field = gmsh::model::mesh::field::add("MathEval");
    gmsh::model::mesh::field::setString(field, "F", f.str());
  }
  gmsh::model::mesh::field::setAsBackgroundMesh(field);
}
}  // namespace

MeshSpec ellipsoid_refined_near(const Vec3& axes, double h, const Vec3& near, double h0, double radius,
                                double grading_length) {
  MeshSpec spec;
  spec.shape = Shape::Ellipsoid;
  spec.axes = axes;
  spec.size = h;
  LocalRefinement r;
  r.centre = near;
  r.size = h0;
  r.radius = radius;
  r.grading_length = grading_length;
  spec.refinement = r;
  return spec;
}

MeshInfo generate_mesh(const MeshSpec& spec, const std::string& out_path) {
  spec.validate();
  require_fits_in_memory(spec, "size", false);
  if (out_path.empty()) throw InputError("out", "no output file given", "a path ending in .msh");
  if (out_path.size() < 4 || out_path.substr(out_path.size() - 4) != ".msh")
    throw InputError("out", "'" + out_path + "' does not end in .msh", "a path ending in .msh");
  {
    std::ofstream probe(out_path + ".partial.msh");
    if (!probe) throw InputError("out", "cannot write '" + out_path + "'", "a writable path");
  }

  detail::GmshLock lock;
  const double h = spec.size;
  MeshInfo info;
  try {
    gmsh::model::add("rubblequake");
    [[maybe_unused]] int volume = 0;
    switch (spec.shape) {
      case Shape::Cuboid:
        volume = gmsh::model::occ::addBox(0.0, 0.0, 0.0, spec.axes[0], spec.axes[1], spec.axes[2]);
        break;
      case Shape::Ellipsoid: {
        // A unit sphere stretched by the semi-axes (a, b, c) = (A, B, C)/2 is the ellipsoid
        // x^2/a^2 + y^2/b^2 + z^2/c^2 = 1.
        const Vec3 s = semi_axes(spec);
        volume = gmsh::model::occ::addSphere(0.0, 0.0, 0.0, 1.0);
        gmsh::model::occ::dilate({{3, volume}}, 0.0, 0.0, 0.0, s[0], s[1], s[2]);
        break;
      }
      case Shape::Sphere:
        volume = gmsh::model::occ::addSphere(0.0, 0.0, 0.0, semi_axes(spec)[0]);
        break;
    }
    gmsh::model::occ::synchronize();

    set_size_field(h, spec.refinement);
    gmsh::model::mesh::generate(3);
    info = collect_info(out_path);
    if (info.dimension != 3 || info.n_tetrahedra == 0)
      throw RunError("gmsh produced no tetrahedra for the " + to_string(spec.shape));
    // MSH 4.1 ASCII: read by deal.II's GridIn::read_msh and by Gmsh itself.  Without physical
    // groups Gmsh writes every element; deal.II uses the surface triangles for boundary ids.
    gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
    gmsh::option::setNumber("Mesh.Binary", 0);
    gmsh::write(out_path + ".partial.msh");
  } catch (const std::string& e) {
    std::remove((out_path + ".partial.msh").c_str());
    throw RunError("gmsh failed to mesh the " + to_string(spec.shape) + ": " + e);
  } catch (const RunError&) {
    std::remove((out_path + ".partial.msh").c_str());
    throw;
  }
  if (std::rename((out_path + ".partial.msh").c_str(), out_path.c_str()) != 0)
    throw InputError("out", "cannot rename the finished mesh to '" + out_path + "'", "a writable path");
  return info;
}

MeshInfo read_mesh_info(const std::string& path, const std::string& parameter) {
  {
    std::ifstream in(path);
    if (!in) throw InputError(parameter, "cannot open '" + path + "' (missing or unreadable)", "a readable Gmsh .msh file");
    std::string first;
    std::getline(in, first);
    if (first.rfind("$MeshFormat", 0) != 0)
      throw InputError(parameter, "'" + path + "' is not a Gmsh mesh (no $MeshFormat header)", "a Gmsh .msh file");
  }
  detail::GmshLock lock;
  MeshInfo info;
  try {
    gmsh::open(path);
    info = collect_info(path);
  } catch (const std::string& e) {
    throw InputError(parameter, "cannot read '" + path + "': " + e, "a valid Gmsh .msh file");
  } catch (const RunError& e) {
    throw InputError(parameter, "cannot read '" + path + "': " + e.what(), "a valid Gmsh .msh file");
  }
  if (info.dimension != 3)
    throw InputError(parameter,
                     "'" + path + "' holds no 3-D elements (highest dimension " + std::to_string(info.dimension) + ")",
                     "a volume mesh of tetrahedra or hexahedra");
  if (info.n_tetrahedra > 0 && !(info.min_tet_volume > 0.0))
    throw InputError(parameter, "'" + path + "' has a degenerate or inverted tetrahedron (volume " +
                                    format_number(info.min_tet_volume) + " m^3)",
                     "positively oriented tetrahedra");
  return info;
}

}  // namespace rubblequake::meshes

namespace rubblequake::meshes {

MeshInfo generate_surface_mesh(const gravity::TriangleSurface& surface, double size,
                               const std::optional<LocalRefinement>& refinement, const std::string& out_path,
                               double feature_angle_deg) {
  // The same limits on h and h0 as for the built-in shapes, relative to the thinnest extent of
  // the surface's bounding box.
  if (surface.vertices.empty()) throw InputError("surface", "is empty", "a closed triangulated surface");
  Vec3 lo = surface.vertices[0], hi = lo;
  for (const Vec3& v : surface.vertices)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], v[k]);
      hi[k] = std::max(hi[k], v[k]);
    }
  MeshSpec spec;
  spec.shape = Shape::Cuboid;
  spec.axes = {hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
  spec.size = size;
  spec.refinement = refinement;
  spec.validate();
  if (!(feature_angle_deg > 0.0 && feature_angle_deg <= 180.0))
    throw InputError("feature-angle", "got " + format_number(feature_angle_deg), "0 < angle <= 180 degrees");
  if (out_path.size() < 4 || out_path.substr(out_path.size() - 4) != ".msh")
    throw InputError("out", "'" + out_path + "' does not end in .msh", "a path ending in .msh");
  {
    std::ofstream probe(out_path + ".partial.msh");
    if (!probe) throw InputError("out", "cannot write '" + out_path + "'", "a writable path");
  }
  detail::GmshLock lock;
  MeshInfo info;
  try {
    gmsh::model::add("rubblequake-surface");
    // The shape model as one discrete surface, classified into patches that Gmsh can
    // parametrise (edges sharper than the feature angle become curves), then a geometry built on
    // them that is remeshed at size h and filled with tetrahedra.
    const int tag = gmsh::model::addDiscreteEntity(2);
    std::vector<std::size_t> nodes(surface.vertices.size());
    std::vector<double> coords;
    coords.reserve(3 * surface.vertices.size());
    for (std::size_t i = 0; i < surface.vertices.size(); ++i) {
      nodes[i] = i + 1;
      for (int k = 0; k < 3; ++k) coords.push_back(surface.vertices[i][k]);
    }
    gmsh::model::mesh::addNodes(2, tag, nodes, coords);
    std::vector<std::size_t> tri;
    tri.reserve(3 * surface.n_facets());
    for (const auto& t : surface.triangles)
      for (int k = 0; k < 3; ++k) tri.push_back(static_cast<std::size_t>(t[k]) + 1);
    gmsh::model::mesh::addElementsByType(tag, 2, {}, tri);
    gmsh::model::mesh::classifySurfaces(feature_angle_deg * constants::pi / 180.0, true, true, constants::pi);
    gmsh::model::mesh::createGeometry();
    std::vector<std::pair<int, int>> surfaces;
    gmsh::model::getEntities(surfaces, 2);
    std::vector<int> tags;
    for (const auto& e : surfaces) tags.push_back(e.second);
    const int loop = gmsh::model::geo::addSurfaceLoop(tags);
    gmsh::model::geo::addVolume({loop});
    gmsh::model::geo::synchronize();
    set_size_field(size, refinement);
    gmsh::model::mesh::generate(3);
    info = collect_info(out_path);
    if (info.dimension != 3 || info.n_tetrahedra == 0) throw RunError("gmsh produced no tetrahedra for the surface");
    gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
    gmsh::option::setNumber("Mesh.Binary", 0);
    // Only the volume and its boundary (not the input's discrete triangles) go to the file.
    gmsh::option::setNumber("Mesh.SaveAll", 0);
    std::vector<std::pair<int, int>> vols;
    gmsh::model::getEntities(vols, 3);
    std::vector<int> vtags;
    for (const auto& v : vols) vtags.push_back(v.second);
    gmsh::model::addPhysicalGroup(3, vtags, 1);
    gmsh::model::addPhysicalGroup(2, tags, 1);
    gmsh::write(out_path + ".partial.msh");
  } catch (const std::string& e) {
    std::remove((out_path + ".partial.msh").c_str());
    throw RunError("gmsh failed to mesh the surface: " + e);
  } catch (const RunError&) {
    std::remove((out_path + ".partial.msh").c_str());
    throw;
  }
  if (std::rename((out_path + ".partial.msh").c_str(), out_path.c_str()) != 0)
    throw InputError("out", "cannot rename the finished mesh to '" + out_path + "'", "a writable path");
  return info;
}

}  // namespace rubblequake::meshes
