// The many-light experiment of thesis chapter 5 (experiments_vpl.cpp): Table 5.1, the numbers of lights and
// clusters of global and local virtual point lights (gll) and the time of each stage.
#pragma once

#include "tools/experiment/experiment.h"

namespace rl {

void runTable51(ExperimentOutput& out);

}  // namespace rl
