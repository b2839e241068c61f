// Fixed-point formats used across algo/. Written down once, here; every name that carries a
// fixed-point value says its format in a suffix (_q7, _q8, _q30).
//
//   pixel_q7   intensity: grey level (0..255) x 128, held in int16_t (0..32640). Pyramid
//              levels, warped samples and derivative planes all use it, so an 8-bit input
//              pixel keeps 7 bits of sub-grey-level precision through filtering.
//   *_q8       positions, displacements, flow and speed: pixels (or px/frame) x 256, int32_t.
//   *_q30      timing-curve fractions p(i): value x 2^30, int32_t; a curve sums to exactly 2^30.
//   ratio_q16  dimensionless ratios (thresholds, fractions of a peak): value x 65536.
//
// Sums of products of pixel_q7 derivatives are int64_t; the 3x3 solve uses i128.
#pragma once

#include <cstdint>

namespace easecam::algo {

// 128-bit integers (GCC/Clang on 64-bit targets) for the exact 3x3 solve.
__extension__ typedef __int128 i128;
__extension__ typedef unsigned __int128 u128;

inline constexpr int kPixelFracBits = 7;
inline constexpr int32_t kPixelOne = 1 << kPixelFracBits;  // one grey level in pixel_q7
inline constexpr int kQ8 = 8;
inline constexpr int32_t kOneQ8 = 1 << kQ8;
inline constexpr int kQ30 = 30;
inline constexpr int32_t kOneQ30 = 1 << kQ30;
inline constexpr int32_t kOneQ16 = 1 << 16;

// Rounded arithmetic right shift (round half away from zero), for signed values.
constexpr int64_t round_shift(int64_t v, int bits) {
    if (bits <= 0) return v;
    const int64_t half = int64_t{1} << (bits - 1);
    return v >= 0 ? (v + half) >> bits : -((-v + half) >> bits);
}

// Rounded division of signed 128-bit values (round half away from zero). d != 0.
constexpr i128 round_div(i128 n, i128 d) {
    if (d < 0) { n = -n; d = -d; }
    return n >= 0 ? (n + d / 2) / d : -((-n + d / 2) / d);
}

// The same for 64-bit values (no 128-bit division helper call).
constexpr int64_t round_div64(int64_t n, int64_t d) {
    if (d < 0) { n = -n; d = -d; }
    return n >= 0 ? (n + d / 2) / d : -((-n + d / 2) / d);
}

namespace detail {
// floor(sqrt(v)), exact, one result bit per step: the reference the fast form starts from.
constexpr uint64_t isqrt_u64_bitwise(uint64_t v) {
    if (v < 2) return v;
    uint64_t r = 0;
    // Highest power of four not above v.
    uint64_t bit = uint64_t{1} << ((63 - __builtin_clzll(v)) & ~1);
    while (bit != 0) {
        if (v >= r + bit) {
            v -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    return r;
}

// ceil(sqrt(t + 1) x 64) for t in [256, 1024): a start above the root of any value whose ten
// leading bits are t.
struct SqrtStartTable {
    uint16_t q6[768];
};
constexpr SqrtStartTable make_sqrt_start_table() {
    SqrtStartTable table{};
    for (int i = 0; i < 768; ++i) {
        const uint64_t v = static_cast<uint64_t>(i + 257) << 12;
        uint64_t r = isqrt_u64_bitwise(v);
        if (r * r < v) ++r;
        table.q6[i] = static_cast<uint16_t>(r);
    }
    return table;
}
inline constexpr SqrtStartTable kSqrtStart = make_sqrt_start_table();
}  // namespace detail

// floor(sqrt(v)) for v >= 0, exact. The flow solve takes two roots per pixel; the bitwise loop
// cost 32 data-dependent branches each. Here a 10-bit table start (within 0.2 % above the root)
// and Newton steps (each squares the relative error, and an integer Newton step from any x > 0
// lands on or above floor(sqrt(v)), by the AM-GM inequality) leave at most a few steps, which the
// exact square test removes: the result is exact whatever the number of steps, only the number
// of decrements depends on it. Below 2^40 one step leaves the start's 2e-3 at 2e-6 of a root
// below 2^20, so at most 3 decrements (tested exhaustively below 2^26, and at every table
// boundary, square and neighbour of a square over the whole range); above, two steps as before.
// Below 2^32 the step divides in 32 bits (the same quotient, a cheaper division).
constexpr uint64_t isqrt_u64(uint64_t v) {
    if (v < 256) return detail::isqrt_u64_bitwise(v);
    const int bits = 64 - __builtin_clzll(v);
    const int e = bits > 10 ? (bits - 9) & ~1 : 0;  // even, so that v >> e in [256, 1024)
    const uint64_t q6 = detail::kSqrtStart.q6[(v >> e) - 256];
    const int h = e / 2;
    uint64_t x = h >= 6 ? q6 << (h - 6) : (q6 + (uint64_t{1} << (6 - h)) - 1) >> (6 - h);
    if (v < (uint64_t{1} << 32)) {  // then x < 2^17
        x = (x + static_cast<uint32_t>(v) / static_cast<uint32_t>(x)) >> 1;
    } else {
        x = (x + v / x) >> 1;
        if (v >= (uint64_t{1} << 40)) x = (x + v / x) >> 1;
    }
    while (static_cast<u128>(x) * x > v) --x;
    return x;
}

// floor(sqrt(v)) for 128-bit v >= 0, exact (used for eigenvalues of 64-bit normal matrices).
constexpr u128 isqrt_u128(u128 v) {
    if (v < 2) return v;
    u128 r = 0;
    u128 bit = u128{1} << 126;
    while (bit > v) bit >>= 2;
    while (bit != 0) {
        if (v >= r + bit) {
            v -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    return r;
}

// Length of the vector (x, y), same units as x and y, rounded down.
constexpr int32_t hypot_q(int32_t x, int32_t y) {
    const uint64_t xx = static_cast<uint64_t>(static_cast<int64_t>(x) * x);
    const uint64_t yy = static_cast<uint64_t>(static_cast<int64_t>(y) * y);
    return static_cast<int32_t>(isqrt_u64(xx + yy));
}

constexpr int32_t clamp_i32(int32_t v, int32_t lo, int32_t hi) {
    return v < lo ? lo : (v > hi ? hi : v);
}

}  // namespace easecam::algo
