// cuboid_vs_ellipsoid_sweep — how wrong is the paper's cuboid, where and by how much?
//
// For each patch centre X1, X2, X3 of the Itokawa-like ellipsoid, one finite-element solve with
// the source at the patch gives, by reciprocity (TransferTable), the signal at the patch for an
// impact anywhere on the surface.  Impact sites run along the surface from 25 m to the far side
// of the body in the two planes through the patch and the other axes.  For each site the
// closed-form cuboid signal (eq. 2.4) is computed for the two cuboids a user would try:
//   bounding-box  L, W, H = the ellipsoid's full axes (535 x 294 x 209 m)
//   equal-volume  the same aspect ratios scaled by (pi/6)^(1/3) (the ellipsoid's volume)
// with the ellipsoid's points carried into each cuboid by diffusion::ellipsoid_to_cuboid (the
// patch centres go to the face centres).  Compared: peak eps, peak time, fall-off time,
// integral of eps, and Gamma (eq. 2.6), which scales as sqrt(eps_p / V): eps is normalised by
// each body's own mean E_i/V, so the energy density per unit seismic energy is eps_p / V.
// Also the area-weighted mean over all surface sites of the integral (the energy a patch
// receives from uniformly distributed impacts; the paper's tab:enrec ordering X3 > X2 > X1).
//
//   cuboid_vs_ellipsoid_sweep [--size h] [--source-width sigma] [--out DIR] [--patches 123]
//
// Writes sweep_X<i>.csv, sweep.png (ratios cuboid/ellipsoid against distance), summary.md.
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "rubblequake/core/errors.h"
#include "rubblequake/diffusion/fem/fem_diffusion.h"
#include "rubblequake/diffusion/metrics.h"
#include "rubblequake/diffusion/paper_cases.h"
#include "rubblequake/meshes/meshes.h"
#include "rubblequake/output/csv_columns.h"
#include "rubblequake/output/output.h"

using namespace rubblequake;
using namespace rubblequake::diffusion;

namespace {

struct Row {
  int patch, axis;       // patch 1..3, the other axis (1..3) whose plane the path lies in
  double distance;       // straight line from the patch, m
  double arc;            // along the surface path from the patch, m
  Vec3 site;
  double fem_volume;     // V of the mesh, m^3
  SignalMetrics fem, box, eqv;
};

double ratio(double a, double b) { return (std::isfinite(a) && std::isfinite(b) && b != 0.0) ? a / b : NAN; }

// A line of sweep_X<i>.csv: the row and its Gamma ratios (each body's mean-normalised peak over its volume).
struct CsvRow {
  const Row& r;
  double gamma_bb, gamma_ev;
};
using Col = output::CsvColumn<CsvRow>;
// The columns of sweep_X<i>.csv, in order; sweep.gp takes its column numbers from here by name.
const std::vector<Col>& sweep_columns() {
  static const std::vector<Col> c = {
      {"arc_m", [](std::ostream& o, const CsvRow& x) { o << x.r.arc; }},
      {"distance_m", [](std::ostream& o, const CsvRow& x) { o << x.r.distance; }},
      {"site_x", [](std::ostream& o, const CsvRow& x) { o << x.r.site[0]; }},
      {"site_y", [](std::ostream& o, const CsvRow& x) { o << x.r.site[1]; }},
      {"site_z", [](std::ostream& o, const CsvRow& x) { o << x.r.site[2]; }},
      {"fem_peak", [](std::ostream& o, const CsvRow& x) { o << x.r.fem.peak_value; }},
      {"fem_peak_time", [](std::ostream& o, const CsvRow& x) { o << x.r.fem.peak_time; }},
      {"fem_fall_off", [](std::ostream& o, const CsvRow& x) { o << x.r.fem.fall_off_time; }},
      {"fem_integral", [](std::ostream& o, const CsvRow& x) { o << x.r.fem.integral; }},
      {"bb_peak", [](std::ostream& o, const CsvRow& x) { o << x.r.box.peak_value; }},
      {"bb_peak_time", [](std::ostream& o, const CsvRow& x) { o << x.r.box.peak_time; }},
      {"bb_fall_off", [](std::ostream& o, const CsvRow& x) { o << x.r.box.fall_off_time; }},
      {"bb_integral", [](std::ostream& o, const CsvRow& x) { o << x.r.box.integral; }},
      {"ev_peak", [](std::ostream& o, const CsvRow& x) { o << x.r.eqv.peak_value; }},
      {"ev_peak_time", [](std::ostream& o, const CsvRow& x) { o << x.r.eqv.peak_time; }},
      {"ev_fall_off", [](std::ostream& o, const CsvRow& x) { o << x.r.eqv.fall_off_time; }},
      {"ev_integral", [](std::ostream& o, const CsvRow& x) { o << x.r.eqv.integral; }},
      {"bb_gamma_ratio", [](std::ostream& o, const CsvRow& x) { o << x.gamma_bb; }},
      {"ev_gamma_ratio", [](std::ostream& o, const CsvRow& x) { o << x.gamma_ev; }},
      {"bb_peak_time_ratio", [](std::ostream& o, const CsvRow& x) { o << ratio(x.r.box.peak_time, x.r.fem.peak_time); }},
      {"ev_peak_time_ratio", [](std::ostream& o, const CsvRow& x) { o << ratio(x.r.eqv.peak_time, x.r.fem.peak_time); }},
      {"bb_fall_off_ratio", [](std::ostream& o, const CsvRow& x) { o << ratio(x.r.box.fall_off_time, x.r.fem.fall_off_time); }},
      {"ev_fall_off_ratio", [](std::ostream& o, const CsvRow& x) { o << ratio(x.r.eqv.fall_off_time, x.r.fem.fall_off_time); }},
      {"bb_integral_ratio", [](std::ostream& o, const CsvRow& x) { o << ratio(x.r.box.integral, x.r.fem.integral); }},
      {"ev_integral_ratio", [](std::ostream& o, const CsvRow& x) { o << ratio(x.r.eqv.integral, x.r.fem.integral); }},
  };
  return c;
}

// Surface points of the ellipsoid (semi-axes s) in the plane of axes i, j, from the apex +s_i e_i
// over to the opposite apex, at straight-line distances >= d_min from the apex.
std::vector<Vec3> path(const Vec3& s, int i, int j, double d_min, int n) {
  Vec3 apex{0, 0, 0};
  apex[i] = s[i];
  auto at = [&](double th) {
    Vec3 p{0, 0, 0};
    p[i] = s[i] * std::cos(th);
    p[j] = s[j] * std::sin(th);
    return p;
  };
  double lo = 0.0, hi = M_PI;
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (distance(at(mid), apex) < d_min ? lo : hi) = mid;
  }
  std::vector<Vec3> out;
  for (int k = 0; k < n; ++k) out.push_back(at(hi + (M_PI - hi) * k / (n - 1)));
  return out;
}

