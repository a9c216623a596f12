#pragma once
// rubblequake::meshes — volume meshes for the finite-element diffusion solver.
//
// Generation uses the Gmsh C++ API (OpenCASCADE kernel, linear tetrahedra); reading checks a
// user's .msh file and reports its size and volume.  Gmsh is an implementation detail: this
// header does not include gmsh.h, and the library owns Gmsh's one-per-process initialisation
// (gmsh::initialize on first use, gmsh::finalize at process exit) behind a mutex, so callers
// never touch Gmsh state.  See docs/meshes.md.
//
// Geometry conventions (SI units, metres).  Every length of a body is a FULL length, as in
// Body::axes and every --axes option (docs/meshes.md); semi-axes a = A/2 appear only inside
// meshes.cpp, where Gmsh is given them:
//   cuboid     [0, L] x [0, W] x [0, H]  (the frame of eq. 2.4 and diffusion::Cuboid)
//   ellipsoid  full axes A, B, C: x^2/a^2 + y^2/b^2 + z^2/c^2 <= 1 with a = A/2, b = B/2,
//              c = C/2, centred at the origin, axes along x, y, z
//   sphere     diameter D: |x| <= D/2, centred at the origin
#include <optional>
#include <string>

#include "rubblequake/core/vec3.h"
#include "rubblequake/gravity/surface.h"

namespace rubblequake::meshes {

enum class Shape { Cuboid, Ellipsoid, Sphere };

/// Parses "cuboid", "ellipsoid" or "sphere"; InputError("shape", ...) otherwise.
Shape parse_shape(const std::string& name);
std::string to_string(Shape shape);

/// Optional local refinement: element size h0 within `radius` of `centre`, growing linearly to
/// the global size h over a further `grading_length` (Gmsh Threshold field on the distance).
struct LocalRefinement {
  Vec3 centre{0.0, 0.0, 0.0};  ///< refine-near, m
  double size = 0.0;           ///< refine-size h0, m (0 < h0 <= h)
  double radius = 0.0;         ///< m; 0 means 4 h0
  double grading_length = 0.0; ///< m; 0 means 4 (h - h0)
};

struct MeshSpec {
  Shape shape = Shape::Ellipsoid;
  /// Full lengths (m) along x, y, z: cuboid edges L, W, H; ellipsoid full axes A, B, C (the
  /// Itokawa-like 535, 294, 209 m by default, as Body::axes); sphere its diameter D in [0] (only
  /// [0] is read).  The bounding box of the body is exactly these lengths.
  Vec3 axes{535.0, 294.0, 209.0};
  double size = 20.0;  ///< target element size h, m
  std::optional<LocalRefinement> refinement;
  /// Exact volume of the shape the mesh approximates, m^3: L W H, pi/6 A B C (= 4/3 pi a b c,
  /// = Body::ellipsoid_volume() for the same axes), pi/6 D^3.
  double exact_volume() const;
  /// Throws InputError naming the CLI parameter (dims/axes/radius, size, refine-size, ...); a
  /// sphere's diameter is checked, and reported, as its radius D/2 (the `mesh --radius` option).
  void validate() const;
};

/// What meshing a MeshSpec, and solving the FEM diffusion on it, would take: estimated from the
/// sizes alone, before Gmsh runs, so that a size that cannot fit in memory is refused at once
/// (docs/meshes.md, "Size limits", gives the measurements behind the constants).
struct MeshCost {
  double tetrahedra = 0.0;  ///< expected linear tetrahedra: c_tet times the integral of 1/h(x)^3 over the body
  double mesh_bytes = 0.0;  ///< peak memory of Gmsh generating the mesh
  double fem_bytes = 0.0;   ///< peak memory of the P2 FEM diffusion solve on it (a transfer table)
};
MeshCost estimate_cost(const MeshSpec& spec);

/// The physical memory of this machine, bytes.
double physical_memory_bytes();

/// InputError naming `parameter` when meshing `spec` (and, with fem_solve, the FEM solve on the
/// mesh) would need more than this machine's physical memory; the message gives the estimate.
void require_fits_in_memory(const MeshSpec& spec, const std::string& parameter, bool fem_solve);

/// The ellipsoid of full axes `axes` at element size h, refined to h0 within `radius` of `near`
/// (grading over `grading_length`, 0: the LocalRefinement default): the meshes the transfer tables
/// of `rubblequake run` and of the cuboid-vs-ellipsoid validation programs are solved on.
MeshSpec ellipsoid_refined_near(const Vec3& axes, double h, const Vec3& near, double h0, double radius,
                                double grading_length = 0.0);

/// What a volume mesh contains.
struct MeshInfo {
  std::string path;
  int dimension = 0;                ///< highest element dimension present (3 for a volume mesh)
  std::size_t n_nodes = 0;
  std::size_t n_tetrahedra = 0;     ///< linear tetrahedra
  std::size_t n_hexahedra = 0;      ///< linear hexahedra
  std::size_t n_other_volume = 0;   ///< prisms, pyramids, higher-order volume elements
  double volume = 0.0;              ///< sum of |det J|/6 over linear tetrahedra, m^3 (0 if none)
  double min_tet_volume = 0.0;      ///< smallest tetrahedron volume, m^3 (inverted: < 0)
  Vec3 bbox_min{0, 0, 0}, bbox_max{0, 0, 0};  ///< bounding box of the nodes, m
};

/// Generates the volume mesh of `spec` and writes it to `out_path` (Gmsh MSH 4.1 ASCII, which
/// deal.II's GridIn::read_msh reads).  Returns the mesh's info.  InputError for a bad spec or
/// an unwritable path; RunError if Gmsh fails to mesh.
MeshInfo generate_mesh(const MeshSpec& spec, const std::string& out_path);

/// Tetrahedral volume mesh of the solid bounded by a closed triangulated surface (a shape model,
/// gravity::read_surface; check it first with gravity::check_surface).  Gmsh classifies the
/// triangles into patches (edges sharper than `feature_angle_deg` are kept as curves), builds a
/// geometry on them, remeshes the surface at size h (or h0 near the refinement centre) and fills
/// it with linear tetrahedra; MSH 4.1 ASCII as generate_mesh.  InputError("size" / "refine-size"
/// / "out", ...) for bad input, RunError if Gmsh fails.
MeshInfo generate_surface_mesh(const gravity::TriangleSurface& surface, double size,
                               const std::optional<LocalRefinement>& refinement, const std::string& out_path,
                               double feature_angle_deg = 40.0);

/// Reads and checks a user's mesh file.  InputError(parameter, ...) with a one-line message if
/// the file is missing, unreadable, not a mesh, or holds no 3-D elements, or if a tetrahedron
/// is degenerate or inverted.
MeshInfo read_mesh_info(const std::string& path, const std::string& parameter = "mesh");

}  // namespace rubblequake::meshes
