#pragma once
// rubblequake::diffusion::fem — damped seismic-energy diffusion (eq. 2.1) on any volume mesh,
// by finite elements (deal.II) and adaptive BDF time stepping (SUNDIALS IDA).
//
//   d eps/dt = K lap(eps) - (2 pi f / Q) eps  in the body,   d eps/dn = 0 on its surface,
//   eps(x, 0) = V g(x) / int_body g,   g(x) = exp(-|x - x0|^2 / (2 sigma^2)),
//
// i.e. a Gaussian source of width sigma > 0 centred at x0 (usually a surface point),
// restricted to the body and normalised so that the volume integral of eps is V at t = 0:
// eps is the energy density divided by its mean E_i / V, as in the closed-form cuboid signal
// (cuboid_signal.h).  With eps = exp(-2 pi f t / Q) phi, phi solves the undamped heat equation;
// the damping factor is applied exactly and int phi = V is conserved by the discretisation.
// The time variable is stretched, t = tau0 (e^s - 1), so that samples equally spaced in s are
// equally spaced in t before tau0 and in ln t after it.  See docs/fem-diffusion.md.
//
// This header does not include deal.II: the solver is behind a pointer to its implementation.
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rubblequake/core/vec3.h"
#include "rubblequake/diffusion/cuboid_signal.h"
#include "rubblequake/diffusion/metrics.h"
#include "rubblequake/diffusion/transfer_table.h"

namespace rubblequake::diffusion::fem {

struct FemOptions {
  int degree = 2;                   ///< polynomial degree of the Lagrange elements (1 or 2)
  double end_time = 1000.0;         ///< last sample, s (the late-time plateau)
  double time_scale = 1e-3;         ///< tau0 of the time stretch, s (~ the first arrival)
  int samples_per_decade = 40;      ///< output samples per decade of t for t >> tau0
  double relative_tolerance = 1e-6; ///< IDA local error tolerance, relative (on phi)
  double absolute_tolerance = 1e-8; ///< IDA local error tolerance, absolute (phi has mean 1)
  /// Linear solver for IDA's Newton systems (alpha M + (t + tau0) A) x = b: "direct" (sparse LU,
  /// exact), "cg" (SSOR-preconditioned CG to `cg_tolerance`, then the exact constant-mode
  /// correction that restores m.x = 1.b / alpha, so int phi stays conserved to round-off), or
  /// "auto": direct below `direct_limit` DoFs, cg above (LU fill grows too fast in 3-D: at
  /// 12.6k P2 DoFs cg is 5x faster).
  std::string linear_solver = "auto";
  std::size_t direct_limit = 10000;
  /// Curved boundary for tetrahedral meshes of an ellipsoid centred at the origin with these
  /// full axis lengths A, B, C (m; Body::axes, meshes::MeshSpec::axes, --curved-axes; a sphere:
  /// three times its diameter): the geometry becomes quadratic (MappingFEField with P2
  /// positions), with the edge-midpoint nodes of boundary faces moved onto
  /// x^2/a^2 + y^2/b^2 + z^2/c^2 = 1, a = A/2, ...  Unset: the faceted (affine) mesh.
  std::optional<Vec3> curved_axes;
  double cg_tolerance = 1e-8;       ///< relative residual of the CG solves
  /// Under MPI (MPI initialised by the program, more than one rank in MPI_COMM_WORLD): solve on
  /// a distributed mesh (shared triangulation, Trilinos matrices and vectors, CG + AMG for every
  /// Newton system, linear_solver and direct_limit ignored); every rank must make the same calls
  /// and gets the whole result.  false: every rank runs the serial solver on its own.
  /// Without MPI_Init or with one rank the serial solver runs whatever this is.
  bool distributed = true;
  /// With MPI initialised and one rank: use the distributed solver (AMG-CG) anyway, e.g. as the
  /// 1-rank point of a scaling measurement (bench_fem_mpi).  Default: the serial solver.
  bool distributed_on_one_rank = false;
  /// ParaView output of the field eps (serial solver): if vtu_prefix is set, solve() writes
  /// <vtu_prefix>_<k>.vtu at the first solver sample at or after each of vtu_times (s,
  /// increasing) and <vtu_prefix>.pvd listing them with their times.  Each file is written to a
  /// temporary name and renamed when complete.
  std::string vtu_prefix;
  std::vector<double> vtu_times;
  void validate() const;
};

// FemRunStats (the cost of one solve) and TransferTable (the reciprocity table a solve makes)
// are plain data of rubblequake::diffusion (transfer_table.h), usable without deal.II.
using diffusion::FemRunStats;
using diffusion::TransferTable;

/// One solve's output: samples of eps at every receiver and of the total energy.
struct FemSolution : FemRunStats {
  double damping_rate = 0.0;                 ///< 2 pi f / Q, 1/s (for the equilibrated tail)
  std::vector<double> times;                 ///< s, increasing, times[0] = 0
  std::vector<std::vector<double>> epsilon;  ///< [receiver][sample], mean-normalised eps
  /// d eps / dt at the samples, 1/s, for Hermite interpolation between samples.
  std::vector<std::vector<double>> epsilon_rate;
  std::vector<double> total_energy;          ///< int eps dV / V at the samples (exp(-2 pi f t/Q) exactly)
  std::vector<double> receiver_offsets;      ///< distance each receiver was moved onto the mesh, m

