#pragma once
// The FEM diffusion solver, written once over the two linear-algebra back ends of
// linear_algebra.h (private to diffusion_fem; FemDiffusion in fem_diffusion.cpp is its public
// face).  The shape is the deal.II tutorials': setup_system, assemble_system, solve,
// output_results and run.
//
// Mathematics (docs/fem-diffusion.md has the full derivation).  eps = exp(-gamma t) phi with
// gamma = 2 pi f / Q turns eq. 2.1 into the heat equation d phi/dt = K lap(phi), d phi/dn = 0.
// Galerkin finite elements N_i give
//     M dphi/dt + A phi = 0,   M_ij = int N_i N_j,   A_ij = K int grad N_i . grad N_j.
// The constant function is in the finite-element space and A 1 = 0, so m . phi = int phi
// (m = M 1) is conserved exactly by any linear multistep method (BDF) whose linear systems are
// solved exactly: by LU, or by CG followed by the exact constant-mode correction (solve()).
// The damping factor exp(-gamma t) is applied exactly to every output.
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/tensor.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_control.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "curved_geometry.h"
#include "ida_driver.h"
#include "linear_algebra.h"
#include "point_location.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/diffusion/fem/fem_diffusion.h"
#include "surface_sites.h"

namespace rubblequake::diffusion::fem::detail {

/// What FemDiffusion needs of a solver, whatever its back end.
class SolverInterface {
 public:
  virtual ~SolverInterface() = default;
  virtual bool distributed() const = 0;
  virtual dealii::Triangulation<3>& triangulation() = 0;
  virtual void setup_system() = 0;
  virtual void assemble_system() = 0;
  virtual FemSolution run(const Vec3& source, const std::vector<Vec3>& receivers) const = 0;
  virtual TransferTable transfer_table(const Vec3& patch) const = 0;
  virtual FemSurface surface() const = 0;
  virtual double volume() const = 0;
  virtual std::size_t n_dofs() const = 0;
  virtual std::size_t n_cells() const = 0;
};

/// Writes eps = damping * phi on the mesh as a VTU file (via a temporary name, renamed when
/// complete).
void write_vtu(const dealii::DoFHandler<3>& dofs, const dealii::Mapping<3>& mapping, const dealii::Vector<double>& phi,
               double damping, double t, const std::string& file);
/// The ParaView index of the files written, via a temporary name; RunError if that fails.
void write_pvd(const std::string& pvd, const std::vector<std::pair<double, std::string>>& files);

template <class LA>
class DiffusionSolver final : public SolverInterface {
 public:
  using Vector = typename LA::Vector;
  using Matrix = typename LA::Matrix;
  /// observe(t, phi, dphi/ds) at t = 0 and every output time; the vectors are readable at every
  /// DoF of a locally owned cell, and every rank is called at the same times.
  using Observer = std::function<void(double, const Vector&, const Vector&)>;

  DiffusionSolver(const DiffusionParameters& params, const FemOptions& options)
      : params_(params), options_(options), triangulation_(LA::create_triangulation()) {}

  bool distributed() const override { return LA::distributed; }
  dealii::Triangulation<3>& triangulation() override { return *triangulation_; }
  FemSurface surface() const override {
    std::vector<dealii::types::global_dof_index> site_dofs;
    return extract_surface(dof_handler_, *mapping_, site_dofs);
  }
  double volume() const override { return volume_; }
  std::size_t n_dofs() const override { return dof_handler_.n_dofs(); }
  std::size_t n_cells() const override { return triangulation_->n_active_cells(); }

