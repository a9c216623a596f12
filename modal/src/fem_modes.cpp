// deal.II elastic eigenmodes of a traction-free sphere or triaxial ellipsoid.
//
// Weak form (no boundary term: the surface is traction-free), for all test functions v:
//   int_Omega  lambda (div u)(div v) + 2 mu eps(u) : eps(v)  dV  =  omega^2 int_Omega rho u . v dV
// i.e. K u = omega^2 M u with K symmetric positive semi-definite (its kernel is the six rigid
// motions) and M symmetric positive definite.  We solve it in shift-and-invert mode,
//   (K - sigma M)^{-1} M u = theta u,   omega^2 = sigma + 1 / theta,
// with ARPACK's dsaupd/dseupd (mode 3, B-inner product M) driven directly by reverse
// communication, and the inverse applied by an UMFPACK LU factorisation.  Driving ARPACK
// ourselves (rather than through deal.II's ArpackSolver, whose error checks are debug-mode
// Asserts) lets a non-converged solve become a RunError in release builds too.
#include "rubblequake/modal/fem_modes.h"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/function.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/manifold_lib.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/arpack_solver.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/sparse_direct.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/sparsity_pattern.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/vector_tools.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <numeric>
#include <random>

#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/modal/lamb.h"
#include "rubblequake/modal/material.h"

namespace rubblequake::modal {
namespace {

using namespace dealii;
constexpr int dim = 3;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The surface of the ellipsoid (x/a)^2 + (y/b)^2 + (z/c)^2 = 1 as the image of the unit sphere
// under the linear map S = diag(a, b, c): new points are placed by mapping the surrounding
// points back to the unit sphere, letting SphericalManifold average them there (geodesically),
// and mapping the result forward.  For a = b = c this is the SphericalManifold of radius a.
class EllipsoidSurfaceManifold : public Manifold<dim> {
 public:
  explicit EllipsoidSurfaceManifold(const Tensor<1, dim>& semi_axes)
      : semi_axes_(semi_axes), unit_sphere_(Point<dim>()) {}

  std::unique_ptr<Manifold<dim>> clone() const override {
    return std::make_unique<EllipsoidSurfaceManifold>(semi_axes_);
  }

  Point<dim> get_intermediate_point(const Point<dim>& p1, const Point<dim>& p2, const double w) const override {
    return forward(unit_sphere_.get_intermediate_point(back(p1), back(p2), w));
  }

  Point<dim> get_new_point(const ArrayView<const Point<dim>>& points,
                           const ArrayView<const double>& weights) const override {
    std::vector<Point<dim>> on_sphere(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) on_sphere[i] = back(points[i]);
    return forward(unit_sphere_.get_new_point(make_array_view(on_sphere), weights));
  }

  // d/dt of the image curve S gamma(t) is S gamma'(t).
  Tensor<1, dim> get_tangent_vector(const Point<dim>& x1, const Point<dim>& x2) const override {
    Tensor<1, dim> t = unit_sphere_.get_tangent_vector(back(x1), back(x2));
    for (int d = 0; d < dim; ++d) t[d] *= semi_axes_[d];
    return t;
  }

 private:
  Point<dim> back(const Point<dim>& p) const {
    Point<dim> q;
    for (int d = 0; d < dim; ++d) q[d] = p[d] / semi_axes_[d];
    return q;
  }
  Point<dim> forward(const Point<dim>& q) const {
    Point<dim> p;
    for (int d = 0; d < dim; ++d) p[d] = q[d] * semi_axes_[d];
    return p;
  }
  Tensor<1, dim> semi_axes_;
  SphericalManifold<dim> unit_sphere_;
};

// Rigid motion number k: translations along x, y, z (k = 0, 1, 2) and rotations about the
// x, y, z axes through the origin, u = e_{k-3} x x (k = 3, 4, 5).
class RigidMotion : public Function<dim> {
 public:
  explicit RigidMotion(int k) : Function<dim>(dim), k_(k) {}
  void vector_value(const Point<dim>& x, Vector<double>& u) const override {
    u = 0;
    if (k_ < 3) {
      u[k_] = 1.0;
      return;
    }
    Tensor<1, dim> w;
    w[k_ - 3] = 1.0;
    const Tensor<1, dim> v = cross_product_3d(w, Tensor<1, dim>(x));
    for (int d = 0; d < dim; ++d) u[d] = v[d];
  }

