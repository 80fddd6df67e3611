// Tests of render/shading/lights.h and scene/distribution.cpp with hand-built lights:
//  (a) the direct-lighting pdf integrates to 1 over the directions and the samples follow it
//      (chi-square tests in the manner of Mitsuba's chi2 suite; E[1/pdf] = solid angle);
//  (b) E[radiance cos / directPdfW] equals the analytic irradiance;
//  (c) the pdfs of illuminateLight, emitLight, areaLightRadiance and backgroundRadiance agree;
//  (d) environment-map tables: texel probabilities proportional to luminance x sin(theta).
// All random numbers come from fixed seeds, so the tests are deterministic. Monte Carlo
// tolerances are kSigmas standard errors of the estimate, chi-square tests reject below kAlpha.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "../common/chi_square.h"
#include "render/shading/lights.h"
#include "scene/distribution.h"

using namespace rl;

namespace {

constexpr double kSigmas = 5.0;  // two-sided z threshold of the Monte Carlo checks (p ~ 6e-7)
constexpr double kAlpha = 1e-4;  // significance level of the chi-square tests
constexpr double kPiD = 3.14159265358979323846;

struct Rng {
    std::mt19937 gen;
    explicit Rng(uint32_t seed) : gen(seed) {}
    float next() { return float(gen() >> 8) * (1.f / 16777216.f); }  // [0, 1)
};

// Mean and standard error of i.i.d. samples.
struct Stats {
    double s = 0.0, s2 = 0.0;
    size_t n = 0;
    void add(double v) { s += v, s2 += v * v, ++n; }
    double mean() const { return s / double(n); }
    double stdErr() const {
        double m = mean();
        return std::sqrt(std::max(s2 / double(n) - m * m, 0.0) / double(n - 1));
    }
};

// Bins of directions around a frame: nc bins uniform in (1 - cos theta) / (1 - cosMin), np in phi.
int directionBin(const Frame& f, const Vec3& d, float cosMin, int nc, int np) {
    Vec3 v = f.toLocal(d);
    double t = (1.0 - double(v.z)) / (1.0 - double(cosMin));
    double phi = std::atan2(double(v.y), double(v.x));
    if (phi < 0.0) phi += 2.0 * kPiD;
    int i = std::min(int(t * nc), nc - 1), j = std::min(int(phi / (2.0 * kPiD) * np), np - 1);
    return i < 0 ? 0 : i * np + j;
}

// A SceneView over test-owned arrays.
struct TestScene {
    std::vector<Light> lights;
    std::vector<TextureView> textures;
    std::vector<float> texels, distribution;
    Vec3 center{0.5f, -0.25f, 0.125f};
    float radius = 3.f;

    int addTexture(const Texture& t) {
        textures.push_back(TextureView{t.width, t.height, uint32_t(texels.size())});
        texels.insert(texels.end(), t.rgb.begin(), t.rgb.end());
        return int(textures.size() - 1);
    }
    SceneView view() const {
        SceneView v;
        v.lights = lights.data();
        v.numLights = uint32_t(lights.size());
        v.textures = textures.data();
        v.texels = texels.data();
        v.distributionData = distribution.data();
        v.sceneCenter = center;
        v.sceneRadius = radius;
        return v;
    }
};

Light makeTriangle() {
    Light l;
    l.type = LightType::Triangle;
    l.p0 = Vec3(-0.5f, 1.5f, -0.3f);
    l.e1 = Vec3(1.2f, 0.1f, 0.2f);
    l.e2 = Vec3(0.3f, 0.2f, 0.9f);
    Vec3 c = cross(l.e1, l.e2);
    l.area = 0.5f * length(c);
    l.normal = normalize(c);
    if (l.normal.y > 0.f) {  // face the origin (below the triangle)
        swapValues(l.e1, l.e2);
        l.normal = -l.normal;
    }
    l.radiance = Vec3(1.5f, 2.f, 0.5f);
    return l;
}

Light makeSphere() {
    Light l;
    l.type = LightType::Sphere;
    l.position = Vec3(0.4f, 2.2f, -0.3f);
    l.radius = 0.6f;
    l.area = 4.f * kPi * l.radius * l.radius;
    l.radiance = Vec3(3.f, 1.f, 2.f);
    return l;
}

// Env map with structure: smooth variation, one black row, a bright texel. Rows alternate colours.
Texture makeEnvTexture(uint32_t w, uint32_t h) {
    Texture t;
    t.name = "test-env";
    t.width = w;
    t.height = h;
    t.rgb.resize(size_t(w) * h * 3);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            float* p = &t.rgb[(size_t(y) * w + x) * 3];
            float base = 0.2f + 0.15f * float((x * 7 + y * 3) % 5) + 0.05f * float(y);
            p[0] = base;
            p[1] = 0.5f * base + 0.1f * float(x % 3);
            p[2] = (y % 2) ? 0.3f : 1.2f * base;
            if (y == 1) p[0] = p[1] = p[2] = 0.f;
        }
    float* b = &t.rgb[(size_t(h - 3) * w + 5) * 3];
    b[0] = 40.f, b[1] = 30.f, b[2] = 20.f;
    return t;
}

// Expected texel probabilities straight from the definition: luminance x sin(theta of the row centre).
std::vector<double> texelProbabilities(const Texture& t) {
    std::vector<double> p(size_t(t.width) * t.height);
    double sum = 0.0;
    for (uint32_t y = 0; y < t.height; ++y)
        for (uint32_t x = 0; x < t.width; ++x) {
            const float* c = &t.rgb[(size_t(y) * t.width + x) * 3];
            double lum = 0.212671 * c[0] + 0.715160 * c[1] + 0.072169 * c[2];
            p[y * t.width + x] = lum * std::sin(kPiD * (y + 0.5) / t.height);
            sum += p[y * t.width + x];
        }
    for (double& v : p) v /= sum;
    return p;
}

// The map convention, written independently of lights.h: texel index of a map-local direction.
void localToTexel(const Vec3& v, uint32_t w, uint32_t h, uint32_t& x, uint32_t& y) {
    double u = std::atan2(double(v.x), -double(v.z)) / (2.0 * kPiD);
    if (u < 0.0) u += 1.0;
    double vc = std::acos(std::clamp(double(v.y), -1.0, 1.0)) / kPiD;
    x = std::min(uint32_t(u * w), w - 1);
    y = std::min(uint32_t(vc * h), h - 1);
}
// True when rounding could put a map-local direction on either side of a texel edge (the azimuth of a
// direction near a pole is sensitive to rounding as 1 / sin(theta)).
bool nearTexelEdge(const Vec3& v, uint32_t w, uint32_t h) {
    double u = std::atan2(double(v.x), -double(v.z)) / (2.0 * kPiD);
    if (u < 0.0) u += 1.0;
    double sinTheta = std::sqrt(double(v.x) * v.x + double(v.z) * v.z);
    double a = u * w, b = std::acos(std::clamp(double(v.y), -1.0, 1.0)) / kPiD * h;
    return std::fabs(a - std::round(a)) < 1e-4 + 1e-6 * w / sinTheta || std::fabs(b - std::round(b)) < 1e-4;
}
Vec3 texelToLocal(double u, double v) {  // u, v in [0, 1]
    double theta = kPiD * v, phi = 2.0 * kPiD * u;
    return Vec3(float(std::sin(theta) * std::sin(phi)), float(std::cos(theta)),
                float(-std::sin(theta) * std::cos(phi)));
}

