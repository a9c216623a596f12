#pragma once
// Finite-element elastic eigenmodes of a traction-free homogeneous body (sphere or triaxial
// ellipsoid): the generalised eigenproblem K u = omega^2 M u of linear elasticity, solved with
// deal.II (FE_Q(p)^3 on a curved hexahedral ball mesh, MappingQ(p)) and ARPACK in
// shift-and-invert mode with an UMFPACK factorisation of K - sigma M.
//
// This header is deal.II-free: plain options in, plain results out.  The implementation is in
// fem_modes.cpp (the only translation unit of the stage that includes deal.II).
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "rubblequake/core/properties.h"
#include "rubblequake/modal/material.h"

namespace rubblequake::modal {

enum class BodyShape { Sphere, Ellipsoid };

struct FemModalOptions {
  BodyShape shape = BodyShape::Sphere;
  /// Full lengths (m) of the principal axes along x, y, z (Body::axes, meshes::MeshSpec::axes);
  /// for a sphere all three are its diameter.
  std::array<double, 3> axes{324.0, 324.0, 324.0};
  double p_wave_speed = SeismicProperties{}.p_wave_speed;  ///< v_p = sqrt((lambda + 2 mu) / rho), m/s
  double poisson = default_poisson_ratio;  ///< nu in (-1, 0.5) (material.h)
  double density = Body{}.bulk_density;  ///< kg/m^3 (the frequencies do not depend on it at fixed v_p, nu)

  unsigned fe_degree = 3;     ///< polynomial degree of FE_Q and of MappingQ (1 ... 4)
  unsigned refinements = 1;   ///< global refinements of the 7-cell ball mesh (0 ... 5)
  /// If > 0 (m): refine until the largest cell diameter is at most this (overrides refinements).
  double max_cell_size = 0.0;

  /// Elastic modes wanted from the bottom of the spectrum (the six rigid modes come on top).
  unsigned n_lowest = 10;
  /// Modes computed nearest to the breathing frequency of the equal-volume Lamb sphere, where
  /// the breathing(-like) mode is searched by its volumetric participation (0: bottom only, and
  /// the bottom solve is then widened to reach 1.25 x that frequency).
  unsigned n_window = 30;
  /// Least volumetric participation the breathing mode must have.  The participations of all
  /// elastic modes sum to 1 (a uniform pressure's volume change, V/K, split over the modes), so
  /// this is the share of the body's volumetric compliance the returned mode must carry.  On a
  /// sphere 0S0 carries 0.77 (nu = 0.25); on the Itokawa-shaped ellipsoid (535 x 294 x 209 m)
  /// the breathing-like mode carries 0.22-0.38 (Q2, 0-2 refinements) and no mode below it more
  /// than 0.095.  If the
  /// best computed mode is below the bound, the window around the Lamb estimate is doubled
  /// (from 30 if it was 0) up to max_window modes; still below: RunError.  0 disables the check.
  double min_breathing_participation = 0.15;
  unsigned max_window = 480;  ///< largest window the widening may reach
  /// ARPACK relative tolerance on the Ritz values.
  double tolerance = 1e-10;
  /// Maximum ARPACK restarts before RunError.
  unsigned max_iterations = 1000;
  /// Lanczos basis size per solve (0: automatic, 2 x modes + 20).
  unsigned arnoldi_vectors = 0;
  /// The six rigid motions (translations, rotations about the centre) are built explicitly,
  /// checked to lie in the kernel of K (|K r| ~ 0: "recognised") and deflated from the
  /// iteration, so that ARPACK cannot miss one of the six-fold zero eigenvalue.  With false
  /// ARPACK computes them like any other mode and they are recognised by |omega^2| < 1e-6 of
  /// the Lamb estimate (kept to test that the solver finds them on its own).
  bool deflate_rigid_modes = true;

  /// If not empty: write the computed mode shapes to this .vtu file (ParaView).
  std::string vtu_file;
};

struct FemMode {
  double frequency_hz = 0.0;  ///< sqrt(max(omega^2, 0)) / (2 pi)
  double omega_squared = 0.0; ///< eigenvalue, 1/s^2
  /// Fraction of the mode's strain energy that is mean volume change,
  /// K (int div u dV)^2 / (V u^T K u), in [0, 1]: 1 for uniform dilatation, 0 for pure shear.
  double volumetric_participation = 0.0;
  /// Share of the radial field r(x) = x carried by the mode, (u^T M r)^2 / ((u^T M u)(r^T M r));
  /// sums to 1 over all modes.
  double radial_participation = 0.0;
  double relative_residual = 0.0;  ///< |K u - omega^2 M u| / (max(omega^2, omega_ref^2) |M u|)
  bool rigid = false;             ///< one of the six zero-frequency rigid-body modes
};

struct FemModalResult {
  std::vector<FemMode> modes;  ///< ascending frequency, rigid modes included and flagged
  int breathing_index = -1;    ///< mode with the largest volumetric participation
  double breathing_participation = 0.0;  ///< its volumetric participation (>= the bound)
  double participation_bound = 0.0;      ///< FemModalOptions::min_breathing_participation
  /// Sum of the volumetric participations of the computed elastic modes (<= 1; the rest is
  /// carried by modes not computed).  A mode not computed can carry at most 1 - this.
  double participation_sum = 0.0;
  unsigned window_used = 0;    ///< window of the final search (> n_window if it was widened)
  int widenings = 0;           ///< number of times the window was doubled
  int lowest_elastic_index = -1;
  int n_rigid = 0;
  std::size_t n_dofs = 0, n_cells = 0;
  unsigned refinements = 0, fe_degree = 0;
  double max_cell_diameter = 0.0;  ///< m
  double volume = 0.0;             ///< FE volume of the body, m^3
  double setup_seconds = 0.0, factorize_seconds = 0.0, eigen_seconds = 0.0;

  double breathing_frequency() const { return modes.at(static_cast<std::size_t>(breathing_index)).frequency_hz; }
  double lowest_frequency() const { return modes.at(static_cast<std::size_t>(lowest_elastic_index)).frequency_hz; }
};

/// Solves the eigenproblem.  InputError for bad options (naming the parameter and the allowed
/// range), RunError if ARPACK does not converge or a computed pair fails the residual check.
FemModalResult solve_fem_modes(const FemModalOptions& options);

}  // namespace rubblequake::modal
