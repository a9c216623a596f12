#include "rubblequake/history/loading.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "rubblequake/core/errors.h"

namespace rubblequake::history {

DurationModel parse_duration_model(const std::string& n) {
  if (n == "eq-3.16") return DurationModel::Eq316;
  if (n == "transient") return DurationModel::Transient;
  if (n == "lift-off") return DurationModel::LiftOff;
  if (n == "fixed") return DurationModel::Fixed;
  throw InputError("duration", "unknown model '" + n + "'", "eq-3.16 | transient | lift-off | fixed");
}
std::string to_string(DurationModel m) {
  switch (m) {
    case DurationModel::Eq316: return "eq-3.16";
    case DurationModel::Transient: return "transient";
    case DurationModel::LiftOff: return "lift-off";
    case DurationModel::Fixed: return "fixed";
  }
  return "?";
}

void LoadingOptions::validate() const {
  require_in_range("fall-off fraction", fall_off_fraction, 1e-300, 0.999999, "");
  require_positive("gamma-min", gamma_min, "");
  require_positive("fixed duration", fixed_duration, "s");
}

namespace {
// The last time after t0 at which f(t) >= 0 (f(t0) >= 0 assumed), searched on a geometric grid
// (ratio 1.3) up to t1 and refined by bisection to 1e-6 relative.  The scan stops early once f
// has been negative on 8 consecutive grid points (a factor 1.3^8 = 8.2 in time): after the peak
// the signals decay (the transient excess as the slowest diffusion mode, eps itself towards
// the damped plateau), so f does not return above 0 that late.
template <class F>
double last_nonnegative(F f, double t0, double t1, double ratio = 1.3) {
  double last_ok = t0, t = t0;
  int below = 0;
  while (t < t1 && below < 8) {
    t = std::min(t1, t * ratio);
    if (f(t) >= 0.0) {
      last_ok = t;
      below = 0;
    } else {
      ++below;
    }
  }
  if (last_ok >= t1) return t1;
  double lo = last_ok, hi = std::min(t1, last_ok * ratio);
  while (hi - lo > 1e-6 * hi) {
    const double m = 0.5 * (lo + hi);
    if (f(m) >= 0.0) lo = m; else hi = m;
  }
  return 0.5 * (lo + hi);
}
}  // namespace

double shaking_duration(const diffusion::ImpactSignal& s, const diffusion::SignalMetrics& m, double gamma_peak,
                        double lambda, const LoadingOptions& o) {
  switch (o.duration) {
    case DurationModel::Eq316: return m.fall_off_time;
    case DurationModel::Fixed: return o.fixed_duration;
    case DurationModel::Transient: {
      const double thr = o.fall_off_fraction * m.peak_value;
      const double t0 = std::max(m.peak_time, 1e-6);
      // scan up to the literal fall-off, where eps itself is at the fraction (the excess is
      // far below it there)
      const double t1 = std::isfinite(m.fall_off_time) ? m.fall_off_time : 1e7;
      auto f = [&](double t) { return std::fabs(s.epsilon(t) - std::exp(-lambda * t)) - thr; };
      if (f(t0) < 0.0) return t0;
      return last_nonnegative(f, t0, t1);
    }
    case DurationModel::LiftOff: {
      if (!(gamma_peak >= o.gamma_min)) return 0.0;
      const double thr = m.peak_value * (o.gamma_min / gamma_peak) * (o.gamma_min / gamma_peak);
      const double t0 = std::max(m.peak_time, 1e-6);
      auto f = [&](double t) { return s.epsilon(t) - thr; };
      double t1 = std::isfinite(m.fall_off_time) ? m.fall_off_time : 1e7;
      while (f(t1) >= 0.0 && t1 < 1e13) t1 *= 2.0;  // threshold below 1e-4 of the peak
      return last_nonnegative(f, t0, t1);
    }
  }
  return 0.0;
}

std::vector<std::pair<double, double>> amplitude_envelope(const diffusion::ImpactSignal& signal,
                                                          const diffusion::SignalMetrics& m, double duration, int points) {
  std::vector<std::pair<double, double>> env;
  const double t0 = m.peak_time;
  if (points < 2 || !(t0 > 0.0) || !(duration > t0 * (1.0 + 1e-9)) || !std::isfinite(duration) || !(m.peak_value > 0.0))
    return env;
  env.reserve(static_cast<std::size_t>(points));
  const double ratio = duration / t0;
  for (int k = 0; k < points; ++k) {
    const double t = k == points - 1 ? duration : t0 * std::pow(ratio, static_cast<double>(k) / (points - 1));
    const double e = std::sqrt(std::max(0.0, signal.epsilon(t)) / m.peak_value);
    env.emplace_back(t, std::min(1.0, e));
  }
  return env;
}

std::vector<ImpactLoad> load_history(const std::vector<Impact>& impacts, const diffusion::PatchSignal& loading,
                                     const Ellipsoid& body, const ShakingSetup& shaking, const GravityModel& gravity,
                                     const LoadingOptions& o) {
  o.validate();
  shaking.validate();
  gravity.validate();
  const Vec3 x = loading.patch();
  const double g = gravity.at(x);
  const double v = loading.volume();
  const double lambda = loading.damping_rate();
  diffusion::MetricOptions mo;
  mo.fall_off_fraction = o.fall_off_fraction;
  std::vector<ImpactLoad> out(impacts.size());
  for (std::size_t i = 0; i < impacts.size(); ++i) {
    const Impact& im = impacts[i];
    ImpactLoad& l = out[i];
    l.chord = distance(im.site, x);
    if (o.surface_distance) l.surface_distance = body.surface_distance(x, im.site);
    diffusion::SignalMetrics m;
    std::unique_ptr<diffusion::ImpactSignal> sig;
    if (o.duration == DurationModel::Transient || o.duration == DurationModel::LiftOff) {
      sig = loading.at(im.site);
      m = sig->metrics(mo);
    } else {
      m = loading.metrics(im.site, mo);
    }
    l.peak_eps = m.peak_value;
    l.peak_time = m.peak_time;
    l.fall_off_time = m.fall_off_time;
    l.integral = m.integral;
    l.amplitude = shaking.amplitude(im.diameter, m.peak_value, v);
    l.gamma = l.amplitude * shaking.omega() * shaking.omega() / g;
    if (!sig) sig = loading.at(im.site);
    l.duration = shaking_duration(*sig, m, l.gamma, lambda, o);
    if ((im.bin == 2 || o.envelopes_of_bin1) && o.envelope_points > 0) l.envelope = amplitude_envelope(*sig, m, l.duration, o.envelope_points);
    const double scale = shaking.specific_energy_scale(im.diameter, v);
    l.energy_literal = scale * m.integral;
    l.energy_dissipated = lambda * l.energy_literal;
  }
  return out;
}

HistoryTotals history_totals(const std::vector<Impact>& impacts, const std::vector<ImpactLoad>& loads,
                             int bins_per_decade) {
  HistoryTotals t;
  if (impacts.size() != loads.size()) throw RunError("history_totals: impacts and loads differ in size");
  if (impacts.empty()) return t;
  double sum_g = 0.0, num = 0.0, den = 0.0;
  t.gamma_max = 0.0;
  t.gamma_min = loads[0].gamma;
  std::map<long, long> hist, hist_bin2;  // log10 bins of width 1 / bins_per_decade decades
  for (std::size_t i = 0; i < impacts.size(); ++i) {
    const int b = impacts[i].bin - 1;
    const ImpactLoad& l = loads[i];
    ++t.impacts[b];
    t.energy_literal[b] += l.energy_literal;
    t.energy_dissipated[b] += l.energy_dissipated;
    t.integral[b] += l.integral;
    sum_g += l.gamma;
    t.gamma_max = std::max(t.gamma_max, l.gamma);
    t.gamma_min = std::min(t.gamma_min, l.gamma);
    if (l.gamma > 0) {
      const long k = static_cast<long>(std::floor(std::log10(l.gamma) * bins_per_decade));
      ++hist[k];
      if (impacts[i].bin == 2) ++hist_bin2[k];
    }
    if (impacts[i].bin == 2) {
      num += l.chord * impacts[i].diameter;
      den += impacts[i].diameter;
    }
  }
  t.gamma_mean = sum_g / impacts.size();
  t.gamma_mid = 0.5 * (t.gamma_max + t.gamma_min);
  // The centre (in log10) of the fullest bin; ties go to the lower bin.
  auto mode = [bins_per_decade](const std::map<long, long>& h) {
    long best = 0, best_count = -1;
    for (const auto& [k, c] : h)
      if (c > best_count) best = k, best_count = c;
    return std::pow(10.0, (best + 0.5) / bins_per_decade);
  };
  t.gamma_mode = mode(hist);
  t.gamma_mode_bin2 = hist_bin2.empty() ? 0.0 : mode(hist_bin2);
  t.d_i = den > 0 ? num / den : 0.0;
  return t;
}

}  // namespace rubblequake::history