Light makeEnvLight(TestScene& ts, const Texture& t) {
    Light l;
    l.type = LightType::EnvMap;
    l.radiance = Vec3(1.f, 0.5f, 2.f);
    l.frame = Frame(normalize(Vec3(0.3f, 0.8f, -0.5f)));
    l.envTexture = ts.addTexture(t);
    l.envDistOffset = appendEnvMapDistribution(t, ts.distribution);
    return l;
}

// Midpoint-rule integral of pdfW over the cap cos(theta) >= cosLimit around `axis` (nc x np equal-area
// cells). `bound` bounds the error from the discontinuity at the edge of the support: the sum, over cells
// with a 4-neighbour on the other side of the edge, of the larger of the two values times the cell area.
struct Integral {
    double value = 0.0, bound = 0.0;
};
Integral integrateCap(const Vec3& axis, double cosLimit, int nc, int np, const std::function<double(Vec3)>& pdfW) {
    Frame f(axis);
    double dA = (1.0 - cosLimit) * 2.0 * kPiD / (double(nc) * np);
    std::vector<double> v(size_t(nc) * np);
    for (int i = 0; i < nc; ++i) {
        double c = 1.0 - (i + 0.5) / nc * (1.0 - cosLimit), s = std::sqrt(std::max(0.0, 1.0 - c * c));
        for (int j = 0; j < np; ++j) {
            double phi = 2.0 * kPiD * (j + 0.5) / np;
            v[size_t(i) * np + j] = pdfW(f.toWorld(Vec3(float(s * std::cos(phi)), float(s * std::sin(phi)), float(c))));
        }
    }
    Integral r;
    for (int i = 0; i < nc; ++i)
        for (int j = 0; j < np; ++j) {
            double a = v[size_t(i) * np + j];
            r.value += a * dA;
            double m = 0.0;
            bool edge = false;
            int ni[4] = {i - 1, i + 1, i, i}, nj[4] = {j, j, (j + np - 1) % np, (j + 1) % np};
            for (int k = 0; k < 4; ++k) {
                if (ni[k] < 0 || ni[k] >= nc) continue;
                double b = v[size_t(ni[k]) * np + nj[k]];
                if ((a > 0.0) != (b > 0.0)) edge = true, m = std::max(m, std::max(a, b));
            }
            if (edge) r.bound += m * dA;
        }
    return r;
}

// Ray from o along unit d against the triangle light; returns t (or -1).
double hitTriangle(const Light& l, const Vec3& o, const Vec3& d) {
    Vec3 pv = cross(d, l.e2);
    double det = dot(l.e1, pv);
    if (std::fabs(det) < 1e-12) return -1.0;
    Vec3 tv = o - l.p0;
    double b1 = dot(tv, pv) / det;
    Vec3 qv = cross(tv, l.e1);
    double b2 = dot(d, qv) / det, t = dot(l.e2, qv) / det;
    return (b1 >= 0.0 && b2 >= 0.0 && b1 + b2 <= 1.0 && t > 0.0) ? t : -1.0;
}
double hitSphere(const Light& l, const Vec3& o, const Vec3& d) {
    Vec3 oc = o - l.position;
    double b = dot(oc, d), c = dot(oc, oc) - double(l.radius) * l.radius, disc = b * b - c;
    if (disc < 0.0) return -1.0;
    double t = -b - std::sqrt(disc);
    return t > 0.0 ? t : -1.0;
}

// Solid-angle pdf of illuminateLight for an area light, through areaLightRadiance (what a BSDF hit reports).
double areaPdfW(const SceneView& s, const Light& l, const Vec3& p, const Vec3& d) {
    double t = l.type == LightType::Triangle ? hitTriangle(l, p, d) : hitSphere(l, p, d);
    if (t < 0.0) return 0.0;
    Vec3 q = p + d * float(t);
    float pdfA = 0.f, emPdf = 0.f;
    Vec3 le = areaLightRadiance(s, l, q, d, &pdfA, &emPdf, &p);
    if (isBlack(le)) return 0.0;
    Vec3 n = l.type == LightType::Triangle ? l.normal : normalize(q - l.position);
    return double(pdfA) * t * t / std::fabs(double(dot(n, d)));
}

double relErr(double a, double b) { return std::fabs(a - b) / std::max(std::fabs(b), 1e-30); }

}  // namespace

// ---------------------------------------------------------------------------------------------------------
// Triangle lights

TEST(LightsTriangle, PdfIntegratesToOneAndInverseMeanIsSolidAngle) {
    TestScene ts;
    ts.lights.push_back(makeTriangle());
    SceneView s = ts.view();
    const Light& l = ts.lights[0];
    Vec3 p(0.1f, -0.2f, 0.05f);
    Vec3 v[3] = {l.p0 - p, l.p0 + l.e1 - p, l.p0 + l.e2 - p};
    Vec3 axis = normalize(v[0] + v[1] + v[2]);
    double cosLimit = 1.0;
    for (const Vec3& a : v) cosLimit = std::min(cosLimit, double(dot(normalize(a), axis)));
    cosLimit -= 0.02;  // the cap strictly contains the spherical triangle
    Integral in = integrateCap(axis, cosLimit, 1600, 3200, [&](Vec3 d) { return areaPdfW(s, l, p, d); });
    EXPECT_LT(in.bound, 0.01);
    EXPECT_NEAR(in.value, 1.0, in.bound + 1e-5);

    // E[1/pdf] = solid angle (Van Oosterom & Strackee: tan(Omega/2) = |a.(b x c)| / (abc + (a.b)c + (a.c)b + (b.c)a)).
    double la = length(v[0]), lb = length(v[1]), lc = length(v[2]);
    double omega = 2.0 * std::atan2(std::fabs(dot(v[0], cross(v[1], v[2]))),
                                    la * lb * lc + dot(v[0], v[1]) * lc + dot(v[0], v[2]) * lb + dot(v[1], v[2]) * la);
    Rng rng(1);
    Stats st;
    for (int i = 0; i < 200000; ++i) {
        IlluminationSample ls;
        ASSERT_TRUE(illuminateLight(s, l, p, rng.next(), rng.next(), ls));
        st.add(1.0 / ls.directPdfW);
    }
    EXPECT_NEAR(st.mean(), omega, kSigmas * st.stdErr() + 1e-6);
}