 private:
  int k_;
};

// The one place where the full lengths of FemModalOptions::axes become the semi-axes
// a = A/2, b = B/2, c = C/2 that scale the unit ball (halving is exact in floating point).
std::array<double, 3> semi_axes(const FemModalOptions& o) {
  return {0.5 * o.axes[0], 0.5 * o.axes[1], 0.5 * o.axes[2]};
}

// The largest cell diameter of the unrefined mesh: deal.II's 7-cell ball of radius 1, scaled
// by the longest semi-axis (make_grid).
double coarse_cell_diameter(const FemModalOptions& o) {
  static const double unit = [] {
    Triangulation<3> t;
    GridGenerator::hyper_ball(t, Point<3>(), 1.0);
    return GridTools::maximal_cell_diameter(t);
  }();
  const auto s = semi_axes(o);
  return unit * std::max({s[0], s[1], s[2]});
}

// Global refinements that bring the largest cell to at most max_cell_size (no cap).
unsigned refinements_for_size(const FemModalOptions& o) {
  const double coarse = coarse_cell_diameter(o);
  unsigned n = 0;
  while (coarse / std::pow(2.0, n) > o.max_cell_size && n < 60) ++n;
  return n;
}

void validate(const FemModalOptions& o) {
  // Named as the `modes` options: --axes A,B,C (full lengths), a sphere's --radius R = D/2.
  if (o.shape == BodyShape::Sphere)
    for (double r : semi_axes(o)) require_positive("radius", r, "m");
  else
    for (double a : o.axes) require_positive("axes", a, "m (full lengths)");
  if (o.shape == BodyShape::Sphere && !(o.axes[0] == o.axes[1] && o.axes[1] == o.axes[2]))
    throw InputError("radius", "a sphere needs three equal axes (its diameter)", "one radius > 0 m");
  require_positive("vp", o.p_wave_speed, "m/s");
  if (!(o.poisson > -1.0 && o.poisson < 0.5))
    throw InputError("poisson", "got " + format_number(o.poisson), "-1 < nu < 0.5");
  require_positive("density", o.density, "kg/m^3");
  if (o.fe_degree < 1 || o.fe_degree > 4)
    throw InputError("degree", "got " + std::to_string(o.fe_degree), "1 ... 4");
  if (o.refinements > 5)
    throw InputError("refinements", "got " + std::to_string(o.refinements), "0 ... 5");
  if (!(o.max_cell_size >= 0.0) || !std::isfinite(o.max_cell_size))
    throw InputError("size", "got " + format_number(o.max_cell_size), "> 0 m (or 0 to use refinements)");
  if (o.max_cell_size > 0.0) {
    // make_grid refines the 7-cell ball (radius 1, scaled by the longest semi-axis) at most 5
    // times: a size it cannot reach is an input error, not a silently coarser mesh.
    const unsigned needed = refinements_for_size(o);
    if (needed > 5) {
      const double finest = coarse_cell_diameter(o) / 32.0;
      throw InputError("size", "got " + format_number(o.max_cell_size) + " m, which needs " + std::to_string(needed) +
                                   " refinements (at most 5: the finest cells are " + format_number(finest) + " m)",
                       ">= " + format_number(finest) + " m for this body");
    }
  }
  if (o.n_lowest < 1 || o.n_lowest > 500)
    throw InputError("count", "got " + std::to_string(o.n_lowest), "1 ... 500");
  if (o.n_window > 500)
    throw InputError("window", "got " + std::to_string(o.n_window), "0 ... 500");
  if (!(o.min_breathing_participation >= 0.0 && o.min_breathing_participation < 1.0))
    throw InputError("min-participation", "got " + format_number(o.min_breathing_participation), "0 <= bound < 1");
  if (o.max_window > 2000)
    throw InputError("max-window", "got " + std::to_string(o.max_window), "0 ... 2000");
  if (o.max_iterations < 1) throw InputError("max-iterations", "got 0", ">= 1");
  if (!(o.tolerance > 0.0 && o.tolerance < 1e-2))
    throw InputError("tolerance", "got " + format_number(o.tolerance), "0 < tol < 1e-2");
}

struct EigenPairs {
  std::vector<double> values;
  std::vector<Vector<double>> vectors;
};

class ElasticModalSolver {
 public:
  explicit ElasticModalSolver(const FemModalOptions& o)
      : options_(o),
        fe_(FE_Q<dim>(o.fe_degree), dim),
        mapping_(o.fe_degree),
        dof_handler_(triangulation_),
        lame_(lame_from_p_wave_speed(o.p_wave_speed, o.poisson, o.density)) {
    const auto& A = o.axes;
    reference_omega2_ = std::pow(constants::two_pi * lamb_breathing_frequency(o.p_wave_speed,
                                                                               equal_volume_radius(A[0], A[1], A[2]),
                                                                               o.poisson),
                                 2);
  }

