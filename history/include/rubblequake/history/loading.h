#pragma once
// What each impact of a history delivers to the patch X, through any loading model
// (diffusion::PatchSignal: the closed-form cuboid, a transfer table, ...).
//
// Per impact: the chord and surface distances from X, the peak eps_p and its time, Gamma_i and
// A_i (eqs. 2.5, 2.6), the fall-off time t_f of eq. 3.16, I = int_0^{t_f} eps dt (the area under
// the curve of eq. 4.22b, in s), the duration of the shaking by the chosen duration model, and
// the energy the patch receives under both readings of eq. 4.22b:
//   literal      E_lit = eps_s-scale * I                J s/kg  (what eq. 4.22b sums, as printed)
//   dissipated   E_dis = lambda * eps_s-scale * I       J/kg    (lambda = 2 pi f/Q: the energy
//                the Q damping dissipates at X up to t_f, dimensionally a specific energy)
// with eps_s-scale = N E_i / (V rho_a) (shaking_setup.h).
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "rubblequake/diffusion/patch_signal.h"
#include "rubblequake/history/ellipsoid.h"
#include "rubblequake/history/sampling.h"
#include "rubblequake/history/shaking_setup.h"

namespace rubblequake::history {

enum class DurationModel {
  Eq316,      ///< "eq-3.16": t_f, eps falls to 1e-4 of its peak (literal)
  Transient,  ///< "transient": |eps - e^{-lambda t}| (excess over the equilibrated level) falls to 1e-4 of the peak
  LiftOff,    ///< "lift-off": while Gamma(t) = Gamma_p sqrt(eps(t)/eps_p) >= Gamma_min
  Fixed       ///< "fixed": a given duration for every impact
};
DurationModel parse_duration_model(const std::string& name);
std::string to_string(DurationModel m);

struct LoadingOptions {
  DurationModel duration = DurationModel::Transient;
  double fall_off_fraction = 1e-4;  ///< eq. 3.16 (also the transient's fraction)
  double gamma_min = 1.0;           ///< lift-off threshold
  double fixed_duration = 120.0;    ///< s, "fixed"
  bool surface_distance = true;     ///< compute the distance along the surface (costs ~64 evaluations)
  /// Samples of the amplitude envelope of each bin-2 impact (the impact-by-impact events of the
  /// SEE/LI schedules): sqrt(eps(t)/eps_p) at this many log-spaced times from the peak time to
  /// the end of the shaking (0: no envelopes).
  int envelope_points = 32;
  /// Envelopes for the bin-1 impacts too (the `all` schedule plays them one by one).
  bool envelopes_of_bin1 = false;
  void validate() const;
};

struct ImpactLoad {
  double chord = 0.0;            ///< |site - X|, m
  double surface_distance = 0.0; ///< along the surface (great-ellipse arc), m; 0 if not computed
  double peak_eps = 0.0;         ///< mean-normalised
  double peak_time = 0.0;        ///< s after the impact
  double gamma = 0.0;            ///< Gamma_i at X (eq. 2.6, g at X)
  double amplitude = 0.0;        ///< A_i, m
  double fall_off_time = 0.0;    ///< t_f of eq. 3.16, s
  double integral = 0.0;         ///< int_0^{t_f} eps dt, s
  double duration = 0.0;         ///< s, by the duration model (0: never reaches Gamma_min)
  double energy_literal = 0.0;   ///< J s/kg
  double energy_dissipated = 0.0;  ///< J/kg
  /// Bin-2 impacts with duration > peak time: (t since the impact, s; sqrt(eps(t)/eps_p)) at
  /// LoadingOptions::envelope_points log-spaced times from peak_time (value 1) to duration.
  /// Before the first sample the schedule holds the first value (ShakingEvent::envelope_at), so
  /// the rise to the peak (peak_time, seconds) is shaken at the peak amplitude.  Empty otherwise.
  std::vector<std::pair<double, double>> envelope;
};

/// The amplitude envelope sqrt(eps(t)/eps_p) of one impact at `points` log-spaced times from
/// the peak time to `duration` (empty if duration <= peak time or points < 2); values clamped
/// to [0, 1] (the numerical peak may sit a hair below the true one).
std::vector<std::pair<double, double>> amplitude_envelope(const diffusion::ImpactSignal& signal,
                                                          const diffusion::SignalMetrics& m, double duration, int points);

/// Duration of one impact's shaking at X by the model (eps from the loading model).
double shaking_duration(const diffusion::ImpactSignal& signal, const diffusion::SignalMetrics& m, double gamma_peak,
                        double damping_rate, const LoadingOptions& o);

/// The loads of every impact of a history at the loading model's patch.
std::vector<ImpactLoad> load_history(const std::vector<Impact>& impacts, const diffusion::PatchSignal& loading,
                                     const Ellipsoid& body, const ShakingSetup& shaking, const GravityModel& gravity,
                                     const LoadingOptions& options);

/// Per-bin totals and summaries of a loaded history (tab:enrec, meanimpact, d_I).
struct HistoryTotals {
  std::array<long, 2> impacts{};
  std::array<double, 2> energy_literal{};     ///< sum of E_lit per bin, J s/kg (tab:enrec)
  std::array<double, 2> energy_dissipated{};  ///< J/kg
  std::array<double, 2> integral{};           ///< sum of I per bin, s
  double gamma_mean = 0.0;   ///< Gamma_1 = sum Gamma_i / N (meanimpact)
  double gamma_mid = 0.0;    ///< Gamma_2 = (max + min) / 2
  double gamma_mode = 0.0;   ///< modal Gamma_i (centre of the fullest bin of a log10 histogram)
  /// The same mode over the bin-2 impacts only (0 without any): the reading of Gamma_3 in which
  /// the paper's "modal value" is that of the large impacts (sec:limits calls Gamma = 100 at the
  /// impact point of a D_c impactor "the modal value").
  double gamma_mode_bin2 = 0.0;
  double gamma_max = 0.0, gamma_min = 0.0;
  double d_i = 0.0;          ///< sum chord_i D_i / sum D_i over bin-2 impacts, m (sec:location)
};
/// bins_per_decade: resolution of the histogram that defines the modal Gamma.
HistoryTotals history_totals(const std::vector<Impact>& impacts, const std::vector<ImpactLoad>& loads,
                             int bins_per_decade = 10);

}  // namespace rubblequake::history