TEST(LightsTriangle, SamplesUniformInAreaChiSquare) {
    TestScene ts;
    ts.lights.push_back(makeTriangle());
    SceneView s = ts.view();
    const Light& l = ts.lights[0];
    // Barycentric cells of side 1/n: full cells have probability 2/n^2, the n diagonal half cells 1/n^2.
    const int n = 12, samples = 400000;
    std::vector<double> obs(n * n, 0.0), expct(n * n, 0.0);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            expct[i * n + j] =
                i + j < n - 1 ? 2.0 / (n * n) * samples : (i + j == n - 1 ? 1.0 / (n * n) * samples : 0.0);
    double g11 = dot(l.e1, l.e1), g12 = dot(l.e1, l.e2), g22 = dot(l.e2, l.e2), det = g11 * g22 - g12 * g12;
    Rng rng(2);
    Vec3 p(0.1f, -0.2f, 0.05f);
    for (int k = 0; k < samples; ++k) {
        IlluminationSample ls;
        ASSERT_TRUE(illuminateLight(s, l, p, rng.next(), rng.next(), ls));
        Vec3 q = p + ls.dirToLight * ls.distance - l.p0;
        double r1 = dot(q, l.e1), r2 = dot(q, l.e2);
        double b1 = (g22 * r1 - g12 * r2) / det, b2 = (g11 * r2 - g12 * r1) / det;
        int i = std::clamp(int(b1 * n), 0, n - 1), j = std::clamp(int(b2 * n), 0, n - 1);
        if (i + j > n - 1) j = n - 1 - i;  // rounding across the diagonal
        obs[i * n + j] += 1.0;
    }
    EXPECT_GT(pooledPValue(obs, expct), kAlpha);
}

TEST(LightsTriangle, IrradianceMatchesLambertPolygonFormula) {
    TestScene ts;
    ts.lights.push_back(makeTriangle());
    SceneView s = ts.view();
    const Light& l = ts.lights[0];
    Vec3 p(0.1f, -0.2f, 0.05f), n = normalize(Vec3(0.2f, 1.f, -0.1f));
    // Lambert: E = L / 2 |sum_i angle(u_i, u_i+1) n . normalize(u_i x u_i+1)| for a polygon above the plane.
    Vec3 u[3] = {normalize(l.p0 - p), normalize(l.p0 + l.e1 - p), normalize(l.p0 + l.e2 - p)};
    double form = 0.0;
    for (int i = 0; i < 3; ++i) {
        ASSERT_GT(dot(u[i], n), 0.f);
        Vec3 a = u[i], b = u[(i + 1) % 3];
        form += std::acos(std::clamp(double(dot(a, b)), -1.0, 1.0)) * dot(n, normalize(cross(a, b)));
    }
    form = 0.5 * std::fabs(form);
    Stats st[3];
    Rng rng(3);
    for (int k = 0; k < 200000; ++k) {
        IlluminationSample ls;
        ASSERT_TRUE(illuminateLight(s, l, p, rng.next(), rng.next(), ls));
        double c = std::max(0.f, dot(n, ls.dirToLight));
        for (int ch = 0; ch < 3; ++ch) st[ch].add(ls.radiance[ch] * c / ls.directPdfW);
    }
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(st[ch].mean(), l.radiance[ch] * form, kSigmas * st[ch].stdErr());
}

TEST(LightsTriangle, EmitIlluminateAndHitPdfsAgree) {
    TestScene ts;
    ts.lights.push_back(makeTriangle());
    SceneView s = ts.view();
    const Light& l = ts.lights[0];
    Rng rng(4);
    for (int k = 0; k < 2000; ++k) {
        float u[4] = {rng.next(), rng.next(), rng.next(), rng.next()};
        EmissionSample es;
        if (!emitLight(s, l, u[0], u[1], u[2], u[3], es)) continue;
        EXPECT_NEAR(es.directPdfA, 1.f / l.area, 1e-6f / l.area);
        EXPECT_NEAR(dot(es.direction, l.normal), es.cosAtLight, 1e-5f);
        EXPECT_NEAR(relErr(es.radiance.x, l.radiance.x * es.cosAtLight), 0.0, 1e-5);
        // A receiver on the emitted ray: illuminateLight with the same position numbers picks the same point.
        Vec3 pr = es.position + es.direction * (0.3f + 2.f * u[2]);
        IlluminationSample ls;
        ASSERT_TRUE(illuminateLight(s, l, pr, u[0], u[1], ls));
        EXPECT_NEAR(dot(ls.dirToLight, -es.direction), 1.f, 1e-4f);
        EXPECT_NEAR(relErr(ls.emissionPdfW, es.emissionPdfW), 0.0, 2e-3);
        EXPECT_NEAR(relErr(ls.directPdfW * ls.cosAtLight / (ls.distance * ls.distance), es.directPdfA), 0.0, 1e-4);
        // The same point found by a BSDF ray from pr.
        float pdfA = 0.f, emPdf = 0.f;
        Vec3 le = areaLightRadiance(s, l, es.position, -es.direction, &pdfA, &emPdf, &pr);
        EXPECT_EQ(le.x, l.radiance.x);
        EXPECT_NEAR(relErr(pdfA, es.directPdfA), 0.0, 1e-6);
        EXPECT_NEAR(relErr(emPdf, es.emissionPdfW), 0.0, 1e-4);
    }
    // Back side: no light, no radiance.
    IlluminationSample ls;
    Vec3 behind = l.p0 + (l.e1 + l.e2) * 0.3f + l.normal * (-0.5f);
    EXPECT_FALSE(illuminateLight(s, l, behind, 0.3f, 0.6f, ls));
    EXPECT_TRUE(isBlack(areaLightRadiance(s, l, l.p0 + (l.e1 + l.e2) * 0.3f, l.normal, nullptr, nullptr)));
}

TEST(LightsTriangle, EmissionIsCosineWeightedChiSquare) {
    TestScene ts;
    ts.lights.push_back(makeTriangle());
    SceneView s = ts.view();
    const Light& l = ts.lights[0];
    // Cosine-weighted: cos^2(theta) and phi are uniform, so bins uniform in cos^2 have equal probability.
    const int nc = 10, np = 20, samples = 200000;
    std::vector<double> obs(nc * np, 0.0), expct(nc * np, double(samples) / (nc * np));
    Frame f(l.normal);
    Rng rng(5);
    for (int k = 0; k < samples; ++k) {
        EmissionSample es;
        // A cosine sample exactly on the horizon (probability ~2^-23) is rejected: it has zero pdf.
        if (!emitLight(s, l, rng.next(), rng.next(), rng.next(), rng.next(), es)) continue;
        Vec3 v = f.toLocal(es.direction);
        double phi = std::atan2(double(v.y), double(v.x));
        if (phi < 0.0) phi += 2.0 * kPiD;
        int i = std::min(int((1.0 - double(v.z) * v.z) * nc), nc - 1), j = std::min(int(phi / (2 * kPiD) * np), np - 1);
        obs[std::max(i, 0) * np + j] += 1.0;
        EXPECT_NEAR(es.emissionPdfW, v.z * kInvPi / l.area, (1e-4f * v.z + 1e-6f) * kInvPi / l.area);
    }
    EXPECT_GT(pooledPValue(obs, expct), kAlpha);
}

// ---------------------------------------------------------------------------------------------------------
// Sphere lights

