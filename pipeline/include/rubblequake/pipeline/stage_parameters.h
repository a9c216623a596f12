#pragma once
// The registry of the stages' parameter-file declarers, built like the subcommand registry: each
// stage's subsections are declared by its own declare_parameters (rubblequake/<stage>/
// parameters.h), and one pipeline/prm_<stage>.cpp file per stage registers it with
// RQ_REGISTER_STAGE_PARAMETERS (pipeline/CMakeLists.txt globs them into an object library that
// the executable, the tests and the consumers link).  A new
// stage adds its subsection with one such file; --print-parameters, the parameter-file reader
// and the run's parameters.prm all iterate the registry.  No deal.II in this header.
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
