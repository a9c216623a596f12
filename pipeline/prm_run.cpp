// The run's own entries (frequency choice, the signature job's receiver and offset, output).
#include "rubblequake/pipeline/run_parameters.h"
#include "rubblequake/pipeline/stage_parameters.h"

RQ_REGISTER_STAGE_PARAMETERS(90, "run", rubblequake::pipeline::declare_run_parameters);
