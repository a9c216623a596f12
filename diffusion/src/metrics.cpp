#include "rubblequake/diffusion/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "rubblequake/core/errors.h"

namespace rubblequake::diffusion {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();
// Plateau test of metrics_from_samples' equilibrated tail.  Near equilibrium the undamped part
// approaches its limit as phi = phi_inf (1 + c e^{-t/tau}); then |d ln phi / d ln t| =
// (t/tau) |c| e^{-t/tau} bounds the change still to come, |c| e^{-t/tau}, once t >= tau.  So
// 0.01 bounds the error of the tail's level to ~1 %, i.e. of t_f to <= 0.01 / lambda (121 s of
// the ~1e5 s fall-off of the paper's body, 0.1 %).
constexpr double kEquilibriumSlope = 0.01;

// 10-point Gauss-Legendre rule on [-1, 1] (nodes +-x_k, weights w_k).
constexpr double gl_x[5] = {0.1488743389816312, 0.4333953941292472, 0.6794095682990244,
                            0.8650633666889845, 0.9739065285171717};
constexpr double gl_w[5] = {0.2955242247147529, 0.2692667193099963, 0.2190863625159820,
                            0.1494513491505806, 0.0666713443086881};

// Brent's root finder (zeroin) for g on [a, b] with g(a), g(b) of opposite sign.
template <class G>
double brent_root(G&& g, double a, double b, double fa, double fb, double tol) {
  if (fa == 0.0) return a;
  if (fb == 0.0) return b;
  double c = a, fc = fa, d = b - a, e = d;
  for (int iter = 0; iter < 100; ++iter) {
    if ((fb > 0) == (fc > 0)) { c = a; fc = fa; d = e = b - a; }
    if (std::fabs(fc) < std::fabs(fb)) { a = b; b = c; c = a; fa = fb; fb = fc; fc = fa; }
    const double tol1 = 2.0 * 2.2e-16 * std::fabs(b) + 0.5 * tol;
    const double m = 0.5 * (c - b);
    if (std::fabs(m) <= tol1 || fb == 0.0) return b;
    if (std::fabs(e) >= tol1 && std::fabs(fa) > std::fabs(fb)) {
      double p, q, r;
      const double s = fb / fa;
      if (a == c) { p = 2.0 * m * s; q = 1.0 - s; }
      else {
        q = fa / fc; r = fb / fc;
        p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0));
        q = (q - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0) q = -q; else p = -p;
      if (2.0 * p < std::min(3.0 * m * q - std::fabs(tol1 * q), std::fabs(e * q))) { e = d; d = p / q; }
      else { d = m; e = d; }
    } else { d = m; e = d; }
    a = b; fa = fb;
    b += std::fabs(d) > tol1 ? d : (m > 0 ? tol1 : -tol1);
    fb = g(b);
  }
  return b;
}

struct Node {
  double u, t, v, rate, w;  // u = ln(t + t_sigma), v = eps, w = quadrature weight in u
};

}  // namespace

