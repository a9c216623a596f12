// rubblequake signal — the seismic signal eps(t) at a receiver for one impact.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "signal_options.h"
#include "rubblequake/core/errors.h"
#include "rubblequake/diffusion/metrics.h"
#include "rubblequake/diffusion/paper_cases.h"
#include "rubblequake/diffusion/shaking.h"

namespace rubblequake::app {
namespace {

std::string fmt(double v) { return format_number(v); }

int run_signal(const std::vector<std::string>& args) {
  using namespace diffusion;
  // --model fem hands the whole command line to the finite-element hook, which has its own
  // options (mesh, time stepping) and help.
  for (size_t i = 0; i < args.size(); ++i) {
    const bool fem = args[i] == "--model=fem" || (args[i] == "--model" && i + 1 < args.size() && args[i + 1] == "fem");
    if (!fem) continue;
    const auto& cmds = subcommands();
    const auto it = cmds.find("signal:fem");
    if (it == cmds.end()) throw InputError("--model", "fem is not built into this rubblequake", "cuboid");
    return it->second.run(args);
  }
  const DiffusionParameters dp;
  Options o("signal",
            "signal [--model cuboid|fem] [--dims L,W,H] [--source P] [--receiver P] [--diffusivity K]\n"
            "                   [--frequency f] [--quality Q] [--source-width sigma] [--times t1,t2,...]\n"
            "                   [--impactor-diameter D] [--json]",
            "The normalised seismic energy density eps (energy density / its mean E_i/V) at a receiver\n"
            "after an impact at a source, from the closed-form solution of eq. 2.1 in the cuboid\n"
            "[0,L]x[0,W]x[0,H] (eq. 2.4), with its peak, fall-off time (eq. 3.16) and integral.  With\n"
            "--impactor-diameter also the peak specific seismic energy, Gamma (eq. 2.6) and the\n"
            "amplitude A (eq. 2.5) for the impactor of tab:properties.  Points are x,y,z in m, or\n"
            "X1, X2, X3 (the centres of the faces x = L, y = W, z = H).  Defaults: receiver X2 and\n"
            "source 50 m east of it (fig:signature).");
  o.value("model", "NAME", "cuboid (closed form, eq. 2.4) or fem (finite elements on --mesh)", "cuboid")
      .value("dims", "L,W,H", "cuboid dimensions, m", "535,294,209")
      .value("source", "P", "impact point (x,y,z in m, or X1|X2|X3)", "X2 + 50 m along x")
      .value("receiver", "P", "receiver point (x,y,z in m, or X1|X2|X3)", "X2")
      .value("times", "t1,t2,...", "times at which eps is reported, s (>= 0)", "25 points, 1e-3 .. 1e5 s")
      .value("fall-off-fraction", "F", "fall-off at F times the peak (eq. 3.16)", "1e-4")
      .value("normalisation", "NAME", "energy normalisation: conserving | paper-implied", "conserving")
      .value("mesh", "FILE", "volume mesh (.msh) for --model fem (see 'signal --model fem --help')")
      .flag("json", "print one JSON object on stdout");
  declare_diffusion_options(o, "standard deviation of the Gaussian source, m (0 = delta)", fmt(dp.source_width));
  declare_impactor_options(o);
  if (!o.parse(args, std::cout)) return 0;

  const std::string model = o.str("model");
  if (model != "cuboid") throw InputError("--model", "unknown model '" + model + "'", "cuboid | fem");
  if (o.given("mesh")) throw InputError("--mesh", "only applies to --model fem", "omit it for the cuboid");

  const auto dims = o.list("dims");
  if (dims.size() != 3) throw InputError("--dims", "needs three lengths", "L,W,H > 0 in m");
  Cuboid box{dims[0], dims[1], dims[2]};
  box.validate();
  const Vec3 receiver = o.given("receiver") ? parse_point("--receiver", o.str("receiver"), box) : patch_point(box, 2);
  const Vec3 x2 = patch_point(box, 2);
  const Vec3 source = o.given("source") ? parse_point("--source", o.str("source"), box) : Vec3{x2[0] + 50.0, x2[1], x2[2]};
  box.require_inside("--receiver", receiver);
  box.require_inside("--source", source);

  const DiffusionParameters p = read_diffusion_options(o, false);
  if (p.source_width == 0.0 && distance(source, receiver) == 0.0)
    throw InputError("--receiver", "equals the source with --source-width 0 (infinite energy density)",
                     "a receiver distinct from the source, or --source-width > 0 m");

  std::vector<double> times;
  if (o.given("times")) {
    times = o.list("times");
    for (double t : times)
      if (!(t >= 0.0) || std::isinf(t)) throw InputError("--times", "got " + fmt(t), ">= 0 s, finite");
  } else {
    for (int i = 0; i <= 24; ++i) times.push_back(std::pow(10.0, -3.0 + i * (8.0 / 24.0)));
  }

  MetricOptions mo;
  mo.fall_off_fraction = o.number("fall-off-fraction");
  if (!(mo.fall_off_fraction > 0 && mo.fall_off_fraction < 1))
    throw InputError("--fall-off-fraction", "got " + fmt(mo.fall_off_fraction), "(0, 1)");

  const CuboidSignal s(box, p, source, receiver);
  std::vector<double> values;
  for (double t : times) values.push_back(s(t));
  const SignalMetrics m = compute_metrics(s, mo);

  nlohmann::ordered_json j;
  j["model"] = "cuboid";
  add_signal(j, times, values, m);
  j["distance"] = s.distance();
  j["source_width"] = p.source_width;

  const EnergyNormalisation norm = parse_normalisation(o.str("normalisation"));
  std::optional<ImpactorShaking> imp = read_impactor_options(o, box.volume(), p.frequency);
  Shaking sh;
  if (imp) {
    if (norm == EnergyNormalisation::PaperImplied)
      imp->model.normalisation_factor = paper_implied_factor(box, p, imp->props, imp->impactor, imp->model);
    sh = add_shaking(j, *imp, m.peak_value, norm);
  }

  if (o.is_set("json")) {
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << "closed-form cuboid signal (eq. 2.4), cuboid " << fmt(box.length) << " x " << fmt(box.width) << " x "
            << fmt(box.height) << " m, K = " << fmt(p.diffusivity) << " m^2/s, f = " << fmt(p.frequency)
            << " Hz, Q = " << fmt(p.quality) << ", sigma = " << fmt(p.source_width) << " m\n"
            << "source-receiver distance " << fmt(s.distance()) << " m\n\n"
            << "        t [s]        eps (mean-normalised)\n";
  for (size_t i = 0; i < times.size(); ++i)
    std::cout << std::setw(14) << fmt(times[i]) << "   " << std::setw(14) << std::setprecision(8) << values[i] << "\n";
  std::cout << "\npeak           eps_p = " << fmt(m.peak_value) << " at t = " << fmt(m.peak_time) << " s\n"
            << "fall-off       t_f = " << fmt(m.fall_off_time) << " s (eps = " << fmt(mo.fall_off_fraction)
            << " eps_p)\n"
            << "integral       int_0^t_f eps dt = " << fmt(m.integral) << " s\n";
  if (imp) print_shaking(std::cout, sh, o.str("normalisation"));
  return 0;
}

}  // namespace

RQ_REGISTER_SUBCOMMAND("signal", "seismic signal at a receiver for one impact (closed-form cuboid, eq. 2.4)", run_signal);

}  // namespace rubblequake::app
