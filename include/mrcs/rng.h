// Deterministic random numbers keyed by (seed, stream), never by thread: the same key gives
// the same sequence whatever thread or order evaluates it.
#pragma once

#include <cstdint>

namespace mrcs {

// SplitMix64 finaliser: a strong 64-bit mix used to derive independent streams.
inline uint64_t mix64(uint64_t x) {
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

inline uint64_t hash_key(uint64_t a, uint64_t b) { return mix64(a ^ mix64(b)); }
inline uint64_t hash_key(uint64_t a, uint64_t b, uint64_t c) { return hash_key(hash_key(a, b), c); }

// PCG32 (O'Neill): small state, good statistics, cheap to seed per work item.
class Rng {
public:
    explicit Rng(uint64_t key) : state_(0), inc_((mix64(key) << 1u) | 1u) {
        next_u32();
        state_ += mix64(key ^ 0x5851f42d4c957f2dull);
        next_u32();
    }
    uint32_t next_u32() {
        uint64_t old = state_;
        state_ = old * 6364136223846793005ull + inc_;
        uint32_t xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
        uint32_t rot = static_cast<uint32_t>(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((-rot) & 31));
    }
    // Uniform in [0, 1).
    float uniform() { return static_cast<float>(next_u32() >> 8) * 0x1p-24f; }
    double uniform_double() {
        uint64_t hi = next_u32(), lo = next_u32();
        return static_cast<double>(((hi << 32) | lo) >> 11) * 0x1p-53;
    }
    // Uniform integer in [0, n), n > 0 (Lemire's multiply-shift; bias < 2^-32 n).
    uint32_t below(uint32_t n) { return static_cast<uint32_t>((uint64_t(next_u32()) * n) >> 32); }

private:
    uint64_t state_, inc_;
};

}  // namespace mrcs