SignalMetrics compute_metrics(const CuboidSignal& s, const MetricOptions& opt) {
  if (!(opt.fall_off_fraction > 0.0 && opt.fall_off_fraction < 1.0))
    throw InputError("fall-off-fraction", "got " + format_number(opt.fall_off_fraction), "(0, 1)");
  if (opt.panels_per_decade < 1)
    throw InputError("panels-per-decade", "got " + std::to_string(opt.panels_per_decade), ">= 1");

  SignalMetrics m;
  const double ts = s.source_time();
  const double lambda = s.damping_rate();
  // eps (one exponential per evaluation) and d ln eps/dt at u = ln tau.
  auto eval = [&](double u, double& v, double& rate) {
    ++m.evaluations;
    s.value_and_rate_at_tau(std::exp(u), u, v, rate);
  };

  // Scan range in tau = t + t_sigma.  Before 0.04 of the free-space arrival time r^2/(6K) the
  // direct wave is below 1e-14 of its peak (exp(-37.5) (0.04)^{-3/2} e^{1.5}), which bounds
  // the neglected part of the integral far below its 1e-9 accuracy; after equilibration
  // eps = exp(-lambda t) exactly.
  const double r = s.distance();
  const double tau0 = std::max(ts, 0.04 * r * r / (6.0 * s.diffusivity()));
  const bool starts_at_zero = (tau0 == ts);
  const double tau1 = std::max(s.equilibration_time(), tau0 * 1.0001);
  const double u0 = std::log(tau0), u1 = std::log(tau1);
  const int panels = std::max(1, static_cast<int>(std::ceil((u1 - u0) * opt.panels_per_decade / std::log(10.0))));
  const double h = (u1 - u0) / panels;

  // Reused between calls: metrics are computed for ~1e5 impacts in a row.
  thread_local std::vector<Node> nodes;
  nodes.clear();
  nodes.reserve(static_cast<size_t>(panels) * 10 + 2);
  // tau at the nodes of a panel centred at c is exp(c) * exp(h x_k / 2): the ten factors are
  // the same for every panel.
  double node_scale[10];
  for (int k = 0; k < 10; ++k) node_scale[k] = std::exp(0.5 * h * (k < 5 ? -gl_x[4 - k] : gl_x[k - 5]));
  {  // left boundary
    Node n{u0, tau0 - ts, 0, 0, 0};
    eval(u0, n.v, n.rate);
    nodes.push_back(n);
  }
  for (int p = 0; p < panels; ++p) {
    const double c = u0 + (p + 0.5) * h, tau_c = std::exp(c);
    for (int k = 0; k < 10; ++k) {  // ascending nodes
      const double x = k < 5 ? -gl_x[4 - k] : gl_x[k - 5];
      const double w = k < 5 ? gl_w[4 - k] : gl_w[k - 5];
      const double tau = tau_c * node_scale[k];
      Node n{c + 0.5 * h * x, tau - ts, 0, 0, 0.5 * h * w};
      ++m.evaluations;
      s.value_and_rate_at_tau(tau, n.u, n.v, n.rate);
      nodes.push_back(n);
    }
  }
  {  // right boundary
    Node n{u1, tau1 - ts, 0, 0, 0};
    eval(u1, n.v, n.rate);
    nodes.push_back(n);
  }

  // ---- peak ----
  size_t best = 0;
  for (size_t i = 1; i < nodes.size(); ++i)
    if (nodes[i].v > nodes[best].v) best = i;
  auto rate_at = [&](double u) { double v, rt; eval(u, v, rt); return rt; };
  double u_peak = nodes[best].u;
  const size_t last = nodes.size() - 1;
  if (best == last && lambda == 0.0 && nodes[last].rate >= 0.0) {
    // No damping and still rising at equilibration: the supremum (eps -> 1) is approached
    // only as t -> infinity, and the signal never falls off.
    m.peak_time = inf;
    m.peak_value = nodes[last].v;
    m.fall_off_time = inf;
    m.integral = inf;
    return m;
  }
  if (best == 0 && starts_at_zero && nodes[0].rate <= 0.0) {
    u_peak = u0;  // eps decreases from t = 0 (receiver inside the source)
  } else {
    size_t lo = best, hi = best;
    if (nodes[best].rate > 0.0 && best < last) hi = best + 1;
    else if (best > 0) lo = best - 1;
    if (lo != hi && (nodes[lo].rate > 0.0) != (nodes[hi].rate > 0.0)) {
      u_peak = brent_root(rate_at, nodes[lo].u, nodes[hi].u, nodes[lo].rate, nodes[hi].rate, 1e-10);
    }
  }
  double v_peak, rate_peak;
  eval(u_peak, v_peak, rate_peak);
  if (v_peak < nodes[best].v) { u_peak = nodes[best].u; v_peak = nodes[best].v; }
  m.peak_time = u_peak == u0 && starts_at_zero ? 0.0 : std::exp(u_peak) - ts;
  m.peak_value = v_peak;

  // ---- fall-off (eq. 3.16) ----
  const double target = v_peak * opt.fall_off_fraction;
  auto excess = [&](double u) { double v, rt; eval(u, v, rt); return v - target; };
  double u_fall = inf;
  {
    double ua = u_peak, ga = v_peak - target;
    for (const Node& n : nodes) {
      if (n.u <= u_peak) continue;
      const double g = n.v - target;
      if (g <= 0.0) { u_fall = brent_root(excess, ua, n.u, ga, g, 1e-11); break; }
      ua = n.u; ga = g;
    }
  }
  if (std::isinf(u_fall)) {
    if (lambda == 0.0) {
      m.fall_off_time = inf;
      m.integral = inf;
      return m;
    }
    // Equilibrated: eps = exp(-lambda t) exactly.
    m.fall_off_time = -std::log(target) / lambda;
  } else {
    m.fall_off_time = std::exp(u_fall) - ts;
  }

  // ---- integral of eps from 0 to t_f ----
  const double t_fall = m.fall_off_time;
  double integral = 0.0;
  for (int p = 0; p < panels; ++p) {
    const double ua = u0 + p * h, ub = ua + h;
    if (std::exp(ub) - ts <= t_fall) {
      for (int k = 1; k <= 10; ++k) {  // nodes[0] is the left boundary
        const Node& n = nodes[static_cast<size_t>(10 * p + k)];
        integral += n.w * n.v * (n.t + ts);
      }
    } else {
      const double uf = std::log(t_fall + ts);
      const double c = 0.5 * (ua + uf), hh = 0.5 * (uf - ua);
      for (int k = 0; k < 5; ++k)
        for (double sgn : {-1.0, 1.0}) {
          double v, rt;
          const double u = c + sgn * hh * gl_x[k];
          eval(u, v, rt);
          integral += hh * gl_w[k] * v * std::exp(u);
        }
      break;
    }
  }
  const double t_end = tau1 - ts;
  if (t_fall > t_end)  // closed form of int exp(-lambda t) dt over [t_end, t_f]
    integral += (std::exp(-lambda * t_end) - std::exp(-lambda * t_fall)) / lambda;
  m.integral = integral;
  return m;
}

