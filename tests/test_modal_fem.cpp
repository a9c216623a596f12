// deal.II elastic eigenmodes of a traction-free sphere against Lamb's exact solution, the six
// rigid-body modes, identification of the breathing mode by character, and the input checks.
// Mesh: the 7-cell ball refined once (56 cells), FE_Q(2)^3 with MappingQ(2), 1551 DoFs: it
// solves in ~2 s on one core.  Measured errors on this mesh (docs/modal.md, convergence
// table): breathing mode 0.074 %, lowest mode 0.19 %; Q2 eigenvalue errors fall as h^4, so the
// 0.5 % tolerance below (the accuracy target, half its 1 % bound for the test) is met
// with a factor ~7 to spare for the breathing mode and ~2.6 for the lowest.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "rubblequake/core/errors.h"
#include "rubblequake/modal/fem_modes.h"
#include "rubblequake/modal/lamb.h"
#include "rubblequake/modal/seismic_frequency.h"

using namespace rubblequake::modal;
using rubblequake::InputError;

namespace {
FemModalOptions coarse_sphere() {
  FemModalOptions o;
  o.shape = BodyShape::Sphere;
  o.axes = {324.0, 324.0, 324.0};  // full lengths: R = 162 m
  o.p_wave_speed = 8.0;
  o.poisson = 0.25;
  o.density = 1900.0;
  o.fe_degree = 2;
  o.refinements = 1;
  o.n_lowest = 10;
  o.n_window = 30;
  return o;
}
const FemModalResult& coarse_result() {
  static const FemModalResult r = solve_fem_modes(coarse_sphere());
  return r;
}
}  // namespace

// Lamb's 0S0 for nu = 1/4: f0 = 0.40798 v_p / R = 0.020147 Hz for v_p = 8 m/s, R = 162 m.
TEST(FemSphere, BreathingFrequencyMatchesLambWithinHalfAPercent) {
  const auto& r = coarse_result();
  const double lamb = lamb_breathing_frequency(8.0, 162.0, 0.25);
  EXPECT_NEAR(r.breathing_frequency(), lamb, 5e-3 * lamb);
  // The Rayleigh-Ritz (conforming Galerkin) eigenvalue is an upper bound of the exact one, up
  // to the geometry error of the curved boundary (volume error 0.2 % here); with MappingQ2 it
  // still lies above: a sign check that the mode is the discretised 0S0 and not a neighbour.
  EXPECT_GT(r.breathing_frequency(), lamb);
}

// The lowest elastic mode of the sphere is the toroidal quadrupole 0T2 (eta = 2.5011), which
// for nu = 1/4 lies below 0S2 (2.6399) and far below 0S0: "first" and "breathing" differ.
TEST(FemSphere, LowestModeIsToroidalQuadrupoleNotTheBreathingMode) {
  const auto& r = coarse_result();
  const double lowest = lowest_sphere_frequency(8.0, 162.0, 0.25);
  EXPECT_NEAR(r.lowest_frequency(), lowest, 5e-3 * lowest);
  EXPECT_LT(r.lowest_elastic_index, r.breathing_index);
  EXPECT_LT(r.lowest_frequency(), 0.6 * r.breathing_frequency());
  // 0S2 of the FEM (the second quintuplet) lies below the breathing mode too (docs/paper-reproduction.md, checked item 2).
  EXPECT_LT(quadrupole_frequency(8.0, 162.0, 0.25), r.breathing_frequency());
}

// Exactly six rigid motions (3 translations, 3 rotations), all with omega^2 ~ 0.  They lie in
// the isoparametric FE space, so omega^2 is rounding noise: |omega^2| < 1e-10 of the breathing
// omega^2 (measured ~1e-16); the detection threshold in the solver is 1e-6.
TEST(FemSphere, SixRigidModesNearZeroAndSkipped) {
  const auto& r = coarse_result();
  EXPECT_EQ(r.n_rigid, 6);
  const double w2 = std::pow(2 * M_PI * r.breathing_frequency(), 2);
  int seen = 0;
  for (const auto& m : r.modes) {
    if (!m.rigid) continue;
    ++seen;
    EXPECT_LT(std::fabs(m.omega_squared), 1e-10 * w2);
    EXPECT_EQ(m.volumetric_participation, 0.0);
  }
  EXPECT_EQ(seen, 6);
  EXPECT_FALSE(r.modes[r.lowest_elastic_index].rigid);
  for (int i = 0; i < r.lowest_elastic_index; ++i) EXPECT_TRUE(r.modes[i].rigid);
}