TEST(LightsSphere, ConePdfIntegratesToOneAndSamplesFillTheCap) {
    TestScene ts;
    ts.lights.push_back(makeSphere());
    SceneView s = ts.view();
    const Light& l = ts.lights[0];
    Vec3 p(0.1f, -0.2f, 0.05f);
    Vec3 axis = normalize(l.position - p);
    double d = length(l.position - p), cosMax = std::sqrt(1.0 - double(l.radius) * l.radius / (d * d));
    Integral in = integrateCap(axis, cosMax - 0.01, 800, 1600, [&](Vec3 dir) { return areaPdfW(s, l, p, dir); });
    EXPECT_LT(in.bound, 0.01);
    EXPECT_NEAR(in.value, 1.0, in.bound + 1e-5);

    // Directions uniform in the cone: uniform in (1 - cos theta) / (1 - cos theta_max) and phi.
    const int nc = 10, np = 20, samples = 200000;
    std::vector<double> obs(nc * np, 0.0), expct(nc * np, double(samples) / (nc * np));
    Frame f(axis);
    Rng rng(6);
    double expectedPdf = 1.0 / (2.0 * kPiD * (1.0 - cosMax));
    for (int k = 0; k < samples; ++k) {
        IlluminationSample ls;
        ASSERT_TRUE(illuminateLight(s, l, p, rng.next(), rng.next(), ls));
        Vec3 q = p + ls.dirToLight * ls.distance;
        ASSERT_NEAR(length(q - l.position), l.radius, 1e-5f);
        ASSERT_GT(ls.cosAtLight, 0.f);
        ASSERT_NEAR(relErr(ls.directPdfW, expectedPdf), 0.0, 1e-4);
        obs[directionBin(f, ls.dirToLight, float(cosMax), nc, np)] += 1.0;
    }
    EXPECT_GT(pooledPValue(obs, expct), kAlpha);
}

TEST(LightsSphere, IrradianceMatchesAnalytic) {
    TestScene ts;
    ts.lights.push_back(makeSphere());
    SceneView s = ts.view();
    const Light& l = ts.lights[0];
    Vec3 p(0.1f, -0.2f, 0.05f), toC = normalize(l.position - p);
    double d = length(l.position - p), sin2Max = double(l.radius) * l.radius / (d * d);
    // A sphere entirely above the plane: E = pi L sin^2(theta_max) cos(beta), beta the tilt of the normal.
    Frame f(toC);
    for (float beta : {0.f, 0.6f}) {
        Vec3 n = normalize(toC * cosf(beta) + f.x * sinf(beta));
        ASSERT_LT(beta + std::asin(std::sqrt(sin2Max)), kPiD / 2);
        Stats st;
        Rng rng(7);
        for (int k = 0; k < 100000; ++k) {
            IlluminationSample ls;
            ASSERT_TRUE(illuminateLight(s, l, p, rng.next(), rng.next(), ls));
            st.add(ls.radiance.x * std::max(0.f, dot(n, ls.dirToLight)) / ls.directPdfW);
        }
        double exact = kPiD * l.radiance.x * sin2Max * std::cos(beta);
        EXPECT_NEAR(st.mean(), exact, kSigmas * st.stdErr() + 1e-6 * exact);
    }
    // Inside the sphere nothing is lit (the outward side is invisible).
    IlluminationSample ls;
    EXPECT_FALSE(illuminateLight(s, l, l.position + Vec3(0.1f, 0.2f, 0.f), 0.5f, 0.5f, ls));
}

TEST(LightsSphere, EmitIlluminateAndHitPdfsAgree) {
    TestScene ts;
    ts.lights.push_back(makeSphere());
    SceneView s = ts.view();
    const Light& l = ts.lights[0];
    Rng rng(8);
    for (int k = 0; k < 2000; ++k) {
        EmissionSample es;
        if (!emitLight(s, l, rng.next(), rng.next(), rng.next(), rng.next(), es)) continue;  // horizon sample
        Vec3 n = normalize(es.position - l.position);
        ASSERT_NEAR(length(es.position - l.position), l.radius, 1e-5f);
        EXPECT_NEAR(dot(n, es.direction), es.cosAtLight, 1e-5f);
        EXPECT_NEAR(relErr(es.emissionPdfW, es.cosAtLight * kInvPi / l.area), 0.0, 1e-4);
        EXPECT_NEAR(relErr(es.directPdfA, 1.0 / l.area), 0.0, 1e-5);  // documented stand-in (uniform area)
        EXPECT_NEAR(relErr(es.radiance.x, l.radiance.x * es.cosAtLight), 0.0, 1e-5);
        Vec3 pr = es.position + es.direction * (0.2f + 3.f * rng.next());
        float pdfA = 0.f, emPdf = 0.f;
        Vec3 le = areaLightRadiance(s, l, es.position, -es.direction, &pdfA, &emPdf, &pr);
        EXPECT_EQ(le.x, l.radiance.x);
        EXPECT_NEAR(relErr(emPdf, es.emissionPdfW), 0.0, 1e-3);
        // The cone pdf of pr, converted to area at the emitted point: cos / (2 pi (1 - cos theta_max) dist^2).
        double d2 = lengthSquared(l.position - pr), dist2 = lengthSquared(es.position - pr);
        double cosMax = std::sqrt(1.0 - double(l.radius) * l.radius / d2);
        double cone = es.cosAtLight / (2.0 * kPiD * (1.0 - cosMax) * dist2);
        EXPECT_NEAR(relErr(pdfA, cone), 0.0, 2e-3);
        EXPECT_NEAR(relErr(areaLightDirectPdfA(l, es.position, pr), cone), 0.0, 2e-3);
        // Direct samples from pr: their BSDF-hit pdfs, converted to solid angle, equal the cone pdf exactly.
        for (int j = 0; j < 4; ++j) {
            IlluminationSample ls;
            ASSERT_TRUE(illuminateLight(s, l, pr, rng.next(), rng.next(), ls));
            Vec3 q = pr + ls.dirToLight * ls.distance;
            float hitPdfA = 0.f, hitEm = 0.f;
            areaLightRadiance(s, l, q, ls.dirToLight, &hitPdfA, &hitEm, &pr);
            EXPECT_NEAR(relErr(hitPdfA * ls.distance * ls.distance / ls.cosAtLight, ls.directPdfW), 0.0, 2e-3);
            EXPECT_NEAR(relErr(hitEm, ls.emissionPdfW), 0.0, 1e-3);
        }
    }
}

// ---------------------------------------------------------------------------------------------------------
// Point and spot lights