  FemModalResult run() {
    auto t0 = std::chrono::steady_clock::now();
    make_grid();
    setup_system();
    assemble_system();
    result_.setup_seconds = seconds_since(t0);
    // Search, and widen the window around the Lamb estimate while the best mode found carries
    // less than the stated share of the volumetric compliance (FemModalOptions::
    // min_breathing_participation): on an elongated body the window may otherwise miss the
    // breathing-like mode and return a mode of almost pure shear without a word.
    const double bound = options_.min_breathing_participation;
    const unsigned cap = std::min<unsigned>(options_.max_window, static_cast<unsigned>(dof_handler_.n_dofs() / 3));
    window_ = options_.n_window;
    solve();
    postprocess();
    while (result_.breathing_participation < bound && window_ < cap) {
      window_ = std::min(cap, window_ == 0 ? 30u : 2 * window_);
      ++result_.widenings;
      result_.modes.clear();
      result_.breathing_index = result_.lowest_elastic_index = -1;
      result_.n_rigid = 0;
      solve();
      postprocess();
    }
    result_.window_used = window_;
    result_.participation_bound = bound;
    if (result_.breathing_participation < bound)
      throw RunError("eigen solver: no breathing mode found: the largest volumetric participation of the " +
                     std::to_string(result_.modes.size() - result_.n_rigid) + " computed elastic modes (window " +
                     std::to_string(window_) + ") is " + format_number(result_.breathing_participation) +
                     ", below the bound " + format_number(bound) +
                     " (refine the mesh, widen the window or lower the bound)");
    if (!options_.vtu_file.empty()) output_results();
    return result_;
  }

 private:
  // The 7-cell ball of deal.II (a central cube and six caps), refined as the unit ball with its
  // own manifolds (SphericalManifold on the surface, transfinite interpolation in the caps),
  // then mapped to the body by x -> (a x, b y, c z): every vertex of the refined ball lands on
  // the image mesh, boundary vertices exactly on the ellipsoid.  Afterwards the surface carries
  // the EllipsoidSurfaceManifold (so MappingQ places its boundary support points on the exact
  // surface) and the cells are flat, which makes MappingQ fill their interior support points
  // by transfinite interpolation from the curved perimeter.  (Refining after the map, with a
  // TransfiniteInterpolationManifold on the stretched caps, fails to invert the cap charts.)
  void make_grid() {
    GridGenerator::hyper_ball(triangulation_, Point<dim>(), 1.0);
    const auto s = semi_axes(options_);
    unsigned n_ref = options_.refinements;
    if (options_.max_cell_size > 0.0) {
      n_ref = refinements_for_size(options_);  // <= 5: validate() refuses more
    }
    triangulation_.refine_global(n_ref);
    GridTools::transform([s](const Point<dim>& p) { return Point<dim>(s[0] * p[0], s[1] * p[1], s[2] * p[2]); },
                         triangulation_);
    for (const auto& cell : triangulation_.cell_iterators()) cell->set_manifold_id(numbers::flat_manifold_id);
    triangulation_.reset_all_manifolds();
    Tensor<1, dim> axes;
    for (int d = 0; d < dim; ++d) axes[d] = s[d];
    triangulation_.set_manifold(0, EllipsoidSurfaceManifold(axes));

    result_.refinements = n_ref;
    result_.fe_degree = options_.fe_degree;
    result_.n_cells = triangulation_.n_active_cells();
    result_.max_cell_diameter = GridTools::maximal_cell_diameter(triangulation_);
  }