SignalMetrics metrics_from_samples(const std::vector<double>& times,
                                   const std::vector<double>& values, double fraction,
                                   double tail_damping_rate) {
  if (times.size() != values.size() || times.size() < 3)
    throw InputError("samples", "need at least 3 (time, value) pairs of equal count", ">= 3 samples");
  for (size_t i = 1; i < times.size(); ++i)
    if (!(times[i] > times[i - 1]))
      throw InputError("samples", "times must increase strictly", "increasing times");
  SignalMetrics m;
  size_t best = 0;
  for (size_t i = 1; i < values.size(); ++i)
    if (values[i] > values[best]) best = i;
  m.peak_time = times[best];
  m.peak_value = values[best];
  if (best > 0 && best + 1 < values.size() && times[best - 1] > 0.0 && values[best - 1] > 0.0 &&
      values[best + 1] > 0.0) {
    // parabola through (ln t, ln eps) at the three samples around the maximum
    const double x0 = std::log(times[best - 1]), x1 = std::log(times[best]), x2 = std::log(times[best + 1]);
    const double y0 = std::log(values[best - 1]), y1 = std::log(values[best]), y2 = std::log(values[best + 1]);
    const double d01 = (y1 - y0) / (x1 - x0), d12 = (y2 - y1) / (x2 - x1);
    const double a = (d12 - d01) / (x2 - x0);
    if (a < 0.0) {
      const double b = d01 - a * (x0 + x1);
      const double xv = -b / (2.0 * a);
      if (xv > x0 && xv < x2) {
        m.peak_time = std::exp(xv);
        m.peak_value = std::exp(y1 + b * (xv - x1) + a * (xv * xv - x1 * x1));
      }
    }
  }
  const double target = fraction * m.peak_value;
  m.fall_off_time = inf;
  for (size_t i = best + 1; i < values.size(); ++i) {
    if (values[i] <= target) {
      const double la = std::log(std::max(values[i - 1], 1e-300)), lb = std::log(std::max(values[i], 1e-300));
      const double lt = std::log(target);
      const double frac = la == lb ? 1.0 : (la - lt) / (la - lb);
      m.fall_off_time = times[i - 1] + frac * (times[i] - times[i - 1]);
      break;
    }
  }
  // Trapezoidal rule from t = 0, taking eps = 0 before the first sample (not yet arrived).
  double integral = 0.0;
  double t_prev = 0.0, v_prev = times.front() > 0.0 ? 0.0 : values.front();
  for (size_t i = 0; i < times.size(); ++i) {
    const double t = std::min(times[i], m.fall_off_time);
    double v = values[i];
    if (times[i] > m.fall_off_time) v = target;
    integral += 0.5 * (v + v_prev) * (t - t_prev);
    t_prev = t; v_prev = v;
    if (times[i] >= m.fall_off_time) break;
  }
  if (std::isinf(m.fall_off_time) && tail_damping_rate > 0.0 && values.back() > target) {
    // eps(t) = eps_last exp(-lambda (t - t_last)) after the last sample -- only if the body has
    // equilibrated there: the undamped part phi = eps e^{lambda t} must have stopped changing.
    const double lam = tail_damping_rate, v_last = values.back();
    const std::size_t n = values.size() - 1;
    // The slope over the last two samples at distinct times: a series whose final time was
    // recorded twice (tables written before the solver kept one sample per output time have
    // their last two samples ~1e-13 s apart) would divide round-off by round-off.
    std::size_t n0 = n - 1;
    while (n0 > 0 && !(times[n0] < times[n] * (1.0 - 1e-9))) --n0;
    const double t0 = times[n0], t1 = times[n];
    double slope = std::numeric_limits<double>::infinity();
    if (t0 > 0.0 && values[n0] > 0.0 && v_last > 0.0)
      slope = (std::log(v_last / values[n0]) + lam * (t1 - t0)) / std::log(t1 / t0);
    if (!(std::fabs(slope) <= kEquilibriumSlope))
      throw InputError("end time",
                       "the series ends at " + format_number(t1) + " s before the body has equilibrated (d ln(eps e^{" +
                           "lambda t}) / d ln t = " + format_number(slope) + " over the last two samples), so the " +
                           "fall-off and the integral after it are unknown",
                       "a series that ends on the plateau, |d ln(eps e^{lambda t}) / d ln t| <= " +
                           format_number(kEquilibriumSlope) + " (an end time >= ~4 L^2 / (pi^2 K))");
    m.fall_off_time = times.back() + std::log(v_last / target) / lam;
    integral += (v_last - target) / lam;
  }
  m.integral = std::isinf(m.fall_off_time) ? inf : integral;
  m.evaluations = static_cast<int>(times.size());
  return m;
}

}  // namespace rubblequake::diffusion
