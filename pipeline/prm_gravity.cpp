// The gravity stage's subsection (Gravity) in parameter files.
#include "rubblequake/gravity/parameters.h"
#include "rubblequake/pipeline/stage_parameters.h"

RQ_REGISTER_STAGE_PARAMETERS(15, "gravity", rubblequake::gravity::declare_parameters);