  // Chooses the element family by the mesh's cells: Lagrange P_k on tetrahedra (FE_SimplexP,
  // with an affine MappingFE, exact for the straight-sided tetrahedra that Gmsh writes, or the
  // quadratic geometry of CurvedGeometry) or Q_k on hexahedra.  Then distributes the DoFs and
  // builds the common sparsity pattern of M and A.
  void setup_system() override {
    using namespace dealii;
    const unsigned int k = options_.degree;
    if (triangulation_->all_reference_cells_are_simplex()) {
      fe_ = std::make_unique<FE_SimplexP<3>>(k);
      mapping_ = std::make_unique<MappingFE<3>>(FE_SimplexP<3>(1));
      if (options_.curved_axes) {
        geometry_.build(*triangulation_, *options_.curved_axes);
        mapping_ = geometry_.mapping();
      }
      quadrature_ = std::make_unique<QGaussSimplex<3>>(k + 1);  // exact for the mass matrix
      source_quadrature_ = std::make_unique<QGaussSimplex<3>>(4);
    } else if (triangulation_->all_reference_cells_are_hyper_cube()) {
      if (options_.curved_axes)
        throw InputError("curved-axes", "is implemented for tetrahedral meshes only", "a tetrahedral mesh");
      fe_ = std::make_unique<FE_Q<3>>(k);
      mapping_ = std::make_unique<MappingQ<3>>(1);
      quadrature_ = std::make_unique<QGauss<3>>(k + 1);
      source_quadrature_ = std::make_unique<QGauss<3>>(k + 3);
    } else {
      throw InputError("mesh", "mixed tetrahedral/hexahedral meshes are not supported",
                       "a mesh of only tetrahedra or only hexahedra");
    }
    dof_handler_.reinit(*triangulation_);
    dof_handler_.distribute_dofs(*fe_);
    layout_.setup(dof_handler_);
    layout_.reinit(mass_);
    layout_.reinit(stiffness_);
  }

  // M_ij = int N_i N_j and A_ij = K int grad N_i . grad N_j, cell by cell over the locally owned
  // cells; also V = int 1, the centroid, and m = M 1 (int phi = m . phi).
  void assemble_system() override {
    using namespace dealii;
    FEValues<3> fe_values(*mapping_, *fe_, *quadrature_,
                          update_values | update_gradients | update_JxW_values | update_quadrature_points);
    const unsigned int n = fe_->n_dofs_per_cell();
    FullMatrix<double> cell_mass(n, n), cell_stiffness(n, n);
    std::vector<types::global_dof_index> dofs(n);
    double local_volume = 0.0;
    Tensor<1, 3> first_moment;
    for (const auto& cell : dof_handler_.active_cell_iterators()) {
      if (!cell->is_locally_owned()) continue;
      fe_values.reinit(cell);
      cell_mass = 0.0;
      cell_stiffness = 0.0;
      for (unsigned int q = 0; q < fe_values.n_quadrature_points; ++q) {
        const double jxw = fe_values.JxW(q);
        local_volume += jxw;
        first_moment += jxw * fe_values.quadrature_point(q);
        for (unsigned int i = 0; i < n; ++i) {
          const double vi = fe_values.shape_value(i, q);
          const Tensor<1, 3> gi = fe_values.shape_grad(i, q);
          for (unsigned int j = 0; j < n; ++j) {
            cell_mass(i, j) += vi * fe_values.shape_value(j, q) * jxw;
            cell_stiffness(i, j) += params_.diffusivity * (gi * fe_values.shape_grad(j, q)) * jxw;
          }
        }
      }
      cell->get_dof_indices(dofs);
      mass_.add(dofs, cell_mass);
      stiffness_.add(dofs, cell_stiffness);
    }
    mass_.compress(VectorOperation::add);
    stiffness_.compress(VectorOperation::add);
    volume_ = layout_.sum(local_volume);
    if constexpr (LA::distributed) {
      for (unsigned int d = 0; d < 3; ++d) centroid_[d] = layout_.sum(first_moment[d]) / volume_;
    } else {
      centroid_ = Point<3>(first_moment / volume_);
    }
    layout_.reinit(ones_);
    ones_ = 1.0;
    layout_.reinit(mass_row_sums_);
    mass_.vmult(mass_row_sums_, ones_);
  }

