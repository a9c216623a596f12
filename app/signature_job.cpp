#include "signature_job.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/hdf5_file.h"
#include "rubblequake/diffusion/paper_cases.h"

namespace rubblequake::app {

using namespace diffusion;

double receiver_gravity(const RunParameters& p, const diffusion::Cuboid& box, const Vec3& receiver) {
  if (p.gravity.model == gravity::GravityModel::Constant) return p.body.surface_gravity;
  const std::string& name = p.receiver;
  if (name == "X1" || name == "X2" || name == "X3") return p.gravity_at(gravity::named_point(p.body, name));
  const Vec3 x{receiver[0] - 0.5 * box.length, receiver[1] - 0.5 * box.width, receiver[2] - 0.5 * box.height};
  try {
    return p.gravity_at(x);
  } catch (const InputError& e) {
    throw InputError("Signal/Receiver", "Gravity/Model = local: " + e.problem(),
                     "X1 | X2 | X3, or a point on the body's ellipsoid (cuboid frame)");
  }
}

SignatureResult compute_signature(const RunParameters& p, int samples) {
  SignatureResult r;
  r.box = p.cuboid();
  r.receiver = parse_point("Signal/Receiver", p.receiver, r.box);
  r.box.require_inside("Signal/Receiver", r.receiver);
  r.source = {r.receiver[0] + p.impact_offset, r.receiver[1], r.receiver[2]};
  r.box.require_inside("Signal/Impact offset", r.source);
  DiffusionParameters dq = p.diffusion_parameters();
  DiffusionParameters dinf = dq;
  dinf.quality = std::numeric_limits<double>::infinity();
  const CuboidSignal sq(r.box, dq, r.source, r.receiver), sinf(r.box, dinf, r.source, r.receiver);
  MetricOptions mo;
  mo.fall_off_fraction = p.fall_off_fraction;
  r.metrics_q = compute_metrics(sq, mo);
  r.metrics_inf = compute_metrics(sinf, mo);
  diffusion::ShakingModel model = p.shaking_model();
  if (p.normalisation == EnergyNormalisation::PaperImplied)
    model.normalisation_factor = paper_implied_factor(r.box, dq, p.seismic, p.impactor, model);
  r.normalisation_factor = model.normalisation_factor;
  // N (paper-implied) is fixed with the paper's one g; Gamma and A at the receiver use the
  // Gravity choice's g there.
  r.gravity = receiver_gravity(p, r.box, r.receiver);
  model.surface_gravity = r.gravity;
  r.shaking = shaking_from_peak(r.metrics_q.peak_value, p.impactor.seismic_energy(p.seismic.efficiency), model);
  // tau from 1e-1 to 1e8 (t from 1.7 ms to 1.7e6 s): arrival, decay and the Q damping.
  for (int i = 0; i < samples; ++i) {
    const double tau = std::pow(10.0, -1.0 + 9.0 * i / (samples - 1));
    const double t = tau * SignatureCase::time_unit;
    r.t.push_back(t);
    r.tau.push_back(tau);
    r.eps_q.push_back(sq(t));
    r.eps_inf.push_back(sinf(t));
  }
  return r;
}

namespace {
std::string f(double v) { return format_number(v); }

// signature.csv: one row per sample; signature.gp takes its column numbers from here by name.
struct SignatureSample {
  double t, tau, eps_q, eps_inf;
};
/// The name of the Q-as-given column (its Q in the name, e.g. eps_Q1500).
std::string eps_q_column(double quality) { return "eps_Q" + f(quality); }
std::vector<CsvColumn<SignatureSample>> signature_columns(double quality) {
  return {
      {"t_s", [](std::ostream& o, const SignatureSample& s) { o << s.t; }},
      {"tau", [](std::ostream& o, const SignatureSample& s) { o << s.tau; }},
      {eps_q_column(quality), [](std::ostream& o, const SignatureSample& s) { o << s.eps_q; }},
      {"eps_Qinf", [](std::ostream& o, const SignatureSample& s) { o << s.eps_inf; }},
  };
}
}  // namespace

void write_signature(const RunParameters& p, const SignatureResult& r, RunDirectory& dir, std::ostream& log) {
  std::ostringstream csv;
  csv.precision(12);
  csv << "# fig:signature: eps (mean-normalised seismic energy density) at the receiver; tau = t / "
      << SignatureCase::time_unit << " s\n";
  const auto columns = signature_columns(p.seismic.quality);
  std::vector<SignatureSample> samples;
  samples.reserve(r.t.size());
  for (std::size_t i = 0; i < r.t.size(); ++i) samples.push_back({r.t[i], r.tau[i], r.eps_q[i], r.eps_inf[i]});
  write_csv(csv, columns, samples);
  write_file_atomically(dir.path("signature.csv"), csv.str());

  // signature.csv's columns by name
  const auto col = [&](const std::string& name) { return csv_column(columns, name); };
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,600 enhanced font 'Sans,11'\n"
     << "set output 'signature.png'\n"
     << "set datafile separator ','\n"
     << "set title 'Seismic energy at X after an impact " << f(p.impact_offset) << " m east (cuboid "
     << f(r.box.length) << "x" << f(r.box.width) << "x" << f(r.box.height) << " m, K = " << f(p.seismic.diffusivity)
     << " m^2/s)'\n"
     << "set xlabel '{/Symbol t} = t / " << SignatureCase::time_unit << " s'\n"
     << "set ylabel '{/Symbol e}_s (normalised to the mean)'\n"
     << "set logscale xy\nset format x '10^{%L}'\nset format y '10^{%L}'\nset grid\n"
     << "set yrange [1e-6:*]\nset key top right\n"
     << "set label 1 sprintf('peak %.3g at {/Symbol t} = %.3g', " << r.metrics_q.peak_value << ", "
     << r.metrics_q.peak_time / SignatureCase::time_unit << ") at " << r.metrics_q.peak_time / SignatureCase::time_unit * 3
     << "," << r.metrics_q.peak_value << "\n"
     << "plot 'signature.csv' skip 2 using " << col("tau") << ":" << col(eps_q_column(p.seismic.quality))
     << " with lines lw 2 title 'Q = " << f(p.seismic.quality) << "', \\\n"
     << "     '' skip 2 using " << col("tau") << ":" << col("eps_Qinf") << " with lines lw 2 dt 2 title 'Q = {/Symbol \\245}'\n";
  write_file_atomically(dir.path("signature.gp"), gp.str());
  bool png = false;
  if (p.figures) png = run_gnuplot(dir.path("signature.gp"));

  std::ostringstream prm;
  write_parameters(p, prm);
  write_file_atomically(dir.path("parameters.prm"), prm.str());

  {  // the same time series in HDF5, with units and every input parameter as attributes
    Hdf5File h5(dir.path("signature.h5"));
    h5.attribute("/", "description", "rubblequake fig:signature: mean-normalised seismic energy density at the receiver");
    h5.dataset("/t", r.t, "s", "time since the impact");
    h5.dataset("/tau", r.tau, "1", "t / 0.0166667 s (P-wave time over 50 m in basalt)");
    h5.dataset("/eps_Q", r.eps_q, "1", "eps for Q = " + f(p.seismic.quality));
    h5.dataset("/eps_Qinf", r.eps_inf, "1", "eps for Q = inf");
    // Single numbers as scalar datasets with their units (docs/schedule-format.md).
    h5.scalar("/metrics/peak_value", r.metrics_q.peak_value, "1", "peak of eps (mean-normalised), Q as given");
    h5.scalar("/metrics/peak_time", r.metrics_q.peak_time, "s", "time of the peak");
    h5.scalar("/metrics/fall_off_time", r.metrics_q.fall_off_time, "s", "fall-off time (eq. 3.16, Signal/Fall-off fraction)");
    h5.scalar("/metrics/integral", r.metrics_q.integral, "s", "integral of eps over time");
    h5.attribute("/", "normalisation", to_string(p.normalisation));
    h5.scalar("/shaking/impactor_diameter", p.impactor.diameter, "m", "impactor diameter D");
    h5.scalar("/shaking/normalisation_factor", r.normalisation_factor, "1", "energy normalisation factor N");
    h5.scalar("/shaking/seismic_energy", r.shaking.seismic_energy, "J", "seismic energy of the impact (eq. 2.10)");
    h5.scalar("/shaking/peak_specific_energy", r.shaking.specific_energy, "J/kg", "peak specific seismic energy at the receiver");
    h5.scalar("/shaking/gamma", r.shaking.gamma, "1", "peak surface acceleration over g (eq. 2.6)");
    h5.scalar("/shaking/amplitude", r.shaking.amplitude, "m", "surface amplitude A = Gamma g / omega^2");
    h5.scalar("/cuboid/length", r.box.length, "m", "cuboid L (along x)");
    h5.scalar("/cuboid/width", r.box.width, "m", "cuboid W (along y)");
    h5.scalar("/cuboid/height", r.box.height, "m", "cuboid H (along z)");
    write_parameters_hdf5(h5, prm.str());
    h5.close();
  }

  auto row = [&](const char* name, const SignalMetrics& m) {
    std::ostringstream s;
    s << "| " << name << " | " << f(m.peak_value) << " | " << f(m.peak_time) << " | "
      << f(m.peak_time / SignatureCase::time_unit) << " | " << f(m.fall_off_time) << " | " << f(m.integral) << " |\n";
    return s.str();
  };
  std::ostringstream md;
  md << "# rubblequake run: fig:signature\n\n"
     << "Closed-form seismic signal in the cuboid (eq. 2.4) at the receiver " << p.receiver << " = (" << f(r.receiver[0])
     << ", " << f(r.receiver[1]) << ", " << f(r.receiver[2]) << ") m for an impact " << f(p.impact_offset)
     << " m east of it at (" << f(r.source[0]) << ", " << f(r.source[1]) << ", " << f(r.source[2]) << ") m.\n\n"
     << "Cuboid (" << to_string(p.cuboid_choice) << "): " << f(r.box.length) << " x " << f(r.box.width) << " x "
     << f(r.box.height) << " m; K = " << f(p.seismic.diffusivity) << " m^2/s; f = " << f(p.seismic.frequency)
     << " Hz; sigma = " << f(p.source_width) << " m.  eps is the energy density over its mean E_i/V.\n\n"
     << "| Q | peak eps | peak time (s) | peak tau | fall-off time (s) | integral (s) |\n|---|---|---|---|---|---|\n"
     << row(("Q = " + f(p.seismic.quality)).c_str(), r.metrics_q) << row("Q = inf", r.metrics_inf)
     << "\nFall-off at " << f(p.fall_off_fraction) << " of the peak (eq. 3.16); the integral runs from 0 to the "
     << "fall-off time.  Infinite values (Q = inf) mean the signal never falls off.\n\n"
     << "Shaking at the receiver (eqs. 2.5, 2.6, 2.10; Q peak) for an impactor of " << f(p.impactor.diameter)
     << " m (" << f(p.impactor.density) << " kg/m^3, " << f(p.impactor.velocity) << " m/s, eta = "
     << f(p.seismic.efficiency) << "): E_i = " << f(r.shaking.seismic_energy) << " J, peak specific energy "
     << f(r.shaking.specific_energy) << " J/kg, Gamma = " << f(r.shaking.gamma) << ", A = " << f(r.shaking.amplitude)
     << " m (rho_a = " << f(p.surface_density) << " kg/m^3, g = " << f(r.gravity) << " m/s^2 (Gravity/Model = "
     << p.gravity.name() << "), "
     << to_string(p.normalisation) << " normalisation, N = " << f(r.normalisation_factor) << ").\n\n"
     << "Files: `signature.csv` (t, tau, eps), " << (png ? "`signature.png`, " : "") << "`signature.gp` (gnuplot), "
     << "`signature.h5` (the same in HDF5), `parameters.prm` (the parameters used).\n";
  write_file_atomically(dir.path("summary.md"), md.str());
  log << md.str();
}

}  // namespace rubblequake::app
