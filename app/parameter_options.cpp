// Command-line options from the declared parameters (parameters.h).
#include <deal.II/base/parameter_handler.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "parameters.h"
#include "rubblequake/core/errors.h"

namespace rubblequake::app {

using dealii::ParameterHandler;

void option_from_parameter(Options& o, const std::string& option, const std::string& metavar, const std::string& path) {
  // The declarations, once: the JSON listing of a handler with every stage declared.
  static const nlohmann::ordered_json tree = [] {
    ParameterHandler h;
    declare_all_parameters(h);
    std::ostringstream js;
    h.print_parameters(js, ParameterHandler::OutputStyle(ParameterHandler::JSON | ParameterHandler::KeepDeclarationOrder));
    return nlohmann::ordered_json::parse(js.str());
  }();
  const nlohmann::ordered_json* node = &tree;
  std::stringstream ss(path);
  std::string part;
  while (std::getline(ss, part, '/')) {
    if (!node->contains(part)) throw RunError("option --" + option + ": no declared parameter " + path);
    node = &(*node)[part];
  }
  if (!node->contains("default_value")) throw RunError("option --" + option + ": " + path + " is a subsection");
  o.value(option, metavar, (*node)["documentation"].get<std::string>(), (*node)["default_value"].get<std::string>());
}

}  // namespace rubblequake::app
