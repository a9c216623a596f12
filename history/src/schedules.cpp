#include "rubblequake/history/schedules.h"

#include <cmath>

#include "rubblequake/core/constants.h"
#include "rubblequake/core/errors.h"

namespace rubblequake::history {

ScheduleKind parse_schedule_kind(const std::string& n) {
  if (n == "ee") return ScheduleKind::EE;
  if (n == "see") return ScheduleKind::SEE;
  if (n == "li") return ScheduleKind::LI;
  if (n == "all") return ScheduleKind::ALL;
  throw InputError("schedule", "unknown kind '" + n + "'", "ee | see | li | all");
}
std::string to_string(ScheduleKind k) {
  switch (k) {
    case ScheduleKind::EE: return "ee";
    case ScheduleKind::SEE: return "see";
    case ScheduleKind::LI: return "li";
    case ScheduleKind::ALL: return "all";
  }
  return "see";
}

GammaEq parse_gamma_eq(const std::string& n) {
  if (n == "gamma1") return GammaEq::Gamma1;
  if (n == "gamma2") return GammaEq::Gamma2;
  if (n == "gamma3") return GammaEq::Gamma3;
  if (n == "gamma3-bin2") return GammaEq::Gamma3Bin2;
  throw InputError("gamma-eq", "unknown choice '" + n + "'", "gamma1 | gamma2 | gamma3 | gamma3-bin2");
}
std::string to_string(GammaEq g) {
  switch (g) {
    case GammaEq::Gamma1: return "gamma1";
    case GammaEq::Gamma2: return "gamma2";
    case GammaEq::Gamma3: return "gamma3";
    case GammaEq::Gamma3Bin2: return "gamma3-bin2";
  }
  return "gamma3";
}

EnergyReading parse_energy_reading(const std::string& n) {
  if (n == "literal") return EnergyReading::Literal;
  if (n == "dissipated") return EnergyReading::Dissipated;
  throw InputError("energy reading", "unknown value '" + n + "'", "literal | dissipated");
}
std::string to_string(EnergyReading r) { return r == EnergyReading::Literal ? "literal" : "dissipated"; }

EquivalentShaking equivalent_shaking(double gamma_eq, double energy, double f, double g) {
  require_positive("gamma-eq", gamma_eq, "");
  const double omega = constants::two_pi * f;
  EquivalentShaking e;
  e.gamma = gamma_eq;
  e.amplitude = gamma_eq * g / (omega * omega);
  e.power = 4.0 * constants::pi * constants::pi * e.amplitude * e.amplitude * f * f * f;  // eq. 4.22a
  e.energy = energy;
  e.duration = energy / e.power;  // eq. 4.22b
  return e;
}

ShakingSchedule build_schedule(const std::vector<Impact>& impacts, const std::vector<ImpactLoad>& loads,
                               const ScheduleOptions& o) {
  ShakingSchedule s;
  s.kind = to_string(o.kind);
  s.gravity = o.gravity;
  auto energy = [&](const ImpactLoad& l) {
    return o.reading == EnergyReading::Literal ? l.energy_literal : l.energy_dissipated;
  };
  double e_bin[2] = {0.0, 0.0};
  for (std::size_t i = 0; i < impacts.size(); ++i) e_bin[impacts[i].bin - 1] += energy(loads[i]);
  auto equivalent_event = [&](double e, bool background) {
    const EquivalentShaking eq = equivalent_shaking(o.gamma_eq, e, o.frequency, o.gravity);
    ShakingEvent ev;
    ev.start = 0.0;
    ev.duration = eq.duration;
    ev.frequency = o.frequency;
    ev.amplitude = eq.amplitude;
    ev.gamma = eq.gamma;
    ev.bin = 0;
    ev.impact_index = -1;
    ev.energy = e;
    ev.background = background;
    return ev;
  };
  if (o.kind == ScheduleKind::EE) {
    if (e_bin[0] + e_bin[1] > 0) s.events.push_back(equivalent_event(e_bin[0] + e_bin[1], false));
  } else {
    if (o.kind == ScheduleKind::SEE && e_bin[0] > 0) s.events.push_back(equivalent_event(e_bin[0], true));
    long skipped = 0;
    for (std::size_t i = 0; i < impacts.size(); ++i) {
      if (impacts[i].bin != 2 && o.kind != ScheduleKind::ALL) continue;
      const ImpactLoad& l = loads[i];
      if (!(l.duration > 0.0)) {
        ++skipped;
        continue;
      }
      ShakingEvent ev;
      ev.start = impacts[i].time;
      ev.duration = l.duration;
      ev.frequency = o.frequency;
      ev.amplitude = l.amplitude;
      ev.gamma = l.gamma;
      ev.bin = impacts[i].bin;
      ev.impact_index = static_cast<long>(i);
      ev.energy = energy(l);
      ev.envelope = l.envelope;  // sqrt(eps(t)/eps_p) from the peak on (loading.h)
      s.events.push_back(ev);
    }
    s.attributes["impacts_without_shaking"] = std::to_string(skipped);
  }
  if (s.events.empty()) throw RunError("the " + s.kind + " schedule has no event (no impact delivers shaking)");
  s.attributes["energy_reading"] = to_string(o.reading);
  s.attributes["energy_units"] = o.reading == EnergyReading::Literal ? "J s/kg" : "J/kg";
  s.attributes["gamma_eq"] = format_number(o.gamma_eq);
  s.validate();
  return s;
}

}  // namespace rubblequake::history