TEST(LightsPoint, IlluminationIsInverseSquareAndEmissionUniform) {
    TestScene ts;
    Light l;
    l.type = LightType::Point;
    l.position = Vec3(0.3f, 2.f, -1.f);
    l.radiance = Vec3(5.f, 4.f, 3.f);
    ts.lights.push_back(l);
    SceneView s = ts.view();
    Vec3 p(0.1f, -0.2f, 0.05f), n = normalize(Vec3(0.1f, 1.f, 0.3f));
    IlluminationSample ls;
    ASSERT_TRUE(illuminateLight(s, l, p, 0.3f, 0.7f, ls));
    double r2 = lengthSquared(l.position - p);
    EXPECT_EQ(ls.directPdfW, 1.f);
    EXPECT_NEAR(ls.distance, std::sqrt(r2), 1e-5);
    EXPECT_NEAR(dot(ls.dirToLight, normalize(l.position - p)), 1.f, 1e-6f);
    // (b) delta light: the single-sample estimate is exact, I cos / r^2.
    EXPECT_NEAR(
        relErr(ls.radiance.y * dot(n, ls.dirToLight) / ls.directPdfW, l.radiance.y * dot(n, ls.dirToLight) / r2), 0.0,
        1e-5);
    EXPECT_EQ(ls.emissionPdfW, kInvFourPi);

    const int nc = 10, np = 20, samples = 200000;
    std::vector<double> obs(nc * np, 0.0), expct(nc * np, double(samples) / (nc * np));
    Frame f(Vec3(0.f, 0.f, 1.f));
    Rng rng(9);
    for (int k = 0; k < samples; ++k) {
        EmissionSample es;
        ASSERT_TRUE(emitLight(s, l, rng.next(), rng.next(), rng.next(), rng.next(), es));
        obs[directionBin(f, es.direction, -1.f, nc, np)] += 1.0;
        if (k < 1000) {  // (c) a receiver on the emitted ray sees the same emission pdf
            float t = 0.5f + rng.next();
            IlluminationSample li;
            ASSERT_TRUE(illuminateLight(s, l, es.position + es.direction * t, 0.f, 0.f, li));
            EXPECT_NEAR(dot(li.dirToLight, -es.direction), 1.f, 1e-5f);
            EXPECT_EQ(li.emissionPdfW, es.emissionPdfW);
            EXPECT_EQ(es.directPdfA, 1.f);
            EXPECT_NEAR(relErr(li.radiance.x * t * t, es.radiance.x), 0.0, 1e-4);
        }
    }
    EXPECT_GT(pooledPValue(obs, expct), kAlpha);
}

TEST(LightsSpot, FalloffIlluminationAndConeEmission) {
    TestScene ts;
    Light l;
    l.type = LightType::Spot;
    l.position = Vec3(0.3f, 2.f, -1.f);
    l.direction = normalize(Vec3(0.1f, -1.f, 0.2f));
    l.cosCutoff = cosf(40.f * kPi / 180.f);
    l.cosFalloffStart = cosf(30.f * kPi / 180.f);
    l.radiance = Vec3(5.f, 4.f, 3.f);
    ts.lights.push_back(l);
    SceneView s = ts.view();
    // Mitsuba's profile: linear in the angle between 30 and 40 degrees.
    EXPECT_EQ(spotFalloff(l, 1.f), 1.f);
    EXPECT_EQ(spotFalloff(l, cosf(29.f * kPi / 180.f)), 1.f);
    EXPECT_NEAR(spotFalloff(l, cosf(35.f * kPi / 180.f)), 0.5f, 1e-4f);
    EXPECT_NEAR(spotFalloff(l, cosf(37.5f * kPi / 180.f)), 0.25f, 1e-4f);
    EXPECT_EQ(spotFalloff(l, cosf(41.f * kPi / 180.f)), 0.f);

    Frame f(l.direction);
    Vec3 n = normalize(Vec3(0.f, 1.f, 0.1f));
    for (float deg : {0.f, 20.f, 33.f, 38.f, 45.f}) {
        Vec3 p = l.position + f.toWorld(Vec3(sinf(deg * kPi / 180.f), 0.f, cosf(deg * kPi / 180.f))) * 2.5f;
        IlluminationSample ls;
        bool ok = illuminateLight(s, l, p, 0.5f, 0.5f, ls);
        EXPECT_EQ(ok, deg < 40.f);
        if (!ok) continue;
        double expected = l.radiance.x * spotFalloff(l, cosf(deg * kPi / 180.f)) * dot(n, ls.dirToLight) / 6.25;
        EXPECT_NEAR(relErr(ls.radiance.x * dot(n, ls.dirToLight) / ls.directPdfW, expected), 0.0, 1e-4);
        EXPECT_NEAR(relErr(ls.emissionPdfW, 1.0 / (2.0 * kPiD * (1.0 - l.cosCutoff))), 0.0, 1e-5);
    }

    const int nc = 10, np = 20, samples = 200000;
    std::vector<double> obs(nc * np, 0.0), expct(nc * np, double(samples) / (nc * np));
    Rng rng(10);
    int emitted = 0;
    for (int k = 0; k < samples; ++k) {
        EmissionSample es;
        float u[4] = {rng.next(), rng.next(), rng.next(), rng.next()};
        bool ok = emitLight(s, l, u[0], u[1], u[2], u[3], es);
        // The direction was still drawn (uniform in the cone); only the zero-radiance rim returns false.
        if (!ok) {
            EXPECT_GT(u[2], 0.99f);
            obs[std::min(int(u[2] * nc), nc - 1) * np + std::min(int(u[3] * np), np - 1)] += 1.0;
            continue;
        }
        ++emitted;
        float cosT = dot(es.direction, l.direction);
        ASSERT_GT(cosT, l.cosCutoff - 1e-6f);
        obs[directionBin(f, es.direction, l.cosCutoff, nc, np)] += 1.0;
        // Absolute tolerance: float cosines carry ~2e-7 rad of angle error, the ramp is 10 degrees wide.
        EXPECT_NEAR(es.radiance.x, l.radiance.x * spotFalloff(l, cosT), 1e-5f * l.radiance.x);
        if (k < 1000) {
            float t = 0.5f + rng.next();
            IlluminationSample li;
            if (illuminateLight(s, l, es.position + es.direction * t, 0.f, 0.f, li)) {
                EXPECT_NEAR(relErr(li.emissionPdfW, es.emissionPdfW), 0.0, 1e-6);
                EXPECT_NEAR(li.radiance.x * t * t, es.radiance.x, 1e-5f * l.radiance.x + 1e-4f * es.radiance.x);
            }
        }
    }
    EXPECT_GT(emitted, samples * 9 / 10);
    EXPECT_GT(pooledPValue(obs, expct), kAlpha);
}

// ---------------------------------------------------------------------------------------------------------
// Directional light

