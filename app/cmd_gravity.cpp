// rubblequake gravity — the gravity of the body at a surface point (ellipsoid or shape model).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"
#include "output.h"
#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/core/physical_ranges.h"
#include "rubblequake/gravity/gravity.h"
#include "rubblequake/gravity/surface.h"

namespace rubblequake::app {
namespace {

using namespace gravity;

std::string vec_text(const Vec3& v) {
  return "(" + format_number(v[0]) + ", " + format_number(v[1]) + ", " + format_number(v[2]) + ")";
}
double norm(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }
double longitude_deg(const Vec3& p) { return std::atan2(p[1], p[0]) * 180.0 / constants::pi; }
double latitude_deg(const Vec3& p) { return std::asin(p[2] / norm(p)) * 180.0 / constants::pi; }

// surface.csv: one row per surface vertex; gravity_map.gp takes its column numbers from here by name.
const std::vector<CsvColumn<SurfaceGravity>>& surface_columns() {
  static const std::vector<CsvColumn<SurfaceGravity>> c = {
      {"x_m", [](std::ostream& o, const SurfaceGravity& x) { o << x.point[0]; }},
      {"y_m", [](std::ostream& o, const SurfaceGravity& x) { o << x.point[1]; }},
      {"z_m", [](std::ostream& o, const SurfaceGravity& x) { o << x.point[2]; }},
      {"longitude_deg", [](std::ostream& o, const SurfaceGravity& x) { o << longitude_deg(x.point); }},
      {"latitude_deg", [](std::ostream& o, const SurfaceGravity& x) { o << latitude_deg(x.point); }},
      {"g_m_s2", [](std::ostream& o, const SurfaceGravity& x) { o << x.g_magnitude(); }},
      {"g_effective_m_s2", [](std::ostream& o, const SurfaceGravity& x) { o << x.g_effective_magnitude(); }},
      {"slope_deg", [](std::ostream& o, const SurfaceGravity& x) { o << x.slope_deg; }},
  };
  return c;
}

/// Plain VTU (XML, ASCII) of a triangulated surface with per-vertex |g_eff|, slope and vectors.
std::string vtu(const TriangleSurface& s, const std::vector<SurfaceGravity>& sg) {
  std::ostringstream o;
  o.precision(9);
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" << s.vertices.size() << "\" NumberOfCells=\"" << s.n_facets() << "\">\n"
    << "<PointData Scalars=\"g_effective_magnitude\">\n";
  auto scalar = [&](const char* name, auto f) {
    o << "<DataArray type=\"Float64\" Name=\"" << name << "\" format=\"ascii\">\n";
    for (const auto& x : sg) o << f(x) << "\n";
    o << "</DataArray>\n";
  };
  auto vector = [&](const char* name, auto f) {
    o << "<DataArray type=\"Float64\" Name=\"" << name << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (const auto& x : sg) {
      const Vec3 v = f(x);
      o << v[0] << " " << v[1] << " " << v[2] << "\n";
    }
    o << "</DataArray>\n";
  };
  scalar("g_effective_magnitude", [](const SurfaceGravity& x) { return x.g_effective_magnitude(); });
  scalar("slope_deg", [](const SurfaceGravity& x) { return x.slope_deg; });
  scalar("g_magnitude", [](const SurfaceGravity& x) { return x.g_magnitude(); });
  vector("g_effective", [](const SurfaceGravity& x) { return x.g_effective; });
  vector("g", [](const SurfaceGravity& x) { return x.g; });
  vector("normal", [](const SurfaceGravity& x) { return x.normal; });
  o << "</PointData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& v : s.vertices) o << v[0] << " " << v[1] << " " << v[2] << "\n";
  o << "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const auto& t : s.triangles) o << t[0] << " " << t[1] << " " << t[2] << "\n";
  o << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t f = 0; f < s.n_facets(); ++f) o << 3 * (f + 1) << "\n";
  o << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t f = 0; f < s.n_facets(); ++f) o << "5\n";
  o << "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  return o.str();
}

