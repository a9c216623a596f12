// The shared value types' subsections (Body, Seismic properties, Impactor) in parameter files.
#include "rubblequake/core/parameters.h"
#include "rubblequake/pipeline/stage_parameters.h"

RQ_REGISTER_STAGE_PARAMETERS(10, "core", rubblequake::declare_parameters);
