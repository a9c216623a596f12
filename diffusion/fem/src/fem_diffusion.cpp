// FemDiffusion, the public face of the finite-element diffusion solver: option checks, the mesh
// (a Gmsh file or a structured cuboid), the choice of back end, and delegation to
// DiffusionSolver<SerialAlgebra> or DiffusionSolver<DistributedAlgebra> (diffusion_solver.h).
//
// Files of the solver (all private to rubblequake::diffusion_fem; only they include deal.II):
//   diffusion_solver.h/.cpp  the solver, once over both back ends: setup_system,
//                            assemble_system, solve (source projection, IDA), output_results,
//                            run (receivers), transfer_table
//   linear_algebra.h         the two back ends (serial SparseMatrix/Vector with LU or SSOR-CG;
//                            Trilinos MPI matrices/vectors with AMG-CG)
//   ida_driver.h/.cpp        SUNDIALS IDA on the stretched time axis t = tau0 (e^s - 1)
//   curved_geometry.h/.cpp   the quadratic geometry of FemOptions::curved_axes
//   point_location.h/.cpp    receivers: cell and shape-function weights of a point
//   surface_sites.h/.cpp     the boundary vertices and triangles (transfer-table sites)
// docs/fem-diffusion.md has the mathematics.
#include "rubblequake/diffusion/fem/fem_diffusion.h"

#include <deal.II/base/mpi.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>

#include <fstream>

#include "diffusion_solver.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/meshes/meshes.h"

namespace rubblequake::diffusion::fem {

using namespace dealii;

void FemOptions::validate() const {
  if (degree != 1 && degree != 2) throw InputError("fem-degree", "got " + std::to_string(degree), "1 or 2");
  require_positive("end-time", end_time, "s");
  require_positive("time-scale", time_scale, "s");
  if (!(time_scale < end_time)) throw InputError("time-scale", "must be below end-time", "0 < time-scale < end-time");
  if (samples_per_decade < 2 || samples_per_decade > 1000)
    throw InputError("samples-per-decade", "got " + std::to_string(samples_per_decade), "2 to 1000");
  require_in_range("relative-tolerance", relative_tolerance, 1e-12, 1e-2, "");
  require_in_range("absolute-tolerance", absolute_tolerance, 1e-15, 1e-2, "");
  if (linear_solver != "direct" && linear_solver != "cg" && linear_solver != "auto")
    throw InputError("linear-solver", "got '" + linear_solver + "'", "direct, cg or auto");
  require_in_range("cg-tolerance", cg_tolerance, 1e-14, 1e-3, "");
  if (curved_axes)
    for (double a : *curved_axes) require_positive("curved-axes", a, "m (full lengths)");
  for (std::size_t k = 0; k < vtu_times.size(); ++k) {
    require_in_range("vtu-times", vtu_times[k], 0.0, end_time, "s (0 .. end-time)");
    if (k > 0 && !(vtu_times[k] > vtu_times[k - 1]))
      throw InputError("vtu-times", "must increase", "increasing times in s");
  }
  if (!vtu_prefix.empty() && vtu_times.empty())
    throw InputError("vtu-times", "none given for the VTU output", "one or more times in s");
}

namespace {

// The distributed back end is used when MPI has been initialised (by the program: MPI_Init or
// dealii::Utilities::MPI::MPI_InitFinalize in main) with more than one rank in MPI_COMM_WORLD,
// unless options.distributed is false.  One rank, or no MPI_Init: the serial back end.
bool use_distributed(const FemOptions& o) {
  return o.distributed && Utilities::MPI::job_supports_mpi() &&
         (Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1 || o.distributed_on_one_rank);
}

}  // namespace

struct FemDiffusion::Impl {
  std::unique_ptr<detail::SolverInterface> solver;
  FemOptions options;

  Impl(DiffusionParameters params, const FemOptions& o) : options(o) {
    params.validate();
    options.validate();
    if (!(params.source_width > 0.0))
      throw InputError("source-width", "got " + format_number(params.source_width) + " m",
                       "> 0 m for the finite-element model (a delta source cannot be represented)");
    if (use_distributed(options))
      solver = std::make_unique<detail::DiffusionSolver<detail::DistributedAlgebra>>(params, options);
    else
      solver = std::make_unique<detail::DiffusionSolver<detail::SerialAlgebra>>(params, options);
  }
};

FemDiffusion::FemDiffusion(const std::string& mesh_file, const DiffusionParameters& params, const FemOptions& options)
    : impl_(std::make_unique<Impl>(params, options)) {
  meshes::read_mesh_info(mesh_file, "mesh");  // one-line InputError for unusable files
  std::ifstream in(mesh_file);
  GridIn<3> grid_in;
  grid_in.attach_triangulation(impl_->solver->triangulation());
  try {
    grid_in.read_msh(in);
  } catch (const std::exception&) {
    throw InputError("mesh", "deal.II cannot read '" + mesh_file + "' as a 3-D Gmsh mesh",
                     "a Gmsh MSH 2.2 or 4.1 ASCII volume mesh");
  }
  impl_->solver->setup_system();
  impl_->solver->assemble_system();
}

FemDiffusion::FemDiffusion(const Cuboid& box, const std::array<int, 3>& cells, const DiffusionParameters& params,
                           const FemOptions& options)
    : impl_(std::make_unique<Impl>(params, options)) {
  box.validate();
  for (int c : cells)
    if (c < 1 || c > 1000) throw InputError("cells", "got " + std::to_string(c), "1 to 1000 per axis");
  const std::vector<unsigned int> n_cells{static_cast<unsigned>(cells[0]), static_cast<unsigned>(cells[1]),
                                          static_cast<unsigned>(cells[2])};
  GridGenerator::subdivided_hyper_rectangle(impl_->solver->triangulation(), n_cells, Point<3>(0, 0, 0),
                                            Point<3>(box.length, box.width, box.height));
  impl_->solver->setup_system();
  impl_->solver->assemble_system();
}

FemDiffusion::~FemDiffusion() = default;
FemDiffusion::FemDiffusion(FemDiffusion&&) noexcept = default;
FemDiffusion& FemDiffusion::operator=(FemDiffusion&&) noexcept = default;

FemSolution FemDiffusion::solve(const Vec3& source, const std::vector<Vec3>& receivers) const {
  if (impl_->solver->distributed() && !impl_->options.vtu_prefix.empty())
    throw InputError("vtu", "VTU output is available from the serial solver only", "a run without mpirun");
  return impl_->solver->run(source, receivers);
}

TransferTable FemDiffusion::transfer_table(const Vec3& patch) const { return impl_->solver->transfer_table(patch); }
FemSurface FemDiffusion::surface() const { return impl_->solver->surface(); }
double FemDiffusion::volume() const { return impl_->solver->volume(); }
std::size_t FemDiffusion::n_dofs() const { return impl_->solver->n_dofs(); }
std::size_t FemDiffusion::n_cells() const { return impl_->solver->n_cells(); }
// Collective under MPI (the shared triangulation reduces over the ranks).
double FemDiffusion::min_cell_diameter() const { return GridTools::minimal_cell_diameter(impl_->solver->triangulation()); }
double FemDiffusion::max_cell_diameter() const { return GridTools::maximal_cell_diameter(impl_->solver->triangulation()); }

}  // namespace rubblequake::diffusion::fem
