// .prm subsections of Body, SeismicProperties and Impactor (parameters.h).
#include "rubblequake/core/parameters.h"

#include <deal.II/base/parameter_handler.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <ostream>
#include <sstream>
#include <vector>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/physical_ranges.h"

namespace rubblequake {
namespace P = dealii::Patterns;
using dealii::ParameterHandler;

namespace {
// The deal.II pattern of a physical range, so that --print-parameters shows it as "allowed".
P::Double ranged(const physical::Range& r) { return P::Double(r.lo, r.hi); }
}  // namespace

namespace prm {

std::string number(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[40];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string vec3(const Vec3& v) { return number(v[0]) + ", " + number(v[1]) + ", " + number(v[2]); }

double get_number(ParameterHandler& h, const std::string& subsection, const std::string& entry) {
  const std::string text = h.get(entry);
  if (text == "inf" || text == "+inf" || text == "infinity") return INFINITY;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v))
    throw InputError(subsection + "/" + entry, "'" + text + "' is not a number", "a decimal number, or inf");
  return v;
}

Vec3 get_vec3(ParameterHandler& h, const std::string& entry) {
  std::vector<double> v;
  std::stringstream ss(h.get(entry));
  std::string item;
  while (std::getline(ss, item, ',')) v.push_back(std::stod(item));
  if (v.size() != 3) throw InputError(entry, "needs three numbers", "x, y, z");
  return {v[0], v[1], v[2]};
}

void print_documented(ParameterHandler& h, std::ostream& out, const std::map<std::string, std::string>& notes) {
  // deal.II's JSON listing keeps the declaration order and every entry's documentation and
  // pattern; this walks it and writes .prm text.
  std::ostringstream js;
  h.print_parameters(js, ParameterHandler::OutputStyle(ParameterHandler::JSON | ParameterHandler::KeepDeclarationOrder));
  const nlohmann::ordered_json tree = nlohmann::ordered_json::parse(js.str());
  std::function<void(const nlohmann::ordered_json&, const std::string&, int)> walk =
      [&](const nlohmann::ordered_json& node, const std::string& path, int depth) {
        const std::string indent(2 * static_cast<std::size_t>(depth), ' ');
        for (const auto& [key, child] : node.items()) {
          if (child.contains("value") && child["value"].is_string()) {
            const auto pattern = P::pattern_factory(child.value("pattern_description", std::string("[Anything]")));
            out << indent << "# " << child.value("documentation", std::string()) << "\n"
                << indent << "#   default: " << child.value("default_value", std::string()) << "\n"
                << indent << "#   allowed: " << pattern->description(P::PatternBase::Text) << "\n"
                << indent << "set " << key << " = " << child["value"].get<std::string>();
            const auto note = notes.find(path + key);
            if (note != notes.end()) out << "  # " << note->second;
            out << "\n";
          } else {
            out << "\n" << indent << "subsection " << key << "\n";
            walk(child, path + key + "/", depth + 1);
            out << indent << "end\n";
          }
        }
      };
  walk(tree, "", 0);
}

}  // namespace prm

void declare_parameters(ParameterHandler& h) {
  const Body b;
  const SeismicProperties s;
  const Impactor i;
  h.enter_subsection("Body");
  h.declare_entry("Axes", prm::vec3(b.axes), P::List(ranged(physical::body_length), 3, 3),
                  "FULL lengths of the ellipsoid's principal axes along x, y, z, m (Itokawa-like: 535, 294, "
                  "209; the semi-axes are half of these).");
  h.declare_entry("Bulk density", prm::number(b.bulk_density), ranged(physical::density),
                  "Bulk density of the body, kg/m^3 (Itokawa: 1900; sec:slope).  Passed to the modal frequency "
                  "choices (the frequencies do not depend on it at fixed P-wave speed and Poisson ratio).");
  h.declare_entry("Surface gravity", prm::number(b.surface_gravity), ranged(physical::gravity),
                  "Gravitational acceleration g_a at the patch, m/s^2 (eq. 2.6; 8.5e-5 at X).");
  h.leave_subsection();

  h.enter_subsection("Seismic properties");
  h.declare_entry("Impact velocity", prm::number(s.impact_velocity), ranged(physical::impact_speed),
                  "Impact speed v_i, m/s (tab:properties: 10 km/s).");
  h.declare_entry("Quality factor", prm::number(s.quality), P::Anything(),
                  "Seismic quality factor Q > 0 (eq. 2.1, 2.7), or inf for no viscous damping.");
  h.declare_entry("Diffusivity", prm::number(s.diffusivity), ranged(physical::diffusivity),
                  "Seismic diffusivity K_s, m^2/s (tab:properties: 0.002 km^2/s = 2000 m^2/s).");
  h.declare_entry("Seismic efficiency", prm::number(s.efficiency), P::Double(0, 1),
                  "Fraction eta of the impact's kinetic energy that becomes seismic energy (eq. 2.10).");
  h.declare_entry("P-wave speed", prm::number(s.p_wave_speed), ranged(physical::wave_speed),
                  "P-wave speed v_p, m/s (fig:pwave: 8 m/s); used by the modal frequency choices.");
  h.declare_entry("Seismic frequency", prm::number(s.frequency), ranged(physical::frequency),
                  "Seismic frequency f, Hz (eq. 2.14: 0.0197 Hz); in a run, used when Frequency choice = paper.");
  h.leave_subsection();

  h.enter_subsection("Impactor");
  h.declare_entry("Diameter", prm::number(i.diameter), ranged(physical::impactor_diameter), "Impactor diameter D, m.");
  h.declare_entry("Density", prm::number(i.density), ranged(physical::density), "Impactor density, kg/m^3.");
  h.leave_subsection();
}