  void setup_system() {
    dof_handler_.distribute_dofs(fe_);
    result_.n_dofs = dof_handler_.n_dofs();
    DynamicSparsityPattern dsp(dof_handler_.n_dofs());
    DoFTools::make_sparsity_pattern(dof_handler_, dsp);
    sparsity_.copy_from(dsp);
    stiffness_.reinit(sparsity_);
    mass_.reinit(sparsity_);
    divergence_functional_.reinit(dof_handler_.n_dofs());
  }

  // Element matrices of the weak form above, plus the functional g(v) = int div v dV and the
  // body volume.  Quadrature QGauss(p + 1) integrates the polynomial parts exactly on affine
  // cells and to the order of the discretisation on curved ones.
  void assemble_system() {
    const QGauss<dim> quadrature(options_.fe_degree + 1);
    FEValues<dim> fe_values(mapping_, fe_, quadrature,
                            update_values | update_gradients | update_JxW_values);
    const unsigned n = fe_.n_dofs_per_cell();
    FullMatrix<double> k_cell(n, n), m_cell(n, n);
    Vector<double> g_cell(n);
    std::vector<types::global_dof_index> dofs(n);
    const FEValuesExtractors::Vector u(0);
    const double lambda = lame_.lambda, mu = lame_.mu, rho = options_.density;
    std::vector<SymmetricTensor<2, dim>> eps(n);
    std::vector<double> div(n);
    std::vector<Tensor<1, dim>> val(n);
    double volume = 0.0;

    for (const auto& cell : dof_handler_.active_cell_iterators()) {
      fe_values.reinit(cell);
      k_cell = 0;
      m_cell = 0;
      g_cell = 0;
      for (unsigned q = 0; q < quadrature.size(); ++q) {
        const double dx = fe_values.JxW(q);
        volume += dx;
        for (unsigned i = 0; i < n; ++i) {
          eps[i] = fe_values[u].symmetric_gradient(i, q);
          div[i] = fe_values[u].divergence(i, q);
          val[i] = fe_values[u].value(i, q);
        }
        for (unsigned i = 0; i < n; ++i) {
          g_cell(i) += div[i] * dx;
          for (unsigned j = 0; j <= i; ++j) {
            k_cell(i, j) += (lambda * div[i] * div[j] + 2.0 * mu * (eps[i] * eps[j])) * dx;
            m_cell(i, j) += rho * (val[i] * val[j]) * dx;
          }
        }
      }
      for (unsigned i = 0; i < n; ++i)
        for (unsigned j = 0; j < i; ++j) {
          k_cell(j, i) = k_cell(i, j);
          m_cell(j, i) = m_cell(i, j);
        }
      cell->get_dof_indices(dofs);
      for (unsigned i = 0; i < n; ++i) {
        divergence_functional_(dofs[i]) += g_cell(i);
        for (unsigned j = 0; j < n; ++j) {
          stiffness_.add(dofs[i], dofs[j], k_cell(i, j));
          mass_.add(dofs[i], dofs[j], m_cell(i, j));
        }
      }
    }
    result_.volume = volume;
  }

