#pragma once
// The run's parameters (rubblequake/pipeline/run_parameters.h) under the app's names, and the
// command-line options built from the same declarations.
#include <string>

#include "cli.h"
#include "rubblequake/pipeline/run_parameters.h"
#include "rubblequake/pipeline/stage_parameters.h"

namespace rubblequake::app {

using pipeline::apply_gravity_option;
using pipeline::declare_all_parameters;
using pipeline::declare_run_parameters;
using pipeline::HandlerFn;
using pipeline::history_config;
using pipeline::print_parameters;
using pipeline::read_parameters;
using pipeline::resolve_frequency;
using pipeline::RunParameters;
using pipeline::stage_parameters;
using pipeline::unit_from_doc;
using pipeline::write_parameters;
using pipeline::write_parameters_hdf5;

/// A command-line option built from a declared parameter: its help is the parameter's
/// documentation and its default the parameter's default ("Subsection/Entry" as in the file).
/// The options of the subcommands come from the same declarations as the parameter files.
void option_from_parameter(Options& o, const std::string& option, const std::string& metavar,
                           const std::string& path);

}  // namespace rubblequake::app