// The breathing mode is found by character: on a sphere only n = 0 modes change the volume
// (int div u = int u.n dS vanishes for every Y_n with n >= 1), so 0S0 has a large volumetric
// participation and every other mode below it ~0 (the cubic symmetry of the mesh leaves them
// below 1e-3 here).  Its radial projection is large too: u = j1(k r) is close to u = x.
TEST(FemSphere, BreathingModeIdentifiedByVolumetricParticipation) {
  const auto& r = coarse_result();
  const auto& b = r.modes[r.breathing_index];
  EXPECT_GT(b.volumetric_participation, 0.5);
  EXPECT_LE(b.volumetric_participation, 1.0);
  EXPECT_GT(b.radial_participation, 0.9);
  for (int i = 0; i < static_cast<int>(r.modes.size()); ++i) {
    if (i == r.breathing_index) continue;
    if (r.modes[i].frequency_hz < b.frequency_hz) {
      EXPECT_LT(r.modes[i].volumetric_participation, 1e-3) << i;
    }
  }
  // More than 20 elastic modes lie below 0S0 (0T2, 0S2, 0S1, 0T3, 0S3: 27 for nu = 1/4), so
  // picking by rank would be wrong.
  EXPECT_GT(r.breathing_index - r.n_rigid, 20);
}

// Without deflation ARPACK must find the six zero eigenvalues itself among the lowest modes,
// and they must be recognised by |omega^2| (threshold 1e-6 of the Lamb estimate; measured
// ~1e-16).  Mesh of 7 cells (237 DoFs): the rigid motions are exact on any mesh.
TEST(FemSphere, SolverFindsTheSixRigidModesWithoutDeflation) {
  FemModalOptions o = coarse_sphere();
  o.refinements = 0;
  o.deflate_rigid_modes = false;
  o.n_window = 0;
  const FemModalResult r = solve_fem_modes(o);
  EXPECT_EQ(r.n_rigid, 6);
  const double w2 = std::pow(2 * M_PI * r.breathing_frequency(), 2);
  for (int i = 0; i < 6; ++i) EXPECT_LT(std::fabs(r.modes[i].omega_squared), 1e-10 * w2);
  EXPECT_GT(r.modes[6].omega_squared, 0.1 * w2);  // then the elastic spectrum starts (0T2 ~ 0.32 w2)
}

// The discrete breathing mode has the character of Lamb's exact one: volumetric participation
// 0.7665 and radial participation 0.9720 for nu = 1/4 (lamb_breathing_character, a 1-D
// quadrature of u = j1(k r), independent of the FEM).  Both are ratios of quadratic forms of
// the mode, so their error is of the order of the eigenvector error, ~h^3 for Q2: measured
// 1e-4 on this mesh; tolerance 2e-3.
TEST(FemSphere, BreathingModeHasLambsCharacter) {
  const auto& b = coarse_result().modes[coarse_result().breathing_index];
  const BreathingModeCharacter exact = lamb_breathing_character(0.25);
  EXPECT_NEAR(b.volumetric_participation, exact.volumetric_participation, 2e-3);
  EXPECT_NEAR(b.radial_participation, exact.radial_participation, 2e-3);
}

// Every reported pair passed the solver's own residual check (1e-6); in practice ~1e-13.
TEST(FemSphere, EigenpairResidualsAreSmall) {
  for (const auto& m : coarse_result().modes) EXPECT_LT(m.relative_residual, 1e-9);
}

// Frequencies scale as v_p / R at fixed nu (density drops out): the FEM on the same mesh
// shape with R -> 2R and v_p -> 3 v_p gives 1.5 times the frequency to rounding (1e-8: the
// ARPACK tolerance of 1e-10 on Ritz values, with margin).
TEST(FemSphere, FrequencyScalesAsVpOverRAndIgnoresDensity) {
  FemModalOptions o = coarse_sphere();
  o.refinements = 0;  // the scaling is exact on any mesh
  const double f1 = solve_fem_modes(o).breathing_frequency();
  o.axes = {648.0, 648.0, 648.0};  // R = 324 m
  o.p_wave_speed = 24.0;
  o.density = 3200.0;
  const double f2 = solve_fem_modes(o).breathing_frequency();
  EXPECT_NEAR(f2 / f1, 1.5, 1e-8);
}

