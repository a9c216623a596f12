// rubblequake mesh — volume meshes of the cuboid, the ellipsoid and the sphere (Gmsh).
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/gravity/surface.h"
#include "rubblequake/meshes/meshes.h"

namespace rubblequake::app {
namespace {

/// Reads the optional local refinement (both --refine-near and --refine-size, or neither).
std::optional<meshes::LocalRefinement> refinement_from(const Options& o) {
  if (o.given("refine-radius") && !o.given("refine-near"))
    throw InputError("--refine-radius", "needs --refine-near and --refine-size", "all three, or none");
  if (!o.given("refine-near")) return std::nullopt;
  meshes::LocalRefinement r;
  r.centre = o.vec3("refine-near");
  r.size = o.number("refine-size");
  if (o.given("refine-radius")) {
    r.radius = o.number("refine-radius");
    require_positive("--refine-radius", r.radius, "m");
  }
  return r;
}

InputError with_dashes(const InputError& e) {
  const std::string p = e.parameter();
  return InputError(p.rfind("--", 0) == 0 ? p : "--" + p, e.problem(), e.allowed());
}

int run_surface_mesh(const Options& o) {
  for (const char* opt : {"dims", "axes", "radius"})
    if (o.given(opt)) throw InputError(std::string("--") + opt, "does not apply to --surface", "omit it");
  const std::string unit = o.str("surface-unit");
  if (unit != "m" && unit != "km") throw InputError("--surface-unit", "got '" + unit + "'", "m or km");
  gravity::TriangleSurface s = gravity::read_surface(o.str("surface"), "--surface", unit == "km" ? 1000.0 : 1.0);
  gravity::SurfaceReport report = gravity::check_surface(s, "--surface");
  if (o.given("scale-volume") && o.given("scale-mean-radius"))
    throw InputError("--scale-mean-radius", "cannot be combined with --scale-volume", "one of them");
  if (o.is_set("recentre")) s.recentre();
  if (o.given("scale-volume")) {
    const double v = o.number("scale-volume");
    require_positive("--scale-volume", v, "m^3");
    s.scale_to_volume(v);
  }
  if (o.given("scale-mean-radius")) {
    const double r = o.number("scale-mean-radius");
    require_positive("--scale-mean-radius", r, "m");
    s.scale_to_mean_radius(r);
  }
  report.volume = s.signed_volume();
  meshes::MeshInfo info;
  try {
    info = meshes::generate_surface_mesh(s, o.number("size"), refinement_from(o), o.str("out"), o.number("feature-angle"));
  } catch (const InputError& e) {
    throw with_dashes(e);
  }
  if (o.is_set("json")) {
    nlohmann::ordered_json j;
    j["surface"] = o.str("surface");
    j["surface_facets"] = report.n_facets;
    j["surface_volume"] = report.volume;
    j["out"] = o.str("out");
    j["size"] = o.number("size");
    j["nodes"] = info.n_nodes;
    j["tetrahedra"] = info.n_tetrahedra;
    j["volume"] = info.volume;
    j["relative_volume_difference"] = info.volume / report.volume - 1.0;
    j["bbox_min"] = info.bbox_min;
    j["bbox_max"] = info.bbox_max;
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << "wrote " << o.str("out") << ": surface " << o.str("surface") << " (" << report.n_facets << " facets), "
            << info.n_tetrahedra << " tetrahedra, " << info.n_nodes << " nodes\n"
            << "volume " << format_number(info.volume) << " m^3 (surface encloses " << format_number(report.volume)
            << " m^3, relative difference " << format_number(info.volume / report.volume - 1.0) << ")\n";
  return 0;
}

int run_mesh(const std::vector<std::string>& args) {
  using namespace meshes;
  Options o("mesh",
            "mesh (--shape cuboid|ellipsoid|sphere (--dims L,W,H | --axes A,B,C | --radius R) |\n"
            "                  --surface FILE [--surface-unit m|km] [--feature-angle deg] [--recentre]\n"
            "                  [--scale-volume V | --scale-mean-radius R]) --size h\n"
            "                 [--refine-near x,y,z --refine-size h0 [--refine-radius r]] --out FILE.msh [--json]",
            "A tetrahedral volume mesh (Gmsh, linear tetrahedra, MSH 4.1 ASCII) for the finite-element\n"
            "signal (signal --model fem).  The cuboid spans [0,L]x[0,W]x[0,H] (the frame of eq. 2.4); the\n"
            "ellipsoid and the sphere are centred at the origin with their axes along x, y, z.  --axes are\n"
            "the FULL axis lengths, as the paper quotes them (535,294,209 m: semi-axes 267.5, 147, 104.5 m,\n"
            "volume pi/6 A B C).  With --refine-near the element size is h0 within --refine-radius of the\n"
            "point (default 4 h0) and grows linearly to h over a further 4 (h - h0).  All lengths in m.\n"
            "--surface meshes the solid inside a closed triangulated shape model (.obj, or ASCII or binary\n"
            ".stl, e.g. a published asteroid shape; checked first: closed, manifold, consistently and\n"
            "outward oriented, not self-intersecting), optionally recentred and scaled, and its surface is\n"
            "remeshed at size h.");
  o.value("shape", "NAME", "cuboid | ellipsoid | sphere")
      .value("dims", "L,W,H", "cuboid edge lengths, m")
      .value("axes", "A,B,C", "ellipsoid full axis lengths, m (e.g. 535,294,209)")
      .value("radius", "R", "sphere radius, m")
      .value("size", "h", "target element size, m")
      .value("refine-near", "x,y,z", "centre of local refinement, m (e.g. the source point)")
      .value("refine-size", "h0", "element size near --refine-near, m (0 < h0 <= h)")
      .value("refine-radius", "r", "radius of the region of size h0, m", "4 h0")
      .value("surface", "FILE", "closed triangulated surface (.obj or .stl) to mesh instead of --shape")
      .value("surface-unit", "U", "length unit of the --surface file: m or km", "m")
      .value("feature-angle", "deg", "--surface: edges sharper than this stay sharp", "40")
      .value("scale-volume", "V", "--surface: scale the shape model to this volume, m^3")
      .value("scale-mean-radius", "R", "--surface: scale it to this volume-equivalent radius, m")
      .flag("recentre", "--surface: move its centre of mass to the origin (the body frame)")
      .value("out", "FILE.msh", "output mesh file (written via a temporary file)")
      .flag("json", "print one JSON object on stdout");
  if (!o.parse(args, std::cout)) return 0;
  if (!o.given("shape") && !o.given("surface"))
    throw InputError("--shape", "is required (or --surface FILE)", "cuboid | ellipsoid | sphere");
  if (o.given("shape") && o.given("surface")) throw InputError("--surface", "cannot be combined with --shape", "one of them");
  if (!o.given("size")) throw InputError("--size", "is required", "element size h > 0 in m");
  if (!o.given("out")) throw InputError("--out", "is required", "a path ending in .msh");
  for (const char* opt : {"surface-unit", "feature-angle", "scale-volume", "scale-mean-radius"})
    if (o.given(opt) && !o.given("surface")) throw InputError(std::string("--") + opt, "only applies to --surface", "use it with --surface FILE");
  if (o.given("refine-near") != o.given("refine-size"))
    throw InputError(o.given("refine-near") ? "--refine-size" : "--refine-near", "is required with the other",
                     "both --refine-near x,y,z and --refine-size h0, or neither");
  if (o.is_set("recentre") && !o.given("surface")) throw InputError("--recentre", "only applies to --surface", "use it with --surface FILE");
  if (o.given("surface")) return run_surface_mesh(o);

  MeshSpec spec;
  try {
    spec.shape = parse_shape(o.str("shape"));
  } catch (const InputError& e) {
    throw InputError("--shape", e.problem(), e.allowed());
  }
  const char* needed = spec.shape == Shape::Cuboid ? "dims" : spec.shape == Shape::Ellipsoid ? "axes" : "radius";
  for (const char* opt : {"dims", "axes", "radius"})
    if (o.given(opt) && std::string(opt) != needed)
      throw InputError(std::string("--") + opt, "does not apply to --shape " + to_string(spec.shape),
                       std::string("--") + needed);
  if (!o.given(needed)) throw InputError(std::string("--") + needed, "is required for --shape " + to_string(spec.shape), "positive lengths in m");
  if (spec.shape == Shape::Sphere) {
    const double d = 2.0 * o.number("radius");  // MeshSpec::axes are full lengths: the diameter
    spec.axes = {d, d, d};
  } else {
    spec.axes = o.vec3(needed);  // --dims L,W,H and --axes A,B,C are full lengths, as MeshSpec::axes
  }
  spec.size = o.number("size");
  spec.refinement = refinement_from(o);
  MeshInfo info;
  try {
    info = generate_mesh(spec, o.str("out"));
  } catch (const InputError& e) {
    throw with_dashes(e);  // MeshSpec names its parameters without dashes; the command line has them
  }
  const double exact = spec.exact_volume();
  if (o.is_set("json")) {
    nlohmann::ordered_json j;
    j["shape"] = to_string(spec.shape);
    j["out"] = o.str("out");
    j["size"] = spec.size;
    j["nodes"] = info.n_nodes;
    j["tetrahedra"] = info.n_tetrahedra;
    j["volume"] = info.volume;
    j["exact_volume"] = exact;
    j["relative_volume_error"] = info.volume / exact - 1.0;
    j["bbox_min"] = info.bbox_min;
    j["bbox_max"] = info.bbox_max;
    if (spec.refinement) j["refine_size"] = spec.refinement->size;
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << "wrote " << o.str("out") << ": " << to_string(spec.shape) << ", " << info.n_tetrahedra
            << " tetrahedra, " << info.n_nodes << " nodes\n"
            << "volume " << format_number(info.volume) << " m^3 (exact " << format_number(exact)
            << " m^3, relative difference " << format_number(info.volume / exact - 1.0) << ")\n";
  return 0;
}

}  // namespace

RQ_REGISTER_SUBCOMMAND("mesh", "tetrahedral volume mesh of a cuboid, ellipsoid or sphere (Gmsh)", run_mesh);

}  // namespace rubblequake::app
