// Owen-scrambled Sobol points, the low-discrepancy alternative to TEA
// (--sampler sobol, docs/render.md "Samplers"). Per dimension pair of a
// pixel, a randomly shuffled and randomly scrambled 2-D Sobol (0,2)-sequence
// (Burley, "Practical Hash-based Owen Scrambling", JCGT 9(4), 2020): the
// shuffle and the scrambles are hashes of (seed, pixel, pair), the point is
// the iteration's, so a number is still a pure function of (seed,
// iteration, pixel, dimension). Host and device.
#pragma once

#include "core/common.h"

namespace rl {

RL_HD inline uint32_t reverseBits32(uint32_t x) {
#ifdef __CUDA_ARCH__
    return __brev(x);
#else
    x = (x << 16) | (x >> 16);
    x = ((x & 0x00ff00ffu) << 8) | ((x & 0xff00ff00u) >> 8);
    x = ((x & 0x0f0f0f0fu) << 4) | ((x & 0xf0f0f0f0u) >> 4);
    x = ((x & 0x33333333u) << 2) | ((x & 0xccccccccu) >> 2);
    x = ((x & 0x55555555u) << 1) | ((x & 0xaaaaaaaau) >> 1);
    return x;
#endif
}

// Sobol dimension 1 of index i before its final bit reversal (dimension 0, van der Corput's, is
// reverseBits32(i)). Its direction numbers follow Sobol's recurrence from Joe and Kuo's first
// primitive polynomial (file new-joe-kuo-6.21201, first line: s = 1, a = 0, m_1 = 1):
// m_{k+1} = 2 m_k xor m_k, so m_k = (1 + x)^(k-1) over GF(2) and fraction bit r (0: the most
// significant) of the point is the xor of the index bits j with C(j, r) odd, i.e. (Lucas) with r's
// bits a subset of j's. That superset sum over the 5-bit positions takes five shift-and-xor steps.
RL_HD inline uint32_t sobolDimension1Reversed(uint32_t i) {
    i ^= (i >> 1) & 0x55555555u;
    i ^= (i >> 2) & 0x33333333u;
    i ^= (i >> 4) & 0x0f0f0f0fu;
    i ^= (i >> 8) & 0x00ff00ffu;
    i ^= (i >> 16) & 0x0000ffffu;
    return i;  // bit r holds fraction bit r
}
RL_HD inline uint32_t sobolDimension1(uint32_t i) { return reverseBits32(sobolDimension1Reversed(i)); }

// A Laine-Karras style permutation: every output bit depends only on the same and lower input
// bits (additions and products with even constants carry upwards only), so applied to
// bit-reversed values it is a nested uniform (Owen) scramble. Constants: Vegdahl's improved
// hash (2021), the one Burley's construction is used with in pbrt-v4.
RL_HD inline uint32_t laineKarrasPermutation(uint32_t x, uint32_t seed) {
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

// Owen scramble of a 0.32 fixed-point value: bit k flips by a random function of bits 0..k-1.
RL_HD inline uint32_t nestedUniformScramble(uint32_t x, uint32_t seed) {
    return reverseBits32(laineKarrasPermutation(reverseBits32(x), seed));
}

// Integer hash (Wellons' lowbias32) that derives independent seeds from one.
RL_HD inline uint32_t hashMix32(uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

// Point `index` of the shuffled, scrambled 2-D sequence of `seed`, as 0.32 fixed-point values.
// The index shuffle is itself a nested scramble (of the index bits from the top): the first 2^m
// indices map onto one aligned block of 2^m Sobol indices, so every prefix of 2^m points is still
// a (0, m, 2)-net, stratified in every elementary interval of area 2^-m.
// (Both points' scrambles are written out so that no value is bit-reversed twice.)
RL_HD inline void owenSobol2(uint32_t index, uint32_t seed, uint32_t& x, uint32_t& y) {
    const uint32_t i = nestedUniformScramble(index, seed);
    x = reverseBits32(laineKarrasPermutation(i, hashMix32(seed ^ 0x5bd1e995u)));
    y = reverseBits32(laineKarrasPermutation(sobolDimension1Reversed(i), hashMix32(seed ^ 0x27d4eb2fu)));
}

// 24 bits to [0, 1): float's full resolution below one.
RL_HD inline float fixed32ToUnitFloat(uint32_t x) { return float(x >> 8) * (1.f / 16777216.f); }

}  // namespace rl