  // One shift-and-invert ARPACK solve for the nev eigenvalues nearest sigma.
  // M-orthogonal projection onto the complement of the rigid motions: y -= sum z (z^T M y).
  void project_out_rigid(Vector<double>& y) const {
    for (std::size_t k = 0; k < rigid_.size(); ++k) y.add(-(y * mass_rigid_[k]), rigid_[k]);
  }

  // The six rigid motions u = t and u = w x (x - 0), interpolated (exactly: they are linear in
  // x and the space is isoparametric) and M-orthonormalised by two passes of Gram-Schmidt.
  void build_rigid_modes() {
    const std::size_t n = dof_handler_.n_dofs();
    Vector<double> scratch(n);
    for (int k = 0; k < 6; ++k) {
      Vector<double> z(n);
      VectorTools::interpolate(mapping_, dof_handler_, RigidMotion(k), z);
      for (int pass = 0; pass < 2; ++pass) project_out_rigid(z);
      mass_.vmult(scratch, z);
      const double norm = std::sqrt(z * scratch);
      z /= norm;
      scratch /= norm;
      rigid_.push_back(std::move(z));
      mass_rigid_.push_back(scratch);  // M z, kept for the projections
    }
  }

  EigenPairs solve_near(double sigma, unsigned nev) {
    unsigned n = static_cast<unsigned>(dof_handler_.n_dofs());
    if (nev + 1 >= n)
      throw InputError("count", "asks for " + std::to_string(nev) + " modes of a " + std::to_string(n) +
                                    "-DoF system", "fewer modes, or a finer mesh");
    auto t0 = std::chrono::steady_clock::now();
    SparseMatrix<double> shifted(sparsity_);
    shifted.copy_from(stiffness_);
    shifted.add(-sigma, mass_);
    SparseDirectUMFPACK inverse;
    inverse.initialize(shifted);
    result_.factorize_seconds += seconds_since(t0);

    t0 = std::chrono::steady_clock::now();
    // Start vector: seeded pseudo-random (reproducible), with the rigid motions projected out
    // when they are deflated; every operator application is projected again, which keeps the
    // Krylov space M-orthogonal to them up to rounding.
    int ido = 0, info = 1;
    char bmat[2] = "G";
    char which[3] = "LM";  // largest theta = eigenvalues nearest sigma
    double tol = options_.tolerance;
    const unsigned ncv_wanted = options_.arnoldi_vectors > 0 ? std::max(options_.arnoldi_vectors, nev + 2) : 2 * nev + 20;
    int ncv = static_cast<int>(std::min<unsigned>(n - 1, ncv_wanted));
    int ldv = static_cast<int>(n);
    std::vector<double> resid(n), v(static_cast<std::size_t>(ldv) * ncv), workd(3 * std::size_t(n));
    int lworkl = ncv * (ncv + 8);
    std::vector<double> workl(lworkl);
    std::vector<int> iparam(11, 0), ipntr(14, 0);
    iparam[0] = 1;  // exact shifts
    iparam[2] = static_cast<int>(options_.max_iterations);
    iparam[6] = 3;  // shift-invert mode
    unsigned nev_arpack = nev;
    Vector<double> x(n), y(n);
    {
      std::mt19937_64 rng(20261213);
      std::uniform_real_distribution<double> uni(-1.0, 1.0);
      for (unsigned i = 0; i < n; ++i) x[i] = uni(rng);
      project_out_rigid(x);
      std::copy(x.begin(), x.end(), resid.begin());
    }
    while (true) {
      dsaupd_(&ido, bmat, &n, which, &nev_arpack, &tol, resid.data(), &ncv, v.data(), &ldv, iparam.data(),
              ipntr.data(), workd.data(), workl.data(), &lworkl, &info);
      if (ido == -1 || ido == 1 || ido == 2) {
        double* in = &workd[ipntr[0] - 1];
        double* out = &workd[ipntr[1] - 1];
        std::copy(in, in + n, x.begin());
        if (ido == 2) {  // out = M in
          mass_.vmult(y, x);
        } else {         // out = (K - sigma M)^{-1} M in; for ido = 1, M in is given at ipntr[2]
          if (ido == 1) {
            const double* bx = &workd[ipntr[2] - 1];
            std::copy(bx, bx + n, y.begin());
          } else {
            mass_.vmult(y, x);
          }
          inverse.solve(y);
          project_out_rigid(y);
        }
        std::copy(y.begin(), y.end(), out);
        continue;
      }
      break;
    }
    if (info == 1)
      throw RunError("eigen solver: ARPACK did not converge in " + std::to_string(options_.max_iterations) +
                     " restarts (" + std::to_string(iparam[4]) + " of " + std::to_string(nev) +
                     " modes converged); raise the iteration limit or lower the count");
    if (info != 0) throw RunError("eigen solver: ARPACK dsaupd failed with info = " + std::to_string(info));
    if (iparam[4] < static_cast<int>(nev))
      throw RunError("eigen solver: only " + std::to_string(iparam[4]) + " of " + std::to_string(nev) +
                     " modes converged");

    int rvec = 1;
    char howmny = 'A';
    std::vector<int> select(ncv, 1);
    std::vector<double> d(nev), z(std::size_t(n) * nev);
    int ldz = static_cast<int>(n);
    double shift = sigma;
    dseupd_(&rvec, &howmny, select.data(), d.data(), z.data(), &ldz, &shift, bmat, &n, which, &nev_arpack, &tol,
            resid.data(), &ncv, v.data(), &ldv, iparam.data(), ipntr.data(), workd.data(), workl.data(), &lworkl,
            &info);
    if (info != 0) throw RunError("eigen solver: ARPACK dseupd failed with info = " + std::to_string(info));
    result_.eigen_seconds += seconds_since(t0);

    EigenPairs out;
    for (unsigned i = 0; i < nev; ++i) {
      out.values.push_back(d[i]);  // dseupd returns omega^2 = sigma + 1/theta
      Vector<double> vec(n);
      std::copy(z.begin() + std::size_t(i) * n, z.begin() + std::size_t(i + 1) * n, vec.begin());
      out.vectors.push_back(std::move(vec));
    }
    return out;
  }

