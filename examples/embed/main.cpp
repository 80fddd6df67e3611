// A program that embeds raylab through its installed package (find_package(raylab), raylab::raylab):
// renders a Cornell box with vertex connection and merging and with the path tracer, checks that the two
// estimators agree, and runs the ray traversal engine simulator on a triangle scene given on the command line.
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

        double meanVcm = 0, meanPt = 0;
        for (size_t i = 0; i < vcm.image.rgb.size(); ++i) meanVcm += vcm.image.rgb[i], meanPt += pt.image.rgb[i];
        meanVcm /= double(vcm.image.rgb.size());
        meanPt /= double(pt.image.rgb.size());
        std::printf("vcm-sk: %u iterations, %llu rays, mean %.4f, %s; pt: mean %.4f\n", vcm.stats.iterations,
                    (unsigned long long)vcm.stats.rays, meanVcm, vcm.stats.mapping.mapping.c_str(), meanPt);
        // Both estimate the same image; their means over 2304 pixels agree far better than 10 %.
        if (!(meanVcm > 0) || std::fabs(meanVcm - meanPt) > 0.1 * meanPt) return 1;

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