  // One source: the projected Gaussian, integrated by IDA to the end time; observe() at t = 0
  // and every output time.  Fills the run statistics.
  void solve(const Vec3& source, FemRunStats& stats, const Observer& observe) const {
    const auto wall_start = std::chrono::steady_clock::now();
    const StretchedTime grid(options_);
    const double tau0 = grid.tau0;
    stats.n_dofs = dof_handler_.n_dofs();
    stats.n_cells = triangulation_->n_active_cells();
    stats.time_scale = tau0;

    double last_s = -1.0;
    Vector ghost_y, ghost_ys;
    auto record = [&](double s, const Vector& y, const Vector& y_s) {
      // IDA reports the final time twice, the second time at s_end plus a rounding error (the
      // output times are accumulated multiples of ds): keep one sample per output time.  Two
      // samples 1e-13 s apart made every two-point slope of the series at its end round-off
      // divided by ~1e-16 (the plateau check of metrics_from_samples failed at random sites).
      if (!(s > last_s + 1e-6 * grid.ds)) return;
      last_s = s;
      const double t = grid.t(s);
      observe(t, layout_.readable(y, ghost_y), layout_.readable(y_s, ghost_ys));
    };

    Vector y = project_source(source);
    Vector y_s, tmp;
    layout_.reinit(y_s);
    layout_.reinit(tmp);
    // Consistent initial slope: M y_s = -tau0 A y at s = 0.
    stiffness_.vmult(tmp, y);
    tmp *= -tau0;
    solve_mass(y_s, tmp, "computing the initial slope");
    record(0.0, y, y_s);

    typename LA::JacobianSolver linear(layout_, options_);
    double jacobian_alpha = 1.0;
    IdaProblem<Vector> problem;
    problem.reinit_vector = [this](Vector& v) { layout_.reinit(v); };
    // F(s, y, y_s) = M y_s + (t(s) + tau0) A y, with t(s) + tau0 = tau0 e^s.
    problem.residual = [&](const double s, const Vector& yy, const Vector& yy_s, Vector& res) {
      ++stats.n_residuals;
      mass_.vmult(res, yy_s);
      stiffness_.vmult(tmp, yy);
      res.add(tau0 * std::exp(s), tmp);
    };
    // J = alpha M + (t + tau0) A, factorised (LU) or preconditioned (SSOR, AMG) once per request.
    problem.setup_jacobian = [&](const double s, const double alpha) {
      ++stats.n_jacobian_setups;
      const auto start = std::chrono::steady_clock::now();
      Matrix& jacobian = linear.matrix();
      jacobian.copy_from(stiffness_);
      jacobian *= tau0 * std::exp(s);
      jacobian.add(alpha, mass_);
      jacobian_alpha = alpha;
      linear.initialize();
      stats.factorization_seconds += seconds_since(start);
    };
    problem.solve_with_jacobian = [&](const Vector& rhs, Vector& dst) {
      ++stats.n_linear_solves;
      const auto start = std::chrono::steady_clock::now();
      const LinearSolveResult r = linear.solve(rhs, dst);
      if (r.status != 0) return r.status;
      if (!r.exact) {
        stats.n_cg_iterations += r.iterations;
        // 1^T J = alpha m^T, so the exact solution has m . x = 1 . b / alpha: restore it with a
        // multiple of the constant vector (J 1 = alpha m, a small change of the residual).
        // Then int phi is conserved to round-off whatever the CG tolerance.
        const double c = ((ones_ * rhs) / jacobian_alpha - mass_row_sums_ * dst) / volume_;
        dst.add(c, ones_);
      }
      stats.solve_seconds += seconds_since(start);
      return 0;
    };
    problem.output_step = [&](const double s, const Vector& yy, const Vector& yy_s) { record(s, yy, yy_s); };
    if constexpr (LA::distributed)
      integrate_with_ida(options_, grid, problem, y, y_s, &layout_.comm);
    else
      integrate_with_ida(options_, grid, problem, y, y_s, nullptr);
    // The slowest rank's wall time (all ranks wait for it).
    stats.wall_seconds = layout_.max(seconds_since(wall_start));
  }

  // eps = exp(-gamma t) phi on the mesh as <vtu_prefix>_<k>.vtu (serial back end only).
  void output_results(const Vector& phi, double damping, double t, const std::string& file) const {
    if constexpr (LA::distributed) {
      throw InputError("vtu", "VTU output is available from the serial solver only", "a run without mpirun");
    } else {
      write_vtu(dof_handler_, *mapping_, phi, damping, t, file);
    }
  }