  // Bottom of the spectrum with a small negative shift (K - sigma M is then positive definite
  // although K is singular), and, if asked, a window around the breathing frequency estimate of
  // the equal-volume Lamb sphere.  The two sets overlap, and either may hold only part of a
  // degenerate multiplet at its edge (a Krylov method sees one direction of an eigenspace at a
  // time), so they are merged by eigenvector, not by eigenvalue: each window vector is
  // M-orthogonalised against the kept vectors of (numerically) the same eigenvalue and kept if
  // more than half of it is new.
  void solve() {
    const double w2 = reference_omega2_;
    unsigned n_bottom = options_.n_lowest + 6;
    if (window_ == 0) {
      // Weyl's law estimate of the number of modes below 1.25 x the Lamb breathing frequency,
      // N(omega) ~ V omega^3 / (6 pi^2) (1 / v_p^3 + 2 / v_s^3), with 30 % margin.
      const double vp = options_.p_wave_speed;
      const double vs = vp * std::sqrt(shear_to_p_speed_ratio_squared(options_.poisson));
      const double w = 1.25 * std::sqrt(w2);
      const auto s = semi_axes(options_);
      const double V = 4.0 / 3.0 * constants::pi * s[0] * s[1] * s[2];
      const double weyl = V * w * w * w / (6.0 * constants::pi * constants::pi) * (1.0 / (vp * vp * vp) + 2.0 / (vs * vs * vs));
      n_bottom = std::max(n_bottom, static_cast<unsigned>(1.3 * weyl) + 6);
    }
    if (options_.deflate_rigid_modes) {
      if (rigid_.empty()) build_rigid_modes();
      n_bottom -= 6;
    }
    EigenPairs bottom = solve_near(-0.01 * w2, n_bottom);
    values_ = bottom.values;
    vectors_ = std::move(bottom.vectors);
    // The deflated rigid motions join the spectrum with their Rayleigh quotient z^T K z
    // (rounding-level) as eigenvalue; postprocess() checks their residual like any other pair.
    Vector<double> kz(dof_handler_.n_dofs());
    for (const auto& z : rigid_) {
      stiffness_.vmult(kz, z);
      values_.push_back(z * kz);
      vectors_.push_back(z);
    }
    if (window_ > 0) {
      EigenPairs window = solve_near(0.98 * w2, window_);
      const std::size_t n = dof_handler_.n_dofs();
      Vector<double> mw(n);
      for (std::size_t i = 0; i < window.values.size(); ++i) {
        Vector<double> w = window.vectors[i];
        const double lw = window.values[i];
        for (std::size_t k = 0; k < values_.size(); ++k) {
          if (std::fabs(values_[k] - lw) > 1e-6 * std::max(std::fabs(lw), w2)) continue;
          mass_.vmult(mw, vectors_[k]);
          w.add(-(w * mw), vectors_[k]);
        }
        mass_.vmult(mw, w);
        const double left = w * mw;  // M-norm^2 of the new part (window vectors have norm 1)
        if (left > 0.5) {
          w /= std::sqrt(left);
          values_.push_back(lw);
          vectors_.push_back(std::move(w));
        }
      }
    }
    std::vector<std::size_t> order(values_.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [this](std::size_t a, std::size_t b) { return values_[a] < values_[b]; });
    std::vector<double> v;
    std::vector<Vector<double>> x;
    for (auto i : order) {
      v.push_back(values_[i]);
      x.push_back(std::move(vectors_[i]));
    }
    values_ = std::move(v);
    vectors_ = std::move(x);
  }