int run_gravity(const std::vector<std::string>& args) {
  Options o("gravity",
            "gravity (--shape ellipsoid [--axes A,B,C] | --surface FILE [--surface-unit U] [--scale-volume V |\n"
            "                  --scale-mean-radius R] [--recentre]) [--density rho] [--spin-period s]\n"
            "                  [--point X1|X2|X3|x,y,z] [--threads n] [--export-surface FILE] [--json] [--out DIR]",
            "The gravity of the body at a surface point: the attraction g of the homogeneous body (an\n"
            "ellipsoid in closed form, or a closed triangulated shape model by the polyhedron method of\n"
            "Werner & Scheeres 1996), the centrifugal acceleration of the spin about the body's z axis\n"
            "through the origin, the effective gravity g_eff = g + g_centrifugal and the local slope (the\n"
            "angle between -g_eff and the outward normal).  All in SI: m, kg/m^3, s, m/s^2.\n"
            "--axes are the FULL lengths of the principal axes (as the paper quotes them: 535,294,209 m,\n"
            "i.e. semi-axes 267.5, 147, 104.5 m), centred at the origin along x, y, z.  --spin-period is in\n"
            "SECONDS (the paper's 12.132 h = 43675.2 s; inf for no spin).  X1, X2, X3 are the surface\n"
            "points on the +x, +y, +z axes (the paper's patches, sec:location).  A point x,y,z must lie on\n"
            "the surface (1e-6 of the size).  With --out, DIR gets surface.vtu (|g_eff|, slope, vectors\n"
            "per vertex, for ParaView), surface.csv, gravity_map.png (longitude-latitude maps) and\n"
            "summary.md.  docs/gravity.md.");
  o.value("shape", "NAME", "ellipsoid (the built-in body; the default without --surface)")
      .value("axes", "A,B,C", "ellipsoid FULL axis lengths, m", "535,294,209")
      .value("surface", "FILE", "closed triangulated shape model (.obj, or ASCII or binary .stl)")
      .value("surface-unit", "U", "length unit of the shape model file: m or km", "m")
      .value("scale-volume", "V", "scale the shape model to this volume, m^3")
      .value("scale-mean-radius", "R", "scale the shape model to this volume-equivalent radius, m")
      .flag("recentre", "move the shape model's centre of mass to the origin")
      .value("density", "rho", "bulk density, kg/m^3", format_number(Body{}.bulk_density))
      .value("spin-period", "s", "spin period about z, s (inf: no spin)", "43675.2")
      .value("point", "P", "X1 | X2 | X3 | x,y,z (m, on the surface)", "X2")
      .value("surface-level", "n", "ellipsoid: 20 4^n facets for --out and --export-surface", "5")
      .value("threads", "n", "threads for --out", "2")
      .value("export-surface", "FILE", "write the surface used (.obj, or binary .stl)")
      .value("out", "DIR", "write the surface map (VTU, CSV, PNG) into DIR")
      .flag("json", "print one JSON object on stdout");
  if (!o.parse(args, std::cout)) return 0;

  const bool surface_given = o.given("surface");
  if (o.given("shape") && o.str("shape") != "ellipsoid")
    throw InputError("--shape", "unknown shape '" + o.str("shape") + "'", "ellipsoid (or --surface FILE)");
  if (surface_given && o.given("shape")) throw InputError("--shape", "cannot be combined with --surface", "one of them");
  if (surface_given && o.given("axes")) throw InputError("--axes", "only applies to --shape ellipsoid", "omit it with --surface");
  for (const char* opt : {"surface-unit", "scale-volume", "scale-mean-radius"})
    if (o.given(opt) && !surface_given) throw InputError(std::string("--") + opt, "only applies to --surface", "use it with --surface FILE");
  if (o.is_set("recentre") && !surface_given) throw InputError("--recentre", "only applies to --surface", "use it with --surface FILE");
  if (o.given("scale-volume") && o.given("scale-mean-radius"))
    throw InputError("--scale-mean-radius", "cannot be combined with --scale-volume", "one of them");

  const double density = o.number("density");
  physical::require("--density", density, physical::density);
  const double period = o.number("spin-period");
  if (!std::isinf(period) || !(period > 0.0))
    physical::require("--spin-period (inf: no spin)", period, physical::spin_period);
  const int threads = static_cast<int>(o.number("threads"));
  if (threads < 1 || threads > 256) throw InputError("--threads", "got " + o.str("threads"), "1 ... 256");

  std::unique_ptr<GravityField> field;
  TriangleSurface surface;
  SurfaceReport report;
  Vec3 semi{0, 0, 0};
  std::string body_text;
  if (surface_given) {
    const std::string unit = o.str("surface-unit");
    if (unit != "m" && unit != "km") throw InputError("--surface-unit", "got '" + unit + "'", "m or km");
    surface = read_surface(o.str("surface"), "--surface", unit == "km" ? 1000.0 : 1.0);
    report = check_surface(surface, "--surface");
    if (o.is_set("recentre")) surface.recentre();
    if (o.given("scale-volume")) {
      const double v = o.number("scale-volume");
      require_positive("--scale-volume", v, "m^3");
      surface.scale_to_volume(v);
    }
    if (o.given("scale-mean-radius")) {
      const double r = o.number("scale-mean-radius");
      require_positive("--scale-mean-radius", r, "m");
      surface.scale_to_mean_radius(r);
    }
    field = make_polyhedron_field(surface, density);
    body_text = "shape model " + o.str("surface") + " (" + std::to_string(surface.n_facets()) + " facets)";
  } else {
    const Vec3 axes = o.given("axes") ? o.vec3("axes") : Vec3{535.0, 294.0, 209.0};
    for (int i = 0; i < 3; ++i) physical::require("--axes (full lengths)", axes[i], physical::body_length);
    semi = {0.5 * axes[0], 0.5 * axes[1], 0.5 * axes[2]};
    field = make_ellipsoid_field(semi, density);
    body_text = "ellipsoid " + format_number(axes[0]) + " x " + format_number(axes[1]) + " x " + format_number(axes[2]) +
                " m (full axes)";
  }

  // The surface point and its outward normal.
  const std::string ptext = o.str("point");
  Vec3 point, normal;
  const bool named = ptext == "X1" || ptext == "X2" || ptext == "X3";
  if (surface_given) {
    SurfacePoint sp;
    if (named) {
      Vec3 dir{0, 0, 0};
      dir[ptext[1] - '1'] = 1.0;
      sp = ray_exit(surface, dir);
    } else {
      const double tol = 1e-6 * surface.mean_radius();
      try {
        sp = locate_on_surface(surface, o.vec3("point"), tol);
      } catch (const InputError& e) {
        throw InputError("--point", e.problem(), e.allowed());
      }
    }
    point = sp.point;
    normal = sp.normal;
  } else {
    const HomogeneousEllipsoid e(semi, density);
    if (named) {
      point = {0, 0, 0};
      point[ptext[1] - '1'] = semi[ptext[1] - '1'];
    } else {
      point = o.vec3("point");
      const double q = e.level(point);
      if (!(std::abs(q - 1.0) <= 2e-6))
        throw InputError("--point", vec_text(point) + " m is not on the ellipsoid (x^2/a^2 + y^2/b^2 + z^2/c^2 = " + format_number(q) + ")",
                         "X1, X2, X3 or a surface point x,y,z in m");
    }
    normal = e.outward_normal(point);
  }
  const SurfaceGravity sg = surface_gravity(*field, point, normal, period);
  const int level = static_cast<int>(o.number("surface-level"));
  if (level < 1 || level > 7) throw InputError("--surface-level", "got " + o.str("surface-level"), "1 ... 7");
  if (o.given("export-surface")) {
    const std::string file = o.str("export-surface");
    const std::string ext = file.size() > 4 ? file.substr(file.size() - 4) : "";
    if (ext != ".obj" && ext != ".stl") throw InputError("--export-surface", "'" + file + "' must end in .obj or .stl", ".obj or .stl");
    const std::string tmp = file + ".tmp" + ext;
    write_surface(surface_given ? surface : make_ellipsoid_surface(semi, level), tmp);
    std::error_code ec;
    std::filesystem::rename(tmp, file, ec);
    if (ec) throw RunError("cannot rename into '" + file + "'");
  }

  // The surface map.
  std::string out_dir;
  if (o.given("out")) {
    RunDirectory dir(o.str("out"));
    TriangleSurface map;
    std::vector<Vec3> normals;
    if (surface_given) {
      map = surface;
      normals = map.vertex_normals();
    } else {
      map = make_ellipsoid_surface(semi, level);  // vertices lie on the ellipsoid exactly
      const HomogeneousEllipsoid e(semi, density);
      for (const Vec3& v : map.vertices) normals.push_back(e.outward_normal(v));
    }
    // Chunks of vertices so that long runs show progress.
    std::vector<SurfaceGravity> all;
    all.reserve(map.vertices.size());
    Progress progress("gravity at the surface vertices", static_cast<long>(map.vertices.size()));
    const std::size_t chunk = 512;
    for (std::size_t b = 0; b < map.vertices.size(); b += chunk) {
      const std::size_t e = std::min(map.vertices.size(), b + chunk);
      const std::vector<Vec3> pts(map.vertices.begin() + b, map.vertices.begin() + e);
      const std::vector<Vec3> nrm(normals.begin() + b, normals.begin() + e);
      const auto part = surface_gravity(*field, pts, nrm, period, static_cast<unsigned>(threads));
      all.insert(all.end(), part.begin(), part.end());
      progress.update(static_cast<long>(e));
    }
    progress.finish();
    write_file_atomically(dir.path("surface.vtu"), vtu(map, all));
    std::ostringstream csv;
    csv.precision(9);
    write_csv(csv, surface_columns(), all);
    double gmin = 1e300, gmax = 0, smax = 0;
    for (const auto& x : all) {
      gmin = std::min(gmin, x.g_effective_magnitude());
      gmax = std::max(gmax, x.g_effective_magnitude());
      smax = std::max(smax, x.slope_deg);
    }
    write_file_atomically(dir.path("surface.csv"), csv.str());
    // surface.csv's columns by name
    const auto col = [](const char* name) { return std::to_string(csv_column(surface_columns(), name)); };
    const std::string lon_lat = col("longitude_deg") + ":" + col("latitude_deg");
    const std::string script =
        "set terminal pngcairo size 1100,1000\nset output 'gravity_map.png'\nset datafile separator ','\n"
        "set multiplot layout 2,1\nset xrange [-180:180]\nset yrange [-90:90]\nset xtics 45\nset ytics 30\n"
        "set xlabel 'longitude atan2(y,x) (deg)'\nset ylabel 'latitude asin(z/r) (deg)'\nset palette rgb 33,13,10\n"
        "set format cb '%.2e'\nset title '|g_{eff}| (m/s^2)'\nplot 'surface.csv' using " +
        lon_lat + ":" + col("g_effective_m_s2") +
        " skip 1 with points pt 7 ps 0.5 lc palette notitle\n"
        "set format cb '%g'\nset title 'slope (deg): angle between -g_{eff} and the outward normal'\n"
        "plot 'surface.csv' using " +
        lon_lat + ":" + col("slope_deg") + " skip 1 with points pt 7 ps 0.5 lc palette notitle\nunset multiplot\n";
    write_file_atomically(dir.path("gravity_map.gp"), script);
    run_gnuplot(dir.path("gravity_map.gp"));
    std::ostringstream md;
    md << "# rubblequake gravity\n\nBody: " << body_text << ", density " << format_number(density) << " kg/m^3, spin period "
       << format_number(period) << " s.\n\nAt " << ptext << " " << vec_text(point) << " m: |g_eff| = "
       << format_number(sg.g_effective_magnitude()) << " m/s^2, slope " << format_number(sg.slope_deg) << " deg.\n\n"
       << "Over the " << all.size() << " surface vertices: |g_eff| from " << format_number(gmin) << " to "
       << format_number(gmax) << " m/s^2, slope up to " << format_number(smax) << " deg.\n\n"
       << "Files: surface.vtu (ParaView), surface.csv, gravity_map.png (gravity_map.gp).\n";
    write_file_atomically(dir.path("summary.md"), md.str());
    dir.commit();
    out_dir = dir.target();
  }

  if (o.is_set("json")) {
    nlohmann::ordered_json j;
    j["body"] = surface_given ? "surface" : "ellipsoid";
    j["density"] = density;
    j["spin_period"] = period;
    j["point_name"] = named ? ptext : "";
    j["point"] = point;
    j["normal"] = normal;
    j["g"] = sg.g;
    j["g_magnitude"] = sg.g_magnitude();
    j["g_centrifugal"] = sg.g_centrifugal;
    j["g_centrifugal_magnitude"] = sg.g_centrifugal_magnitude();
    j["g_effective"] = sg.g_effective;
    j["g_effective_magnitude"] = sg.g_effective_magnitude();
    j["g_normal"] = sg.g_normal();
    j["slope_deg"] = sg.slope_deg;
    j["potential"] = sg.potential;
    j["volume"] = field->volume();
    if (surface_given) {
      j["surface"] = o.str("surface");
      j["facets"] = surface.n_facets();
      j["vertices"] = surface.vertices.size();
      j["mean_radius"] = surface.mean_radius();
    } else {
      j["axes_full"] = Vec3{2 * semi[0], 2 * semi[1], 2 * semi[2]};
    }
    if (!out_dir.empty()) j["out"] = out_dir;
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << "body: " << body_text << ", density " << format_number(density) << " kg/m^3, spin period "
            << format_number(period) << " s\n"
            << "point " << (named ? ptext + " " : "") << vec_text(point) << " m, outward normal " << vec_text(normal) << "\n"
            << "g             " << vec_text(sg.g) << " m/s^2, |g| = " << format_number(sg.g_magnitude()) << " m/s^2\n"
            << "g_centrifugal " << vec_text(sg.g_centrifugal) << " m/s^2, |g_c| = " << format_number(sg.g_centrifugal_magnitude()) << " m/s^2\n"
            << "g_effective   " << vec_text(sg.g_effective) << " m/s^2, |g_eff| = " << format_number(sg.g_effective_magnitude()) << " m/s^2\n"
            << "slope_deg     " << format_number(sg.slope_deg) << "\n";
  if (!out_dir.empty()) std::cout << "wrote " << out_dir << "/ (surface.vtu, surface.csv, gravity_map.png, summary.md)\n";
  return 0;
}

}  // namespace

RQ_REGISTER_SUBCOMMAND("gravity", "gravity, spin, effective gravity and slope at a surface point (ellipsoid or shape model)", run_gravity);

}  // namespace rubblequake::app