// Ellipsoid path, volume-preserving stretch (a, b, c) = R (1 + e, 1, 1/(1 + e)).  Perturbation
// theory: the simple eigenvalue 0S0 shifts only at second order in e (the first-order term is
// the average of a Y_2 boundary displacement over the sphere, which vanishes), whereas the
// degenerate 0T2 quintuplet splits at first order.  On the same mesh as the sphere (so that the
// discretisation error, 0.07 %, cancels) we measure shifts of 0S0 of -0.10 % (e = 0.05) and
// -0.30 % (e = 0.1) against a first-order scale of e = 5 % and 10 %; the lowest mode moves by -5 %
// and -10 %.  Assertions: |shift of 0S0| < 0.5 % (a tenth of the first-order scale at e = 0.05),
// the lowest mode drops by more than 0.5 e (half its measured first-order rate of ~1 e), and the volumetric
// character is kept (P_vol > 0.6 against 0.77 on the sphere).
TEST(FemEllipsoid, BreathingModeShiftsAtSecondOrderLowestModeAtFirstOrder) {
  const auto& sphere = coarse_result();
  for (double e : {0.05, 0.1}) {
    FemModalOptions o = coarse_sphere();
    o.shape = BodyShape::Ellipsoid;
    o.axes = {324.0 * (1 + e), 324.0, 324.0 / (1 + e)};  // full lengths 2 R (1 + e, 1, 1/(1 + e))
    const FemModalResult r = solve_fem_modes(o);
    EXPECT_EQ(r.n_rigid, 6);
    EXPECT_NEAR(r.breathing_frequency(), sphere.breathing_frequency(), 5e-3 * sphere.breathing_frequency()) << e;
    EXPECT_LT(r.lowest_frequency(), (1.0 - 0.5 * e) * sphere.lowest_frequency()) << e;
    EXPECT_GT(r.modes[r.breathing_index].volumetric_participation, 0.6) << e;
    // The FE volume converges to the ellipsoid's 4/3 pi abc = the sphere's (0.2 % geometry error).
    EXPECT_NEAR(r.volume, 4.0 / 3.0 * M_PI * 162.0 * 162.0 * 162.0, 3e-3 * r.volume);
  }
}

// An elongated body: the Itokawa-shaped ellipsoid (full axes 535 x 294 x 209 m), the 7-cell
// ball mesh mapped onto it, Q2 (237 DoFs, well under a second per solve).  Its breathing-like
// mode (0.0244 Hz on this mesh, 0.0232 Hz two refinements finer) carries 0.38 of the volumetric
// compliance, the modes below it at most 0.095.  A window of 4 modes around the Lamb estimate
// (0.0204 Hz) misses it; without the participation bound the best of the narrow set, the
// 0.0090 Hz mode of almost pure shear (0.095), was returned as "breathing" without a word.  With
// the bound the search widens and must return the mode a window of 30 finds (same pencil, same
// shift: the eigenpairs agree to the ARPACK tolerance, 1e-6 relative is generous).
namespace {
FemModalOptions coarse_itokawa() {
  FemModalOptions o = coarse_sphere();
  o.shape = BodyShape::Ellipsoid;
  o.axes = {535.0, 294.0, 209.0};
  o.refinements = 0;
  o.n_lowest = 4;
  return o;
}
}  // namespace

