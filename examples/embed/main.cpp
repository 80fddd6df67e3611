// A program that embeds raylab through its installed package (find_package(raylab), raylab::raylab):
// renders a Cornell box with a mapping of vertex connection and merging and with the path tracer, checks what
// the API reports, and runs the ray traversal engine simulator on a triangle scene given on the command line.
//   raylab-embed-example TRIANGLE_SCENE OUT_DIR
#include <raylab/raylab.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: %s TRIANGLE_SCENE OUT_DIR\n", argv[0]);
        return 2;
    }
    try {
        std::printf("raylab %s\n", raylab::version());
        raylab::LoadOptions load;
        load.beforeFinalize = [](raylab::Scene& s) { s.camera.width = s.camera.height = 48; };
        raylab::Scene box = raylab::loadScene("smallvcm:1", load);

        raylab::RenderSettings st;
        st.mapping.id = raylab::parseMapping("vcm-sk");  // implies --algo vcm
        st.iterations = 8;
        st.maxDepth = 6;
        raylab::RenderResult vcm = raylab::render(box, st);
        st = raylab::RenderSettings();
        st.algorithm = raylab::Algorithm::Pt;
        st.iterations = 64;
        st.maxDepth = 6;
        raylab::RenderResult pt = raylab::render(box, st);
        raylab::saveImage(vcm.image, std::string(argv[2]) + "/embed-vcm.exr");

        // What the API promises, not an estimate (the estimators' agreement is tested statistically elsewhere):
        // the asked-for iterations, a finite image with light in it, the mapping's statistics.
        double sumVcm = 0, sumPt = 0;
        bool finite = true;
        for (size_t i = 0; i < vcm.image.rgb.size(); ++i) {
            finite = finite && std::isfinite(vcm.image.rgb[i]) && std::isfinite(pt.image.rgb[i]);
            sumVcm += vcm.image.rgb[i], sumPt += pt.image.rgb[i];
        }
        const double n = double(vcm.image.rgb.size());
        std::printf("vcm-sk: %u iterations, %llu rays, mean %.4f, %s; pt: %u iterations, mean %.4f\n",
                    vcm.stats.iterations, (unsigned long long)vcm.stats.rays, sumVcm / n,
                    vcm.stats.mapping.mapping.c_str(), pt.stats.iterations, sumPt / n);
        if (!finite || !(sumVcm > 0) || !(sumPt > 0) || vcm.stats.iterations != 8 || pt.stats.iterations != 64 ||
            vcm.stats.mapping.mapping != "vcm-sk" || vcm.stats.rays == 0)
            return 1;

        raylab::Scene tri = raylab::loadScene(argv[1], load);
        raylab::RteSimulationResult rte = raylab::simulateRte(tri);
        std::printf("rte: %llu rays in %llu cycles, %s\n", (unsigned long long)rte.stats.rays,
                    (unsigned long long)rte.stats.cycles, rte.valid() ? "every ray validated" : "INVALID");
        return rte.valid() && rte.stats.rays > 0 ? 0 : 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
}
