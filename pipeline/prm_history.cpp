// The collision-history stage's subsection (History) in parameter files.
#include "rubblequake/history/parameters.h"
#include "rubblequake/pipeline/stage_parameters.h"

RQ_REGISTER_STAGE_PARAMETERS(40, "history", rubblequake::history::declare_parameters);
