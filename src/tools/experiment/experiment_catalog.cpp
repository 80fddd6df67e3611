// The one list of experiments: one entry per table and figure of the thesis (docs/experiments.md). Each
// engineer's experiments are declared in their own header; add an entry here for a new one.
#include "tools/experiment/experiment.h"
#include "tools/experiment/experiments_bidir.h"
#include "tools/experiment/experiments_gallery.h"
#include "tools/experiment/experiments_photon.h"
#include "tools/experiment/experiments_pt.h"
#include "tools/experiment/experiments_rte.h"
#include "tools/experiment/experiments_vpl.h"

namespace rl {

const std::vector<Experiment>& experimentCatalog() {
    static const std::vector<Experiment> catalog = {
        {"table-3.1", "RTE without treelets: caches, bandwidths, throughput", "Table 3.1, lines 2683-2725", 0.1, 3,
         runTable31},
        {"table-3.2", "RTE with treelets: caches, bandwidths, queues, throughput", "Table 3.2, lines 2726-2827", 0.1, 3,
         runTable32},
        {"table-3.3", "RTE acceleration structures: B-KD tree, Node BVH, Child BVH", "Table 3.3, lines 2860-2903", 0.1,
         3, runTable33},
        {"table-4.1", "PT mappings: rays/s of the kernel configurations", "Table 4.1, lines 3733-3882", 0.1, 5,
         runTable41},
        {"figure-4.3", "PT mappings: rays/s against paths per frame", "Figure 4.3, lines 3833-3868", 0.1, 20,
         runFigure43},
        {"table-4.2", "Memory of each mapping", "Table 4.2, lines 4146-4160", 0.1, 2, runTable42},
        {"table-4.3", "BPT mappings: speedup at the RMSE the baseline reaches in T", "Table 4.3, lines 4165-4303", 0.3,
         130, runTable43},
        {"table-a.1", "BPT mappings at two frame sizes: speedup at equal RMSE", "Table A.1, lines 6014-6081", 0.5, 300,
         runTableA1},
        {"table-4.4", "Photon search: WhileQuery speedup over NaiveQuery", "Table 4.4, lines 4531-4632", 0.1, 20,
         runTable44},
        {"table-4.5", "Photon search structures at equal quality, and their memory", "Table 4.5, lines 4603-4660", 0.4,
         170, runTable45},
        {"table-4.6", "Photon search structures: time per pass of PPM", "Table 4.6, lines 4661-4690", 0.1, 10,
         runTable46},
        {"figure-4.8", "Original and rectified stochastic grid, albedo-0.99 box", "Figure 4.8, lines 4476-4520", 0.1,
         10, runFigure48},
        {"table-4.7", "VCM single-kernel and multi-kernel mappings", "Table 4.7, lines 4724-4816", 0.2, 80, runTable47},
        {"figure-4.10", "RMSE against time of every algorithm on every scene", "Figure 4.10, lines 4817-4968", 0.5, 270,
         runFigure410},
        {"table-5.1", "Global and local VPLs (gll): lights, clusters, stage times", "Table 5.1, lines 5693-5706", 0.1,
         45, runTable51},
        {"gallery", "The README gallery: pt, bpt, vcm at equal time against a vcm reference", "Figure 4.10 (style)",
         0.5, 6, runGallery},
    };
    return catalog;
}

}  // namespace rl
