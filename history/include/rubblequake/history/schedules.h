#pragma once
// Shaking schedules from a loaded history (paper sec. 4, eq. 4.22, meanimpact, fig:eqsim).
//
//   EE   one equivalent sinusoidal shaking with Gamma_eq, A_E = Gamma_eq g / omega^2,
//        f_E = f, the specific power zeta_E = 4 pi^2 A_E^2 f_E^3 (eq. 4.22a, as printed) and the
//        duration Delta t_E = (energy of all impacts) / zeta_E (eq. 4.22b).
//   SEE  bin 1 as one background EE event (its own energy, the same Gamma_eq), bin 2 impact by
//        impact (start = impact time, amplitude A_i, duration by the duration model).
//   LI   bin 2 impact by impact only.
// Energy reading of eq. 4.22b: "literal" sums I_i scaled to J s/kg as printed (then Delta t_E =
// J s/kg / (W/kg) is numerically a duration but dimensionally s^2); "dissipated" sums the
// energy the damping dissipates at X, lambda * that, in J/kg (dimensionally consistent).
#include <string>
#include <vector>

#include "rubblequake/core/properties.h"
#include "rubblequake/core/schedule.h"
#include "rubblequake/history/loading.h"

namespace rubblequake::history {

/// EE: one equivalent event; SEE: bin 1 as an equivalent background, bin-2 impacts one by one;
/// LI: the bin-2 impacts one by one, nothing for bin 1; ALL: every impact of both bins as its own
/// event (the paper's "ideal simulation", fig:eqsim(a); docs/history.md §7).
enum class ScheduleKind { EE, SEE, LI, ALL };
ScheduleKind parse_schedule_kind(const std::string& name);  ///< "ee" | "see" | "li" | "all"
std::string to_string(ScheduleKind k);

/// Gamma_eq of EE/SEE (meanimpact): Gamma_1 the mean, Gamma_2 the mid-range, Gamma_3 the
/// ensemble mean of the modal Gamma over all impacts, and Gamma3Bin2 the same mode taken over
/// the bin-2 impacts only (the other reading of the paper's "modal value"; docs/history.md).
enum class GammaEq { Gamma1, Gamma2, Gamma3, Gamma3Bin2 };
GammaEq parse_gamma_eq(const std::string& name);  ///< "gamma1" | "gamma2" | "gamma3" | "gamma3-bin2"
std::string to_string(GammaEq g);

enum class EnergyReading { Literal, Dissipated };
EnergyReading parse_energy_reading(const std::string& name);  ///< "literal" | "dissipated"
std::string to_string(EnergyReading r);

struct EquivalentShaking {
  double gamma = 0.0;      ///< Gamma_eq
  double amplitude = 0.0;  ///< A_E, m
  double power = 0.0;      ///< zeta_E, W/kg (eq. 4.22a)
  double energy = 0.0;     ///< the energy to deliver (reading's unit)
  double duration = 0.0;   ///< Delta t_E, s
};
EquivalentShaking equivalent_shaking(double gamma_eq, double energy, double frequency, double gravity);

struct ScheduleOptions {
  ScheduleKind kind = ScheduleKind::SEE;
  double gamma_eq = 0.0;   ///< the chosen Gamma_eq value
  EnergyReading reading = EnergyReading::Dissipated;
  double frequency = SeismicProperties{}.frequency;  ///< f, Hz
  double gravity = Body{}.surface_gravity;  ///< g at X, m/s^2
};

/// The schedule; events of zero duration (lift-off below Gamma_min) are left out and counted in
/// the attribute "impacts_without_shaking".  RunError if the schedule would be empty.
ShakingSchedule build_schedule(const std::vector<Impact>& impacts, const std::vector<ImpactLoad>& loads,
                               const ScheduleOptions& options);

}  // namespace rubblequake::history