CoreParameters parse_parameters(ParameterHandler& h) {
  CoreParameters p;
  h.enter_subsection("Body");
  p.body.axes = prm::get_vec3(h, "Axes");
  p.body.bulk_density = h.get_double("Bulk density");
  p.body.surface_gravity = h.get_double("Surface gravity");
  h.leave_subsection();
  h.enter_subsection("Seismic properties");
  p.seismic.impact_velocity = h.get_double("Impact velocity");
  p.seismic.quality = prm::get_number(h, "Seismic properties", "Quality factor");
  p.seismic.diffusivity = h.get_double("Diffusivity");
  p.seismic.efficiency = h.get_double("Seismic efficiency");
  p.seismic.p_wave_speed = h.get_double("P-wave speed");
  p.seismic.frequency = h.get_double("Seismic frequency");
  h.leave_subsection();
  h.enter_subsection("Impactor");
  p.impactor.diameter = h.get_double("Diameter");
  p.impactor.density = h.get_double("Density");
  p.impactor.velocity = p.seismic.impact_velocity;
  h.leave_subsection();
  // The entries' own names in the errors (the patterns above already refuse a file's values
  // outside these ranges; values set by a program through the handler pass here too).
  for (int k = 0; k < 3; ++k) physical::require("Body/Axes", p.body.axes[k], physical::body_length);
  physical::require("Body/Bulk density", p.body.bulk_density, physical::density);
  physical::require("Body/Surface gravity", p.body.surface_gravity, physical::gravity);
  physical::require("Seismic properties/Impact velocity", p.seismic.impact_velocity, physical::impact_speed);
  physical::require("Seismic properties/Diffusivity", p.seismic.diffusivity, physical::diffusivity);
  physical::require("Seismic properties/P-wave speed", p.seismic.p_wave_speed, physical::wave_speed);
  physical::require("Seismic properties/Seismic frequency", p.seismic.frequency, physical::frequency);
  physical::require("Impactor/Diameter", p.impactor.diameter, physical::impactor_diameter);
  physical::require("Impactor/Density", p.impactor.density, physical::density);
  p.body.validate();
  p.seismic.validate();
  p.impactor.validate();
  return p;
}

void store_parameters(ParameterHandler& h, const CoreParameters& p) {
  h.enter_subsection("Body");
  h.set("Axes", prm::vec3(p.body.axes));
  h.set("Bulk density", prm::number(p.body.bulk_density));
  h.set("Surface gravity", prm::number(p.body.surface_gravity));
  h.leave_subsection();
  h.enter_subsection("Seismic properties");
  h.set("Impact velocity", prm::number(p.seismic.impact_velocity));
  h.set("Quality factor", prm::number(p.seismic.quality));
  h.set("Diffusivity", prm::number(p.seismic.diffusivity));
  h.set("Seismic efficiency", prm::number(p.seismic.efficiency));
  h.set("P-wave speed", prm::number(p.seismic.p_wave_speed));
  h.set("Seismic frequency", prm::number(p.seismic.frequency));
  h.leave_subsection();
  h.enter_subsection("Impactor");
  h.set("Diameter", prm::number(p.impactor.diameter));
  h.set("Density", prm::number(p.impactor.density));
  h.leave_subsection();
}

}  // namespace rubblequake
