// The PT-mapping experiments of thesis section 4.3 (experiments_pt.cpp): Table 4.1 and Figure 4.3 (kernel
// configurations and paths per frame), Table 4.2 (memory of each mapping).
#pragma once

#include "tools/experiment/experiment.h"

namespace rl {

void runTable41(ExperimentOutput& out);
void runFigure43(ExperimentOutput& out);
void runTable42(ExperimentOutput& out);

}  // namespace rl
