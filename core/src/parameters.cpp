// .prm subsections of Body, SeismicProperties and Impactor (parameters.h).
#include "rubblequake/core/parameters.h"

#include <deal.II/base/parameter_handler.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <optional>
#include <ostream>
#include <regex>
#include <sstream>
#include <vector>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/physical_ranges.h"
#include "rubblequake/core/prm_visit.h"

namespace rubblequake {
namespace P = dealii::Patterns;
using dealii::ParameterHandler;

namespace prm {

namespace {
// deal.II's exception texts span many lines; keep "Additional information" as one line.
std::string first_useful_line(const std::string& what) {
  std::string text = what;
  const auto info = text.find("Additional information:");
  if (info != std::string::npos) text = text.substr(info + 23);
  const auto stack = text.find("Stacktrace");
  if (stack != std::string::npos) text = text.substr(0, stack);
  std::istringstream in(text);
  std::string line, out;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line.find_first_not_of("- \t") == std::string::npos) continue;
    line = line.substr(first, line.find_last_not_of(" \t") - first + 1);
    out += (out.empty() ? "" : " ") + line;
  }
  return out.empty() ? "could not be parsed" : out;
}

// deal.II refuses a value outside its entry's pattern (the physical ranges, for instance) with
// "Line <N> of file <F>: The entry value V for the entry named E does not match the given
// pattern: P".  This names the entry as everywhere else, "Subsection/Entry" (the subsections
// open at line N of the file), so that the error is the same whichever check caught the value.
std::optional<InputError> pattern_error(const std::string& one_line, const std::string& file) {
  static const std::regex re(
      R"(Line <(\d+)> of file <[^>]*>: The entry value (.*) for the entry named (.*) does not match the given pattern: (.*))");
  std::smatch m;
  if (!std::regex_search(one_line, m, re)) return std::nullopt;
  const long line_no = std::stol(m[1]);
  std::ifstream in(file);
  std::vector<std::string> path;
  std::string line;
  for (long n = 1; n < line_no && std::getline(in, line); ++n) {
    const auto hash = line.find('#');
    std::string t = hash == std::string::npos ? line : line.substr(0, hash);
    const auto a = t.find_first_not_of(" \t");
    if (a == std::string::npos) continue;
    t = t.substr(a, t.find_last_not_of(" \t") - a + 1);
    if (t.rfind("subsection ", 0) == 0) {
      std::string name = t.substr(11);
      name = name.substr(name.find_first_not_of(" \t"));
      path.push_back(name);
    } else if (t == "end" && !path.empty()) {
      path.pop_back();
    }
  }
  std::string entry;
  for (const auto& s : path) entry += s + "/";
  entry += m[3].str();
  return InputError(entry, "got " + m[2].str() + " (line " + m[1].str() + " of '" + file + "')", m[4].str());
}

}  // namespace

InputError parse_error(const std::string& what, const std::string& file, const std::string& option,
                       const std::string& allowed) {
  const std::string one = first_useful_line(what);
  if (const auto named = pattern_error(one, file)) return *named;
  return InputError(option, "'" + file + "': " + one, allowed);
}

std::string number(double v) { return detail::number_text(v); }

std::string vec3(const Vec3& v) { return text(v, 6); }

double get_number(ParameterHandler& h, const std::string& subsection, const std::string& entry) {
  return detail::number_or_inf_from_text(subsection + "/" + entry, h.get(entry));
}

Vec3 get_vec3(ParameterHandler& h, const std::string& entry) { return detail::vec3_from_text(entry, h.get(entry)); }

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

namespace {
// Every entry of subsections "Body", "Seismic properties" and "Impactor", once: name, field,
// pattern and documentation (rubblequake/core/prm_visit.h).  Declaring, reading and storing
// them all walk this list.
template <class D, class F>
void visit(D& d, F& f) {
  f.enter("Body");
  f("Axes", d.body.axes, P::List(prm::ranged(physical::body_length), 3, 3),
    "FULL lengths of the ellipsoid's principal axes along x, y, z, m (Itokawa-like: 535, 294, "
    "209; the semi-axes are half of these).");
  f("Bulk density", d.body.bulk_density, prm::ranged(physical::density),
    "Bulk density of the body, kg/m^3 (Itokawa: 1900; sec:slope).  Passed to the modal frequency "
    "choices (the frequencies do not depend on it at fixed P-wave speed and Poisson ratio).");
  f("Surface gravity", d.body.surface_gravity, prm::ranged(physical::gravity),
    "Gravitational acceleration g_a at the patch, m/s^2 (eq. 2.6; 8.5e-5 at X).");
  f.leave();

  f.enter("Seismic properties");
  f("Impact velocity", d.seismic.impact_velocity, prm::ranged(physical::impact_speed),
    "Impact speed v_i, m/s (tab:properties: 10 km/s).");
  f("Quality factor", prm::number_or_inf(d.seismic.quality), P::Anything(),
    "Seismic quality factor Q > 0 (eq. 2.1, 2.7), or inf for no viscous damping.");
  f("Diffusivity", d.seismic.diffusivity, prm::ranged(physical::diffusivity),
    "Seismic diffusivity K_s, m^2/s (tab:properties: 0.002 km^2/s = 2000 m^2/s).");
  f("Seismic efficiency", d.seismic.efficiency, P::Double(0, 1),
    "Fraction eta of the impact's kinetic energy that becomes seismic energy (eq. 2.10).");
  f("P-wave speed", d.seismic.p_wave_speed, prm::ranged(physical::wave_speed),
    "P-wave speed v_p, m/s (fig:pwave: 8 m/s); used by the modal frequency choices.");
  f("Seismic frequency", d.seismic.frequency, prm::ranged(physical::frequency),
    "Seismic frequency f, Hz (eq. 2.14: 0.0197 Hz); in a run, used when Frequency choice = paper.");
  f.leave();

  f.enter("Impactor");
  f("Diameter", d.impactor.diameter, prm::ranged(physical::impactor_diameter), "Impactor diameter D, m.");
  f("Density", d.impactor.density, prm::ranged(physical::density), "Impactor density, kg/m^3.");
  f.leave();
}
}  // namespace

void declare_parameters(ParameterHandler& h) {
  const CoreParameters d;
  prm::Declare f(h);
  visit(d, f);
}

CoreParameters parse_parameters(ParameterHandler& h) {
  CoreParameters p;
  prm::Read f(h);
  visit(p, f);
  p.impactor.velocity = p.seismic.impact_velocity;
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
  prm::Store f(h);
  visit(p, f);
}

}  // namespace rubblequake