TEST(LightsDirectional, IlluminationAndDiskEmission) {
    TestScene ts;
    Light l;
    l.type = LightType::Directional;
    l.direction = normalize(Vec3(0.3f, -1.f, 0.2f));
    l.radiance = Vec3(2.f, 3.f, 4.f);
    ts.lights.push_back(l);
    SceneView s = ts.view();
    Vec3 n = normalize(Vec3(0.1f, 1.f, -0.2f));
    IlluminationSample ls;
    ASSERT_TRUE(illuminateLight(s, l, Vec3(0.1f, 0.2f, 0.3f), 0.4f, 0.6f, ls));
    EXPECT_EQ(ls.distance, kInfinity);
    EXPECT_NEAR(dot(ls.dirToLight, -l.direction), 1.f, 1e-6f);
    EXPECT_NEAR(ls.radiance.y * dot(n, ls.dirToLight) / ls.directPdfW, l.radiance.y * dot(n, -l.direction), 1e-5f);
    float diskPdf = 1.f / (kPi * ts.radius * ts.radius);
    EXPECT_NEAR(relErr(ls.emissionPdfW, diskPdf), 0.0, 1e-6);

    // Origins uniform on the disk of radius R, tangent to the bounding sphere: bins equal in r^2 and phi.
    const int nc = 10, np = 20, samples = 200000;
    std::vector<double> obs(nc * np, 0.0), expct(nc * np, double(samples) / (nc * np));
    Frame f(l.direction);
    Rng rng(11);
    for (int k = 0; k < samples; ++k) {
        EmissionSample es;
        ASSERT_TRUE(emitLight(s, l, rng.next(), rng.next(), rng.next(), rng.next(), es));
        Vec3 v = f.toLocal(es.position - ts.center) / ts.radius;
        ASSERT_NEAR(v.z, -1.f, 1e-5f);
        double r2 = double(v.x) * v.x + double(v.y) * v.y, phi = std::atan2(double(v.y), double(v.x));
        ASSERT_LE(r2, 1.0 + 1e-5);
        if (phi < 0.0) phi += 2.0 * kPiD;
        obs[std::min(int(r2 * nc), nc - 1) * np + std::min(int(phi / (2 * kPiD) * np), np - 1)] += 1.0;
        EXPECT_NEAR(dot(es.direction, l.direction), 1.f, 1e-6f);
        EXPECT_EQ(es.emissionPdfW, ls.emissionPdfW);
        EXPECT_EQ(es.directPdfA, 1.f);
        EXPECT_EQ(es.radiance.z, l.radiance.z);
    }
    EXPECT_GT(pooledPValue(obs, expct), kAlpha);
}

// ---------------------------------------------------------------------------------------------------------
// Constant environment

TEST(LightsConstant, UniformSphereSamplingAndPiLIrradiance) {
    TestScene ts;
    Light l;
    l.type = LightType::Constant;
    l.radiance = Vec3(0.7f, 0.8f, 0.9f);
    ts.lights.push_back(l);
    SceneView s = ts.view();
    Integral in = integrateCap(Vec3(0.f, 0.f, 1.f), -1.0, 200, 400, [&](Vec3 d) {
        float pdf = 0.f;
        backgroundRadiance(s, l, d, &pdf, nullptr);
        return double(pdf);
    });
    EXPECT_NEAR(in.value, 1.0, 1e-5);

    const int nc = 10, np = 20, samples = 200000;
    std::vector<double> obs(nc * np, 0.0), expct(nc * np, double(samples) / (nc * np));
    Frame f(normalize(Vec3(0.2f, 0.9f, 0.1f)));
    Stats st;
    Rng rng(12);
    for (int k = 0; k < samples; ++k) {
        IlluminationSample ls;
        ASSERT_TRUE(illuminateLight(s, l, Vec3(0.f), rng.next(), rng.next(), ls));
        obs[directionBin(f, ls.dirToLight, -1.f, nc, np)] += 1.0;
        st.add(ls.radiance.y * std::max(0.f, dot(f.z, ls.dirToLight)) / ls.directPdfW);
    }
    EXPECT_GT(pooledPValue(obs, expct), kAlpha);
    EXPECT_NEAR(st.mean(), kPiD * l.radiance.y, kSigmas * st.stdErr());
}

TEST(LightsConstant, EmitIlluminateAndBackgroundPdfsAgree) {
    TestScene ts;
    Light l;
    l.type = LightType::Constant;
    l.radiance = Vec3(0.7f, 0.8f, 0.9f);
    ts.lights.push_back(l);
    SceneView s = ts.view();
    Rng rng(13);
    for (int k = 0; k < 1000; ++k) {
        EmissionSample es;
        ASSERT_TRUE(emitLight(s, l, rng.next(), rng.next(), rng.next(), rng.next(), es));
        Vec3 rel = es.position - ts.center;
        EXPECT_NEAR(dot(rel, -es.direction), ts.radius, 1e-4f);
        EXPECT_LE(lengthSquared(rel + es.direction * ts.radius), ts.radius * ts.radius * (1.f + 1e-5f));
        float dirPdf = 0.f, emPdf = 0.f;
        Vec3 le = backgroundRadiance(s, l, -es.direction, &dirPdf, &emPdf);
        EXPECT_EQ(le.x, es.radiance.x);
        EXPECT_NEAR(relErr(dirPdf, es.directPdfA), 0.0, 1e-6);
        EXPECT_NEAR(relErr(emPdf, es.emissionPdfW), 0.0, 1e-6);
        EXPECT_NEAR(relErr(es.emissionPdfW, kInvFourPi / (kPi * ts.radius * ts.radius)), 0.0, 1e-6);
        IlluminationSample ls;
        ASSERT_TRUE(illuminateLight(s, l, Vec3(0.f), rng.next(), rng.next(), ls));
        backgroundRadiance(s, l, ls.dirToLight, &dirPdf, &emPdf);
        EXPECT_EQ(dirPdf, ls.directPdfW);
        EXPECT_EQ(emPdf, ls.emissionPdfW);
    }
}

// ---------------------------------------------------------------------------------------------------------
// Environment map

TEST(LightsEnvMap, TablesLayout) {
    Texture t = makeEnvTexture(16, 8);
    std::vector<float> pool(7, 0.f);  // tables are appended after existing data
    uint32_t off = appendEnvMapDistribution(t, pool);
    EXPECT_EQ(off, 7u);
    const uint32_t w = 16, h = 8;
    ASSERT_EQ(pool.size(), 7u + 3 + 2 * h + h * (2 * w + 1));
    EXPECT_EQ(pool[off], 16.f);
    EXPECT_EQ(pool[off + 1], 8.f);
    std::vector<double> expected = texelProbabilities(t);
    const float* m = &pool[off + 2];
    EXPECT_EQ(m[h], 0.f);  // M[0]
    EXPECT_EQ(m[2 * h], 1.f);
    double sumRows = 0.0;
    for (uint32_t y = 0; y < h; ++y) {
        const float* row = &pool[off + 3 + 2 * h + y * (2 * w + 1)];
        EXPECT_EQ(row[w], 0.f);
        EXPECT_EQ(row[2 * w], 1.f);
        double rowSum = 0.0, rowExpected = 0.0;
        for (uint32_t x = 0; x < w; ++x) rowSum += row[x], rowExpected += expected[y * w + x];
        sumRows += m[y];
        EXPECT_NEAR(m[y], rowExpected, 1e-6);
        if (rowExpected > 0.0) {
            EXPECT_NEAR(rowSum, 1.0, 1e-5);
            for (uint32_t x = 0; x < w; ++x) EXPECT_NEAR(m[y] * row[x], expected[y * w + x], 1e-6);
        }
    }
    EXPECT_NEAR(sumRows, 1.0, 1e-5);

    // A texel with radiance far below the others keeps a positive probability (epsilon floor).
    Texture tiny = t;
    tiny.rgb[(2 * w + 3) * 3 + 0] = 1e-30f;
    tiny.rgb[(2 * w + 3) * 3 + 1] = tiny.rgb[(2 * w + 3) * 3 + 2] = 0.f;
    std::vector<float> pool2;
    appendEnvMapDistribution(tiny, pool2);
    EXPECT_GT(pool2[2 + 2] * pool2[3 + 2 * h + 2 * (2 * w + 1) + 3], 0.f);
    // A black map gets valid uniform tables; an empty one is rejected.
    Texture black = t;
    std::fill(black.rgb.begin(), black.rgb.end(), 0.f);
    std::vector<float> pool3;
    appendEnvMapDistribution(black, pool3);
    // sum_y sin(pi (y + 1/2) / H) = 1 / sin(pi / (2H)), so texel (0, 0) has probability sin^2(pi / (2H)) / W.
    EXPECT_NEAR(pool3[2] * pool3[3 + 2 * h], sqr(std::sin(kPiD / (2.0 * h))) / w, 1e-7);
    Texture empty;
    EXPECT_THROW(appendEnvMapDistribution(empty, pool3), SceneError);
}

