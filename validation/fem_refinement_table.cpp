// The finite-element refinement table of docs/fem-diffusion.md: the FEM diffusion solver (Q1/Q2
// hexahedra, P2 tetrahedra from Gmsh) against the closed-form cuboid (eq. 2.4) on the small test
// box, at three receivers 2-3.6 sigma from the source, under refinement (~2 min).
//   build/bin/fem_refinement_table
// Rows: mesh, h (h0 near the source), DoFs, max relative error from the peak on over the three
// receivers, and the same for the peak value alone, and the solve's wall time.  It prints a table
// and asserts nothing: the convergence the tests assert is in test_fem_diffusion (FemConvergence.*).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "../tests/fem_small_box.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/diffusion/cuboid_signal.h"
#include "rubblequake/diffusion/fem/fem_diffusion.h"
#include "rubblequake/diffusion/metrics.h"
#include "rubblequake/meshes/meshes.h"

using namespace rubblequake;
using namespace rubblequake::diffusion;

namespace {
const Cuboid kBox = rq_test::kSmallBox;
const Vec3 kSource{0.5, 0.4, 0.0};  // centre of the bottom face, 4 sigma from the nearest edge
const std::vector<Vec3> kReceivers{{0.7, 0.4, 0.0}, {0.5, 0.4, 0.3}, {0.5, 0.7, 0.2}};
std::string temp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("rq-fem-refinement-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}
}  // namespace

int main() {
  try {
    const DiffusionParameters p = rq_test::small_box_parameters();
    fem::FemOptions o;
    o.end_time = 0.3;
    o.samples_per_decade = 20;
    o.relative_tolerance = 1e-8;
    o.absolute_tolerance = 1e-10;
    const std::vector<Vec3>& receivers = kReceivers;
    auto row = [&](const std::string& name, const fem::FemDiffusion& solver, const std::string& h) {
      const fem::FemSolution s = solver.solve(kSource, receivers);
      double worst = 0.0, worst_peak = 0.0;
      for (std::size_t r = 0; r < receivers.size(); ++r) {
        const CuboidSignal exact(kBox, p, kSource, receivers[r]);
        const SignalMetrics me = compute_metrics(exact);
        worst_peak = std::max(worst_peak, std::abs(s.metrics(r).peak_value / me.peak_value - 1.0));
        for (std::size_t k = 0; k < s.times.size(); ++k)
          if (s.times[k] >= me.peak_time) worst = std::max(worst, std::abs(s.epsilon[r][k] / exact(s.times[k]) - 1.0));
      }
      std::printf("| %s | %s | %zu | %.2e | %.2e | %.1f |\n", name.c_str(), h.c_str(), s.n_dofs, worst, worst_peak,
                  s.wall_seconds);
      std::fflush(stdout);
    };
    std::printf("| mesh | h (h0) [m] | DoFs | max rel. error, t >= t_peak | peak value error | wall [s] |\n");
    std::printf("|---|---|---|---|---|---|\n");
    for (int degree : {1, 2})
      for (int n : {1, 2, 4}) {
        if (degree == 2 && n == 4) continue;  // 33825 DoFs: a few minutes of LU factorisations
        o.degree = degree;
        row("Q" + std::to_string(degree) + " hex", fem::FemDiffusion(kBox, {5 * n, 4 * n, 3 * n}, p, o),
            format_number(0.2 / n));
      }
    o.degree = 2;
    // Gmsh meshes refined to h0 = h / 5 within a fixed 0.2 m = 2 sigma of the source (the region
    // that the signal at >= 2 sigma comes from early on), h elsewhere.
    for (double h : {0.3, 0.2, 0.15, 0.1}) {
      meshes::MeshSpec spec;
      spec.shape = meshes::Shape::Cuboid;
      spec.axes = {kBox.length, kBox.width, kBox.height};
      spec.size = h;
      meshes::LocalRefinement r;
      r.centre = kSource;
      r.size = h / 5;
      r.radius = 0.2;
      spec.refinement = r;
      const std::string path = temp_path("table.msh");
      meshes::generate_mesh(spec, path);
      row("P2 tet (Gmsh)", fem::FemDiffusion(path, p, o), format_number(h) + " (" + format_number(h / 5) + ")");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fem_refinement_table: error: %s\n", e.what());
    return 1;
  }
  std::filesystem::remove_all(std::filesystem::path(temp_path("x")).parent_path());
  return 0;
}