  // The signal at the receivers for one source: eps and d eps/dt at every sample, the total
  // energy int eps dV / V, and VTU snapshots if asked.
  FemSolution run(const Vec3& source, const std::vector<Vec3>& receivers) const override {
    const double tau0 = options_.time_scale;
    const double gamma = params_.damping_rate();
    const unsigned int me = layout_.rank();
    std::vector<PointWeights> where;
    for (const Vec3& r : receivers)
      where.push_back(locate_point(*triangulation_, *mapping_, dof_handler_, centroid_, r, "receiver"));
    FemSolution out;
    out.damping_rate = gamma;
    out.epsilon.assign(receivers.size(), {});
    out.epsilon_rate.assign(receivers.size(), {});
    for (const auto& w : where) out.receiver_offsets.push_back(w.offset);
    std::size_t next_vtu = 0;
    std::vector<std::pair<double, std::string>> vtu_written;
    std::vector<double> values(2 * where.size());
    solve(source, out, [&](double t, const Vector& y, const Vector& y_s) {
      const double damping = std::exp(-gamma * t);
      out.times.push_back(t);
      out.total_energy.push_back(damping * layout_.weighted_sum(mass_row_sums_, y) / volume_);
      // Each receiver is evaluated by the rank owning its cell; one sum gives every rank all.
      for (std::size_t r = 0; r < where.size(); ++r) {
        const bool mine = where[r].owner == me;
        values[2 * r] = mine ? where[r].apply(y) : 0.0;
        values[2 * r + 1] = mine ? where[r].apply(y_s) : 0.0;
      }
      layout_.sum(values);
      for (std::size_t r = 0; r < where.size(); ++r) {
        const double phi = values[2 * r], phi_s = values[2 * r + 1];
        out.epsilon[r].push_back(damping * phi);
        // d eps/dt = e^{-gamma t} (phi_s / (t + tau0) - gamma phi).
        out.epsilon_rate[r].push_back(damping * (phi_s / (t + tau0) - gamma * phi));
      }
      const auto& vt = options_.vtu_times;
      if (!options_.vtu_prefix.empty() && next_vtu < vt.size() && t >= vt[next_vtu]) {
        const std::string file = options_.vtu_prefix + "_" + std::to_string(vtu_written.size()) + ".vtu";
        output_results(y, damping, t, file);
        vtu_written.emplace_back(t, file.substr(file.find_last_of('/') + 1));
        while (next_vtu < vt.size() && t >= vt[next_vtu]) ++next_vtu;
      }
    });
    if (!vtu_written.empty()) write_pvd(options_.vtu_prefix + ".pvd", vtu_written);
    return out;
  }

  // One solve with the source at the patch, recorded at every surface site (extract_surface):
  // by reciprocity the signal at the patch for an impact at each site.
  TransferTable transfer_table(const Vec3& patch) const override {
    const double tau0 = options_.time_scale;
    const double gamma = params_.damping_rate();
    TransferTable table;
    table.patch = patch;
    table.source_width = params_.source_width;
    table.diffusivity = params_.diffusivity;
    table.damping_rate = gamma;
    std::vector<dealii::types::global_dof_index> site_dofs;
    FemSurface surface = extract_surface(dof_handler_, *mapping_, site_dofs);
    table.sites = std::move(surface.sites);
    table.triangles = std::move(surface.triangles);
    table.edge_sites = std::move(surface.edge_sites);
    table.values.assign(site_dofs.size(), {});
    table.rates.assign(site_dofs.size(), {});
    std::vector<double> values(2 * site_dofs.size());
    solve(patch, table.stats, [&](double t, const Vector& y, const Vector& y_s) {
      const double damping = std::exp(-gamma * t);
      table.times.push_back(t);
      // Each site is read by the rank owning its DoF; one sum gives every rank all.
      for (std::size_t i = 0; i < site_dofs.size(); ++i) {
        const bool mine = layout_.owns(site_dofs[i]);
        values[2 * i] = mine ? y[site_dofs[i]] : 0.0;
        values[2 * i + 1] = mine ? y_s[site_dofs[i]] : 0.0;
      }
      layout_.sum(values);
      for (std::size_t i = 0; i < site_dofs.size(); ++i) {
        const double phi = values[2 * i], phi_s = values[2 * i + 1];
        table.values[i].push_back(damping * phi);
        table.rates[i].push_back(damping * (phi_s / (t + tau0) - gamma * phi));
      }
    });
    return table;
  }

