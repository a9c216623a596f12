// The diffusion stage's subsections (Cuboid, Source, Signal/Fall-off fraction) in parameter files.
#include "rubblequake/diffusion/parameters.h"
#include "rubblequake/pipeline/stage_parameters.h"

RQ_REGISTER_STAGE_PARAMETERS(20, "diffusion", rubblequake::diffusion::declare_parameters);
