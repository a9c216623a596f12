#pragma once
// The reciprocity transfer table of one patch X: eps at X for an impact at any surface site,
// tabulated by one finite-element solve with the source at X (fem_diffusion.h makes it; the
// operator K lap - 2 pi f / Q with d eps/dn = 0 is self-adjoint, so G(X, y, t) = G(y, X, t)).
// Plain data and plain C++: reading, querying, saving and loading a table needs
// rubblequake::diffusion only (no deal.II; HDF5 is a private dependency of the library).
//
// Interpolation in space: linear on the surface triangles (P1 elements: the sites are the mesh's
// boundary vertices), or, for P2 elements, quadratic on the six-node triangles the boundary faces
// of the solve are made of (the sites are then the boundary vertices followed by the midpoint
// nodes of the boundary edges; edge_sites names them per triangle).  The quadratic table is
// isoparametric: the point's reference coordinates in its triangle are those whose quadratic
// image of the six node positions is nearest to it (Gauss-Newton from the flat triangle's
// barycentric coordinates), so on a mesh whose geometry is itself quadratic (CurvedGeometry) the
// table returns the finite-element solution's own trace at the point, not an interpolant of it.
//
// Frame: the sites are the mesh's boundary nodes, in the mesh's frame; the meshes of
// `rubblequake mesh --shape ellipsoid` are centred at the body's centre with the axes along the
// principal axes, i.e. the BODY frame of patch_signal.h.
//
// Lookup: the nearest point of the surface triangulation to a query point, found with a k-d
// tree (nanoflann) over the triangle centroids: the k nearest centroids give an upper bound d
// on the distance, and every triangle that can be closer has its centroid within d + R of the
// query (R = the largest centroid-to-vertex distance of any triangle), so a radius search of
// that size followed by the exact point-triangle distance is the exact nearest triangle.
// A query farther from the surface than the tolerance (surface_tolerance()) is an
// InputError("impact site", ...), not silently moved.
#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "rubblequake/core/vec3.h"
#include "rubblequake/diffusion/metrics.h"

namespace rubblequake::diffusion {

/// Cost of the finite-element solve (fem_diffusion.h) that produced a time series or table.
struct FemRunStats {
  std::size_t n_dofs = 0, n_cells = 0;
  long n_residuals = 0, n_jacobian_setups = 0, n_linear_solves = 0;
  long n_cg_iterations = 0;            ///< total, with linear_solver = "cg"
  double time_scale = 0.0;             ///< tau0 used, s
  double wall_seconds = 0.0;           ///< whole solve, s
  double factorization_seconds = 0.0;  ///< Jacobian set-ups (LU factorisations, SSOR or AMG set-ups), s
  double solve_seconds = 0.0;          ///< Newton-system solves (LU back-substitutions or CG), s
};

/// Cubic Hermite interpolation of samples (times, values, rates) at t in [0, times.back()]:
/// exact for cubics, continuous with its first derivative.  InputError("time") outside.
double hermite_interpolate(const std::vector<double>& times, const std::vector<double>& values,
                           const std::vector<double>& rates, double t);
/// Its time derivative (the same polynomial, differentiated).
double hermite_derivative(const std::vector<double>& times, const std::vector<double>& values,
                          const std::vector<double>& rates, double t);

namespace detail {
struct SurfaceIndex;  // k-d tree over the triangle centroids (transfer_table.cpp)
}

/// Reciprocity table of one patch X: eps(y_i, t_k) at the surface sites y_i, interpolated
/// on the surface triangles (linear, or quadratic where edge_sites is given) and by cubic
/// Hermite polynomials in time.
struct TransferTable {
  Vec3 patch{0, 0, 0};       ///< X, the point whose signal the table gives, m
  double source_width = 0.0; ///< sigma of the Gaussian used, m
  double diffusivity = 0.0;  ///< K, m^2/s
  double damping_rate = 0.0; ///< 2 pi f / Q, 1/s
  double volume = 0.0;       ///< V of the mesh (the eps normalisation), m^3; 0: not recorded
  std::vector<Vec3> sites;   ///< surface sites y_i, m
  std::vector<std::array<std::size_t, 3>> triangles;  ///< surface triangles (site indices of their vertices)
  /// Quadratic tables: per triangle, the sites of the midpoint nodes of its edges (t0,t1),
  /// (t1,t2), (t2,t0), aligned with `triangles`; empty: linear interpolation on the vertices.
  std::vector<std::array<std::size_t, 3>> edge_sites;
  std::vector<double> times;                     ///< s, increasing, times[0] = 0
  std::vector<std::vector<double>> values;       ///< [site][sample] eps
  std::vector<std::vector<double>> rates;        ///< [site][sample] d eps / dt, 1/s
  FemRunStats stats;