 private:
  static double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  // Solves M x = b by preconditioned CG to a relative residual of 1e-13 (the mass matrix is well
  // conditioned: its condition number depends on the element shapes and the size ratio, not on h).
  void solve_mass(Vector& x, const Vector& b, const char* what) const {
    x = 0.0;
    if (b.l2_norm() == 0.0) return;
    dealii::SolverControl control(10000, 1e-13 * b.l2_norm());
    dealii::SolverCG<Vector> cg(control);
    typename LA::MassPreconditioner preconditioner;
    preconditioner.initialize(mass_);
    try {
      cg.solve(mass_, x, b, preconditioner());
    } catch (const dealii::SolverControl::NoConvergence& e) {
      throw RunError(std::string("mass-matrix solve did not converge while ") + what + " (residual " +
                     format_number(e.last_residual) + " after " + std::to_string(e.last_step) + " CG steps)");
    }
  }

  // The initial phi: the L2 projection of V g / int g, g the Gaussian of width sigma at the
  // source.  Because the N_i sum to 1, int phi_h = sum_i (V G_i / sum_j G_j) = V exactly (up to
  // the CG tolerance of the mass solve), whatever the quadrature error of G_i = int g N_i.
  Vector project_source(const Vec3& source) const {
    using namespace dealii;
    const Point<3> x0(source[0], source[1], source[2]);
    const double two_sigma2 = 2.0 * params_.source_width * params_.source_width;
    FEValues<3> fe_values(*mapping_, *fe_, *source_quadrature_, update_values | update_JxW_values | update_quadrature_points);
    const unsigned int n = fe_->n_dofs_per_cell();
    std::vector<types::global_dof_index> dofs(n);
    Vector b;
    layout_.reinit(b);
    double total = 0.0;
    if constexpr (LA::distributed) {
      // Contributions to other ranks' DoFs go through a vector with writable ghosts.
      dealii::Vector<double> cell_rhs(n);
      Vector rhs;
      rhs.reinit(layout_.owned, layout_.relevant, layout_.comm, true);
      for (const auto& cell : dof_handler_.active_cell_iterators()) {
        if (!cell->is_locally_owned()) continue;
        fe_values.reinit(cell);
        cell->get_dof_indices(dofs);
        cell_rhs = 0.0;
        for (unsigned int q = 0; q < fe_values.n_quadrature_points; ++q) {
          const double g = std::exp(-fe_values.quadrature_point(q).distance_square(x0) / two_sigma2) * fe_values.JxW(q);
          if (g == 0.0) continue;
          for (unsigned int i = 0; i < n; ++i) cell_rhs[i] += g * fe_values.shape_value(i, q);
        }
        rhs.add(dofs, cell_rhs);
      }
      rhs.compress(VectorOperation::add);
      b = rhs;
      total = b * ones_;
    } else {
      for (const auto& cell : dof_handler_.active_cell_iterators()) {
        fe_values.reinit(cell);
        cell->get_dof_indices(dofs);
        for (unsigned int q = 0; q < fe_values.n_quadrature_points; ++q) {
          const double g = std::exp(-fe_values.quadrature_point(q).distance_square(x0) / two_sigma2) * fe_values.JxW(q);
          if (g == 0.0) continue;
          for (unsigned int i = 0; i < n; ++i) b[dofs[i]] += g * fe_values.shape_value(i, q);
        }
      }
      for (double v : b) total += v;
    }
    if (!(total > 0.0))
      throw InputError("source", "the Gaussian source does not overlap the mesh", "a point on or inside the body");
    b *= volume_ / total;
    Vector phi;
    layout_.reinit(phi);
    solve_mass(phi, b, "projecting the source");
    return phi;
  }

  DiffusionParameters params_;
  FemOptions options_;
  std::unique_ptr<dealii::Triangulation<3>> triangulation_;
  std::unique_ptr<dealii::FiniteElement<3>> fe_;
  CurvedGeometry geometry_;  // before mapping_, which refers to it
  std::unique_ptr<dealii::Mapping<3>> mapping_;
  std::unique_ptr<dealii::Quadrature<3>> quadrature_;         // exact for the mass matrix
  std::unique_ptr<dealii::Quadrature<3>> source_quadrature_;  // for the Gaussian source
  dealii::DoFHandler<3> dof_handler_;
  typename LA::Layout layout_;
  Matrix mass_, stiffness_;    // M and A = K x (Laplacian)
  Vector mass_row_sums_, ones_;  // m = M 1: int phi = m . phi
  double volume_ = 0.0;
  dealii::Point<3> centroid_;
};

extern template class DiffusionSolver<SerialAlgebra>;
extern template class DiffusionSolver<DistributedAlgebra>;

}  // namespace rubblequake::diffusion::fem::detail