  /// eps at receiver r and time t in [0, times.back()], by cubic Hermite interpolation.
  double epsilon_at(std::size_t receiver, double t) const;
  /// Metrics of receiver r's time series (metrics_from_samples).
  SignalMetrics metrics(std::size_t receiver, double fall_off_fraction = 1e-4) const;
};

/// The surface of the mesh: its boundary nodes (the transfer table's sites; values there are
/// DoF values) and its boundary faces as triangles of site indices (quadrilaterals split in
/// two), in the mesh's frame.  The sites are the boundary vertices, then, for degree-2
/// elements, the midpoint nodes of the triangles' edges (edge_sites, one triple per triangle:
/// edges (t0,t1), (t1,t2), (t2,t0); a quadrilateral's diagonal has its centre node).
struct FemSurface {
  std::vector<Vec3> sites;                            ///< m
  std::vector<std::array<std::size_t, 3>> triangles;  ///< site indices of the vertices
  std::vector<std::array<std::size_t, 3>> edge_sites; ///< degree 2 only: site indices of the edge midpoints
};

/// The solver on one mesh: set up once (mesh, DoFs, mass and stiffness matrices), then solve for
/// any number of sources.  Serial, or distributed over MPI_COMM_WORLD (FemOptions::distributed;
/// docs/fem-diffusion.md, "Running under MPI").
class FemDiffusion {
 public:
  /// Reads a Gmsh .msh file (checked by meshes::read_mesh_info; InputError if unusable).
  FemDiffusion(const std::string& mesh_file, const DiffusionParameters& params, const FemOptions& options = {});
  /// A structured hexahedral mesh of the cuboid [0,L]x[0,W]x[0,H] with n[i] cells along axis i
  /// (used to cross-check the closed form without a mesh file).
  FemDiffusion(const Cuboid& box, const std::array<int, 3>& cells, const DiffusionParameters& params,
               const FemOptions& options = {});
  ~FemDiffusion();
  FemDiffusion(FemDiffusion&&) noexcept;
  FemDiffusion& operator=(FemDiffusion&&) noexcept;

  /// Solves for a Gaussian source of width params.source_width (> 0) at `source` and records
  /// eps at `receivers` (interior or surface points; points up to one cell size outside a
  /// curved, faceted surface are moved to the nearest point of the mesh).
  FemSolution solve(const Vec3& source, const std::vector<Vec3>& receivers) const;

  /// One solve with the source at `patch` (a surface point), recorded at every surface site.
  TransferTable transfer_table(const Vec3& patch) const;

  /// The mesh's boundary nodes and triangles (the sites, triangles and edge_sites of transfer_table()).
  FemSurface surface() const;

  double volume() const;        ///< volume of the mesh, m^3 (the V of the normalisation)
  std::size_t n_dofs() const;
  std::size_t n_cells() const;
  double min_cell_diameter() const;
  double max_cell_diameter() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rubblequake::diffusion::fem
