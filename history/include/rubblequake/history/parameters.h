#pragma once
// The "History" subsection of a .prm file, declared and parsed beside the options it fills
// (ASPECT's pattern).  Implemented in the small target rq_history_prm, which links deal.II
// privately; this header only forward-declares the ParameterHandler.
//
// The body, seismic properties, source and impactor come from the file's Body, Seismic
// properties, Source and Impactor subsections (declared by the app); this subsection holds what
// only the collision history needs.
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "rubblequake/history/history.h"

namespace dealii {
class ParameterHandler;
}

namespace rubblequake::history {

/// Declares subsection "History" (defaults from HistoryConfig{}).
void declare_parameters(dealii::ParameterHandler& prm);
/// Reads subsection "History" into `config` (only the fields it declares); InputError naming
/// "History/<entry>" on a bad value.
void parse_parameters(dealii::ParameterHandler& prm, HistoryConfig& config);
/// Every entry of subsection "History" as (name, text) pairs, as read; and the inverse, which
/// sets them in a handler that has them declared (the run's parameters.prm lists them).
std::vector<std::pair<std::string, std::string>> entry_values(dealii::ParameterHandler& prm);
void set_entry_values(dealii::ParameterHandler& prm, const std::vector<std::pair<std::string, std::string>>& values);
/// Sets subsection "History" (declared) from `config` (only the fields it declares; Lifetime in
/// years), so that it reads back to the same values.
void store_parameters(dealii::ParameterHandler& prm, const HistoryConfig& config);

}  // namespace rubblequake::history