  // Residuals, rigid-body recognition and the participations that identify the breathing mode.
  void postprocess() {
    const std::size_t n = dof_handler_.n_dofs();
    // r(x) = x interpolated; exact in the isoparametric space (mapping degree = FE degree).
    Vector<double> position(n), m_position(n);
    VectorTools::interpolate(mapping_, dof_handler_, Functions::IdentityFunction<dim>(), position);
    mass_.vmult(m_position, position);
    const double r_norm2 = position * m_position;
    const double bulk = bulk_modulus(lame_);
    const double w2 = reference_omega2_;
    Vector<double> kx(n), mx(n);
    double worst = 0.0;
    for (std::size_t i = 0; i < values_.size(); ++i) {
      const Vector<double>& u = vectors_[i];
      FemMode m;
      m.omega_squared = values_[i];
      m.frequency_hz = std::sqrt(std::max(values_[i], 0.0)) / constants::two_pi;
      stiffness_.vmult(kx, u);
      mass_.vmult(mx, u);
      const double um = u * mx;  // 1 for ARPACK's M-orthonormal vectors; kept for safety
      Vector<double> r(kx);
      r.add(-values_[i], mx);
      m.relative_residual = r.l2_norm() / (std::max(std::fabs(values_[i]), w2) * mx.l2_norm());
      worst = std::max(worst, m.relative_residual);
      // Rigid motions have omega^2 = 0 up to rounding (they lie exactly in the isoparametric
      // space); 1e-6 of the breathing estimate is far below the lowest elastic mode (~0.3).
      m.rigid = std::fabs(values_[i]) < 1e-6 * w2;
      if (!m.rigid) {
        const double g = divergence_functional_ * u;
        const double strain_energy = u * kx;  // = omega^2 u^T M u
        m.volumetric_participation = bulk * g * g / (result_.volume * strain_energy);
      }
      const double p = u * m_position;
      m.radial_participation = p * p / (um * r_norm2);
      result_.modes.push_back(m);
    }
    // ARPACK's tolerance is on the Ritz values of the shifted-inverted operator; 1e-6 on the
    // residual of the original pencil is a loose, solver-independent acceptance check.
    if (worst > 1e-6)
      throw RunError("eigen solver: residual check failed (worst relative residual " + format_number(worst) +
                     " > 1e-6)");
    double best = -1.0;
    for (std::size_t i = 0; i < result_.modes.size(); ++i) {
      const auto& m = result_.modes[i];
      if (m.rigid) {
        ++result_.n_rigid;
        continue;
      }
      if (result_.lowest_elastic_index < 0) result_.lowest_elastic_index = static_cast<int>(i);
      if (m.volumetric_participation > best) {
        best = m.volumetric_participation;
        result_.breathing_index = static_cast<int>(i);
      }
    }
    if (result_.n_rigid != 6)
      throw RunError("eigen solver: found " + std::to_string(result_.n_rigid) +
                     " rigid-body modes instead of 6 (mesh too coarse or solver failure)");
    if (result_.breathing_index < 0) throw RunError("eigen solver: no elastic mode was computed");
    result_.breathing_participation = best;
    // The participations of all elastic modes sum to 1: with M-orthonormal modes u_i,
    // sum_i K (d.u_i)^2 / (V omega_i^2) = (K / V) d^T K^+ d, and d^T K^+ d is the volume change
    // under a unit uniform pressure, V / K (a uniform strain, exactly representable here).
    result_.participation_sum = 0.0;
    for (const auto& m : result_.modes)
      if (!m.rigid) result_.participation_sum += m.volumetric_participation;
  }

