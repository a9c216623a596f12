// rubblequake modes — the breathing-mode frequency of a sphere or an ellipsoid: Lamb's exact
// sphere solution, or deal.II elastic eigenmodes of the body (docs/modal.md).
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/core/physical_ranges.h"
#include "rubblequake/core/properties.h"
#include "rubblequake/modal/fem_modes.h"
#include "rubblequake/modal/lamb.h"
#include "rubblequake/modal/material.h"

namespace rubblequake::app {
namespace {

using namespace rubblequake::modal;

std::string fmt(double v) { return format_number(v); }

// Library errors name parameters without the leading dashes; on the command line they are
// options, so "poisson: ..." becomes "--poisson: ...".
[[noreturn]] void rethrow_as_option(const InputError& e) {
  const std::string p = e.parameter();
  const std::string name = p.rfind("--", 0) == 0 ? p : "--" + p;
  throw InputError(name, e.problem(), e.allowed());
}

int modes_impl(const std::vector<std::string>& args) {
  Options o("modes",
            "modes --shape sphere|ellipsoid (--radius R | --axes a,b,c) --vp v --poisson nu\n"
            "                  [--density rho] --method lamb|fem [--size h | --refinements n] [--degree p]\n"
            "                  [--count k] [--window w] [--min-participation p] [--vp-convention p-wave|bar]\n"
            "                  [--vtu FILE] [--json]",
            "Free vibrations of a homogeneous, traction-free elastic body.  --method lamb: Lamb's exact\n"
            "solution for a sphere (for an ellipsoid: the sphere of equal volume), the breathing mode 0S0\n"
            "and its overtones, f = xi v_p / (2 pi R), beside 0S2, 0T2 and the lowest mode.  --method fem:\n"
            "deal.II eigenmodes K u = omega^2 M u of the body itself; the six rigid modes are recognised\n"
            "and skipped, the breathing mode is the one with the largest volumetric participation (share\n"
            "of strain energy in mean volume change), and the lowest elastic mode is reported beside it.\n"
            "--axes are the FULL lengths of the principal axes (Itokawa-like: 535,294,209).  SI units.");
  o.value("shape", "NAME", "sphere | ellipsoid", "sphere")
      .value("radius", "R", "sphere radius, m")
      .value("axes", "a,b,c", "ellipsoid full axis lengths, m")
      .value("vp", "v", "P-wave speed, m/s (see --vp-convention)")
      .value("poisson", "nu", "Poisson's ratio, -1 < nu < 0.5")
      .value("density", "rho", "density, kg/m^3 (frequencies do not depend on it at fixed v_p, nu)", fmt(Body{}.bulk_density))
      .value("vp-convention", "NAME",
             "p-wave: v = sqrt((lambda+2mu)/rho); bar: v = sqrt(Y/rho), the paper's eq. 2.9", "p-wave")
      .value("method", "NAME", "lamb | fem", "lamb")
      .value("size", "h", "fem: largest cell diameter, m (chooses the refinements)")
      .value("refinements", "n", "fem: global refinements of the 7-cell ball, 0 ... 5", "1")
      .value("degree", "p", "fem: polynomial degree of FE and mapping, 1 ... 4", "3")
      .value("count", "k", "lamb: radial overtones listed; fem: elastic modes from the bottom", "10")
      .value("window", "w", "fem: modes computed around the Lamb breathing estimate (0: bottom only)", "30")
      .value("min-participation", "p",
             "fem: least volumetric participation of the breathing mode (below: window doubled up to 480, then exit 1)", "0.15")
      .value("vtu", "FILE", "fem: write the mode shapes to FILE (.vtu, ParaView)")
      .flag("json", "print one JSON object on stdout");
  if (!o.parse(args, std::cout)) return 0;

  const std::string shape = o.str("shape");
  if (shape != "sphere" && shape != "ellipsoid")
    throw InputError("--shape", "unknown shape '" + shape + "'", "sphere | ellipsoid");
  const std::string method = o.str("method");
  if (method != "lamb" && method != "fem") throw InputError("--method", "unknown method '" + method + "'", "lamb | fem");
  const std::string conv = o.str("vp-convention");
  if (conv != "p-wave" && conv != "bar")
    throw InputError("--vp-convention", "unknown convention '" + conv + "'", "p-wave | bar");

  std::array<double, 3> full{};
  if (shape == "sphere") {
    if (o.given("axes")) throw InputError("--axes", "applies to --shape ellipsoid", "--radius R for a sphere");
    const double R = o.number("radius");
    physical::require("--radius", R, physical::domain_length);
    full = {2 * R, 2 * R, 2 * R};
  } else {
    if (o.given("radius")) throw InputError("--radius", "applies to --shape sphere", "--axes a,b,c for an ellipsoid");
    if (!o.given("axes")) throw InputError("--axes", "is required for --shape ellipsoid", "a,b,c > 0 in m");
    const auto a = o.list("axes");
    if (a.size() != 3) throw InputError("--axes", "needs three lengths", "a,b,c > 0 in m");
    for (double x : a) physical::require("--axes", x, physical::domain_length);
    full = {a[0], a[1], a[2]};
  }
  const double quoted_vp = o.number("vp");
  const double nu = o.number("poisson");
  const double rho = o.number("density");
  const int count = static_cast<int>(o.integer("count", 1, 500));

  double vp = 0.0;
  try {
    physical::require("vp", quoted_vp, physical::wave_speed);
    if (!(nu > -1.0 && nu < 0.5)) throw InputError("poisson", "got " + fmt(nu), "-1 < nu < 0.5");
    physical::require("density", rho, physical::density);
    vp = p_wave_speed(quoted_vp, nu, conv == "bar" ? SpeedConvention::Bar : SpeedConvention::PWave);
  } catch (const InputError& e) {
    rethrow_as_option(e);
  }
  const double R_eq = shape == "sphere" ? full[0] / 2 : equal_volume_radius(full[0], full[1], full[2]);
  const double lamb_f0 = lamb_breathing_frequency(vp, R_eq, nu);
  nlohmann::ordered_json j;
  j["method"] = method;
  j["shape"] = shape;
  j["axes_m"] = full;
  j["vp"] = vp;
  j["vp_quoted"] = quoted_vp;
  j["vp_convention"] = conv;
  j["poisson"] = nu;
  j["density"] = rho;
  j["equal_volume_radius"] = R_eq;

  if (method == "lamb") {
    for (const char* opt : {"size", "refinements", "degree", "window", "vtu"})
      if (o.given(opt)) throw InputError(std::string("--") + opt, "only applies to --method fem", "omit it for lamb");
    const auto xi = lamb_radial_roots(nu, count);
    std::vector<double> f;
    for (double x : xi) f.push_back(x * vp / (constants::two_pi * R_eq));
    const double f_s2 = quadrupole_frequency(vp, R_eq, nu);
    const double f_t2 = toroidal_quadrupole_frequency(vp, R_eq, nu);
    const double f_low = lowest_sphere_frequency(vp, R_eq, nu);
    j["breathing_frequency_hz"] = f[0];
    j["breathing_xi"] = xi[0];
    j["radial_frequencies_hz"] = f;
    j["radial_xi"] = xi;
    j["quadrupole_0S2_hz"] = f_s2;
    j["toroidal_0T2_hz"] = f_t2;
    j["lowest_frequency_hz"] = f_low;
    j["paper_frequency_hz"] = SeismicProperties{}.frequency;
    if (o.is_set("json")) {
      std::cout << j.dump() << "\n";
      return 0;
    }
    std::cout << "Lamb's free elastic sphere" << (shape == "ellipsoid" ? " of the ellipsoid's volume" : "")
              << ": R = " << fmt(R_eq) << " m, v_p = " << fmt(vp) << " m/s, nu = " << fmt(nu) << "\n"
              << "  breathing mode 0S0: xi = " << std::setprecision(8) << xi[0] << ", f0 = " << fmt(f[0])
              << " Hz (" << fmt(xi[0] / constants::two_pi) << " v_p/R; paper, eq. 2.14: " << fmt(SeismicProperties{}.frequency) << " Hz)\n";
    for (int i = 1; i < count; ++i)
      std::cout << "  overtone " << i << "S0: xi = " << xi[i] << ", f = " << fmt(f[i]) << " Hz\n";
    std::cout << "  quadrupole 0S2: f = " << fmt(f_s2) << " Hz;  toroidal 0T2: f = " << fmt(f_t2) << " Hz\n"
              << "  lowest elastic mode: " << fmt(f_low) << " Hz\n";
    return 0;
  }

  FemModalOptions fo;
  fo.shape = shape == "sphere" ? BodyShape::Sphere : BodyShape::Ellipsoid;
  fo.axes = {full[0], full[1], full[2]};  // full lengths (a sphere: its diameter)
  fo.p_wave_speed = vp;
  fo.poisson = nu;
  fo.density = rho;
  if (o.given("size") && o.given("refinements"))
    throw InputError("--size", "given together with --refinements", "one of --size h | --refinements n");
  fo.refinements = static_cast<unsigned>(o.integer("refinements", 0, 5));
  fo.fe_degree = static_cast<unsigned>(o.integer("degree", 1, 4));
  fo.n_window = static_cast<unsigned>(o.integer("window", 0, 500));
  fo.n_lowest = static_cast<unsigned>(count);
  if (o.given("size")) {
    fo.max_cell_size = o.number("size");
    require_positive("--size", fo.max_cell_size, "m");
  }
  if (o.given("vtu")) fo.vtu_file = o.str("vtu");
  fo.min_breathing_participation = o.number("min-participation");

  FemModalResult r;
  try {
    r = solve_fem_modes(fo);
  } catch (const InputError& e) {
    rethrow_as_option(e);
  }
  // --size chooses the refinements (at most 5; a size that needs more is refused by
  // solve_fem_modes as an InputError naming --size, before any work).
  const FemMode& b = r.modes[r.breathing_index];
  std::vector<double> freqs;
  nlohmann::ordered_json modes = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < r.modes.size(); ++i) {
    const FemMode& m = r.modes[i];
    if (m.rigid) continue;
    freqs.push_back(m.frequency_hz);
    nlohmann::ordered_json mj;
    mj["frequency_hz"] = m.frequency_hz;
    mj["volumetric_participation"] = m.volumetric_participation;
    mj["radial_participation"] = m.radial_participation;
    mj["breathing"] = static_cast<int>(i) == r.breathing_index;
    modes.push_back(mj);
  }
  j["breathing_frequency_hz"] = b.frequency_hz;
  j["breathing_volumetric_participation"] = b.volumetric_participation;
  j["breathing_participation_bound"] = r.participation_bound;
  j["participation_sum"] = r.participation_sum;
  j["window_used"] = r.window_used;
  j["window_widenings"] = r.widenings;
  j["lowest_frequency_hz"] = r.lowest_frequency();
  j["frequencies_hz"] = freqs;
  j["modes"] = modes;
  j["rigid_modes_skipped"] = r.n_rigid;
  j["lamb_equal_volume_breathing_hz"] = lamb_f0;
  j["paper_frequency_hz"] = SeismicProperties{}.frequency;
  j["dofs"] = r.n_dofs;
  j["cells"] = r.n_cells;
  j["refinements"] = r.refinements;
  j["degree"] = r.fe_degree;
  j["max_cell_diameter_m"] = r.max_cell_diameter;
  j["volume_m3"] = r.volume;
  j["solve_seconds"] = r.setup_seconds + r.factorize_seconds + r.eigen_seconds;
  if (!fo.vtu_file.empty()) j["vtu"] = fo.vtu_file;
  if (o.is_set("json")) {
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << "FEM elastic modes of the " << shape << " " << fmt(full[0]) << " x " << fmt(full[1]) << " x "
            << fmt(full[2]) << " m (v_p = " << fmt(vp) << " m/s, nu = " << fmt(nu) << "): " << r.n_cells
            << " cells, Q" << r.fe_degree << ", " << r.n_dofs << " DoFs, "
            << fmt(r.setup_seconds + r.factorize_seconds + r.eigen_seconds) << " s\n"
            << "  rigid modes recognised and skipped: " << r.n_rigid << "\n"
            << "      f (Hz)     vol. part.  radial part.\n";
  for (std::size_t i = 0; i < r.modes.size(); ++i) {
    const FemMode& m = r.modes[i];
    if (m.rigid) continue;
    std::cout << "  " << std::setw(12) << fmt(m.frequency_hz) << "  " << std::fixed << std::setprecision(4)
              << std::setw(10) << m.volumetric_participation << "  " << std::setw(10) << m.radial_participation
              << std::defaultfloat << std::setprecision(6)
              << (static_cast<int>(i) == r.breathing_index ? "   <- breathing" : "")
              << (static_cast<int>(i) == r.lowest_elastic_index ? "   <- lowest" : "") << "\n";
  }
  std::cout << "  breathing mode: " << fmt(b.frequency_hz) << " Hz (volumetric participation "
            << fmt(b.volumetric_participation) << ", bound " << fmt(r.participation_bound) << "; computed modes carry "
            << fmt(r.participation_sum) << " of 1";
  if (r.widenings > 0) std::cout << "; window widened to " << r.window_used;
  std::cout << ");  lowest elastic mode: " << fmt(r.lowest_frequency())
            << " Hz\n  Lamb, sphere of equal volume (R = " << fmt(R_eq) << " m): " << fmt(lamb_f0)
            << " Hz;  paper (eq. 2.14): " << fmt(SeismicProperties{}.frequency) << " Hz\n";
  if (!fo.vtu_file.empty()) std::cout << "  mode shapes: " << fo.vtu_file << "\n";
  return 0;
}

}  // namespace

/// The `modes` subcommand (registered below); exposed for callers that bypass the registry.
int run_modes(const std::vector<std::string>& args) { return modes_impl(args); }

RQ_REGISTER_SUBCOMMAND("modes", "breathing-mode frequency: Lamb's sphere or FEM eigenmodes of sphere/ellipsoid",
                       run_modes);

}  // namespace rubblequake::app
