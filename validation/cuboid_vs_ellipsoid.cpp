// cuboid_vs_ellipsoid — the paper's best-fit-cuboid signal (eq. 2.4) against the finite-element
// signal on the true triaxial ellipsoid, for the same body dimensions, source and receiver.
//
//   cuboid_vs_ellipsoid [--axes A,B,C] [--patch X1|X2|X3] [--offset d] [--source-width sigma]
//                       [--size h] [--refine-size h0] [--end-time T] [--cuboid-source offset|mapped]
//                       [--curved yes|no] [--out DIR]
// --curved yes (default): quadratic geometry with the boundary nodes on the true ellipsoid.
//
// Geometry.  The cuboid [0,A]x[0,B]x[0,C] and the ellipsoid with semi-axes A/2, B/2, C/2 centred at
// the origin share their centre (A/2, B/2, C/2 in the cuboid frame).  The patch X_i is the centre
// of the face / the apex on the positive i axis.  The impact lies on the surface `offset` metres
// from X_i along +x for X2 and X3 (the paper's "50 m east") and along +y for X1: on the cuboid
// face at X_i + offset e_j; on the ellipsoid at the surface point with coordinate `offset` along e_j.
// (--cuboid-source offset, the default: both source-receiver distances are `offset`.)  With
// --cuboid-source mapped the cuboid source is the ellipsoid source carried over by
// diffusion::ellipsoid_to_cuboid (radial push onto the cube).
// Both use the same Gaussian source width sigma and the physical parameters of tab:properties.
// Writes signals.csv (t, eps cuboid, eps ellipsoid) and summary.md into DIR.
#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>

#include "rubblequake/core/errors.h"
#include "rubblequake/diffusion/cuboid_signal.h"
#include "rubblequake/diffusion/fem/fem_diffusion.h"
#include "rubblequake/diffusion/metrics.h"
#include "rubblequake/diffusion/paper_cases.h"
#include "rubblequake/meshes/meshes.h"

using namespace rubblequake;
using namespace rubblequake::diffusion;

namespace {
Vec3 parse3(const char* s) {
  Vec3 v{};
  if (std::sscanf(s, "%lf,%lf,%lf", &v[0], &v[1], &v[2]) != 3) throw InputError("--axes", "needs A,B,C", "three lengths in m");
  return v;
}
}  // namespace

