// Kernels shared by the two ways algo/ evaluates the flow estimator (flow.cpp: at every pixel;
// patch_flow.cpp: per patch): the derivative taps, the warp's cubic weights, symmetric rounding.
// Internal to algo/src.
#pragma once

#include <cstdint>

#include "easecam/algo/image.h"

namespace easecam::algo::kernels {

struct Taps {
    int half;          // taps run -half..half
    int32_t p[5];      // prefilter, sums to 256
    int32_t d[5];      // derivative, sum k*d[k] = 256
};
inline constexpr Taps kTaps5 = {2, {9, 64, 110, 64, 9}, {-28, -72, 0, 72, 28}};
inline constexpr Taps kTaps3 = {1, {64, 128, 64, 0, 0}, {-128, 0, 128, 0, 0}};

inline int clampi(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }

// Rounding half away from zero without a branch on the sign (derivative and increment signs are
// random, so a branch mispredicts about half the time): with m = 0 or -1 for v >= 0 or v < 0,
// (v ^ m) - m = |v| and (r ^ m) - m = r with v's sign, so these are v >= 0 ? (v + h) >> b :
// -((-v + h) >> b) and n >= 0 ? (n + d/2) / d : -((-n + d/2) / d), value for value.
inline int32_t round_shift_sym32(int32_t v, int b) {
    const int32_t m = v >> 31;
    const int32_t r = (((v ^ m) - m) + (int32_t{1} << (b - 1))) >> b;
    return (r ^ m) - m;
}
inline int64_t round_shift_sym64(int64_t v, int b) {
    const int64_t m = v >> 63;
    const int64_t r = (((v ^ m) - m) + (int64_t{1} << (b - 1))) >> b;
    return (r ^ m) - m;
}
inline int64_t round_div_sym(int64_t n, int64_t d) {  // d > 0
    const int64_t m = n >> 63;
    const int64_t r = (((n ^ m) - m) + d / 2) / d;
    return (r ^ m) - m;
}

struct Box {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // [x0, x1) x [y0, y1)
    int w() const { return x1 - x0; }
    int h() const { return y1 - y0; }
};

// A region (full-resolution coordinates) at `level`, grown by `margin` level pixels and
// clipped to the level's lw x lh; the whole level when `full`.
inline Box level_box(Rect region, int level, int margin, int lw, int lh, bool full) {
    if (full) return {0, 0, lw, lh};
    const int s = 1 << level;
    Box b;
    b.x0 = clampi((region.x >> level) - margin, 0, lw);
    b.y0 = clampi((region.y >> level) - margin, 0, lh);
    b.x1 = clampi(((region.x + region.w + s - 1) >> level) + margin, 0, lw);
    b.y1 = clampi(((region.y + region.h + s - 1) >> level) + margin, 0, lh);
    if (b.x1 <= b.x0) b.x1 = b.x0 + 1 <= lw ? b.x0 + 1 : lw;
    if (b.y1 <= b.y0) b.y1 = b.y0 + 1 <= lh ? b.y0 + 1 : lh;
    return b;
}

// Catmull-Rom cubic weights for a fraction t/256, in Q10, summing to exactly 1024. A cubic
// keeps the warped frames as sharp as the unwarped centre frame; bilinear interpolation would
// blur them by an amount that depends on the fraction, which reads as motion.
struct CubicWeights {
    int16_t w[256][4];
};
constexpr CubicWeights make_cubic_weights() {
    CubicWeights cw{};
    for (int i = 0; i < 256; ++i) {
        const int64_t t = i;                      // Q8
        const int64_t t2 = t * t, t3 = t2 * t;    // Q16, Q24
        // 2*w in Q24: w-1 = (-t^3 + 2t^2 - t)/2, w1 = (-3t^3 + 4t^2 + t)/2, w2 = (t^3 - t^2)/2.
        const int64_t a = -t3 + 2 * (t2 << 8) - (t << 16);
        const int64_t c = -3 * t3 + 4 * (t2 << 8) + (t << 16);
        const int64_t d = t3 - (t2 << 8);
        // Q24 x 2 -> Q10: divide by 2^15 with rounding.
        auto q10 = [](int64_t v) { return static_cast<int16_t>(v >= 0 ? (v + (1 << 14)) >> 15 : -((-v + (1 << 14)) >> 15)); };
        cw.w[i][0] = q10(a);
        cw.w[i][2] = q10(c);
        cw.w[i][3] = q10(d);
        cw.w[i][1] = static_cast<int16_t>(1024 - cw.w[i][0] - cw.w[i][2] - cw.w[i][3]);
    }
    return cw;
}
inline constexpr CubicWeights kCubic = make_cubic_weights();

}  // namespace easecam::algo::kernels
