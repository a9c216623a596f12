#pragma once
// The registry of the stages' parameter-file declarers, built like the subcommand registry: each
// stage's subsections are declared by its own declare_parameters (rubblequake/<stage>/
// parameters.h).  The built-in stages (core, gravity, diffusion, history, run) are in the
// registry from the start (pipeline/src/run_parameters.cpp); a research code adds a stage of its
// own with RQ_REGISTER_STAGE_PARAMETERS in one of its source files (linked as an object file, as
// an executable's sources are).  --print-parameters, the parameter-file reader and the run's
// parameters.prm all iterate the registry.  No deal.II in this header.
#include <string>
#include <vector>

namespace dealii {
class ParameterHandler;
}

namespace rubblequake::pipeline {

using DeclareParametersFn = void (*)(dealii::ParameterHandler&);

struct StageParameters {
  int order;          ///< position in the file (pipeline order: core 10, diffusion 20, ..., run 90)
  std::string stage;  ///< e.g. "diffusion"
  DeclareParametersFn declare;
};

bool register_stage_parameters(const StageParameters& s);
/// Every registered stage, by ascending order.
std::vector<StageParameters> stage_parameters();
/// Declares every registered stage's entries in `prm`.
void declare_all_parameters(dealii::ParameterHandler& prm);

#define RQ_REGISTER_STAGE_PARAMETERS(ORDER, STAGE, FN)                     \
  static const bool rq_stage_parameters_##ORDER [[maybe_unused]] = \
      ::rubblequake::pipeline::register_stage_parameters({ORDER, STAGE, FN})

}  // namespace rubblequake::pipeline
