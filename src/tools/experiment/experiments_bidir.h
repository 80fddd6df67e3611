// The bidirectional experiments of thesis sections 4.4-4.7 (experiments_bidir.cpp): Tables 4.3 and A.1 (BPT
// mappings), Table 4.7 (VCM sk/mk) and Figure 4.10 (RMSE against time of every algorithm on every scene).
#pragma once

#include "tools/experiment/experiment.h"

namespace rl {

void runTable43(ExperimentOutput& out);
void runTableA1(ExperimentOutput& out);
void runTable47(ExperimentOutput& out);
void runFigure410(ExperimentOutput& out);

}  // namespace rl
