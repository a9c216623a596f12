#pragma once
// Parameter-file (.prm) subsections of the shared value types, declared and parsed beside them
// (the ASPECT pattern; every stage has the same three functions in its own
// rubblequake/<stage>/parameters.h):
//
//   declare_parameters(prm)    declares the stage's entries, defaults taken from its value types
//   parse_parameters(prm)      reads them back into the value types (after prm.parse_input)
//   store_parameters(prm, p)   sets them from values, so that a run's parameters.prm is
//                              printed from the handler and reads back to the same values
//
// Each stage lists its entries once, in its .cpp, and declares, parses and stores them by walking
// that list (rubblequake/core/prm_visit.h, which includes deal.II: never include it from a public
// header such as this one).
//
// Subsections here: "Body" (Axes, Bulk density, Surface gravity), "Seismic properties"
// (Impact velocity, Quality factor, Diffusivity, Seismic efficiency, P-wave speed, Seismic
// frequency) and "Impactor" (Diameter, Density).  Axes are FULL LENGTHS (Body::axes).
//
// Implemented in rq_core_prm, which links deal.II privately: this header only forward-declares
// dealii::ParameterHandler, and rubblequake::core itself never links deal.II.
#include <iosfwd>
#include <map>
#include <string>

#include "rubblequake/core/errors.h"
#include "rubblequake/core/properties.h"
#include "rubblequake/core/vec3.h"

namespace dealii {
class ParameterHandler;
}

namespace rubblequake {

struct CoreParameters {
  Body body;
  SeismicProperties seismic;
  Impactor impactor;  ///< velocity = seismic.impact_velocity
};

void declare_parameters(dealii::ParameterHandler& prm);
/// InputError naming "Subsection/Entry" for values out of range (validate() of each type).
CoreParameters parse_parameters(dealii::ParameterHandler& prm);
void store_parameters(dealii::ParameterHandler& prm, const CoreParameters& p);

/// Helpers for every stage's parameter files.
namespace prm {
/// The shortest decimal text that reads back to exactly v ("inf" for +infinity).
std::string number(double v);
/// "x, y, z" with number() for each.
std::string vec3(const Vec3& v);
/// A number that may be "inf" (deal.II's Double pattern does not accept it); InputError naming
/// "Subsection/Entry" otherwise.  Call inside the entry's subsection.
double get_number(dealii::ParameterHandler& prm, const std::string& subsection, const std::string& entry);
/// Three comma-separated numbers.
Vec3 get_vec3(dealii::ParameterHandler& prm, const std::string& entry);
/// The error of a parameter file deal.II's parse_input refused (`what`: its exception text) as one
/// line: a value outside its entry's pattern names the entry as everywhere else,
/// "Subsection/Entry" (from the subsections open at the value's line of `file`), with the value,
/// the line and the allowed values; any other refusal (an unknown entry, a malformed line) is
/// InputError(option, "'file': " + deal.II's message on one line, allowed).
InputError parse_error(const std::string& what, const std::string& file, const std::string& option,
                       const std::string& allowed);
/// The one printed form of every parameter listing (--print-parameters, shake --print-parameters,
/// a run's parameters.prm): the handler's entries in declaration order, each with its
/// documentation, default and allowed values (the pattern in words), then "set Name = value".
/// The listing is itself a valid .prm.  notes: "Subsection/Entry" -> a comment on that set line.
void print_documented(dealii::ParameterHandler& prm, std::ostream& out,
                      const std::map<std::string, std::string>& notes = {});
}  // namespace prm

}  // namespace rubblequake
