// Random numbers from the Tiny Encryption Algorithm (TEA), as the thesis uses
// (section 4.2.2, after Zafar et al. 2010). TEA is a counter-based generator:
// a number is a pure function of (seed, iteration, pixel, dimension), so an
// image depends only on the seed and the iteration count, never on the thread
// count, the scheduling or the back end.
#pragma once

#include "core/common.h"
#include "core/sobol.h"

namespace rl {

// One TEA encryption of the 64-bit block (v0, v1) under the 128-bit key k.
// Zafar et al. trade rounds for speed; 8 rounds ("TEA8", the setting later
// GPU-RNG comparisons use) keep the generator off the path tracer's profile.
// tests/core/test_rng.cpp checks uniformity and the independence of
// neighbouring pixels, dimensions, iterations and seeds at this setting.
constexpr int kTeaRounds = 8;

RL_HD RL_FORCE_INLINE void teaEncrypt(uint32_t& v0, uint32_t& v1, uint32_t k0, uint32_t k1, uint32_t k2, uint32_t k3) {
    uint32_t sum = 0;
    const uint32_t delta = 0x9e3779b9u;
    for (int i = 0; i < kTeaRounds; ++i) {
        sum += delta;
        v0 += ((v1 << 4) + k0) ^ (v1 + sum) ^ ((v1 >> 5) + k1);
        v1 += ((v0 << 4) + k2) ^ (v0 + sum) ^ ((v0 >> 5) + k3);
    }
}

// 21 random bits mapped to [0, 1): the resolution (4.8e-7) is far below any
// sampling decision's scale, and it lets one encryption feed three dimensions.
RL_HD inline float bits21ToUnitFloat(uint32_t x) { return float(x) * (1.f / 2097152.f); }

// Where a Sampler's numbers come from (--sampler, docs/render.md "Samplers"): TEA, the thesis's, or
// Owen-scrambled Sobol points (core/sobol.h). Both are pure functions of the same key.
enum class SamplerKind : uint32_t { Tea, Sobol };

// Per-path sampler keyed by (seed, iteration, pixel, dimension).
// TEA: the block is (pixel, iteration), the key is (seed, dimension / 3). Each encryption's 64 bits
// give three 21-bit numbers, for dimensions 3k, 3k+1 and 3k+2; the last encryption is cached.
// Sobol: dimensions 2k and 2k+1 are point `iteration` of the 2-D sequence whose shuffle and
// scrambles are hashed from (seed, pixel, k) (a chain of hashMix32); the pair is cached.
struct Sampler {
    uint32_t pixel = 0, iteration = 0, seed = 0, dimension = 0;
    SamplerKind kind = SamplerKind::Tea;
    Sampler() = default;
    RL_HD Sampler(uint32_t seed_, uint32_t iteration_, uint32_t pixel_, uint32_t firstDimension = 0,
                  SamplerKind kind_ = SamplerKind::Tea)
        : pixel(pixel_), iteration(iteration_), seed(seed_), dimension(firstDimension), kind(kind_) {}

    RL_HD RL_FORCE_INLINE float next() { return kind == SamplerKind::Tea ? nextTea() : nextSobol(); }
    // Two numbers meant as one 2-D sample (a point on a light, a BSDF direction): with Sobol they
    // start at an even dimension, so that they are one jointly stratified pair (an odd dimension is
    // skipped); with TEA they are simply the next two, as they always were.
    RL_HD RL_FORCE_INLINE void next2D(float& u0, float& u1) {
        if (kind == SamplerKind::Sobol) dimension += dimension & 1u;
        u0 = next();
        u1 = next();
    }
    RL_HD void skipTo(uint32_t d) { dimension = d; }

 private:
    RL_HD RL_FORCE_INLINE float nextTea() {
        uint32_t d = dimension++;
        uint32_t b = d / 3u, slot = d - 3u * b;
        if (b != block_) {
            w0_ = pixel;
            w1_ = iteration;
            teaEncrypt(w0_, w1_, seed, b, 0xa341316cu, 0xc8013ea4u);
            block_ = b;
        }
        uint32_t bits = slot == 0 ? (w0_ >> 11) : (slot == 1 ? (w1_ >> 11) : (((w0_ & 0x7ffu) << 10) | (w1_ & 0x3ffu)));
        return bits21ToUnitFloat(bits);
    }
    RL_HD RL_FORCE_INLINE float nextSobol() {
        uint32_t d = dimension++;
        uint32_t b = d >> 1;
        if (b != block_) {
            owenSobol2(iteration, hashMix32(pixel ^ hashMix32(b ^ hashMix32(seed ^ 0x2545f491u))), w0_, w1_);
            block_ = b;
        }
        return fixed32ToUnitFloat((d & 1u) ? w1_ : w0_);
    }

    uint32_t block_ = 0xffffffffu;
    uint32_t w0_ = 0, w1_ = 0;  // TEA: the cached encryption of block_; Sobol: the cached pair
};

}  // namespace rl
