#pragma once
// The bin's .prm subsection "Regolith bin" (deal.II ParameterHandler syntax, as in ASPECT).
// Implemented in the separate target rq_dem_prm, which links deal.II privately, so that
// rubblequake::dem itself stays deal.II-free.  docs/dem.md lists every entry.
#include <string>

#include "rubblequake/dem/options.h"

namespace dealii {
class ParameterHandler;
}

namespace rubblequake::dem {

/// Declares subsection "Regolith bin" with the values of `defaults` (a preset) as defaults.
void declare_parameters(dealii::ParameterHandler& prm, const DemParameters& defaults = DemParameters{});
/// Reads the subsection declared above; InputError on values outside their range.
DemParameters parse_parameters(dealii::ParameterHandler& prm, const DemParameters& defaults = DemParameters{});
/// Reads a parameter file holding (only) subsection "Regolith bin"; defaults from the preset.
/// InputError naming the file on an unknown entry, a malformed value or an unreadable file.
DemParameters read_parameters_file(const std::string& file, const DemParameters& defaults);
/// Writes the subsection with every entry, its default, allowed values and documentation (a
/// valid .prm; the listing style of rubblequake --print-parameters, prm::print_documented).
void print_parameters(std::ostream& out, const DemParameters& defaults);
/// Sets every entry of the subsection (declared before, e.g. with a preset's defaults) to the
/// values of `p`, so that a listing of `prm` shows the preset's defaults and these values.
void store_parameters(dealii::ParameterHandler& prm, const DemParameters& p);

}  // namespace rubblequake::dem
