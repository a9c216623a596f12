// rubblequake signal --model fem — the signal eps(t) at a receiver from the finite-element
// solution of eq. 2.1 on a volume mesh.  Registered as the internal hook "signal:fem", which
// `rubblequake signal` calls with its own arguments when --model fem is given.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "signal_options.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/diffusion/fem/fem_diffusion.h"
#include "rubblequake/meshes/meshes.h"

namespace rubblequake::app {

int run_signal_fem(const std::vector<std::string>& args) {
  using namespace diffusion;
  const fem::FemOptions fo;
  auto fmt = [](double v) { return format_number(v); };
  Options o("signal --model fem",
            "signal --model fem --mesh FILE.msh --source x,y,z --receiver x,y,z --source-width sigma\n"
            "                   [--diffusivity K] [--frequency f] [--quality Q] [--times t1,t2,...] [--json]",
            "The normalised seismic energy density eps (energy density / its mean E_i/V, V the mesh volume)\n"
            "at a receiver, from the finite-element solution of eq. 2.1 with d eps/dn = 0 on the mesh\n"
            "surface: P2 (tetrahedra) or Q2 (hexahedra) elements, adaptive BDF time stepping (SUNDIALS\n"
            "IDA) from 0 to --end-time, the damping exp(-2 pi f t/Q) applied exactly.  The source is a\n"
            "Gaussian of width sigma > 0 at --source, restricted to the body and carrying the whole\n"
            "energy.  Reports eps at --times (interpolated) and the peak, fall-off (eq. 3.16) and\n"
            "integral of the sampled series.  Points are x,y,z in m in the mesh's frame.");
  o.value("model", "NAME", "fem", "fem")
      .value("mesh", "FILE", "volume mesh (.msh), e.g. from `rubblequake mesh`")
      .value("source", "x,y,z", "centre of the Gaussian source (impact point), m")
      .value("receiver", "x,y,z", "receiver point (inside or on the surface), m")
      .value("times", "t1,t2,...", "times at which eps is reported, s (0 .. end time)", "the solver's samples")
      .value("fall-off-fraction", "F", "fall-off at F times the peak (eq. 3.16)", "1e-4")
      .value("end-time", "T", "last time solved, s", fmt(fo.end_time))
      .value("time-scale", "tau0", "time stretch t = tau0 (e^s - 1): linear sampling before tau0, s", fmt(fo.time_scale))
      .value("samples-per-decade", "N", "output samples per decade of t", std::to_string(fo.samples_per_decade))
      .value("fem-degree", "p", "element degree, 1 or 2", std::to_string(fo.degree))
      .value("rtol", "r", "relative local error tolerance of the time stepping", fmt(fo.relative_tolerance))
      .value("vtu", "PREFIX", "write eps on the mesh for ParaView: PREFIX_<k>.vtu and PREFIX.pvd")
      .value("vtu-times", "t1,t2,...", "times of the VTU snapshots, s", "0.01,0.1,1,10,100,1000")
      .flag("json", "print one JSON object on stdout");
  declare_diffusion_options(o, "standard deviation of the Gaussian source, m (> 0)", "");
  declare_impactor_options(o);
  // Options of the closed-form `signal` that the FEM does not use: accepted by the parser so
  // that `signal` can pass its arguments on, and rejected here with a clear message.
  for (const char* name : {"dims", "normalisation"}) o.value(name, "V", "(--model cuboid only)");
  declare_curved_options(o);
  if (!o.parse(args, std::cout)) return 0;
  for (const char* name : {"dims", "normalisation"})
    if (o.given(name))
      throw InputError(std::string("--") + name, "is not supported with --model fem (yet)", "omit it, or --model cuboid");
  if (o.str("model") != "fem") throw InputError("--model", "got '" + o.str("model") + "'", "fem");
  for (const char* name : {"mesh", "source", "receiver", "source-width"})
    if (!o.given(name))
      throw InputError(std::string("--") + name, "is required with --model fem",
                       std::string(name) == "source-width" ? "sigma > 0 in m (e.g. the crater radius)" : "see --help");

  const DiffusionParameters p = read_diffusion_options(o, true);
  fem::FemOptions opt;
  opt.end_time = o.number("end-time");
  opt.time_scale = o.number("time-scale");
  opt.samples_per_decade = static_cast<int>(o.integer("samples-per-decade", 1, 1000));
  opt.degree = static_cast<int>(o.integer("fem-degree", 1, 2));
  opt.relative_tolerance = o.number("rtol");
  opt.curved_axes = read_curved_options(o, std::cerr);
  if (o.given("vtu")) {
    opt.vtu_prefix = o.str("vtu");
    // Snapshot times past the end time: an error when given, reported when from the default.
    std::string skipped;
    for (double t : o.list("vtu-times")) {
      if (t <= opt.end_time) opt.vtu_times.push_back(t);
      else if (o.given("vtu-times"))
        throw InputError("--vtu-times", "got " + fmt(t) + " s, past the --end-time " + fmt(opt.end_time) + " s",
                         "times 0 ... " + fmt(opt.end_time) + " s");
      else skipped += (skipped.empty() ? "" : ", ") + fmt(t);
    }
    if (!skipped.empty())
      std::cerr << "rubblequake: default VTU times past the end time " << fmt(opt.end_time) << " s skipped: " << skipped
                << " s\n";
  }
  const Vec3 source = o.vec3("source"), receiver = o.vec3("receiver");
  MetricOptions mo;
  mo.fall_off_fraction = o.number("fall-off-fraction");
  if (!(mo.fall_off_fraction > 0 && mo.fall_off_fraction < 1))
    throw InputError("--fall-off-fraction", "got " + fmt(mo.fall_off_fraction), "(0, 1)");

  const fem::FemDiffusion solver = [&] {
    try {
      return fem::FemDiffusion(o.str("mesh"), p, opt);
    } catch (const InputError& e) {
      const std::string name = e.parameter();
      throw InputError(name.rfind("--", 0) == 0 ? name : "--" + name, e.problem(), e.allowed());
    }
  }();
  fem::FemSolution s;
  try {
    s = solver.solve(source, {receiver});
  } catch (const InputError& e) {
    const std::string name = e.parameter();
    throw InputError(name.rfind("--", 0) == 0 ? name : "--" + name, e.problem(), e.allowed());
  }
  std::vector<double> times = s.times, values = s.epsilon[0];
  if (o.given("times")) {
    times = o.list("times");
    values.clear();
    for (double t : times) {
      if (!(t >= 0.0) || t > opt.end_time)
        throw InputError("--times", "got " + fmt(t), "0 .. " + fmt(opt.end_time) + " s (the --end-time)");
      values.push_back(s.epsilon_at(0, t));
    }
  }
  const SignalMetrics m = s.metrics(0, mo.fall_off_fraction);
  double energy_error = 0.0;
  for (std::size_t k = 0; k < s.times.size(); ++k)
    energy_error = std::max(energy_error, std::abs(s.total_energy[k] / std::exp(-p.damping_rate() * s.times[k]) - 1.0));

  // Shaking from the peak (eqs. 2.5, 2.6, 2.10), with the mesh's volume as V (conserving).
  std::optional<ImpactorShaking> imp = read_impactor_options(o, solver.volume(), p.frequency);
  nlohmann::ordered_json j;
  Shaking sh;
  if (imp) sh = add_shaking(j, *imp, m.peak_value, EnergyNormalisation::Conserving);
  if (o.is_set("json")) {
    j["model"] = "fem";
    j["mesh"] = o.str("mesh");
    add_signal(j, times, values, m);
    j["distance"] = distance(source, receiver);
    j["source_width"] = p.source_width;
    j["receiver_offset"] = s.receiver_offsets[0];
    j["mesh_volume"] = solver.volume();
    j["dofs"] = s.n_dofs;
    j["cells"] = s.n_cells;
    j["energy_conservation_error"] = energy_error;
    j["wall_seconds"] = s.wall_seconds;
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << "finite-element signal (eq. 2.1) on " << o.str("mesh") << ": " << s.n_cells << " cells, " << s.n_dofs
            << " DoFs, volume " << fmt(solver.volume()) << " m^3\n"
            << "K = " << fmt(p.diffusivity) << " m^2/s, f = " << fmt(p.frequency) << " Hz, Q = " << fmt(p.quality)
            << ", sigma = " << fmt(p.source_width) << " m, source-receiver distance " << fmt(distance(source, receiver))
            << " m\n";
  if (s.receiver_offsets[0] > 0)
    std::cout << "receiver moved " << fmt(s.receiver_offsets[0]) << " m onto the faceted mesh surface\n";
  std::cout << "\n        t [s]        eps (mean-normalised)\n";
  for (std::size_t i = 0; i < times.size(); ++i)
    std::cout << std::setw(14) << fmt(times[i]) << "   " << std::setw(14) << std::setprecision(8) << values[i] << "\n";
  std::cout << "\npeak           eps_p = " << fmt(m.peak_value) << " at t = " << fmt(m.peak_time) << " s\n"
            << "fall-off       t_f = " << fmt(m.fall_off_time) << " s (eps = " << fmt(mo.fall_off_fraction)
            << " eps_p)\n"
            << "integral       int_0^t_f eps dt = " << fmt(m.integral) << " s\n"
            << "energy         max |int eps dV / (V exp(-2 pi f t/Q)) - 1| = " << fmt(energy_error) << "\n"
            << "solve          " << fmt(s.wall_seconds) << " s\n";
  if (imp) print_shaking(std::cout, sh, "conserving");
  if (!opt.vtu_prefix.empty()) std::cout << "wrote " << opt.vtu_prefix << ".pvd and its .vtu files\n";
  return 0;
}

RQ_REGISTER_SUBCOMMAND("signal:fem", "finite-element signal on a mesh (signal --model fem)", run_signal_fem);

}  // namespace rubblequake::app