TEST(FemEllipsoid, ItokawaBreathingModeIsFoundByWideningTheSearch) {
  FemModalOptions o = coarse_itokawa();
  const FemModalResult wide = solve_fem_modes(o);
  EXPECT_EQ(wide.widenings, 0);
  EXPECT_EQ(wide.window_used, 30u);
  EXPECT_GE(wide.breathing_participation, o.min_breathing_participation);
  EXPECT_DOUBLE_EQ(wide.breathing_participation, wide.modes[wide.breathing_index].volumetric_participation);
  // The participations of all elastic modes sum to 1 (FemModalOptions::min_breathing_participation),
  // so any computed subset sums to at most 1 (1e-9: rounding of ~40 terms).
  EXPECT_LE(wide.participation_sum, 1.0 + 1e-9);
  EXPECT_GT(wide.participation_sum, wide.breathing_participation);

  o.n_window = 4;
  const FemModalResult narrow = solve_fem_modes(o);
  EXPECT_GT(narrow.widenings, 0);
  EXPECT_GT(narrow.window_used, 4u);
  EXPECT_NEAR(narrow.breathing_frequency(), wide.breathing_frequency(), 1e-6 * wide.breathing_frequency());
  EXPECT_NEAR(narrow.breathing_participation, wide.breathing_participation, 1e-6);

  // The defect the bound fixes: with the check off the narrow search returns a mode below a
  // third of the breathing frequency that carries less than the bound.
  o.min_breathing_participation = 0.0;
  const FemModalResult unchecked = solve_fem_modes(o);
  EXPECT_EQ(unchecked.widenings, 0);
  EXPECT_LT(unchecked.breathing_frequency(), 0.5 * wide.breathing_frequency());
  EXPECT_LT(unchecked.breathing_participation, 0.15);
}

// A bound no mode of the Itokawa ellipsoid reaches is a run error after the widening (which
// is capped), and it says why.
TEST(FemEllipsoid, UnreachableParticipationBoundIsRunError) {
  FemModalOptions o = coarse_itokawa();
  o.min_breathing_participation = 0.9;
  o.max_window = 60;
  try {
    solve_fem_modes(o);
    FAIL() << "a breathing mode below the bound was accepted";
  } catch (const rubblequake::RunError& e) {
    EXPECT_NE(std::string(e.what()).find("below the bound"), std::string::npos) << e.what();
  }
  o.min_breathing_participation = 1.5;
  EXPECT_THROW(solve_fem_modes(o), InputError);
}

// seismic_frequency: the three choices of the pipeline's f.
TEST(SeismicFrequency, PaperLambAndFemChoices) {
  SeismicFrequencyInputs in;
  EXPECT_DOUBLE_EQ(seismic_frequency(FrequencyChoice::Paper, in), 0.0197);
  const double R = equal_volume_radius(535.0, 294.0, 209.0);
  EXPECT_DOUBLE_EQ(seismic_frequency(FrequencyChoice::LambEqualVolume, in), lamb_breathing_frequency(8.0, R, 0.25));
  in.full_axes = {324.0, 324.0, 324.0};
  in.fem_refinements = 1;
  in.fem_degree = 2;
  const double f = seismic_frequency(FrequencyChoice::FemBreathing, in);
  EXPECT_NEAR(f, lamb_breathing_frequency(8.0, 162.0, 0.25), 5e-3 * f);  // as above
}

TEST(FemInput, RejectsBadParametersWithNamedErrors) {
  auto expect_param = [](FemModalOptions o, const std::string& name) {
    try {
      solve_fem_modes(o);
      ADD_FAILURE() << name << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.parameter(), name);
    }
  };
  FemModalOptions o = coarse_sphere();
  o.poisson = 0.5;
  expect_param(o, "poisson");
  o = coarse_sphere();
  o.poisson = -1.0;
  expect_param(o, "poisson");
  o = coarse_sphere();
  o.p_wave_speed = 0.0;
  expect_param(o, "vp");
  o = coarse_sphere();
  o.axes = {-2.0, -2.0, -2.0};
  expect_param(o, "radius");
  o = coarse_sphere();
  o.shape = BodyShape::Ellipsoid;
  o.axes = {200.0, 0.0, 100.0};
  expect_param(o, "axes");
  o = coarse_sphere();
  o.refinements = 9;
  expect_param(o, "refinements");
  o = coarse_sphere();
  o.refinements = 0;
  o.n_lowest = 300;  // more modes than the 237-DoF coarse system holds
  expect_param(o, "count");
}

// A solver that is not allowed to converge reports RunError, not a silent partial result:
// a Lanczos basis of only nev + 2 vectors and a single restart cannot resolve 16 modes.
TEST(FemInput, NonConvergedEigenSolveIsRunError) {
  FemModalOptions o = coarse_sphere();
  o.refinements = 0;
  o.max_iterations = 1;
  o.arnoldi_vectors = 1;  // raised to nev + 2 by the solver
  try {
    solve_fem_modes(o);
    ADD_FAILURE() << "no error";
  } catch (const rubblequake::RunError& e) {
    EXPECT_NE(std::string(e.what()).find("did not converge"), std::string::npos) << e.what();
  }
}