  // One VTU with every computed mode as a displacement field "mode_NNN", plus copies named
  // "breathing" and "lowest", on curved patches of the mapping's degree.
  void output_results() {
    DataOut<dim> data_out;
    data_out.attach_dof_handler(dof_handler_);
    const std::vector<DataComponentInterpretation::DataComponentInterpretation> vec(
        dim, DataComponentInterpretation::component_is_part_of_vector);
    auto add = [&](const Vector<double>& u, const std::string& name) {
      data_out.add_data_vector(u, std::vector<std::string>(dim, name), DataOut<dim>::type_dof_data, vec);
    };
    add(vectors_[result_.breathing_index], "breathing");
    add(vectors_[result_.lowest_elastic_index], "lowest");
    for (std::size_t i = 0; i < vectors_.size(); ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "mode_%03zu", i);
      add(vectors_[i], name);
    }
    data_out.build_patches(mapping_, options_.fe_degree, DataOut<dim>::curved_inner_cells);
    const std::string tmp = options_.vtu_file + ".tmp";
    {
      std::ofstream out(tmp);
      if (!out) throw RunError("cannot write " + options_.vtu_file);
      data_out.write_vtu(out);
      if (!out) throw RunError("writing " + options_.vtu_file + " failed");
    }
    if (std::rename(tmp.c_str(), options_.vtu_file.c_str()) != 0)
      throw RunError("cannot rename " + tmp + " to " + options_.vtu_file);
  }

  const FemModalOptions options_;
  Triangulation<dim> triangulation_;
  FESystem<dim> fe_;
  MappingQ<dim> mapping_;
  DoFHandler<dim> dof_handler_;
  Lame lame_;
  double reference_omega2_ = 1.0;
  unsigned window_ = 0;  // current window (options_.n_window, doubled while widening)
  SparsityPattern sparsity_;
  SparseMatrix<double> stiffness_, mass_;
  Vector<double> divergence_functional_;
  std::vector<Vector<double>> rigid_, mass_rigid_;
  std::vector<double> values_;
  std::vector<Vector<double>> vectors_;
  FemModalResult result_;
};

}  // namespace

FemModalResult solve_fem_modes(const FemModalOptions& options) {
  validate(options);
  try {
    ElasticModalSolver solver(options);
    return solver.run();
  } catch (const InputError&) {
    throw;
  } catch (const RunError&) {
    throw;
  } catch (const std::exception& e) {
    // deal.II and UMFPACK report failures as exceptions of their own.
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    throw RunError("eigen solver: " + what);
  }
}

}  // namespace rubblequake::modal
