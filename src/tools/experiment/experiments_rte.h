// The ray traversal engine's experiments of thesis chapter 3 (experiments_rte.cpp): Tables 3.1 (without
// treelets), 3.2 (with treelets) and 3.3 (B-KD tree, Node BVH, Child BVH), each run through the simulation
// `raylab rte` runs (rte_args.h).
#pragma once

#include "tools/experiment/experiment.h"

namespace rl {

void runTable31(ExperimentOutput& out);
void runTable32(ExperimentOutput& out);
void runTable33(ExperimentOutput& out);

}  // namespace rl