int main(int argc, char** argv) {
  Vec3 axes{535.0, 294.0, 209.0};
  int patch = 2;
  double offset = 50.0, sigma = 10.0, h = 40.0, h0 = 4.0, end_time = 1e5;
  std::string out = "runs/cuboid_vs_ellipsoid", cuboid_source = "offset", curved = "yes";
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (i + 1 >= argc) throw InputError(a, "needs a value", "see the header of cuboid_vs_ellipsoid.cpp");
      const char* v = argv[++i];
      if (a == "--axes") axes = parse3(v);
      else if (a == "--patch") patch = std::string(v) == "X1" ? 1 : std::string(v) == "X3" ? 3 : std::string(v) == "X2" ? 2 : 0;
      else if (a == "--offset") offset = std::atof(v);
      else if (a == "--source-width") sigma = std::atof(v);
      else if (a == "--size") h = std::atof(v);
      else if (a == "--refine-size") h0 = std::atof(v);
      else if (a == "--end-time") end_time = std::atof(v);
      else if (a == "--out") out = v;
      else if (a == "--cuboid-source") cuboid_source = v;
      else if (a == "--curved") curved = v;
      else throw InputError(a, "unknown option", "--axes --patch --offset --source-width --size --refine-size --end-time --out");
    }
    if (patch == 0) throw InputError("--patch", "unknown patch", "X1, X2 or X3");
    if (cuboid_source != "offset" && cuboid_source != "mapped")
      throw InputError("--cuboid-source", "got '" + cuboid_source + "'", "offset or mapped");
    const int i = patch - 1, j = i == 0 ? 1 : 0;  // X1: along y; X2, X3: along x (east)
    const Vec3 semi{axes[0] / 2, axes[1] / 2, axes[2] / 2};
    require_in_range("--offset", offset, 0.0, 0.9 * semi[j], "m");

    // Cuboid frame: corner at the origin.  Ellipsoid frame: centre at the origin.
    Vec3 x_cuboid = semi, s_cuboid = semi;
    x_cuboid[i] = axes[i];
    s_cuboid[i] = axes[i];
    s_cuboid[j] += offset;
    Vec3 x_ell{0, 0, 0}, s_ell{0, 0, 0};
    x_ell[i] = semi[i];
    s_ell[j] = offset;
    s_ell[i] = semi[i] * std::sqrt(1.0 - (offset / semi[j]) * (offset / semi[j]));

    DiffusionParameters p;  // tab:properties: K = 2000 m^2/s, f = 0.0197 Hz, Q = 1500
    p.source_width = sigma;
    fem::FemOptions o;
    o.end_time = end_time;
    o.samples_per_decade = 20;
    if (curved != "yes" && curved != "no") throw InputError("--curved", "got '" + curved + "'", "yes or no");
    if (curved == "yes") o.curved_axes = axes;  // full lengths

    if (mkdir(out.c_str(), 0755) != 0 && errno != EEXIST)
      throw InputError("--out", "cannot create directory '" + out + "'", "a writable path");
    // Resolve the source and the path to the receiver.
    const meshes::MeshSpec spec =
        meshes::ellipsoid_refined_near(axes, h, s_ell, h0, 2.0 * sigma + offset, 2.0 * (h - h0));
    const std::string mesh = out + "/ellipsoid.msh";
    const meshes::MeshInfo info = meshes::generate_mesh(spec, mesh);
    std::cout << "ellipsoid mesh: " << info.n_tetrahedra << " tetrahedra, volume " << format_number(info.volume)
              << " m^3 (exact " << format_number(spec.exact_volume()) << ")\n";
    const fem::FemDiffusion solver(mesh, p, o);
    const fem::FemSolution s = solver.solve(s_ell, {x_ell});
    std::cout << "FEM: " << s.n_dofs << " DoFs, " << s.times.size() << " samples, " << s.n_jacobian_setups
              << " factorisations, " << format_number(s.wall_seconds) << " s\n";

    const Cuboid box{axes[0], axes[1], axes[2]};
    if (cuboid_source == "mapped") s_cuboid = ellipsoid_to_cuboid(s_ell, axes, box);
    const CuboidSignal cs(box, p, s_cuboid, x_cuboid);
    const SignalMetrics mc = compute_metrics(cs), me = s.metrics(0);

    std::ofstream csv(out + "/signals.csv");
    csv << "# t [s], eps cuboid (eq. 2.4), eps ellipsoid (FEM); eps = energy density / (E_i/V)\n";
    csv.precision(10);
    for (std::size_t k = 0; k < s.times.size(); ++k)
      csv << s.times[k] << "," << cs(s.times[k]) << "," << s.epsilon[0][k] << "\n";

    char buf[4096];
    std::snprintf(buf, sizeof buf,
                  "# cuboid vs ellipsoid\n\n"
                  "Body %g x %g x %g m; patch X%d; impact %g m from it along axis %d (cuboid source: %s); sigma = %g m;\n"
                  "K = %g m^2/s, f = %g Hz, Q = %g. Ellipsoid: Gmsh P2 tetrahedra (curved boundary: %s), h = %g m, h0 = %g m near the\n"
                  "source, %zu DoFs, mesh volume %.6g m^3 (exact %.6g).\n\n"
                  "| metric | cuboid (eq. 2.4) | ellipsoid (FEM) | ratio |\n|---|---|---|---|\n"
                  "| peak eps | %.5g | %.5g | %.4f |\n| peak time [s] | %.5g | %.5g | %.4f |\n"
                  "| fall-off time [s] | %.5g | %.5g | %.4f |\n| integral [s] | %.5g | %.5g | %.4f |\n"
                  "| peak energy density per unit seismic energy, eps_p / V [1/m^3] | %.5g | %.5g | %.4f |\n"
                  "| body volume V [m^3] | %.5g | %.5g | %.4f |\n"
                  "| source-receiver distance [m] | %.5g | %.5g | |\n\n"
                  "eps is normalised by the mean E_i/V of each body, so at early times, when the energy has\n"
                  "not yet felt the body's size, eps scales with V: compare eps_p / V for the energy density.\n",
                  axes[0], axes[1], axes[2], patch, offset, j + 1, cuboid_source.c_str(), sigma, p.diffusivity, p.frequency, p.quality, curved.c_str(), h, h0,
                  s.n_dofs, solver.volume(), spec.exact_volume(), mc.peak_value, me.peak_value,
                  me.peak_value / mc.peak_value, mc.peak_time, me.peak_time, me.peak_time / mc.peak_time,
                  mc.fall_off_time, me.fall_off_time, me.fall_off_time / mc.fall_off_time, mc.integral, me.integral,
                  me.integral / mc.integral, mc.peak_value / box.volume(), me.peak_value / solver.volume(),
                  (me.peak_value / solver.volume()) / (mc.peak_value / box.volume()), box.volume(), solver.volume(),
                  solver.volume() / box.volume(), distance(s_cuboid, x_cuboid), distance(s_ell, x_ell));
    std::ofstream(out + "/summary.md") << buf;
    std::cout << buf << "wrote " << out << "/\n";
    return 0;
  } catch (const InputError& e) {
    std::cerr << "cuboid_vs_ellipsoid: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "cuboid_vs_ellipsoid: error: " << e.what() << "\n";
    return 1;
  }
}