TEST(LightsEnvMap, ConventionMatchesMitsuba) {
    // Map-local directions (Mitsuba 3): u grows from -z (u = 0) to +x (1/4), +z (1/2), -x (3/4); row 0 at +y.
    // Each probe is the axis turned by 0.3 rad toward the next one, inside texel column 2k of 8; rows of 4.
    const uint32_t w = 8, h = 4;
    Texture t;
    t.width = w;
    t.height = h;
    t.rgb.assign(w * h * 3, 0.f);
    for (uint32_t i = 0; i < w * h; ++i) t.rgb[i * 3] = float(i + 1);  // red = 1 + texel index
    TestScene ts;
    Light l = makeEnvLight(ts, t);
    l.radiance = Vec3(1.f);
    ts.lights.push_back(l);
    SceneView s = ts.view();
    const float c = cosf(0.3f), sn = sinf(0.3f);
    const Vec3 horizontal[4] = {{sn, 0.f, -c}, {c, 0.f, sn}, {-sn, 0.f, c}, {-c, 0.f, -sn}};
    const float cosTheta[4] = {0.9f, 0.3f, -0.3f, -0.9f};
    for (int k = 0; k < 4; ++k)
        for (int r = 0; r < 4; ++r) {
            float sinTheta = sqrtf(1.f - cosTheta[r] * cosTheta[r]);
            Vec3 local(horizontal[k].x * sinTheta, cosTheta[r], horizontal[k].z * sinTheta);
            Vec3 le = backgroundRadiance(s, l, l.frame.toWorld(local), nullptr, nullptr);
            EXPECT_EQ(le.x, float(r * w + 2 * k + 1)) << "axis " << k << " row " << r;
        }
}

TEST(LightsEnvMap, PdfIntegratesToOneAndIsLuminanceProportional) {
    Texture t = makeEnvTexture(16, 8);
    TestScene ts;
    Light l = makeEnvLight(ts, t);
    ts.lights.push_back(l);
    SceneView s = ts.view();
    std::vector<double> prob = texelProbabilities(t);
    // pdf sin(theta) is constant on a texel, so the midpoint rule on 4x4 sub-cells per texel is exact;
    // pdfW itself must be prob / (texel solid angle in (u, v)) / sin(theta) = prob W H / (2 pi^2 sin theta).
    double integral = 0.0;
    const int sub = 4;
    for (uint32_t y = 0; y < t.height; ++y)
        for (uint32_t x = 0; x < t.width; ++x)
            for (int a = 0; a < sub; ++a)
                for (int b = 0; b < sub; ++b) {
                    double u = (x + (a + 0.5) / sub) / t.width, v = (y + (b + 0.5) / sub) / t.height;
                    Vec3 world = l.frame.toWorld(texelToLocal(u, v));
                    float pdf = 0.f, emPdf = 0.f;
                    Vec3 le = backgroundRadiance(s, l, world, &pdf, &emPdf);
                    double sinT = std::sin(kPiD * v);
                    double expected = prob[y * t.width + x] * t.width * t.height / (2.0 * kPiD * kPiD * sinT);
                    EXPECT_NEAR(pdf, expected, 1e-4 * expected + 1e-9);
                    EXPECT_NEAR(relErr(emPdf, pdf / (kPi * ts.radius * ts.radius)), 0.0, 1e-5);
                    const float* c = &t.rgb[(y * t.width + x) * 3];
                    EXPECT_EQ(le.z, c[2] * l.radiance.z);  // nearest texel
                    integral += pdf * sinT * (kPiD / (t.height * sub)) * (2.0 * kPiD / (t.width * sub));
                }
    EXPECT_NEAR(integral, 1.0, 1e-5);
}

TEST(LightsEnvMap, SamplesFollowTexelProbabilitiesChiSquare) {
    Texture t = makeEnvTexture(16, 8);
    TestScene ts;
    Light l = makeEnvLight(ts, t);
    ts.lights.push_back(l);
    SceneView s = ts.view();
    std::vector<double> prob = texelProbabilities(t);
    const int samples = 400000;
    std::vector<double> obs(prob.size(), 0.0), expct(prob.size());
    for (size_t i = 0; i < prob.size(); ++i) expct[i] = prob[i] * samples;
    // Second set of bins: within each texel, a 2x2 split (uniform inside the texel in (u, v)).
    std::vector<double> obsSub(prob.size() * 4, 0.0), expSub(prob.size() * 4);
    for (size_t i = 0; i < expSub.size(); ++i) expSub[i] = expct[i / 4] / 4.0;
    Rng rng(14);
    for (int k = 0; k < samples; ++k) {
        IlluminationSample ls;
        ASSERT_TRUE(illuminateLight(s, l, Vec3(0.f), rng.next(), rng.next(), ls));
        Vec3 v = l.frame.toLocal(ls.dirToLight);
        uint32_t x, y;
        localToTexel(v, t.width, t.height, x, y);
        obs[y * t.width + x] += 1.0;
        double u = std::atan2(double(v.x), -double(v.z)) / (2.0 * kPiD);
        if (u < 0.0) u += 1.0;
        double vc = std::acos(std::clamp(double(v.y), -1.0, 1.0)) / kPiD;
        int sx = std::min(int((u * t.width - x) * 2.0), 1), sy = std::min(int((vc * t.height - y) * 2.0), 1);
        obsSub[(y * t.width + x) * 4 + std::max(sy, 0) * 2 + std::max(sx, 0)] += 1.0;
        // A BSDF ray along the sampled direction finds the same radiance and pdfs (away from texel edges).
        if (nearTexelEdge(v, t.width, t.height)) continue;
        float pdf = 0.f, emPdf = 0.f;
        Vec3 le = backgroundRadiance(s, l, ls.dirToLight, &pdf, &emPdf);
        // Rounding of the direction (~1e-7) changes sin(theta) relatively by ~1e-7 / sin(theta).
        double tol = 1e-5 + 1e-6 / std::sqrt(double(v.x) * v.x + double(v.z) * v.z);
        ASSERT_NEAR(relErr(pdf, ls.directPdfW), 0.0, tol);
        ASSERT_NEAR(relErr(emPdf, ls.emissionPdfW), 0.0, tol);
        ASSERT_EQ(le.x, ls.radiance.x);
    }
    EXPECT_GT(pooledPValue(obs, expct), kAlpha);
    EXPECT_GT(pooledPValue(obsSub, expSub), kAlpha);
}

