// The few integer vector operations the patch warp needs, for SSE2 (every x86-64), NEON
// (aarch64) and plain C++ (anything else, and the reference the tests hold the others to).
// Eight int16 lanes or four int32 lanes of 128 bits; every result is exact (no saturation is
// ever reached by the values the callers pass), so each backend gives the same bits.
//
// Why not Highway: Debian 12's Highway (1.0.3) has no SSE2 target, so its static dispatch on
// baseline x86-64 is its scalar emulation, and its dynamic dispatch needs its run-time library.
// Internal to algo/src.
#pragma once

#include <cstddef>
#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#define EASECAM_SIMD_SSE2 1
#elif defined(__ARM_NEON) && defined(__aarch64__)
#include <arm_neon.h>
#define EASECAM_SIMD_NEON 1
#endif

namespace easecam::algo::simd {

#if defined(EASECAM_SIMD_SSE2)
inline constexpr const char* kBackend = "sse2";
struct I16x8 {
    __m128i v;
};
struct I32x4 {
    __m128i v;
};
inline I16x8 load(const int16_t* p) { return {_mm_loadu_si128(reinterpret_cast<const __m128i*>(p))}; }
inline void store(int16_t* p, I16x8 a) { _mm_storeu_si128(reinterpret_cast<__m128i*>(p), a.v); }
inline void store(int32_t* p, I32x4 a) { _mm_storeu_si128(reinterpret_cast<__m128i*>(p), a.v); }
// (a, b, a, b, ...)
inline I16x8 pairs(int16_t a, int16_t b) {
    return {_mm_set1_epi32(static_cast<int32_t>(static_cast<uint16_t>(a) | (static_cast<uint32_t>(static_cast<uint16_t>(b)) << 16)))};
}
inline I32x4 splat(int32_t a) { return {_mm_set1_epi32(a)}; }
// lane i = a[2i] * b[2i] + a[2i+1] * b[2i+1]
inline I32x4 madd_pairs(I16x8 a, I16x8 b) { return {_mm_madd_epi16(a.v, b.v)}; }
inline I32x4 add(I32x4 a, I32x4 b) { return {_mm_add_epi32(a.v, b.v)}; }
template <int kBits>
inline I32x4 shift_right(I32x4 a) { return {_mm_srai_epi32(a.v, kBits)}; }
// (a0, b0, a1, b1, a2, b2, a3, b3) and (a4, b4, ..., a7, b7)
inline I16x8 zip_lo(I16x8 a, I16x8 b) { return {_mm_unpacklo_epi16(a.v, b.v)}; }
inline I16x8 zip_hi(I16x8 a, I16x8 b) { return {_mm_unpackhi_epi16(a.v, b.v)}; }
// (a0, b0, a1, b1) and (a2, b2, a3, b3)
inline I32x4 zip_lo(I32x4 a, I32x4 b) { return {_mm_unpacklo_epi32(a.v, b.v)}; }
inline I32x4 zip_hi(I32x4 a, I32x4 b) { return {_mm_unpackhi_epi32(a.v, b.v)}; }
// (a0..a3, b0..b3) as int16; every lane must fit
inline I16x8 narrow(I32x4 a, I32x4 b) { return {_mm_packs_epi32(a.v, b.v)}; }
inline I16x8 splat16(int16_t a) { return {_mm_set1_epi16(a)}; }
inline I16x8 sub(I16x8 a, I16x8 b) { return {_mm_sub_epi16(a.v, b.v)}; }
inline I32x4 sub(I32x4 a, I32x4 b) { return {_mm_sub_epi32(a.v, b.v)}; }
inline I32x4 bit_xor(I32x4 a, I32x4 b) { return {_mm_xor_si128(a.v, b.v)}; }
#elif defined(EASECAM_SIMD_NEON)
inline constexpr const char* kBackend = "neon";
struct I16x8 {
    int16x8_t v;
};
struct I32x4 {
    int32x4_t v;
};
inline I16x8 load(const int16_t* p) { return {vld1q_s16(p)}; }
inline void store(int16_t* p, I16x8 a) { vst1q_s16(p, a.v); }
inline void store(int32_t* p, I32x4 a) { vst1q_s32(p, a.v); }
inline I32x4 splat(int32_t a) { return {vdupq_n_s32(a)}; }
inline I32x4 add(I32x4 a, I32x4 b) { return {vaddq_s32(a.v, b.v)}; }
template <int kBits>
inline I32x4 shift_right(I32x4 a) { return {vshrq_n_s32(a.v, kBits)}; }
inline I16x8 narrow(I32x4 a, I32x4 b) { return {vqmovn_high_s32(vqmovn_s32(a.v), b.v)}; }
inline I16x8 splat16(int16_t a) { return {vdupq_n_s16(a)}; }
inline I16x8 sub(I16x8 a, I16x8 b) { return {vsubq_s16(a.v, b.v)}; }
inline I32x4 sub(I32x4 a, I32x4 b) { return {vsubq_s32(a.v, b.v)}; }
inline I32x4 bit_xor(I32x4 a, I32x4 b) { return {veorq_s32(a.v, b.v)}; }
// NEON only: the pair products (pmaddwd) and zips of the other backends are not needed here,
// since its filters multiply lanes by a scalar (below); and widening int32 x int32 -> int64
// multiply-accumulate (smlal) for the sums of the normal equations, which SSE2 has no signed
// form of (there those sums stay scalar).
struct I64x2 {
    int64x2_t v;
};
inline I32x4 load(const int32_t* p) { return {vld1q_s32(p)}; }
inline I32x4 mul(I32x4 a, I32x4 b) { return {vmulq_s32(a.v, b.v)}; }  // every product must fit int32
inline I32x4 bit_and(I32x4 a, I32x4 b) { return {vandq_s32(a.v, b.v)}; }
inline I64x2 zero64() { return {vdupq_n_s64(0)}; }
// acc[0] += a[0] b[0] + a[2] b[2], acc[1] += a[1] b[1] + a[3] b[3], exact
inline I64x2 mla_wide(I64x2 acc, I32x4 a, I32x4 b) {
    return {vmlal_high_s32(vmlal_s32(acc.v, vget_low_s32(a.v), vget_low_s32(b.v)), a.v, b.v)};
}
inline int64_t sum_lanes(I64x2 a) { return vaddvq_s64(a.v); }
#else
inline constexpr const char* kBackend = "scalar";
struct I16x8 {
    int16_t v[8];
};
struct I32x4 {
    int32_t v[4];
};
inline I16x8 load(const int16_t* p) {
    I16x8 r;
    for (int i = 0; i < 8; ++i) r.v[i] = p[i];
    return r;
}
inline void store(int16_t* p, I16x8 a) {
    for (int i = 0; i < 8; ++i) p[i] = a.v[i];
}
inline void store(int32_t* p, I32x4 a) {
    for (int i = 0; i < 4; ++i) p[i] = a.v[i];
}
inline I16x8 pairs(int16_t a, int16_t b) { return {{a, b, a, b, a, b, a, b}}; }
inline I32x4 splat(int32_t a) { return {{a, a, a, a}}; }
inline I32x4 madd_pairs(I16x8 a, I16x8 b) {
    I32x4 r;
    for (int i = 0; i < 4; ++i) r.v[i] = a.v[2 * i] * b.v[2 * i] + a.v[2 * i + 1] * b.v[2 * i + 1];
    return r;
}
inline I32x4 add(I32x4 a, I32x4 b) {
    for (int i = 0; i < 4; ++i) a.v[i] += b.v[i];
    return a;
}
template <int kBits>
inline I32x4 shift_right(I32x4 a) {
    for (int i = 0; i < 4; ++i) a.v[i] >>= kBits;
    return a;
}
inline I16x8 zip_lo(I16x8 a, I16x8 b) {
    I16x8 r;
    for (int i = 0; i < 4; ++i) {
        r.v[2 * i] = a.v[i];
        r.v[2 * i + 1] = b.v[i];
    }
    return r;
}
inline I16x8 zip_hi(I16x8 a, I16x8 b) {
    I16x8 r;
    for (int i = 0; i < 4; ++i) {
        r.v[2 * i] = a.v[4 + i];
        r.v[2 * i + 1] = b.v[4 + i];
    }
    return r;
}
inline I32x4 zip_lo(I32x4 a, I32x4 b) { return {{a.v[0], b.v[0], a.v[1], b.v[1]}}; }
inline I32x4 zip_hi(I32x4 a, I32x4 b) { return {{a.v[2], b.v[2], a.v[3], b.v[3]}}; }
inline I16x8 narrow(I32x4 a, I32x4 b) {
    I16x8 r;
    for (int i = 0; i < 4; ++i) {
        r.v[i] = static_cast<int16_t>(a.v[i]);
        r.v[4 + i] = static_cast<int16_t>(b.v[i]);
    }
    return r;
}
inline I16x8 splat16(int16_t a) { return {{a, a, a, a, a, a, a, a}}; }
inline I16x8 sub(I16x8 a, I16x8 b) {
    for (int i = 0; i < 8; ++i) a.v[i] = static_cast<int16_t>(a.v[i] - b.v[i]);
    return a;
}
inline I32x4 sub(I32x4 a, I32x4 b) {
    for (int i = 0; i < 4; ++i) a.v[i] -= b.v[i];
    return a;
}
inline I32x4 bit_xor(I32x4 a, I32x4 b) {
    for (int i = 0; i < 4; ++i) a.v[i] ^= b.v[i];
    return a;
}
#endif

// Built from the operations above, the same on every backend.

// Eight int32 lanes as two halves (lanes 0..3, 4..7).
struct I32x8 {
    I32x4 lo, hi;
};
inline I32x8 add(I32x8 a, I32x8 b) { return {add(a.lo, b.lo), add(a.hi, b.hi)}; }
inline I32x8 add(I32x8 a, I32x4 b) { return {add(a.lo, b), add(a.hi, b)}; }
// Weighted sums of int16 lanes into int32 lanes, exact (no result the callers produce leaves
// int32). NEON multiplies lanes by a scalar and accumulates (smull/smlal); SSE2 and the scalar
// reference multiply interleaved pairs and add them (pmaddwd), which needs the inputs zipped.
#if defined(EASECAM_SIMD_NEON)
// lane i = a[i] * wa + b[i] * wb
inline I32x8 dot_pairs(I16x8 a, I16x8 b, int16_t wa, int16_t wb) {
    return {vmlal_n_s16(vmull_n_s16(vget_low_s16(a.v), wa), vget_low_s16(b.v), wb),
            vmlal_high_n_s16(vmull_high_n_s16(a.v, wa), b.v, wb)};
}
// lane i = a[i] * w
inline I32x8 scale(I16x8 a, int16_t w) { return {vmull_n_s16(vget_low_s16(a.v), w), vmull_high_n_s16(a.v, w)}; }
// lane x = sum over k of w[k] * r[x + k], x = 0..7 (reads r[0] .. r[7 + taps - 1]); zero taps
// cost nothing. Unrolled at compile time.
template <std::size_t k, int16_t... w>
inline I32x8 fir_from(const int16_t* r, I32x8 acc) {
    constexpr int16_t taps[] = {w...};
    if constexpr (k >= sizeof...(w)) {
        return acc;
    } else if constexpr (taps[k] == 0) {
        return fir_from<k + 1, w...>(r, acc);
    } else {
        const int16x8_t q = vld1q_s16(r + k);
        return fir_from<k + 1, w...>(r, {{vmlal_n_s16(acc.lo.v, vget_low_s16(q), taps[k])},
                                         {vmlal_high_n_s16(acc.hi.v, q, taps[k])}});
    }
}
template <int16_t... w>
inline I32x8 fir_along(const int16_t* r) {
    return fir_from<0, w...>(r, {{vdupq_n_s32(0)}, {vdupq_n_s32(0)}});
}
// fir_along with four weights known at run time (weights4 once, fir4_along per block)
struct Weights4 {
    int16_t w[4];
};
inline Weights4 weights4(const int16_t* w) { return {{w[0], w[1], w[2], w[3]}}; }
inline I32x8 fir4_along(const int16_t* r, Weights4 w) {
    I32x8 acc{{vdupq_n_s32(0)}, {vdupq_n_s32(0)}};
    for (int k = 0; k < 4; ++k) {
        const int16x8_t q = vld1q_s16(r + k);
        acc = {{vmlal_n_s16(acc.lo.v, vget_low_s16(q), w.w[k])}, {vmlal_high_n_s16(acc.hi.v, q, w.w[k])}};
    }
    return acc;
}
#else
inline I32x8 dot_pairs(I16x8 a, I16x8 b, int16_t wa, int16_t wb) {
    const I16x8 w = pairs(wa, wb);
    return {madd_pairs(zip_lo(a, b), w), madd_pairs(zip_hi(a, b), w)};
}
inline I32x8 scale(I16x8 a, int16_t w) { return dot_pairs(a, a, w, 0); }
// Even outputs (x = 0, 2, 4, 6) from adjacent taps taken two at a time, a zero tap skipped; the
// odd ones are the same from r + 1. Unrolled at compile time.
template <std::size_t k, int16_t... w>
inline I32x4 fir_even_from(const int16_t* r) {
    constexpr int16_t taps[] = {w...};
    constexpr std::size_t n = sizeof...(w);
    if constexpr (k >= n) {
        return splat(0);
    } else if constexpr (taps[k] == 0) {
        return fir_even_from<k + 1, w...>(r);
    } else {
        constexpr int16_t next = k + 1 < n ? taps[k + 1 < n ? k + 1 : k] : int16_t{0};
        return add(madd_pairs(load(r + k), pairs(taps[k], next)), fir_even_from<k + 2, w...>(r));
    }
}
template <int16_t... w>
inline I32x8 fir_along(const int16_t* r) {
    const I32x4 even = fir_even_from<0, w...>(r), odd = fir_even_from<0, w...>(r + 1);
    return {zip_lo(even, odd), zip_hi(even, odd)};
}
struct Weights4 {
    I16x8 w01, w23;
};
inline Weights4 weights4(const int16_t* w) { return {pairs(w[0], w[1]), pairs(w[2], w[3])}; }
inline I32x8 fir4_along(const int16_t* r, Weights4 w) {
    const I32x4 even = add(madd_pairs(load(r), w.w01), madd_pairs(load(r + 2), w.w23));
    const I32x4 odd = add(madd_pairs(load(r + 1), w.w01), madd_pairs(load(r + 3), w.w23));
    return {zip_lo(even, odd), zip_hi(even, odd)};
}
#endif
// kernels::round_shift_sym32 lane by lane: v / 2^kBits rounded half away from zero
#if defined(EASECAM_SIMD_NEON)
template <int kBits>
inline I32x4 round_shift_sym(I32x4 v) {
    // |v| shifted with rounding (vrshr adds 2^(kBits-1)), then v's sign put back
    const int32x4_t m = vshrq_n_s32(v.v, 31);
    const int32x4_t r = vrshrq_n_s32(vabsq_s32(v.v), kBits);
    return {vsubq_s32(veorq_s32(r, m), m)};
}
#else
template <int kBits>
inline I32x4 round_shift_sym(I32x4 v) {
    const I32x4 m = shift_right<31>(v);
    const I32x4 r = shift_right<kBits>(add(sub(bit_xor(v, m), m), splat(int32_t{1} << (kBits - 1))));
    return sub(bit_xor(r, m), m);
}
#endif
template <int kBits>
inline I32x8 round_shift_sym(I32x8 v) { return {round_shift_sym<kBits>(v.lo), round_shift_sym<kBits>(v.hi)}; }
template <int kBits>
inline I32x8 shift_right(I32x8 v) { return {shift_right<kBits>(v.lo), shift_right<kBits>(v.hi)}; }
// every lane must fit int16
inline I16x8 narrow(I32x8 v) { return narrow(v.lo, v.hi); }
// (v + 2^(kBits-1)) >> kBits (arithmetic) narrowed to int16: every result must fit
template <int kBits>
inline I16x8 round_shift_narrow(I32x8 v) {
#if defined(EASECAM_SIMD_NEON)
    return {vrshrn_high_n_s32(vrshrn_n_s32(v.lo.v, kBits), v.hi.v, kBits)};
#else
    const I32x4 half = splat(int32_t{1} << (kBits - 1));
    return narrow(shift_right<kBits>(add(v.lo, half)), shift_right<kBits>(add(v.hi, half)));
#endif
}
inline void store(int32_t* p, I32x8 a) {
    store(p, a.lo);
    store(p + 4, a.hi);
}

}  // namespace easecam::algo::simd