  /// True when the table interpolates quadratically (edge_sites given).
  bool quadratic() const { return !edge_sites.empty(); }

  struct SurfacePoint {
    std::size_t triangle = 0;
    /// Reference (barycentric) coordinates in the triangle, >= 0, sum 1: of the nearest point of
    /// the flat triangle (linear tables) or of the quadratic triangle (quadratic tables).
    std::array<double, 3> weights{1, 0, 0};
    double distance = 0.0;                    ///< from the query point to the surface, m
  };
  /// The sites and interpolation weights that make up a value at `at`: 3 (linear) or 6
  /// (quadratic: vertices, then edge midpoints; weights sum to 1, some may be negative).
  std::size_t interpolation_nodes(const SurfacePoint& at, std::array<std::size_t, 6>& sites_out,
                                  std::array<double, 6>& weights_out) const;
  /// The surface point `at` stands for: its image on the flat (linear) or quadratic triangle, m.
  Vec3 point_of(const SurfacePoint& at) const;
  /// eps at `at` at sample k of `times` (no time interpolation).
  double sample_at(const SurfacePoint& at, std::size_t k) const;
  /// The nearest point of the surface triangulation to `p` (k-d tree; any distance).
  SurfacePoint nearest(const Vec3& p) const;
  /// The same by a scan over every triangle (reference for tests; O(triangles)).
  SurfacePoint nearest_by_scan(const Vec3& p) const;
  /// Farthest a site may lie from the surface triangulation: a quarter of its longest edge.
  /// A point on the smooth surface the mesh approximates lies within the chord sag
  /// h^2 / (8 R) <= h / 8 of the facets (edge h <= radius of curvature R), so such points pass
  /// with a margin of 2; a point a cell deep inside the body does not.
  double surface_tolerance() const;
  /// nearest(p), or InputError("impact site", ...) if it is farther than surface_tolerance().
  SurfacePoint locate(const Vec3& impact_site) const;
  /// eps at X at time t in [0, times.back()] for an impact at `impact_site` (locate()).
  double epsilon(const Vec3& impact_site, double t) const;
  /// d eps / dt at X at time t, 1/s (the same interpolation, differentiated in time).
  double rate(const Vec3& impact_site, double t) const;
  /// The signal at X for an impact at `impact_site`, at the table's sample times.
  std::vector<double> signal(const Vec3& impact_site) const;
  /// The same three at a point already located (saves the lookup when one site is queried at
  /// many times, as the "table" loading model does).
  double epsilon_at(const SurfacePoint& at, double t) const;
  double rate_at(const SurfacePoint& at, double t) const;
  std::vector<double> signal_at(const SurfacePoint& at) const;
  SignalMetrics metrics(const Vec3& impact_site, double fall_off_fraction = 1e-4) const;
  /// Drops the cached k-d tree (built on the first lookup from the sites and triangles then
  /// present); call it after changing sites or triangles of a table already queried.
  void reindex() const;

  /// Cache of the spatial index; shared between copies (it holds its own copy of the geometry).
  mutable std::shared_ptr<const detail::SurfaceIndex> index_cache;

 private:
  std::shared_ptr<const detail::SurfaceIndex> index() const;
};

/// Saves a table as HDF5, so that one finite-element solve per patch serves any number of later
/// history runs.  Layout: /sites (n x 3, m), /triangles (m x 3, site indices), /edge_sites
/// (m x 3, site indices; quadratic tables only), /times (s),
/// /values and /rates (n x samples), attributes patch_x/y/z, source_width, diffusivity,
/// damping_rate, volume, n_dofs.  Written to a temporary name and renamed when complete.
void save_transfer_table(const TransferTable& table, const std::string& path);
/// InputError("transfer table", ...) for a missing, corrupt or inconsistent file.  Files
/// written before the volume attribute existed load with volume = 0; files without
/// /edge_sites load as linear tables.
TransferTable load_transfer_table(const std::string& path);

}  // namespace rubblequake::diffusion
