// The C++20 side of the SystemC testbench (rte_tb_case.h): scene, RteAccel, workloads.
#include "rte/systemc/rte_tb_case.h"

#include <algorithm>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "core/image.h"
#include "render/settings.h"
#include "rte/rte_accel.h"
#include "rte/rte_workload.h"
#include "scene/scene.h"
#include "scene/scene_loader.h"

namespace rl {

namespace {

RteAccelKind parseRteAccel(const std::string& name) {
    if (name == "bkd") return RteAccelKind::BKd;
    if (name == "node-bvh") return RteAccelKind::NodeBvh;
    if (name == "child-bvh") return RteAccelKind::ChildBvh;
    throw std::invalid_argument("--accel '" + name + "': expected bkd, node-bvh or child-bvh");
}

RteShader parseShader(const std::string& name) {
    if (name == "tail") return RteShader::TailRecursive;
    if (name == "continuation") return RteShader::Continuation;
    throw std::invalid_argument("--shader '" + name + "': expected tail or continuation");
}

std::vector<float> toVector(const Image& image) { return image.rgb; }

class TbWorkload final : public RteTbWorkload {
 public:
    explicit TbWorkload(std::unique_ptr<RteShadingWorkload> w) : w_(std::move(w)) {}
    void start(RteUnit& unit) override { w_->start(unit); }
    void consume(const RteResult& result, RteUnit& unit) override { w_->consume(result, unit); }
    std::vector<float> image() const override { return toVector(w_->image()); }
    uint64_t raysSubmitted() const override { return w_->raysSubmitted(); }
    uint64_t raysReturned() const override { return w_->raysReturned(); }
    uint64_t rayDifferences(const RteTbWorkload& other) const override {
        const auto& o = static_cast<const TbWorkload&>(other).w_;
        const auto &ra = w_->rays(), &rb = o->rays();
        const auto &ha = w_->hits(), &hb = o->hits();
        size_t n = std::max(ra.size(), rb.size()), common = std::min(ra.size(), rb.size());
        uint64_t differences = n - common;
        for (size_t i = 0; i < common; ++i) {
            bool same = std::memcmp(&ra[i], &rb[i], sizeof(Ray)) == 0;
            if (same && i < ha.size() && i < hb.size())
                same = std::memcmp(&ha[i], &hb[i], sizeof(Hit)) == 0;
            else if (same)
                same = (i < ha.size()) == (i < hb.size());
            differences += same ? 0 : 1;
        }
        return differences;
    }

 private:
    std::unique_ptr<RteShadingWorkload> w_;
};

}  // namespace

struct RteTbCase::Impl {
    RteTbOptions options;
    RteConfig config;
    Scene scene;
    SceneView view;
    RteAccel accel;
    RteWorkloadOptions workloadOptions;
};

RteTbCase::RteTbCase(const RteTbOptions& options, const RteConfig& config) : impl_(std::make_unique<Impl>()) {
    Impl& m = *impl_;
    m.options = options;
    m.config = config;
    if (options.width <= 0 || options.height <= 0) throw std::invalid_argument("the image size must be positive");
    LoadOptions load;
    const std::vector<float>& l = options.lookat;
    if (!l.empty() && l.size() != 6 && l.size() != 9) throw std::invalid_argument("--lookat: expected 6 or 9 values");
    load.beforeFinalize = [w = options.width, h = options.height, l, fov = options.fov](Scene& s) {
        s.camera.width = w;
        s.camera.height = h;
        if (l.empty()) return;
        Vec3 pos(l[0], l[1], l[2]), target(l[3], l[4], l[5]);
        Vec3 up = l.size() == 9 ? Vec3(l[6], l[7], l[8]) : Vec3(0.f, 1.f, 0.f);
        if (!(length(target - pos) > 0.f) || !(length(cross(target - pos, up)) > 0.f))
            throw std::invalid_argument("--lookat: target equals position, or up is parallel to the view");
        s.camera.setLookDirection(pos, target - pos, up, fov > 0.f ? fov : 45.f);
    };
    if (options.workload == "pt") {  // as `raylab rte`: a sun and sky when the scene has no light
        auto inner = load.beforeFinalize;
        load.beforeFinalize = [inner](Scene& s) {
            inner(s);
            if (!hasEmitters(s)) addDefaultLights(s, Vec3(0.2f), std::make_pair(Vec3(0.3f, -1.f, -0.4f), Vec3(5.f)));
        };
    }
    m.scene = loadScene(options.scene, load);
    m.view = m.scene.view();
    if (m.view.numSpheres > 0)
        throw std::invalid_argument("the RTE unit intersects triangles only; " + options.scene + " has " +
                                    std::to_string(m.view.numSpheres) + " sphere(s)");

    m.accel = buildRteAccel(m.view, parseRteAccel(options.accel), rteBuildOptionsFor(config));

    m.workloadOptions.shader = parseShader(options.shader);
    m.workloadOptions.seed = options.seed;
    m.workloadOptions.spp = options.spp;
    m.workloadOptions.record = true;
    m.workloadOptions.maxDepth = pathTracerParams(m.scene, RenderSettings{}).maxDepth;  // pt: as `raylab rte`
    makeRteWorkload(options.workload, m.view, m.workloadOptions);                       // validates the name
}

RteTbCase::~RteTbCase() = default;

const RteAccel& RteTbCase::accel() const { return impl_->accel; }
int RteTbCase::width() const { return impl_->view.camera.width; }
int RteTbCase::height() const { return impl_->view.camera.height; }

std::string RteTbCase::description() const {
    const Impl& m = *impl_;
    std::ostringstream s;
    size_t treelets = m.accel.treeletBytes.empty() ? 1 : m.accel.treeletBytes.size();
    s << m.scene.name << ": " << m.view.numTriangles << " triangles, " << rteAccelName(m.accel.kind) << " "
      << m.accel.numNodes << " nodes of " << m.accel.nodeSize << " B, depth " << m.accel.depth << ", " << treelets
      << " treelet(s), image " << m.accel.bytes.size() << " B; " << width() << "x" << height() << ", "
      << m.options.workload << ", " << rteShaderName(m.workloadOptions.shader) << " shader, seed " << m.options.seed;
    return s.str();
}

std::unique_ptr<RteTbWorkload> RteTbCase::makeWorkload() const {
    return std::make_unique<TbWorkload>(makeRteWorkload(impl_->options.workload, impl_->view, impl_->workloadOptions));
}

std::vector<float> RteTbCase::softwareImage() const {
    auto w = makeRteWorkload(impl_->options.workload, impl_->view, impl_->workloadOptions);
    w->runImmediate(impl_->accel);
    return toVector(w->image());
}

void RteTbCase::saveImage(const std::vector<float>& rgb, const std::string& path) const {
    Image image(width(), height());
    if (rgb.size() != image.rgb.size()) throw std::invalid_argument("saveImage: the image size does not match");
    image.rgb = rgb;
    rl::saveImage(image, path);
}

}  // namespace rl
