// The photon-mapping experiments of thesis section 4.5 (experiments_photon.cpp): Table 4.4 (NaiveQuery against
// WhileQuery), Table 4.5 (the search structures at equal quality, and their memory), Table 4.6 (time per
// pass) and Figure 4.8 (the original and the rectified stochastic hash grid on the albedo-0.99 box).
#pragma once

#include "tools/experiment/experiment.h"

namespace rl {

void runTable44(ExperimentOutput& out);
void runTable45(ExperimentOutput& out);
void runTable46(ExperimentOutput& out);
void runFigure48(ExperimentOutput& out);

}  // namespace rl
