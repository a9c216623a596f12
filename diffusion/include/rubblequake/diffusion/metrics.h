#pragma once
// Metrics of one seismic signal eps(t) at a receiver (paper, sec. 2 and eq. 3.16):
//   peak      eps_p = max_{t >= 0} eps(t) and its time (a true maximum, not a grid sample)
//   fall-off  t_f, the first time after the peak at which eps = fraction * eps_p (eq. 3.16,
//             fraction = 1e-4)
//   integral  int_0^{t_f} eps dt, in s (eps is dimensionless), the "area under the curve" of
//             eq. 4.22b
#include <vector>

#include "rubblequake/diffusion/cuboid_signal.h"

namespace rubblequake::diffusion {

struct MetricOptions {
  double fall_off_fraction = 1e-4;  ///< eq. 3.16
  int panels_per_decade = 1;        ///< Gauss-Legendre panels per decade of time
};

struct SignalMetrics {
  double peak_time = 0.0;      ///< s; +inf if eps only approaches its supremum (Q = inf)
  double peak_value = 0.0;     ///< mean-normalised eps at the peak
  double fall_off_time = 0.0;  ///< s; +inf if eps never falls to the fraction (Q = inf)
  double integral = 0.0;       ///< int_0^{t_f} eps dt, s; +inf if t_f is infinite
  int evaluations = 0;         ///< number of eps evaluations used (cost diagnostics)
};

/// Metrics of the closed-form cuboid signal.  The peak is located on a log-time scan of
/// Gauss-Legendre nodes that spans the arrival to the equilibration of the box, then refined
/// to machine precision by Brent's method on d ln eps / dt; the same nodes integrate eps.
/// After equilibration eps = exp(-2 pi f t / Q) exactly and the rest is done in closed form.
SignalMetrics compute_metrics(const CuboidSignal& signal, const MetricOptions& options = {});

/// Metrics of a tabulated signal (e.g. a finite-element time series), using the samples as
/// given: peak by parabolic refinement of the largest sample in ln t, fall-off by linear
/// interpolation of ln eps, integral by the trapezoidal rule.  times must increase.
///
/// Equilibrated tail: if the series ends before it falls off and tail_damping_rate (2 pi f/Q)
/// is > 0, the body is taken to have equilibrated at the last sample, after which eps decays
/// as exp(-lambda t) exactly (eq. 2.1 with a uniform eps); t_f and the rest of the integral
/// then follow in closed form.  The plateau is checked: unless the undamped part
/// phi = eps e^{lambda t} has stopped changing at the end, |d ln phi / d ln t| <= 0.01 over
/// the last two samples at distinct times (a final time recorded twice, 1e-9 relative or
/// closer, is skipped), the series ended too early and this is InputError("end time", ...)
/// (the FEM's end time must be >= ~4 L^2/(pi^2 K)).  With tail_damping_rate = 0 such a series
/// has t_f = inf.
SignalMetrics metrics_from_samples(const std::vector<double>& times,
                                   const std::vector<double>& values,
                                   double fall_off_fraction = 1e-4,
                                   double tail_damping_rate = 0.0);

}  // namespace rubblequake::diffusion