TEST(LightsEnvMap, IrradianceMatchesTexelSum) {
    Texture t = makeEnvTexture(16, 8);
    TestScene ts;
    Light l = makeEnvLight(ts, t);
    ts.lights.push_back(l);
    SceneView s = ts.view();
    // Plane facing the map's +y axis: rows y < H/2 are the upper hemisphere, and per texel
    // int cos(theta) sin(theta) dtheta dphi = (2 pi / W) (sin^2 theta1 - sin^2 theta0) / 2.
    Vec3 n = l.frame.toWorld(Vec3(0.f, 1.f, 0.f));
    double exact[3] = {0.0, 0.0, 0.0};
    for (uint32_t y = 0; y < t.height / 2; ++y) {
        double s0 = std::sin(kPiD * y / t.height), s1 = std::sin(kPiD * (y + 1) / t.height);
        double weight = (2.0 * kPiD / t.width) * 0.5 * (s1 * s1 - s0 * s0);
        for (uint32_t x = 0; x < t.width; ++x)
            for (int c = 0; c < 3; ++c) exact[c] += weight * t.rgb[(y * t.width + x) * 3 + c] * l.radiance[c];
    }
    Stats st[3];
    Rng rng(15);
    for (int k = 0; k < 400000; ++k) {
        IlluminationSample ls;
        ASSERT_TRUE(illuminateLight(s, l, Vec3(0.f), rng.next(), rng.next(), ls));
        double c = std::max(0.f, dot(n, ls.dirToLight));
        for (int ch = 0; ch < 3; ++ch) st[ch].add(ls.radiance[ch] * c / ls.directPdfW);
    }
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(st[ch].mean(), exact[ch], kSigmas * st[ch].stdErr() + 1e-6 * exact[ch]);
}

TEST(LightsEnvMap, EmitIlluminateAndBackgroundPdfsAgree) {
    Texture t = makeEnvTexture(16, 8);
    TestScene ts;
    Light l = makeEnvLight(ts, t);
    ts.lights.push_back(l);
    SceneView s = ts.view();
    Rng rng(16);
    for (int k = 0; k < 2000; ++k) {
        EmissionSample es;
        ASSERT_TRUE(emitLight(s, l, rng.next(), rng.next(), rng.next(), rng.next(), es));
        Vec3 rel = es.position - ts.center;
        EXPECT_NEAR(dot(rel, -es.direction), ts.radius, 1e-4f);
        EXPECT_LE(lengthSquared(rel + es.direction * ts.radius), ts.radius * ts.radius * (1.f + 1e-5f));
        EXPECT_NEAR(relErr(es.emissionPdfW, es.directPdfA / (kPi * ts.radius * ts.radius)), 0.0, 1e-6);
        if (nearTexelEdge(l.frame.toLocal(-es.direction), t.width, t.height)) continue;
        float dirPdf = 0.f, emPdf = 0.f;
        Vec3 le = backgroundRadiance(s, l, -es.direction, &dirPdf, &emPdf);
        EXPECT_EQ(le.y, es.radiance.y);
        Vec3 v = l.frame.toLocal(-es.direction);
        double tol = 1e-5 + 1e-6 / std::sqrt(double(v.x) * v.x + double(v.z) * v.z);
        EXPECT_NEAR(relErr(dirPdf, es.directPdfA), 0.0, tol);
        EXPECT_NEAR(relErr(emPdf, es.emissionPdfW), 0.0, tol);
    }
}

TEST(LightsEnvMap, OneBrightTexelIsSampledWithItsProbability) {
    const uint32_t w = 32, h = 16, bx = 5, by = 3;
    Texture t;
    t.width = w;
    t.height = h;
    t.rgb.assign(w * h * 3, 0.01f);
    for (int c = 0; c < 3; ++c) t.rgb[(by * w + bx) * 3 + c] = 50.f;
    std::vector<double> prob = texelProbabilities(t);
    TestScene ts;
    Light l = makeEnvLight(ts, t);
    ts.lights.push_back(l);
    SceneView s = ts.view();
    const int samples = 200000;
    int hits = 0;
    Rng rng(17);
    for (int k = 0; k < samples; ++k) {
        IlluminationSample ls;
        ASSERT_TRUE(illuminateLight(s, l, Vec3(0.f), rng.next(), rng.next(), ls));
        uint32_t x, y;
        Vec3 v = l.frame.toLocal(ls.dirToLight);
        localToTexel(v, w, h, x, y);
        if (x == bx && y == by && !nearTexelEdge(v, w, h)) {
            ++hits;
            double sinT = std::sqrt(std::max(0.0, 1.0 - sqr(dot(ls.dirToLight, l.frame.y))));
            EXPECT_NEAR(relErr(ls.directPdfW, prob[by * w + bx] * w * h / (2.0 * kPiD * kPiD * sinT)), 0.0, 1e-3);
        }
    }
    double pb = prob[by * w + bx];
    EXPECT_GT(pb, 0.5);  // the bright texel dominates, as luminance x sin(theta) says
    EXPECT_NEAR(double(hits) / samples, pb, kSigmas * std::sqrt(pb * (1.0 - pb) / samples));

    // Only the bright texel has radiance: every sample lands in it.
    Texture single = t;
    std::fill(single.rgb.begin(), single.rgb.end(), 0.f);
    for (int c = 0; c < 3; ++c) single.rgb[(by * w + bx) * 3 + c] = 50.f;
    TestScene ts2;
    Light l2 = makeEnvLight(ts2, single);
    ts2.lights.push_back(l2);
    SceneView s2 = ts2.view();
    for (int k = 0; k < 10000; ++k) {
        IlluminationSample ls;
        ASSERT_TRUE(illuminateLight(s2, l2, Vec3(0.f), rng.next(), rng.next(), ls));
        uint32_t x, y;
        Vec3 v = l2.frame.toLocal(ls.dirToLight);
        localToTexel(v, w, h, x, y);
        EXPECT_TRUE((x == bx && y == by) || nearTexelEdge(v, w, h));
        EXPECT_EQ(ls.radiance.x, 50.f * l2.radiance.x);  // the sampled texel's radiance, even on an edge
    }
}

// Lights that are not of the asked kind contribute nothing.
TEST(LightsMisc, WrongKindReturnsZero) {
    TestScene ts;
    Light pt;
    pt.type = LightType::Point;
    ts.lights.push_back(pt);
    SceneView s = ts.view();
    float a = 1.f, b = 1.f;
    EXPECT_TRUE(isBlack(areaLightRadiance(s, pt, Vec3(0.f), Vec3(0.f, 0.f, 1.f), &a, &b)));
    EXPECT_EQ(a, 0.f);
    EXPECT_TRUE(isBlack(backgroundRadiance(s, makeTriangle(), Vec3(0.f, 0.f, 1.f), &a, &b)));
    EXPECT_EQ(a, 0.f);
    EXPECT_EQ(b, 0.f);
}
