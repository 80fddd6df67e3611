// BSDF models (render/shading/bsdf.h): chi-square goodness of fit of every sampler against its pdf (after the
// chi2 tests of Mitsuba and pbrt-v3), sample / evaluate consistency, reciprocity, energy, Fresnel and
// microfacet identities, and the discrete (delta) lobes. Deterministic: every random stream has a fixed seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "../common/chi_square.h"
#include "render/shading/bsdf.h"

namespace rl {
namespace {

// ---------------------------------------------------------------------------------------------------
// Utilities

struct TestRng {
    std::mt19937 g;
    explicit TestRng(uint32_t seed) : g(seed) {}
    float next() { return float(g() >> 8) * (1.f / 16777216.f); }  // [0, 1), 24 bits
};

Vec3 dirFromAngles(float thetaDeg, float phiDeg) {
    float t = thetaDeg * kPi / 180.f, p = phiDeg * kPi / 180.f;
    return {sinf(t) * cosf(p), sinf(t) * sinf(p), cosf(t)};
}

double maxAbsDiff(const Vec3& a, const Vec3& b) { return maxComponent(vabs(a - b)); }
double relClose(double a, double b, double rel, double abs = 1e-7) {
    return std::fabs(a - b) <= rel * std::max(std::fabs(a), std::fabs(b)) + abs;
}

// Materials used throughout.
Material makeDiffuse(Vec3 kd) {
    Material m;
    m.type = BsdfType::Diffuse;
    m.diffuse = kd;
    return m;
}
Material makePhong(Vec3 kd, Vec3 rho, float n) {
    Material m;
    m.type = BsdfType::Phong;
    m.diffuse = kd;
    m.specular = rho;
    m.exponent = n;
    return m;
}
Material makeWard(Vec3 kd, Vec3 rho, float au, float av) {
    Material m;
    m.type = BsdfType::Ward;
    m.diffuse = kd;
    m.specular = rho;
    m.alphaU = au;
    m.alphaV = av;
    return m;
}
Material makeConductor(MicrofacetDistribution d, float au, float av, bool fresnel) {
    Material m;
    m.type = BsdfType::RoughConductor;
    m.distribution = d;
    m.alphaU = au;
    m.alphaV = av;
    m.specular = Vec3(1.f);
    m.conductorFresnel = fresnel ? 1u : 0u;
    m.condEta = Vec3(0.2f, 0.92f, 1.1f);  // gold-like
    m.condK = Vec3(3.9f, 2.45f, 2.1f);
    return m;
}
Material makeRoughDielectric(MicrofacetDistribution d, float au, float av, float eta = 1.5f) {
    Material m;
    m.type = BsdfType::RoughDielectric;
    m.distribution = d;
    m.alphaU = au;
    m.alphaV = av;
    m.eta = eta;
    m.specular = Vec3(1.f);
    m.transmittance = Vec3(1.f);
    return m;
}
Material makePlastic(Vec3 kd, float alpha, MicrofacetDistribution d = MicrofacetDistribution::GGX,
                     float alphaV = -1.f) {
    Material m;
    m.type = BsdfType::Plastic;
    m.diffuse = kd;
    m.specular = Vec3(1.f);
    m.eta = 1.5f;
    m.distribution = d;
    m.alphaU = alpha;
    m.alphaV = alphaV < 0.f ? alpha : alphaV;
    return m;
}

const char* distName(MicrofacetDistribution d) { return d == MicrofacetDistribution::GGX ? "GGX" : "Beckmann"; }

// ---------------------------------------------------------------------------------------------------
// Chi-square machinery

constexpr int kZBins = 40, kPhiBins = 80;  // sphere binned in (cos theta, phi): equal-area cells
constexpr int kChi2Samples = 600000;
constexpr double kSignificance = 0.01;

struct Chi2Case {
    std::string name;
    Material m;
    Vec3 kd;
    Vec3 wo;
    TransportMode mode = TransportMode::Radiance;
};

// Expected counts: N times the pdf integrated over each cell. The z range of a cell is integrated in theta
// (dz = sin(theta) dtheta: in z the pdf has a square-root singularity at the poles, in theta it is smooth) by
// adaptive Gauss-Legendre cubature: a cell's 6x6-point rule is compared with the sum over its four quarters,
// which are refined recursively until they agree to kCellTolerance. Gauss points never lie on a cell edge, so
// the pdf's jump at the horizon (z = 0 is a cell edge) and the thresholds near it are seen from the right side.
constexpr double kCellTolerance = 2e-8;  // in probability: 0.008 expected samples
constexpr int kMaxRefinement = 6;

struct PdfIntegrator {
    const Chi2Case& c;
    const Material& mat;
    double rule(double th0, double th1, double ph0, double ph1) const {
        static const double x[6] = {-0.9324695142031521, -0.6612093864662645, -0.2386191860831969,
                                    0.2386191860831969,  0.6612093864662645,  0.9324695142031521};
        static const double w[6] = {0.1713244923791704, 0.3607615730481386, 0.4679139345726910,
                                    0.4679139345726910, 0.3607615730481386, 0.1713244923791704};
        double sum = 0.0;
        for (int j = 0; j < 6; ++j) {
            double th = 0.5 * (th0 + th1) + 0.5 * (th1 - th0) * x[j], st = std::sin(th), ct = std::cos(th);
            for (int k = 0; k < 6; ++k) {
                double phi = 0.5 * (ph0 + ph1) + 0.5 * (ph1 - ph0) * x[k];
                Vec3 wi(float(st * std::cos(phi)), float(st * std::sin(phi)), float(ct));
                sum += w[j] * w[k] * st * evaluateBsdf(mat, c.kd, c.wo, wi, c.mode).pdf;
            }
        }
        return sum * 0.25 * (th1 - th0) * (ph1 - ph0);
    }
    double adaptive(double th0, double th1, double ph0, double ph1, double whole, int depth) const {
        double tm = 0.5 * (th0 + th1), pm = 0.5 * (ph0 + ph1);
        double q[4] = {rule(th0, tm, ph0, pm), rule(tm, th1, ph0, pm), rule(th0, tm, pm, ph1), rule(tm, th1, pm, ph1)};
        double parts = q[0] + q[1] + q[2] + q[3];
        if (depth >= kMaxRefinement || std::fabs(parts - whole) < kCellTolerance) return parts;
        return adaptive(th0, tm, ph0, pm, q[0], depth + 1) + adaptive(tm, th1, ph0, pm, q[1], depth + 1) +
               adaptive(th0, tm, pm, ph1, q[2], depth + 1) + adaptive(tm, th1, pm, ph1, q[3], depth + 1);
    }
};

std::vector<double> expectedCounts(const Chi2Case& c, const Material& pdfMat, double n) {
    std::vector<double> expd(kZBins * kPhiBins + 1, 0.0);
    const double dphi = 2.0 * M_PI / kPhiBins;
    PdfIntegrator integ{c, pdfMat};
    double total = 0.0;
    for (int iz = 0; iz < kZBins; ++iz) {
        double th0 = std::acos(std::min(1.0, -1.0 + 2.0 * (iz + 1) / kZBins));
        double th1 = std::acos(std::max(-1.0, -1.0 + 2.0 * iz / kZBins));
        for (int ip = 0; ip < kPhiBins; ++ip) {
            double ph0 = dphi * ip, ph1 = dphi * (ip + 1);
            double integral = integ.adaptive(th0, th1, ph0, ph1, integ.rule(th0, th1, ph0, ph1), 0);
            expd[iz * kPhiBins + ip] = n * integral;
            total += integral;
        }
    }
    // The last cell collects what is not binned: failed samples and delta components.
    expd.back() = std::max(0.0, n * (1.0 - total));
    return expd;
}

// Samples c.m and compares the histogram of non-delta directions with the pdf of pdfMat (c.m itself,
// except in the negative controls).
Chi2Result runChi2(const Chi2Case& c, uint32_t seed, const Material& pdfMat, std::string* problems) {
    TestRng rng(seed);
    std::vector<double> obs(kZBins * kPhiBins + 1, 0.0);
    for (int i = 0; i < kChi2Samples; ++i) {
        float u0 = rng.next(), u1 = rng.next(), u2 = rng.next();
        BsdfSample s;
        if (!sampleBsdf(c.m, c.kd, c.wo, u0, u1, u2, c.mode, s) || s.delta) {
            obs.back() += 1.0;
            continue;
        }
        if (problems && problems->empty() &&
            (!(s.pdf > 0.f) || !isFiniteVec(s.f) || std::fabs(length(s.wi) - 1.f) > 1e-4f)) {
            *problems = "bad sample: pdf " + std::to_string(s.pdf) + " |wi| " + std::to_string(length(s.wi));
        }
        int iz = std::clamp(int((s.wi.z + 1.f) * 0.5f * kZBins), 0, kZBins - 1);
        double phi = std::atan2(double(s.wi.y), double(s.wi.x));
        if (phi < 0.0) phi += 2.0 * M_PI;
        int ip = std::clamp(int(phi / (2.0 * M_PI) * kPhiBins), 0, kPhiBins - 1);
        obs[iz * kPhiBins + ip] += 1.0;
    }
    return pearsonPooled(obs, expectedCounts(c, pdfMat, kChi2Samples), true);
}

std::vector<Chi2Case> chi2Cases() {
    std::vector<Chi2Case> cs;
    const Vec3 woNear = dirFromAngles(10.f, 30.f), woMid = dirFromAngles(50.f, 200.f),
               woGrazing = dirFromAngles(85.f, 110.f);
    const Vec3 opaqueWos[3] = {woNear, woMid, woGrazing};
    const char* woNames[3] = {"near", "mid", "grazing"};
    auto add = [&](const std::string& name, const Material& m, Vec3 kd, Vec3 wo,
                   TransportMode mode = TransportMode::Radiance) {
        cs.push_back({name, m, kd, wo, mode});
    };

    for (int w = 0; w < 3; ++w)
        add(std::string("Diffuse/") + woNames[w], makeDiffuse(Vec3(0.5f)), Vec3(0.5f), opaqueWos[w]);
    add("Diffuse/twoSidedBelow", makeDiffuse(Vec3(0.5f)), Vec3(0.5f), -woMid);

    struct PhongCfg {
        const char* name;
        Vec3 kd, rho;
        float n;
    } phongs[3] = {{"cornellFloor", Vec3(0.1f), Vec3(0.7f), 90.f},
                   {"broad", Vec3(0.5f, 0.4f, 0.3f), Vec3(0.3f), 5.f},
                   {"pureLobe", Vec3(0.f), Vec3(0.8f), 20.f}};
    for (auto& p : phongs)
        for (int w = 0; w < 3; ++w)
            add(std::string("Phong/") + p.name + "/" + woNames[w], makePhong(p.kd, p.rho, p.n), p.kd, opaqueWos[w]);

    struct WardCfg {
        const char* name;
        Vec3 kd, rho;
        float au, av;
    } wards[3] = {{"iso", Vec3(0.3f), Vec3(0.5f), 0.2f, 0.2f},
                  {"aniso", Vec3(0.2f), Vec3(0.6f), 0.1f, 0.4f},
                  {"pureLobe", Vec3(0.f), Vec3(0.7f), 0.3f, 0.15f}};
    for (auto& p : wards)
        for (int w = 0; w < 3; ++w)
            add(std::string("Ward/") + p.name + "/" + woNames[w], makeWard(p.kd, p.rho, p.au, p.av), p.kd,
                opaqueWos[w]);

    for (MicrofacetDistribution d : {MicrofacetDistribution::Beckmann, MicrofacetDistribution::GGX}) {
        for (int aniso = 0; aniso < 2; ++aniso) {
            float au = aniso ? 0.1f : 0.3f, av = aniso ? 0.5f : 0.3f;
            std::string base = std::string("RoughConductor/") + distName(d) + (aniso ? "/aniso/" : "/iso/");
            for (int w = 0; w < 3; ++w) add(base + woNames[w], makeConductor(d, au, av, true), Vec3(0.f), opaqueWos[w]);
        }
    }

    // Dielectrics: from outside (near / grazing) and from inside (below and beyond the critical angle 41.8 deg).
    const Vec3 dielWos[4] = {woNear, woGrazing, -dirFromAngles(30.f, 70.f), -dirFromAngles(60.f, 250.f)};
    const char* dielNames[4] = {"outsideNear", "outsideGrazing", "inside30", "inside60"};
    for (MicrofacetDistribution d : {MicrofacetDistribution::Beckmann, MicrofacetDistribution::GGX}) {
        for (int aniso = 0; aniso < 2; ++aniso) {
            float au = aniso ? 0.15f : 0.3f, av = aniso ? 0.45f : 0.3f;
            std::string base = std::string("RoughDielectric/") + distName(d) + (aniso ? "/aniso/" : "/iso/");
            for (int w = 0; w < 4; ++w)
                add(base + dielNames[w], makeRoughDielectric(d, au, av), Vec3(0.f), dielWos[w],
                    w % 2 ? TransportMode::Importance : TransportMode::Radiance);
        }
    }

    // Plastic: the smooth coat's delta samples go to the unbinned cell with their probability.
    for (int w = 0; w < 3; ++w)
        add(std::string("Plastic/smooth/") + woNames[w], makePlastic(Vec3(0.5f), 0.f), Vec3(0.5f), opaqueWos[w]);
    for (MicrofacetDistribution d : {MicrofacetDistribution::Beckmann, MicrofacetDistribution::GGX}) {
        for (int aniso = 0; aniso < 2; ++aniso) {
            float au = aniso ? 0.1f : 0.2f, av = aniso ? 0.3f : 0.2f;
            std::string base = std::string("Plastic/") + distName(d) + (aniso ? "/aniso/" : "/iso/");
            add(base + "near", makePlastic(Vec3(0.4f), au, d, av), Vec3(0.4f), woNear);
            add(base + "grazing", makePlastic(Vec3(0.4f), au, d, av), Vec3(0.4f), woGrazing);
        }
    }
    return cs;
}

const std::vector<Chi2Case>& allChi2Cases() {
    static const std::vector<Chi2Case> cases = chi2Cases();
    return cases;
}

// Sidak-corrected per-test significance, so that the whole family rejects a correct sampler with
// probability 0.01.
double perTestSignificance() { return 1.0 - std::pow(1.0 - kSignificance, 1.0 / double(allChi2Cases().size())); }

class BsdfChi2 : public ::testing::TestWithParam<size_t> {};

TEST_P(BsdfChi2, SamplerMatchesPdf) {
    const Chi2Case& c = allChi2Cases()[GetParam()];
    std::string problems;
    Chi2Result r = runChi2(c, 0x9e3779b9u ^ uint32_t(GetParam() * 7919u), c.m, &problems);
    EXPECT_TRUE(problems.empty()) << c.name << ": " << problems;
    EXPECT_FALSE(r.zeroCellHit) << c.name << ": a sample fell in a cell of zero integrated pdf";
    EXPECT_GT(r.dof, 10) << c.name;
    EXPECT_GE(r.pValue, perTestSignificance())
        << c.name << ": chi2 = " << r.chi2 << ", dof = " << r.dof << ", p = " << r.pValue;
}

INSTANTIATE_TEST_SUITE_P(BsdfAllModels, BsdfChi2, ::testing::Range<size_t>(0, allChi2Cases().size()),
                         [](const ::testing::TestParamInfo<size_t>& info) {
                             std::string n = allChi2Cases()[info.param].name;
                             for (char& ch : n)
                                 if (!isalnum(static_cast<unsigned char>(ch))) ch = '_';
                             return n;
                         });

// The test has power: slightly wrong pdfs (roughness +10 %, Phong exponent +10 %, GGX vs Beckmann) are
// rejected far below the corrected significance.
TEST(BsdfChi2Power, RejectsWrongPdfs) {
    struct Wrong {
        Chi2Case c;
        Material pdf;
    };
    std::vector<Wrong> ws;
    {
        Material m = makeConductor(MicrofacetDistribution::GGX, 0.3f, 0.3f, true), p = m;
        p.alphaU = p.alphaV = 0.33f;
        ws.push_back({{"ggx alpha", m, Vec3(0.f), dirFromAngles(40.f, 10.f)}, p});
    }
    {
        Material m = makePhong(Vec3(0.1f), Vec3(0.7f), 20.f), p = m;
        p.exponent = 22.f;
        ws.push_back({{"phong n", m, Vec3(0.1f), dirFromAngles(30.f, 10.f)}, p});
    }
    {
        Material m = makeRoughDielectric(MicrofacetDistribution::GGX, 0.3f, 0.3f), p = m;
        p.distribution = MicrofacetDistribution::Beckmann;
        ws.push_back({{"ggx vs beckmann", m, Vec3(0.f), dirFromAngles(30.f, 10.f)}, p});
    }
    for (size_t i = 0; i < ws.size(); ++i) {
        Chi2Result r = runChi2(ws[i].c, 1234u + uint32_t(i), ws[i].pdf, nullptr);
        EXPECT_LT(r.pValue, perTestSignificance() * 1e-3) << ws[i].c.name << ": p = " << r.pValue;
    }
}

TEST(BsdfChi2Power, IncompleteGammaMatchesTables) {
    EXPECT_NEAR(chi2PValue(5.991464547, 2), 0.05, 1e-8);  // dof 2: p = exp(-x / 2)
    EXPECT_NEAR(chi2PValue(23.20925116, 10), 0.01, 1e-7);
    EXPECT_NEAR(chi2PValue(3.940299136, 10), 0.95, 1e-7);
    EXPECT_NEAR(chi2PValue(1200.0, 1000), 1.22559423306e-5, 1e-14);  // mpmath
    EXPECT_NEAR(chi2PValue(30.0, 20), 0.0698536606994098, 1e-12);
}

// ---------------------------------------------------------------------------------------------------
// Sample / evaluate consistency and reciprocity

struct NamedMaterial {
    std::string name;
    Material m;
    Vec3 kd;
};

std::vector<NamedMaterial> nonDeltaMaterials() {
    std::vector<NamedMaterial> v;
    v.push_back({"diffuse", makeDiffuse(Vec3(0.6f, 0.5f, 0.4f)), Vec3(0.6f, 0.5f, 0.4f)});
    v.push_back({"phong", makePhong(Vec3(0.1f), Vec3(0.7f), 90.f), Vec3(0.1f)});
    v.push_back({"phongBroad", makePhong(Vec3(0.4f), Vec3(0.2f, 0.3f, 0.4f), 3.f), Vec3(0.4f)});
    v.push_back({"ward", makeWard(Vec3(0.2f), Vec3(0.6f), 0.1f, 0.4f), Vec3(0.2f)});
    for (MicrofacetDistribution d : {MicrofacetDistribution::Beckmann, MicrofacetDistribution::GGX}) {
        v.push_back({std::string("conductor") + distName(d), makeConductor(d, 0.15f, 0.45f, true), Vec3(0.f)});
        Material plain = makeConductor(d, 0.3f, 0.3f, false);
        plain.specular = Vec3(0.9f, 0.8f, 0.7f);
        v.push_back({std::string("conductorPlain") + distName(d), plain, Vec3(0.f)});
        v.push_back({std::string("roughDielectric") + distName(d), makeRoughDielectric(d, 0.2f, 0.35f), Vec3(0.f)});
        v.push_back({std::string("roughPlastic") + distName(d), makePlastic(Vec3(0.5f), 0.2f, d, 0.3f), Vec3(0.5f)});
    }
    v.push_back({"smoothPlastic", makePlastic(Vec3(0.5f), 0.f), Vec3(0.5f)});
    Material oneSided = makeWard(Vec3(0.3f), Vec3(0.3f), 0.2f, 0.2f);
    oneSided.twoSided = 0;
    v.push_back({"wardOneSided", oneSided, Vec3(0.3f)});
    return v;
}

TEST(BsdfConsistency, SampleAgreesWithEvaluate) {
    TestRng rng(42);
    for (const NamedMaterial& nm : nonDeltaMaterials()) {
        bool dielectric = nm.m.type == BsdfType::RoughDielectric;
        int checked = 0;
        for (int t = 0; t < 4000; ++t) {
            Vec3 wo = sampleUniformSphere(rng.next(), rng.next());
            TransportMode mode = t % 2 ? TransportMode::Importance : TransportMode::Radiance;
            BsdfSample s;
            if (!sampleBsdf(nm.m, nm.kd, wo, rng.next(), rng.next(), rng.next(), mode, s)) continue;
            EXPECT_TRUE(dielectric || s.wi.z * wo.z > 0.f) << nm.name << ": reflection crossed the surface";
            if (s.delta) continue;
            BsdfEval e = evaluateBsdf(nm.m, nm.kd, wo, s.wi, mode);
            BsdfEval r = evaluateBsdf(nm.m, nm.kd, s.wi, wo, mode);
            double fs = std::max(1e-6, double(maxComponent(s.f)));
            ASSERT_LE(maxAbsDiff(s.f, e.f), 1e-4 * fs) << nm.name;
            ASSERT_TRUE(relClose(s.pdf, e.pdf, 1e-4)) << nm.name << " " << s.pdf << " vs " << e.pdf;
            ASSERT_TRUE(relClose(s.pdfRev, e.pdfRev, 1e-4)) << nm.name;
            ASSERT_TRUE(relClose(s.pdfRev, r.pdf, 2e-3, 1e-6)) << nm.name << " " << s.pdfRev << " vs " << r.pdf;
            ++checked;
        }
        EXPECT_GT(checked, 800) << nm.name;
    }
}

TEST(BsdfConsistency, PdfRevIsReversePdfAndPdfIsZeroWhereFIs) {
    TestRng rng(7);
    for (const NamedMaterial& nm : nonDeltaMaterials()) {
        for (int t = 0; t < 20000; ++t) {
            Vec3 wo = sampleUniformSphere(rng.next(), rng.next()), wi = sampleUniformSphere(rng.next(), rng.next());
            BsdfEval e = evaluateBsdf(nm.m, nm.kd, wo, wi, TransportMode::Radiance);
            BsdfEval r = evaluateBsdf(nm.m, nm.kd, wi, wo, TransportMode::Radiance);
            ASSERT_TRUE(relClose(e.pdfRev, r.pdf, 2e-3, 1e-6)) << nm.name << " " << e.pdfRev << " vs " << r.pdf;
            ASSERT_TRUE(e.pdf >= 0.f && e.pdfRev >= 0.f && isFiniteVec(e.f)) << nm.name;
            // Where f > 0 the sampler must be able to produce the direction (an unbiased estimator).
            if (!isBlack(e.f)) {
                ASSERT_GT(e.pdf, 0.f) << nm.name;
            }
        }
    }
}

TEST(BsdfReciprocity, SymmetricModels) {
    TestRng rng(11);
    for (const NamedMaterial& nm : nonDeltaMaterials()) {
        int nonzero = 0;
        for (int t = 0; t < 20000; ++t) {
            Vec3 wo = sampleUniformSphere(rng.next(), rng.next()), wi = sampleUniformSphere(rng.next(), rng.next());
            // Rough dielectric: reflection is reciprocal; transmission obeys the adjoint relation instead.
            for (TransportMode mode : {TransportMode::Radiance, TransportMode::Importance}) {
                Vec3 a = evaluateBsdf(nm.m, nm.kd, wo, wi, mode).f, b = evaluateBsdf(nm.m, nm.kd, wi, wo, mode).f;
                if (nm.m.type == BsdfType::RoughDielectric && wo.z * wi.z < 0.f) continue;
                double scale = std::max(double(maxComponent(a)), double(maxComponent(b)));
                ASSERT_LE(maxAbsDiff(a, b), 2e-4 * scale + 1e-7) << nm.name;
                if (scale > 0.0) ++nonzero;
            }
        }
        EXPECT_GT(nonzero, 2000) << nm.name;
    }
}

// Transmission is not symmetric, but its Importance form is the adjoint: f*(wo, wi) = f(wi, wo).
TEST(BsdfReciprocity, RoughDielectricTransmissionAdjoint) {
    TestRng rng(12);
    for (MicrofacetDistribution d : {MicrofacetDistribution::Beckmann, MicrofacetDistribution::GGX}) {
        Material m = makeRoughDielectric(d, 0.3f, 0.2f, 1.33f);
        int nonzero = 0;
        for (int t = 0; t < 20000; ++t) {
            Vec3 wo = sampleUniformSphere(rng.next(), rng.next()), wi = sampleUniformSphere(rng.next(), rng.next());
            if (wo.z * wi.z >= 0.f) continue;
            Vec3 imp = evaluateBsdf(m, Vec3(0.f), wo, wi, TransportMode::Importance).f;
            Vec3 rad = evaluateBsdf(m, Vec3(0.f), wi, wo, TransportMode::Radiance).f;
            Vec3 radFwd = evaluateBsdf(m, Vec3(0.f), wo, wi, TransportMode::Radiance).f;
            double scale = std::max(double(maxComponent(imp)), double(maxComponent(rad)));
            ASSERT_LE(maxAbsDiff(imp, rad), 2e-4 * scale + 1e-7);
            if (scale > 1e-6) {
                ++nonzero;
                // Radiance mode carries the factor (eta_o / eta_i)^2 relative to Importance mode.
                float etaO = wo.z > 0.f ? 1.f : m.eta, etaI = wo.z > 0.f ? m.eta : 1.f;
                ASSERT_NEAR(radFwd.x / imp.x, sqr(etaO / etaI), 1e-4);
            }
        }
        EXPECT_GT(nonzero, 300);
    }
}

// ---------------------------------------------------------------------------------------------------
// Sidedness, flags and SmallVCM specifics

TEST(BsdfSidedness, OneSidedIsBlackFromBehindTwoSidedMirrors) {
    TestRng rng(5);
    Material one = makeDiffuse(Vec3(0.5f));
    one.twoSided = 0;
    Material two = makeConductor(MicrofacetDistribution::GGX, 0.2f, 0.4f, true);
    Vec3 wo = dirFromAngles(40.f, 20.f), wi = dirFromAngles(30.f, 230.f);
    auto flip = [](Vec3 v) { return Vec3(v.x, v.y, -v.z); };
    EXPECT_TRUE(isBlack(evaluateBsdf(one, one.diffuse, flip(wo), flip(wi), TransportMode::Radiance).f));
    EXPECT_EQ(continuationProbability(one, one.diffuse, flip(wo)), 0.f);
    BsdfSample s;
    EXPECT_FALSE(sampleBsdf(one, one.diffuse, flip(wo), 0.3f, 0.3f, 0.3f, TransportMode::Radiance, s));
    // Reflection needs wi on the side of wo.
    EXPECT_TRUE(isBlack(evaluateBsdf(one, one.diffuse, wo, flip(wi), TransportMode::Radiance).f));
    EXPECT_TRUE(isBlack(evaluateBsdf(two, Vec3(0.f), wo, flip(wi), TransportMode::Radiance).f));
    BsdfEval up = evaluateBsdf(two, Vec3(0.f), wo, wi, TransportMode::Radiance);
    BsdfEval down = evaluateBsdf(two, Vec3(0.f), flip(wo), flip(wi), TransportMode::Radiance);
    EXPECT_LT(maxAbsDiff(up.f, down.f), 1e-6);
    EXPECT_FLOAT_EQ(up.pdf, down.pdf);
    for (int i = 0; i < 100; ++i) {
        if (sampleBsdf(two, Vec3(0.f), flip(wo), rng.next(), rng.next(), rng.next(), TransportMode::Radiance, s)) {
            EXPECT_LT(s.wi.z, 0.f);
        }
    }
}

TEST(BsdfFlags, PurelySpecular) {
    Material m;
    for (BsdfType t : {BsdfType::Mirror, BsdfType::Dielectric}) {
        m.type = t;
        EXPECT_TRUE(isPurelySpecular(m));
    }
    for (BsdfType t : {BsdfType::Diffuse, BsdfType::Phong, BsdfType::Ward, BsdfType::RoughConductor,
                       BsdfType::RoughDielectric, BsdfType::Plastic}) {
        m.type = t;
        m.alphaU = 0.f;  // a smooth plastic coat still has the diffuse base
        EXPECT_FALSE(isPurelySpecular(m));
    }
}

// SmallVCM's material (bsdf.hxx): component probabilities from luminances, the lobe normalization, its
// pdf and the continuation probability, on its Cornell floor (kd 0.1, Phong 0.7, n 90).
TEST(BsdfPhong, MatchesSmallVcmFormulas) {
    Material m = makePhong(Vec3(0.1f), Vec3(0.7f), 90.f);
    Vec3 kd(0.1f);
    Vec3 wo = dirFromAngles(35.f, 10.f), r(-wo.x, -wo.y, wo.z);
    const double pd = 0.1 / 0.8, pp = 0.7 / 0.8;  // luminances of grey colours are the grey values
    BsdfEval atR = evaluateBsdf(m, kd, wo, r, TransportMode::Radiance);
    EXPECT_NEAR(atR.f.x, 0.1 / M_PI + 0.7 * 92.0 / (2.0 * M_PI), 1e-4);
    EXPECT_NEAR(atR.pdf, pd * r.z / M_PI + pp * 91.0 / (2.0 * M_PI), 1e-3);
    EXPECT_NEAR(atR.pdfRev, pd * wo.z / M_PI + pp * 91.0 / (2.0 * M_PI), 1e-3);
    Vec3 off = dirFromAngles(35.f, 10.f);  // 70 degrees from r: cos^90 underflows
    BsdfEval e = evaluateBsdf(m, kd, wo, off, TransportMode::Radiance);
    EXPECT_NEAR(e.f.x, 0.1 / M_PI, 1e-6);
    EXPECT_NEAR(e.pdf, pd * off.z / M_PI, 1e-6);
    EXPECT_FLOAT_EQ(continuationProbability(m, kd, wo), 0.8f);
    Material bright = makePhong(Vec3(0.5f, 0.2f, 0.1f), Vec3(0.6f, 0.1f, 0.1f), 10.f);
    EXPECT_FLOAT_EQ(continuationProbability(bright, bright.diffuse, wo), 1.f);
    // A coloured pair: probabilities proportional to Rec. 709 luminance.
    Material col = makePhong(Vec3(0.6f, 0.1f, 0.1f), Vec3(0.1f, 0.1f, 0.5f), 10.f);
    Vec3 kdc = col.diffuse;
    double ld = 0.212671 * 0.6 + 0.715160 * 0.1 + 0.072169 * 0.1;
    double ls = 0.212671 * 0.1 + 0.715160 * 0.1 + 0.072169 * 0.5;
    BsdfEval ec = evaluateBsdf(col, kdc, wo, off, TransportMode::Radiance);
    EXPECT_NEAR(ec.pdf,
                ld / (ld + ls) * off.z / M_PI + ls / (ld + ls) * 11.0 / (2 * M_PI) * std::pow(dot(r, off), 10.0), 1e-5);
    EXPECT_FLOAT_EQ(continuationProbability(col, kdc, wo), 0.7f);
}

// ---------------------------------------------------------------------------------------------------
// Fresnel and microfacet identities

// Reference: the Fresnel equations in complex arithmetic, n = eta + i k, cos_t = sqrt(1 - sin^2 / n^2).
double conductorReference(double cosI, double eta, double k) {
    std::complex<double> n(eta, k);
    double s2 = 1.0 - cosI * cosI;
    std::complex<double> ct = std::sqrt(1.0 - s2 / (n * n));
    std::complex<double> rs = (cosI - n * ct) / (cosI + n * ct), rp = (n * cosI - ct) / (n * cosI + ct);
    return 0.5 * (std::norm(rs) + std::norm(rp));
}

TEST(BsdfFresnel, ConductorMatchesComplexFresnelEquations) {
    const double etas[] = {0.2, 0.92, 1.1, 2.5}, ks[] = {0.0, 0.5, 2.45, 3.9};
    for (double eta : etas)
        for (double k : ks) {
            if (k == 0.0 && eta < 1.0) continue;  // a lossless medium of eta < 1: TIR, not a conductor
            for (int i = 0; i <= 50; ++i) {
                double c = std::max(1e-3, i / 50.0);
                EXPECT_NEAR(fresnelConductor1(float(c), float(eta), float(k)), conductorReference(c, eta, k), 2e-5)
                    << eta << " " << k << " " << c;
            }
        }
    // k = 0 is a dielectric.
    for (int i = 1; i <= 20; ++i)
        EXPECT_NEAR(fresnelConductor1(i / 20.f, 1.5f, 0.f), fresnelDielectric(i / 20.f, 1.5f), 1e-5);
}

TEST(BsdfFresnel, DielectricBasics) {
    EXPECT_NEAR(fresnelDielectric(1.f, 1.5f), 0.04f, 1e-6);
    EXPECT_NEAR(fresnelDielectric(-1.f, 1.5f), 0.04f, 1e-6);
    // Beyond the critical angle from inside: total internal reflection.
    float crit = sqrtf(1.f - 1.f / 2.25f);
    EXPECT_EQ(fresnelDielectric(-(crit - 1e-3f), 1.5f), 1.f);
    EXPECT_LT(fresnelDielectric(-(crit + 1e-3f), 1.5f), 1.f);
    // Stokes: same reflectance seen from either side of a refraction pair.
    for (int i = 1; i < 20; ++i) {
        float ci = i / 20.f, ct, e;
        float fo = fresnelDielectric(ci, 1.5f, &ct, &e);
        EXPECT_NEAR(fresnelDielectric(-ct, 1.5f), fo, 1e-5);
        EXPECT_NEAR(e * e * (1.f - ct * ct), 1.f - ci * ci, 1e-5);  // Snell
    }
}

TEST(BsdfFresnel, DiffuseReflectanceMatchesQuadrature) {
    for (double eta : {1.05, 1.33, 1.5, 2.4, 1.0 / 1.5, 0.8}) {
        double sum = 0.0;
        const int n = 200000;
        for (int i = 0; i < n; ++i) {
            double c = (i + 0.5) / n;
            sum += fresnelDielectric(float(c), float(eta)) * 2.0 * c / n;
        }
        EXPECT_NEAR(fresnelDiffuseReflectance(float(eta)), sum, 2e-6) << eta;
    }
}

// int D cos = 1 and int G1(w, h) max(0, w.h) D(h) dh = w.z (the projected area of the microsurface, Heitz
// 2014 eq. 4: it holds only with the exact Smith Lambda). Quadrature over (theta, phi) of the hemisphere.
TEST(BsdfMicrofacet, NormalizationAndProjectedArea) {
    const int nt = 1500, np = 600;
    const Vec3 ws[3] = {dirFromAngles(0.f, 0.f), dirFromAngles(45.f, 30.f), dirFromAngles(80.f, 120.f)};
    for (MicrofacetDistribution d : {MicrofacetDistribution::Beckmann, MicrofacetDistribution::GGX}) {
        for (int aniso = 0; aniso < 2; ++aniso) {
            Microfacet mf(d, aniso ? 0.25f : 0.4f, aniso ? 0.6f : 0.4f);
            double norm = 0.0, proj[3] = {0.0, 0.0, 0.0};
            for (int i = 0; i < nt; ++i) {
                double th = (i + 0.5) / nt * (M_PI / 2);
                for (int j = 0; j < np; ++j) {
                    double ph = (j + 0.5) / np * 2.0 * M_PI;
                    Vec3 h(float(std::sin(th) * std::cos(ph)), float(std::sin(th) * std::sin(ph)), float(std::cos(th)));
                    double dw = std::sin(th) * (M_PI / 2 / nt) * (2.0 * M_PI / np);
                    double dh = mf.D(h);
                    norm += dh * h.z * dw;
                    for (int k = 0; k < 3; ++k) proj[k] += mf.G1(ws[k], h) * std::max(0.f, dot(ws[k], h)) * dh * dw;
                }
            }
            EXPECT_NEAR(norm, 1.0, 1e-3) << distName(d) << aniso;
            for (int k = 0; k < 3; ++k) EXPECT_NEAR(proj[k] / ws[k].z, 1.0, 2e-3) << distName(d) << aniso << " w" << k;
        }
    }
}

// ---------------------------------------------------------------------------------------------------
// Delta lobes: discrete probabilities, directions and weights

TEST(BsdfDelta, MirrorDirectionAndWeight) {
    Material m;
    m.type = BsdfType::Mirror;
    m.specular = Vec3(0.9f, 0.8f, 0.7f);
    for (uint32_t fr : {0u, 1u}) {
        m.conductorFresnel = fr;
        for (Vec3 wo : {dirFromAngles(20.f, 40.f), dirFromAngles(75.f, 300.f), -dirFromAngles(50.f, 10.f)}) {
            BsdfSample s;
            ASSERT_TRUE(sampleBsdf(m, Vec3(0.f), wo, 0.5f, 0.5f, 0.5f, TransportMode::Radiance, s));
            EXPECT_TRUE(s.delta);
            EXPECT_FLOAT_EQ(s.pdf, 1.f);
            EXPECT_FLOAT_EQ(s.pdfRev, 1.f);
            EXPECT_LT(maxAbsDiff(s.wi, Vec3(-wo.x, -wo.y, wo.z)), 1e-6);
            Vec3 r = fr ? m.specular * fresnelConductor(fabsf(wo.z), m.condEta, m.condK) : m.specular;
            EXPECT_LT(maxAbsDiff(s.f * fabsf(s.wi.z) / s.pdf, r), 1e-5);
            EXPECT_TRUE(isBlack(evaluateBsdf(m, Vec3(0.f), wo, s.wi, TransportMode::Radiance).f));
            EXPECT_LE(continuationProbability(m, Vec3(0.f), wo), 1.f);
        }
    }
}

TEST(BsdfDelta, DielectricProbabilitiesDirectionsWeights) {
    Material m;
    m.type = BsdfType::Dielectric;
    m.eta = 1.5f;
    m.specular = Vec3(0.9f, 1.f, 1.f);
    m.transmittance = Vec3(1.f, 0.8f, 0.6f);
    const Vec3 wos[] = {dirFromAngles(0.f, 0.f),    dirFromAngles(45.f, 30.f),  dirFromAngles(85.f, 200.f),
                        -dirFromAngles(20.f, 60.f), -dirFromAngles(40.f, 10.f), -dirFromAngles(60.f, 100.f)};
    TestRng rng(99);
    const int n = 40000;
    for (Vec3 wo : wos) {
        float f = fresnelDielectric(wo.z, m.eta);
        float etaO = wo.z > 0.f ? 1.f : m.eta, etaI = wo.z > 0.f ? m.eta : 1.f;
        for (TransportMode mode : {TransportMode::Radiance, TransportMode::Importance}) {
            int reflections = 0;
            for (int i = 0; i < n; ++i) {
                BsdfSample s;
                ASSERT_TRUE(sampleBsdf(m, Vec3(0.f), wo, rng.next(), rng.next(), rng.next(), mode, s));
                ASSERT_TRUE(s.delta);
                ASSERT_FLOAT_EQ(s.pdf, s.pdfRev);
                Vec3 weight = s.f * fabsf(s.wi.z) / s.pdf;
                if (s.wi.z * wo.z > 0.f) {
                    ++reflections;
                    ASSERT_LT(maxAbsDiff(s.wi, Vec3(-wo.x, -wo.y, wo.z)), 1e-6);
                    ASSERT_NEAR(s.pdf, f, 1e-6);
                    ASSERT_LT(maxAbsDiff(weight, m.specular), 1e-5);
                } else {
                    ASSERT_NEAR(s.pdf, 1.f - f, 1e-6);
                    float sinO = sqrtf(wo.x * wo.x + wo.y * wo.y), sinI = sqrtf(s.wi.x * s.wi.x + s.wi.y * s.wi.y);
                    ASSERT_NEAR(etaO * sinO, etaI * sinI, 1e-5);            // Snell
                    ASSERT_NEAR(wo.x * s.wi.y - wo.y * s.wi.x, 0.f, 1e-6);  // plane of incidence
                    ASSERT_LE(wo.x * s.wi.x + wo.y * s.wi.y, 1e-7f);        // opposite azimuth
                    ASSERT_NEAR(length(s.wi), 1.f, 1e-5);
                    float scale = mode == TransportMode::Radiance ? sqr(etaO / etaI) : 1.f;
                    ASSERT_LT(maxAbsDiff(weight, m.transmittance * scale), 1e-5);
                }
            }
            double sigma = std::sqrt(std::max(1e-12, double(f) * (1.0 - f) / n));
            EXPECT_NEAR(double(reflections) / n, f, 5.0 * sigma + 1e-9) << "wo.z " << wo.z;
            if (f == 1.f) {
                EXPECT_EQ(reflections, n);  // total internal reflection
            }
        }
    }
}

TEST(BsdfDelta, SmoothPlasticCoatProbabilityAndWeight) {
    Material m = makePlastic(Vec3(0.5f, 0.3f, 0.2f), 0.f);
    Vec3 kd = m.diffuse;
    TestRng rng(3);
    const int n = 100000;
    for (Vec3 wo : {dirFromAngles(10.f, 0.f), dirFromAngles(70.f, 40.f), dirFromAngles(88.f, 40.f)}) {
        float fo = fresnelDielectric(wo.z, m.eta);
        double ws = fo * luminance(m.specular), wd = (1.0 - fo) * luminance(kd), ps = ws / (ws + wd);
        int coat = 0;
        for (int i = 0; i < n; ++i) {
            BsdfSample s;
            ASSERT_TRUE(sampleBsdf(m, kd, wo, rng.next(), rng.next(), rng.next(), TransportMode::Radiance, s));
            if (!s.delta) continue;
            ++coat;
            ASSERT_NEAR(s.pdf, ps, 1e-5);
            ASSERT_LT(maxAbsDiff(s.wi, Vec3(-wo.x, -wo.y, wo.z)), 1e-6);
            ASSERT_NEAR(s.f.x * s.wi.z / s.pdf, fo / ps, 1e-4);
        }
        EXPECT_NEAR(double(coat) / n, ps, 5.0 * std::sqrt(ps * (1.0 - ps) / n));
    }
}

// ---------------------------------------------------------------------------------------------------
// Energy: the directional albedo int f |cos| dwi, estimated twice: with sampleBsdf (weights f |cos| / pdf,
// the delta lobes included) and, for the non-delta part, with uniform sphere sampling of evaluateBsdf.
// Standard errors are the sample standard deviations / sqrt(N).

struct AlbedoEstimate {
    Vec3 sampled, sampledErr;       // all components, through sampleBsdf
    Vec3 sampledSmooth, smoothErr;  // non-delta samples only
    Vec3 uniform, uniformErr;       // non-delta, through evaluateBsdf
};

AlbedoEstimate estimateAlbedo(const Material& m, Vec3 kd, Vec3 wo, TransportMode mode, int n, uint32_t seed) {
    TestRng rng(seed);
    double s[3] = {0, 0, 0}, s2[3] = {0, 0, 0}, d[3] = {0, 0, 0}, d2[3] = {0, 0, 0}, u[3] = {0, 0, 0},
           u2[3] = {0, 0, 0};
    for (int i = 0; i < n; ++i) {
        BsdfSample bs;
        Vec3 w(0.f), wd(0.f);
        if (sampleBsdf(m, kd, wo, rng.next(), rng.next(), rng.next(), mode, bs)) {
            w = bs.f * (fabsf(bs.wi.z) / bs.pdf);
            if (!bs.delta) wd = w;
        }
        Vec3 dir = sampleUniformSphere(rng.next(), rng.next());
        Vec3 wu = evaluateBsdf(m, kd, wo, dir, mode).f * (fabsf(dir.z) * 4.f * kPi);
        for (int c = 0; c < 3; ++c) {
            s[c] += w[c], s2[c] += double(w[c]) * w[c];
            d[c] += wd[c], d2[c] += double(wd[c]) * wd[c];
            u[c] += wu[c], u2[c] += double(wu[c]) * wu[c];
        }
    }
    AlbedoEstimate a;
    for (int c = 0; c < 3; ++c) {
        auto mean = [&](double x) { return float(x / n); };
        auto err = [&](double x, double x2) { return float(std::sqrt(std::max(0.0, x2 / n - sqr(x / n)) / n)); };
        a.sampled[c] = mean(s[c]), a.sampledErr[c] = err(s[c], s2[c]);
        a.sampledSmooth[c] = mean(d[c]), a.smoothErr[c] = err(d[c], d2[c]);
        a.uniform[c] = mean(u[c]), a.uniformErr[c] = err(u[c], u2[c]);
    }
    return a;
}

TEST(BsdfEnergy, AlbedoAtMostOneAndEstimatorsAgree) {
    std::vector<NamedMaterial> ms = nonDeltaMaterials();
    Material mirror;
    mirror.type = BsdfType::Mirror;
    mirror.specular = Vec3(1.f);
    mirror.conductorFresnel = 1;
    ms.push_back({"mirror", mirror, Vec3(0.f)});
    Material glass;
    glass.type = BsdfType::Dielectric;
    glass.specular = glass.transmittance = Vec3(1.f);
    ms.push_back({"glass", glass, Vec3(0.f)});
    ms.push_back({"whitePlastic", makePlastic(Vec3(1.f), 0.f), Vec3(1.f)});
    ms.push_back({"whiteRoughPlasticGGX", makePlastic(Vec3(1.f), 0.3f), Vec3(1.f)});
    const Vec3 wos[] = {dirFromAngles(5.f, 0.f), dirFromAngles(60.f, 45.f), dirFromAngles(80.f, 100.f),
                        -dirFromAngles(35.f, 200.f), -dirFromAngles(65.f, 20.f)};
    const int n = 60000;
    uint32_t seed = 1000;
    for (const NamedMaterial& nm : ms) {
        for (Vec3 wo : wos) {
            // Energy conservation concerns the adjoint direction for transmission: Importance mode.
            AlbedoEstimate a = estimateAlbedo(nm.m, nm.kd, wo, TransportMode::Importance, n, seed++);
            for (int c = 0; c < 3; ++c) {
                EXPECT_LE(a.sampled[c], 1.f + 4.f * a.sampledErr[c] + 1e-5f)
                    << nm.name << " wo.z " << wo.z << " channel " << c;
                float sigma = sqrtf(sqr(a.smoothErr[c]) + sqr(a.uniformErr[c]));
                EXPECT_NEAR(a.sampledSmooth[c], a.uniform[c], 5.f * sigma + 1e-5f)
                    << nm.name << " wo.z " << wo.z << " channel " << c;
            }
        }
    }
}

TEST(BsdfEnergy, KnownAlbedos) {
    const Vec3 wos[] = {dirFromAngles(5.f, 0.f), dirFromAngles(60.f, 45.f), dirFromAngles(85.f, 100.f)};
    for (Vec3 wo : wos) {
        // Diffuse: exactly kd (the importance weight is kd; the uniform estimate must agree within 4 sigma).
        Vec3 kd(0.7f, 0.5f, 0.2f);
        AlbedoEstimate a = estimateAlbedo(makeDiffuse(kd), kd, wo, TransportMode::Radiance, 100000, 1);
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(a.sampled[c], kd[c], 1e-5f);
            EXPECT_NEAR(a.uniform[c], kd[c], 4.f * a.uniformErr[c]);
        }
        // White smooth dielectric, Importance mode: F + (1 - F) = 1 from both sides (TIR included).
        Material glass;
        glass.type = BsdfType::Dielectric;
        glass.eta = 1.5f;
        glass.specular = glass.transmittance = Vec3(1.f);
        for (Vec3 w : {wo, -wo}) {
            AlbedoEstimate g = estimateAlbedo(glass, Vec3(0.f), w, TransportMode::Importance, 20000, 2);
            EXPECT_NEAR(g.sampled.x, 1.f, 1e-5f) << w.z;
            // Radiance mode: F + (1 - F) (eta_o / eta_i)^2.
            AlbedoEstimate gr = estimateAlbedo(glass, Vec3(0.f), w, TransportMode::Radiance, 20000, 3);
            float f = fresnelDielectric(w.z, 1.5f), scale = w.z > 0.f ? 1.f / 2.25f : 2.25f;
            EXPECT_NEAR(gr.sampled.x, f + (1.f - f) * scale, 5.f * gr.sampledErr.x + 1e-5f) << w.z;
        }
        // White smooth plastic: F(wo) + (1 - F(wo)) kd-albedo = 1 exactly with the exact Fdr.
        Material pl = makePlastic(Vec3(1.f), 0.f);
        AlbedoEstimate p = estimateAlbedo(pl, Vec3(1.f), wo, TransportMode::Radiance, 200000, 4);
        EXPECT_NEAR(p.sampled.x, 1.f, 4.f * p.sampledErr.x + 1e-4f) << wo.z;
    }
    // Nearly smooth white microfacet surfaces lose little energy near normal incidence.
    Vec3 wo = dirFromAngles(10.f, 0.f);
    for (MicrofacetDistribution d : {MicrofacetDistribution::Beckmann, MicrofacetDistribution::GGX}) {
        AlbedoEstimate c =
            estimateAlbedo(makeConductor(d, 0.1f, 0.1f, false), Vec3(0.f), wo, TransportMode::Radiance, 50000, 5);
        EXPECT_GT(c.sampled.x, 0.97f) << distName(d);
        EXPECT_LE(c.sampled.x, 1.f + 4.f * c.sampledErr.x) << distName(d);
        for (Vec3 w : {wo, -wo}) {
            AlbedoEstimate g =
                estimateAlbedo(makeRoughDielectric(d, 0.1f, 0.1f), Vec3(0.f), w, TransportMode::Importance, 50000, 6);
            EXPECT_GT(g.sampled.x, 0.95f) << distName(d) << " wo.z " << w.z;
            EXPECT_LE(g.sampled.x, 1.f + 4.f * g.sampledErr.x) << distName(d) << " wo.z " << w.z;
        }
    }
}

TEST(BsdfEnergy, ContinuationProbabilityInRange) {
    TestRng rng(21);
    for (const NamedMaterial& nm : nonDeltaMaterials()) {
        for (int i = 0; i < 200; ++i) {
            Vec3 wo = sampleUniformSphere(rng.next(), rng.next());
            float q = continuationProbability(nm.m, nm.kd, wo);
            ASSERT_TRUE(q >= 0.f && q <= 1.f) << nm.name;
        }
    }
    EXPECT_NEAR(continuationProbability(makeDiffuse(Vec3(0.3f, 0.6f, 0.2f)), Vec3(0.3f, 0.6f, 0.2f), Vec3(0, 0, 1)),
                0.6f, 1e-6f);
}

// Extreme parameters inside the domains materialProblem accepts (roughness 0 and 1, Phong exponents 0 and 10^6,
// IOR 1 and 100, reflectances above 1): every sample and evaluation is finite and non-negative, and the
// directional albedo stays within the bound of the lobes' reflectances (1 for white ones, else the largest
// reflectance or their sum), at 4 sigma of its estimate, for wo from normal to grazing (cos 1e-4) on both sides.
TEST(BsdfEnergy, ExtremeParametersStayFiniteAndBounded) {
    struct Case {
        std::string name;
        Material m;
        Vec3 kd;
        float bound;
    };
    std::vector<Case> cases;
    cases.push_back({"diffuseAboveOne", makeDiffuse(Vec3(3.f, 1.f, 0.f)), Vec3(3.f, 1.f, 0.f), 3.f});
    cases.push_back({"phongExponent0", makePhong(Vec3(0.f), Vec3(1.f), 0.f), Vec3(0.f), 1.f});
    cases.push_back({"phongExponent1e6", makePhong(Vec3(0.f), Vec3(1.f), 1e6f), Vec3(0.f), 1.f});
    cases.push_back({"phongAboveOne", makePhong(Vec3(1.5f), Vec3(0.5f), 20.f), Vec3(1.5f), 2.f});
    cases.push_back({"wardAlpha0", makeWard(Vec3(0.f), Vec3(1.f), 0.f, 0.f), Vec3(0.f), 1.f});
    cases.push_back({"wardAlpha1", makeWard(Vec3(0.f), Vec3(1.f), 1.f, 1.f), Vec3(0.f), 1.f});
    cases.push_back({"wardAnisotropic", makeWard(Vec3(0.f), Vec3(1.f), 1e-4f, 1.f), Vec3(0.f), 1.f});
    for (MicrofacetDistribution d : {MicrofacetDistribution::Beckmann, MicrofacetDistribution::GGX}) {
        const std::string n = distName(d);
        cases.push_back({"conductorAlpha0" + n, makeConductor(d, 0.f, 0.f, false), Vec3(0.f), 1.f});
        cases.push_back({"conductorAlpha1" + n, makeConductor(d, 1.f, 1.f, true), Vec3(0.f), 1.f});
        Material bright = makeConductor(d, 0.5f, 0.5f, false);
        bright.specular = Vec3(2.f);
        cases.push_back({"conductorAboveOne" + n, bright, Vec3(0.f), 2.f});
        cases.push_back({"roughDielectricIor1" + n, makeRoughDielectric(d, 0.3f, 0.3f, 1.f), Vec3(0.f), 1.f});
        cases.push_back({"roughDielectricAlpha0" + n, makeRoughDielectric(d, 0.f, 0.f), Vec3(0.f), 1.f});
        cases.push_back({"roughDielectricAlpha1" + n, makeRoughDielectric(d, 1.f, 1.f), Vec3(0.f), 1.f});
        cases.push_back({"roughDielectricIor100" + n, makeRoughDielectric(d, 0.2f, 0.2f, 100.f), Vec3(0.f), 1.f});
        Material coat = makePlastic(Vec3(1.f), 1.f, d);
        cases.push_back({"plasticAlpha1" + n, coat, Vec3(1.f), 1.f});
        coat.eta = 1.f;
        cases.push_back({"plasticIor1" + n, coat, Vec3(1.f), 1.f});
    }
    cases.push_back({"smoothPlasticAboveOne", makePlastic(Vec3(2.f), 0.f), Vec3(2.f), 2.f});
    Material glass;
    glass.type = BsdfType::Dielectric;
    glass.eta = 1.f;
    glass.specular = glass.transmittance = Vec3(1.f);
    cases.push_back({"glassIor1", glass, Vec3(0.f), 1.f});
    Material mirror;
    mirror.type = BsdfType::Mirror;
    mirror.specular = Vec3(1.f);
    cases.push_back({"mirror", mirror, Vec3(0.f), 1.f});

    auto finite = [](const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
    auto nonNegative = [](const Vec3& v) { return v.x >= 0.f && v.y >= 0.f && v.z >= 0.f; };
    const float grazing = 1e-4f;
    const Vec3 wos[] = {Vec3(0.f, 0.f, 1.f), dirFromAngles(60.f, 30.f), normalize(Vec3(1.f, 0.f, grazing)),
                        -dirFromAngles(40.f, 250.f), normalize(Vec3(0.f, 1.f, -grazing))};
    uint32_t seed = 7000;
    for (const Case& c : cases) {
        TestRng rng(seed);
        for (Vec3 wo : wos) {
            SCOPED_TRACE(c.name + " wo.z " + std::to_string(wo.z));
            for (int i = 0; i < 4000; ++i) {
                BsdfSample bs;
                if (sampleBsdf(c.m, c.kd, wo, rng.next(), rng.next(), rng.next(), TransportMode::Importance, bs)) {
                    ASSERT_TRUE(finite(bs.wi) && std::fabs(length(bs.wi) - 1.f) < 1e-3f) << i;
                    ASSERT_TRUE(finite(bs.f) && nonNegative(bs.f)) << i;
                    ASSERT_TRUE(std::isfinite(bs.pdf) && bs.pdf > 0.f) << i;
                    ASSERT_TRUE(std::isfinite(bs.pdfRev) && bs.pdfRev >= 0.f) << i;
                }
                const Vec3 wi = sampleUniformSphere(rng.next(), rng.next());
                for (TransportMode mode : {TransportMode::Radiance, TransportMode::Importance}) {
                    const BsdfEval e = evaluateBsdf(c.m, c.kd, wo, wi, mode);
                    ASSERT_TRUE(finite(e.f) && nonNegative(e.f)) << i;
                    ASSERT_TRUE(std::isfinite(e.pdf) && e.pdf >= 0.f && std::isfinite(e.pdfRev) && e.pdfRev >= 0.f)
                        << i;
                }
            }
            const AlbedoEstimate a = estimateAlbedo(c.m, c.kd, wo, TransportMode::Importance, 40000, seed++);
            for (int ch = 0; ch < 3; ++ch) {
                EXPECT_TRUE(std::isfinite(a.sampled[ch]) && std::isfinite(a.uniform[ch])) << ch;
                EXPECT_LE(a.sampled[ch], c.bound + 4.f * a.sampledErr[ch] + 1e-5f) << ch;
            }
        }
    }
}

}  // namespace
}  // namespace rl
