// Validation of the FEM eigenmodes: the sphere's breathing and lowest modes against Lamb under
// refinement (h and p), and the Itokawa-like ellipsoid's breathing-like and lowest modes
// against the equal-volume sphere and the paper's 0.0197 Hz.  Prints markdown tables (the ones
// in docs/modal.md).  Usage:
//   modal_convergence [sphere|ellipsoid|all] [ref,deg ...]   e.g. modal_convergence sphere 1,2 2,2
// Without configurations it runs the default list of each table; VTU of the ellipsoid's modes
// is written to modal_ellipsoid.vtu in the working directory.
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "rubblequake/modal/fem_modes.h"
#include "rubblequake/modal/lamb.h"

using namespace rubblequake::modal;

namespace {
constexpr double vp = 8.0, nu = 0.25;

void sphere_table(const std::vector<std::pair<unsigned, unsigned>>& configs) {
  const double R = 162.0;
  const double f0 = lamb_breathing_frequency(vp, R, nu), fl = lowest_sphere_frequency(vp, R, nu);
  std::printf("Sphere R = %g m, v_p = %g m/s, nu = %g: Lamb 0S0 = %.7f Hz, 0T2 (lowest) = %.7f Hz\n\n", R, vp, nu,
              f0, fl);
  std::printf("| refinements | degree | cells | DoFs | h_max (m) | f_breathing (Hz) | error | f_lowest (Hz) | error | vol. part. | time (s) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (auto [ref, deg] : configs) {
    FemModalOptions o;
    o.axes = {2 * R, 2 * R, 2 * R};  // full lengths: the diameter
    o.refinements = ref;
    o.fe_degree = deg;
    const FemModalResult r = solve_fem_modes(o);
    std::printf("| %u | %u | %zu | %zu | %.1f | %.7f | %+.4f %% | %.7f | %+.4f %% | %.4f | %.1f |\n", ref, deg, r.n_cells,
                r.n_dofs, r.max_cell_diameter, r.breathing_frequency(), 100 * (r.breathing_frequency() / f0 - 1),
                r.lowest_frequency(), 100 * (r.lowest_frequency() / fl - 1),
                r.modes[r.breathing_index].volumetric_participation,
                r.setup_seconds + r.factorize_seconds + r.eigen_seconds);
    std::fflush(stdout);
  }
}

void ellipsoid_table(const std::vector<std::pair<unsigned, unsigned>>& configs) {
  const double a = 535.0, b = 294.0, c = 209.0;
  const double R = equal_volume_radius(a, b, c);
  const double f0 = lamb_breathing_frequency(vp, R, nu), fl = lowest_sphere_frequency(vp, R, nu);
  std::printf("\nEllipsoid %g x %g x %g m (equal-volume R = %.2f m): Lamb 0S0 = %.7f Hz, lowest = %.7f Hz, paper 0.0197 Hz\n\n",
              a, b, c, R, f0, fl);
  for (std::size_t k = 0; k < configs.size(); ++k) {
    auto [ref, deg] = configs[k];
    FemModalOptions o;
    o.shape = BodyShape::Ellipsoid;
    o.axes = {a, b, c};
    o.refinements = ref;
    o.fe_degree = deg;
    o.n_lowest = 20;
    o.n_window = 60;
    if (k + 1 == configs.size()) o.vtu_file = "modal_ellipsoid.vtu";
    const FemModalResult r = solve_fem_modes(o);
    std::printf("refinements %u, degree %u: %zu cells, %zu DoFs, %.1f s; breathing-like %.7f Hz (%+.2f %% vs Lamb equal "
                "volume, %+.2f %% vs paper), lowest %.7f Hz\n",
                ref, deg, r.n_cells, r.n_dofs, r.setup_seconds + r.factorize_seconds + r.eigen_seconds,
                r.breathing_frequency(), 100 * (r.breathing_frequency() / f0 - 1),
                100 * (r.breathing_frequency() / 0.0197 - 1), r.lowest_frequency());
    std::printf("  lowest elastic modes (Hz):");
    int shown = 0;
    for (const auto& m : r.modes)
      if (!m.rigid && shown++ < 8) std::printf(" %.6f", m.frequency_hz);
    std::printf("\n  modes with volumetric participation > 0.01:\n");
    std::printf("  | f (Hz) | f / f_Lamb | vol. part. | radial part. |\n  |---|---|---|---|\n");
    for (const auto& m : r.modes) {
      if (m.rigid) continue;
      if (m.volumetric_participation > 0.01)
        std::printf("  | %.6f | %.4f | %.4f | %.4f |\n", m.frequency_hz, m.frequency_hz / f0, m.volumetric_participation,
                    m.radial_participation);
    }
    std::fflush(stdout);
  }
}
}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "all";
  std::vector<std::pair<unsigned, unsigned>> configs;
  for (int i = 2; i < argc; ++i) {
    unsigned r = 0, d = 0;
    if (std::sscanf(argv[i], "%u,%u", &r, &d) != 2) {
      std::fprintf(stderr, "modal_convergence: bad configuration '%s' (want ref,deg)\n", argv[i]);
      return 2;
    }
    configs.emplace_back(r, d);
  }
  try {
    if (what == "sphere" || what == "all")
      sphere_table(configs.empty() ? std::vector<std::pair<unsigned, unsigned>>{{0, 2}, {1, 2}, {2, 2}, {0, 3}, {1, 3}, {1, 4}}
                                   : configs);
    if (what == "ellipsoid" || what == "all")
      ellipsoid_table(configs.empty() ? std::vector<std::pair<unsigned, unsigned>>{{1, 2}, {2, 2}, {1, 3}} : configs);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "modal_convergence: %s\n", e.what());
    return 1;
  }
  return 0;
}