// Length of the ellipse arc from the apex (theta = 0) to the surface point p of path(), m.
double arc_length(const Vec3& s, int i, int j, const Vec3& p) {
  const double th = std::atan2(p[j] / s[j], p[i] / s[i]);
  const int n = 2000;
  double sum = 0.0;
  for (int k = 0; k < n; ++k) {
    const double t = th * (k + 0.5) / n;
    sum += std::hypot(s[i] * std::sin(t), s[j] * std::cos(t));
  }
  return sum * th / n;
}

}  // namespace

int main(int argc, char** argv) {
  double h = 25.0, sigma = 10.0;
  std::string out = "runs/cuboid_vs_ellipsoid_sweep", patches = "123";
  try {
    for (int a = 1; a < argc; ++a) {
      const std::string k = argv[a];
      if (a + 1 >= argc) throw InputError(k, "needs a value", "--size h | --source-width s | --out DIR | --patches 123");
      const std::string v = argv[++a];
      if (k == "--size") h = std::stod(v);
      else if (k == "--source-width") sigma = std::stod(v);
      else if (k == "--out") out = v;
      else if (k == "--patches") patches = v;
      else throw InputError(k, "unknown option", "--size, --source-width, --out, --patches");
    }
    require_positive("--size", h, "m");
    require_positive("--source-width", sigma, "m");
    const Body body;
    const Vec3 axes = body.axes, semi{axes[0] / 2, axes[1] / 2, axes[2] / 2};
    const Cuboid bb = cuboid_for(body, CuboidChoice::BoundingBox), ev = cuboid_for(body, CuboidChoice::EqualVolume);
    DiffusionParameters p;
    p.source_width = sigma;
    fem::FemOptions o;
    o.end_time = 1e5;
    o.samples_per_decade = 20;
    o.curved_axes = axes;  // full lengths, as Body::axes

    output::RunDirectory dir(out);
    std::vector<Row> rows;
    std::ostringstream md, means;
    md << "# Cuboid vs ellipsoid\n\nEllipsoid " << axes[0] << " x " << axes[1] << " x " << axes[2]
       << " m (Gmsh P2 tetrahedra, curved boundary, h = " << h << " m, h0 = " << sigma / 2 << " m within "
       << 3 * sigma << " m of the patch); Gaussian source sigma = " << sigma << " m; K = " << p.diffusivity
       << " m^2/s, f = " << p.frequency << " Hz, Q = " << p.quality << ".\n"
       << "Cuboids: bounding-box " << bb.length << " x " << bb.width << " x " << bb.height << " m, equal-volume "
       << format_number(ev.length) << " x " << format_number(ev.width) << " x " << format_number(ev.height)
       << " m.  Ratios are cuboid / ellipsoid; Gamma ratio = sqrt of the ratio of eps_p / V.\n\n";
    means << "\n## Energy received from uniformly distributed impacts (tab:enrec)\n\n"
          << "Area-weighted means over the ellipsoid's surface (impact sites >= 2 sigma from the patch) of the\n"
          << "integral of eps at the patch (s) and of the peak energy density per unit seismic energy eps_p / V\n"
          << "(1/m^3, which sets Gamma).\n\n"
          << "| patch | integral, ellipsoid (FEM) | integral, bounding-box | integral, equal-volume | eps_p/V, ellipsoid | "
             "eps_p/V, bounding-box | eps_p/V, equal-volume |\n|---|---|---|---|---|---|---|\n";
    for (char pc : patches) {
      const int i = pc - '1';
      if (i < 0 || i > 2) throw InputError("--patches", std::string("'") + pc + "'", "digits 1, 2, 3");
      Vec3 x{0, 0, 0};
      x[i] = semi[i];
      const meshes::MeshSpec spec = meshes::ellipsoid_refined_near(axes, h, x, sigma / 2, 3 * sigma);
      const std::string mesh = dir.path("ellipsoid_X" + std::string(1, pc) + ".msh");
      meshes::generate_mesh(spec, mesh);
      std::cerr << "X" << pc << ": solving on the ellipsoid...\n";
      const fem::FemDiffusion solver(mesh, p, o);
      const fem::TransferTable table = solver.transfer_table(x);
      const double v_e = solver.volume();
      std::cerr << "X" << pc << ": " << table.stats.n_dofs << " DoFs, " << table.sites.size() << " sites, "
                << format_number(table.stats.wall_seconds) << " s\n";

      auto cuboid_metrics = [&](const Cuboid& box, const Vec3& site) {
        const Vec3 s = ellipsoid_to_cuboid(site, axes, box);
        return compute_metrics(CuboidSignal(box, p, s, patch_point(box, i + 1)));
      };
      std::ostringstream csv;
      csv << "# patch X" << pc << "; ratios cuboid/ellipsoid; eps normalised by each body's mean\n"
          << output::csv_header(sweep_columns()) << "\n";
      csv.precision(8);
      for (int j = 0; j < 3; ++j) {
        if (j == i) continue;
        for (const Vec3& site : path(semi, i, j, 25.0, 12)) {
          Row row{i + 1, j + 1, distance(site, x), arc_length(semi, i, j, site), site, v_e, table.metrics(site),
                  cuboid_metrics(bb, site), cuboid_metrics(ev, site)};
          rows.push_back(row);
          const double gb = std::sqrt(ratio(row.box.peak_value / bb.volume(), row.fem.peak_value / v_e));
          const double ge = std::sqrt(ratio(row.eqv.peak_value / ev.volume(), row.fem.peak_value / v_e));
          output::write_csv_row(csv, sweep_columns(), CsvRow{row, gb, ge});
        }
        csv << "\n\n";  // gnuplot: one block per path
      }
      output::write_file_atomically(dir.path("sweep_X" + std::string(1, pc) + ".csv"), csv.str());

      // tab:enrec: area-weighted mean of the integral over all surface sites.
      std::vector<double> area(table.sites.size(), 0.0);
      for (const auto& t : table.triangles) {
        const Vec3 &a = table.sites[t[0]], &b = table.sites[t[1]], &c = table.sites[t[2]];
        const Vec3 u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        const double A = 0.5 * std::sqrt(std::pow(u[1] * w[2] - u[2] * w[1], 2) + std::pow(u[2] * w[0] - u[0] * w[2], 2) +
                                         std::pow(u[0] * w[1] - u[1] * w[0], 2));
        for (std::size_t k : t) area[k] += A / 3.0;
      }
      double sum_a = 0, sum_f = 0, sum_b = 0, sum_e = 0, pk_f = 0, pk_b = 0, pk_e = 0;
      for (std::size_t k = 0; k < table.sites.size(); ++k) {
        if (area[k] == 0.0) continue;                             // an edge midpoint node (quadratic table)
        if (distance(table.sites[k], x) < 2 * sigma) continue;  // the source itself
        const SignalMetrics mf = metrics_from_samples(table.times, table.values[k], 1e-4, table.damping_rate);
        const SignalMetrics mb = cuboid_metrics(bb, table.sites[k]), me = cuboid_metrics(ev, table.sites[k]);
        sum_a += area[k];
        sum_f += area[k] * mf.integral;
        sum_b += area[k] * mb.integral;
        sum_e += area[k] * me.integral;
        pk_f += area[k] * mf.peak_value / v_e;
        pk_b += area[k] * mb.peak_value / bb.volume();
        pk_e += area[k] * me.peak_value / ev.volume();
      }
      char buf[512];
      std::snprintf(buf, sizeof buf, "| X%c | %.6g | %.6g | %.6g | %.4g | %.4g | %.4g |\n", pc, sum_f / sum_a,
                    sum_b / sum_a, sum_e / sum_a, pk_f / sum_a, pk_b / sum_a, pk_e / sum_a);
      means << buf;
    }

    // Summary table: every site, ratios cuboid / ellipsoid.
    md << "| patch | path in plane | along surface (m) | straight (m) | peak eps bb | peak eps ev | Gamma bb | Gamma ev | peak time bb | "
          "peak time ev | fall-off bb | integral bb |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const Row& r : rows) {
      const double gb = std::sqrt(ratio(r.box.peak_value / bb.volume(), r.fem.peak_value / r.fem_volume));
      const double ge = std::sqrt(ratio(r.eqv.peak_value / ev.volume(), r.fem.peak_value / r.fem_volume));
      char buf[512];
      std::snprintf(buf, sizeof buf, "| X%d | %c%c | %.0f | %.0f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.4f |\n",
                    r.patch, "xyz"[r.patch - 1], "xyz"[r.axis - 1], r.arc, r.distance, ratio(r.box.peak_value, r.fem.peak_value),
                    ratio(r.eqv.peak_value, r.fem.peak_value), gb, ge, ratio(r.box.peak_time, r.fem.peak_time),
                    ratio(r.eqv.peak_time, r.fem.peak_time), ratio(r.box.fall_off_time, r.fem.fall_off_time),
                    ratio(r.box.integral, r.fem.integral));
      md << buf;
    }
    md << means.str()
       << "\nbb = bounding-box cuboid, ev = equal-volume cuboid.  Files: sweep_X<i>.csv (every site, all metrics), "
          "sweep.png.\n";
    output::write_file_atomically(dir.path("summary.md"), md.str());

    std::ostringstream gp;
    gp << "set terminal pngcairo size 1500,500 enhanced font 'Sans,10'\nset output 'sweep.png'\n"
       << "set datafile separator ','\nset multiplot layout 1," << patches.size()
       << " title 'Cuboid / ellipsoid (FEM) against distance of the impact from the patch'\n"
       << "set grid\nset xlabel 'distance along the surface from the patch (m)'\nset ylabel 'ratio cuboid / ellipsoid'\n"
       << "set key bottom right\nset yrange [0:2.5]\n";
    for (char pc : patches) {
      const std::string f = "sweep_X" + std::string(1, pc) + ".csv";
      auto col = [](const char* name) { return std::to_string(output::csv_column(sweep_columns(), name)); };
      const std::string u = "' using " + col("arc_m") + ":";
      gp << "set title 'X" << pc << "'\n"
         << "plot '" << f << u << col("bb_gamma_ratio") << " with linespoints pt 7 ps 0.5 lw 2 title '{/Symbol G} bounding-box', \\\n"
         << "     '" << u << col("ev_gamma_ratio") << " with linespoints pt 6 ps 0.5 lw 2 dt 2 title '{/Symbol G} equal-volume', \\\n"
         << "     '" << u << col("bb_peak_time_ratio") << " with linespoints pt 5 ps 0.5 title 'peak time bb', \\\n"
         << "     '" << u << col("bb_fall_off_ratio") << " with linespoints pt 9 ps 0.5 title 'fall-off bb', \\\n"
         << "     '" << u << col("bb_integral_ratio") << " with linespoints pt 11 ps 0.5 title 'integral bb'\n";
    }
    gp << "unset multiplot\n";
    output::write_file_atomically(dir.path("sweep.gp"), gp.str());
    output::run_gnuplot(dir.path("sweep.gp"));
    dir.commit();
    std::cout << md.str() << "\nwrote " << out << "/\n";
    return 0;
  } catch (const InputError& e) {
    std::cerr << "cuboid_vs_ellipsoid_sweep: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "cuboid_vs_ellipsoid_sweep: error: " << e.what() << "\n";
    return 1;
  }
}
