// Dense flow with an illumination term (docs/algorithm.md, "Per frame"), solved exactly in integers.
//
// Per level, coarse to fine, and per warping iteration:
//  1. warp the stack: frame t+k is sampled at x + k*d(x), d the current flow (Catmull-Rom
//     cubic, Q8 positions), so only a small residual motion is left for the gradient constraint;
//  2. derivatives of the warped stack with matched 5-tap filters (Farid & Simoncelli 2004):
//     prefilter p = [9 64 110 64 9]/256 and derivative d = [-28 -72 0 72 28]/256, the integer
//     forms of their 5-tap pair. A derivative taken with its matched prefilter in the other
//     dimensions has the same frequency response as the signal it is compared with, which keeps
//     the gradient direction right for sub-pixel and high-frequency motion (central differences
//     bias it). N = 3 uses the binomial pair [1 2 1]/4, [-1 0 1]/2 in time;
//  3. per pixel, the normal equations of E = sum (fx*u + fy*v + ft - f*w)^2 over L x M pixels,
//     solved exactly in 128-bit integers for the increment (du, dv, w): the illumination
//     unknowns by a Schur complement, then the 2x2 system in closed form;
//  4. reliability: the predicted standard error of (du, dv) from the residual and the smallest
//     eigenvalue of the (u, v) normal matrix once w is eliminated; vectors above the limit are
//     replaced by the mean of reliable neighbours (5x5), or keep the coarser estimate.
// Each level starts from twice the coarser flow; the levels above 0 that are not the coarsest
// (nor, with the affine model, the two-model level below it) also from their own flow of the
// previous frame, and the coarsest from zero and a block search too (see estimate_flow).
#include "easecam/algo/flow.h"

#include "easecam/algo/fixed_point.h"
#include "flow_kernels.h"

namespace easecam::algo {

namespace {

using namespace kernels;

// Cubic sample of a pixel_q7 level at a Q8 position, clamped to the image.
[[gnu::always_inline]] inline int32_t sample_q7(ImageView<const int16_t> img, int32_t xq, int32_t yq) {
    xq = clamp_i32(xq, 0, (img.width - 1) << kQ8);
    yq = clamp_i32(yq, 0, (img.height - 1) << kQ8);
    const int ix = xq >> kQ8, iy = yq >> kQ8;
    const int16_t* wx = kCubic.w[xq & 0xff];
    const int16_t* wy = kCubic.w[yq & 0xff];
    // Inside (1 <= ix <= width - 3, the same for iy): no clamping. One unsigned compare each.
    if (static_cast<unsigned>(ix - 1) < static_cast<unsigned>(img.width - 3) &&
        static_cast<unsigned>(iy - 1) < static_cast<unsigned>(img.height - 3)) {
        const int16_t* r = img.row(iy - 1) + (ix - 1);
        const long s = img.stride;
        const int32_t w0 = wx[0], w1 = wx[1], w2 = wx[2], w3 = wx[3];
        auto h = [=](const int16_t* q) { return (q[0] * w0 + q[1] * w1 + q[2] * w2 + q[3] * w3 + 512) >> 10; };
        const int32_t acc = h(r) * wy[0] + h(r + s) * wy[1] + h(r + 2 * s) * wy[2] + h(r + 3 * s) * wy[3];
        return (acc + 512) >> 10;
    }
    int xs[4];
    for (int i = 0; i < 4; ++i) xs[i] = clampi(ix - 1 + i, 0, img.width - 1);
    int32_t acc = 0;
    for (int j = 0; j < 4; ++j) {
        const int16_t* r = img.row(clampi(iy - 1 + j, 0, img.height - 1));
        const int32_t h = r[xs[0]] * wx[0] + r[xs[1]] * wx[1] + r[xs[2]] * wx[2] + r[xs[3]] * wx[3];
        acc += ((h + 512) >> 10) * wy[j];
    }
    return (acc + 512) >> 10;
}

// Bilinear sample of a flow plane at a level-of-its-own position (x/2, y/2 from the finer
// level), clamped to the rectangle where that plane is valid.
inline int32_t upsample_q8(ImageView<const int32_t> plane, const Box& valid, int x, int y) {
    const int cx = clampi(x >> 1, valid.x0, valid.x1 - 1);
    const int cy = clampi(y >> 1, valid.y0, valid.y1 - 1);
    const int cx1 = (x & 1) && cx + 1 < valid.x1 ? cx + 1 : cx;
    const int cy1 = (y & 1) && cy + 1 < valid.y1 ? cy + 1 : cy;
    const int32_t s = plane.at(cx, cy) + plane.at(cx1, cy) + plane.at(cx, cy1) + plane.at(cx1, cy1);
    return s / 2;  // mean of four, times two for the finer scale
}

inline int bit_length(uint64_t v) { return v == 0 ? 0 : 64 - __builtin_clzll(v); }

inline uint64_t abs_u64(int64_t v) { return v < 0 ? static_cast<uint64_t>(-v) : static_cast<uint64_t>(v); }

using namespace detail;
constexpr int kBaseTerms = kTT + 1;


using Solution = NormalSolution;

inline int bit_length_u128(u128 v) {
    const uint64_t hi = static_cast<uint64_t>(v >> 64);
    return hi != 0 ? 64 + bit_length(hi) : bit_length(static_cast<uint64_t>(v));
}
inline u128 abs_u128(i128 v) { return v < 0 ? static_cast<u128>(-v) : static_cast<u128>(v); }

// Solves one pixel's normal equations for (du, dv) and k illumination unknowns: none (k = 0),
// the paper's uniform w (k = 1), or an affine w0 + wx*dx + wy*dy over the neighbourhood
// (k = 3: a shadow edge or a spotlight's flank changes brightness unevenly within 5x5 pixels).
// The illumination unknowns are eliminated exactly (Schur complement with the adjugate in 128-bit
// integers), leaving the 2x2 system M [du dv] = r; M is also what the reliability index uses:
// its smallest eigenvalue is the texture left once illumination has taken its share.
// The shifts below depend only on bit lengths: the bit length of the largest magnitude among
// several values is the bit length of their bitwise OR, which needs no compare chain.
template <int K>
Solution solve_pixel_k(const int64_t* raw, int n, int xc, int yc, int32_t noise_q7, int32_t max_step_q8) {
    const Solution bad{0, 0, kUnreliable};
    // Sums of the model's coefficient products: g0 = fx, g1 = fy, basis phi = {1, dx, dy}.
    int64_t sg[2][3];      // sum g_i * f * phi_j
    int64_t sff[3][3];     // sum f^2 * phi_j * phi_l
    int64_t sft[3];        // sum f * ft * phi_j
    sg[0][0] = raw[kXF];
    sg[1][0] = raw[kYF];
    sff[0][0] = raw[kFF];
    sft[0] = raw[kFT];
    // Normalise: the largest sum below 2^28 keeps every 128-bit product below 2^120.
    uint64_t mx = 0;
    for (int i = 0; i < kBaseTerms; ++i) mx |= abs_u64(raw[i]);
    if constexpr (K == 3) {
        const int64_t X = xc, Y = yc;
        sg[0][1] = raw[kXFx] - X * raw[kXF];
        sg[0][2] = raw[kXFy] - Y * raw[kXF];
        sg[1][1] = raw[kYFx] - X * raw[kYF];
        sg[1][2] = raw[kYFy] - Y * raw[kYF];
        sff[0][1] = sff[1][0] = raw[kFFx] - X * raw[kFF];
        sff[0][2] = sff[2][0] = raw[kFFy] - Y * raw[kFF];
        sff[1][1] = raw[kFFxx] - 2 * X * raw[kFFx] + X * X * raw[kFF];
        sff[2][2] = raw[kFFyy] - 2 * Y * raw[kFFy] + Y * Y * raw[kFF];
        sff[1][2] = sff[2][1] = raw[kFFxy] - X * raw[kFFy] - Y * raw[kFFx] + X * Y * raw[kFF];
        sft[1] = raw[kFTx] - X * raw[kFT];
        sft[2] = raw[kFTy] - Y * raw[kFT];
        mx |= abs_u64(sg[0][1]) | abs_u64(sg[0][2]) | abs_u64(sg[1][1]) | abs_u64(sg[1][2]) | abs_u64(sft[1]) |
              abs_u64(sft[2]) | abs_u64(sff[0][1]) | abs_u64(sff[0][2]) | abs_u64(sff[1][1]) | abs_u64(sff[2][2]) |
              abs_u64(sff[1][2]);
    }
    const int shift = bit_length(mx) > 28 ? bit_length(mx) - 28 : 0;
    // Every sum is now below 2^28 in magnitude; the elimination below runs in 64-bit integers,
    // with two renormalising shifts (s1 on adj(R), s2 on det(R) and Q adj(R)) that keep each
    // product below 2^62 and drop only bits beyond the 30th significant one.
    const int64_t sxx = raw[kXX] >> shift, sxy = raw[kXY] >> shift, syy = raw[kYY] >> shift;
    const int64_t sxt = raw[kXT] >> shift, syt = raw[kYT] >> shift, stt = raw[kTT] >> shift;
    const int64_t noise = (static_cast<int64_t>(noise_q7) * noise_q7 * n) >> shift;
    int64_t det_r, m11, m12, m22, r1, r2;
    i128 wnum = 0;  // b_w^T adj(R) b_w, scaled like det(R)
    if constexpr (K == 3) {
        // The k = 3 elimination below written out in scalars (R is symmetric, and so is adj(R));
        // the same products and sums as the loops of the k < 3 path.
        const int64_t q00 = -(sg[0][0] >> shift), q01 = -(sg[0][1] >> shift), q02 = -(sg[0][2] >> shift);
        const int64_t q10 = -(sg[1][0] >> shift), q11 = -(sg[1][1] >> shift), q12 = -(sg[1][2] >> shift);
        const int64_t b0 = sft[0] >> shift, b1 = sft[1] >> shift, b2 = sft[2] >> shift;
        const int64_t r00 = sff[0][0] >> shift, r01 = sff[0][1] >> shift, r02 = sff[0][2] >> shift;
        const int64_t r11 = sff[1][1] >> shift, r12 = sff[1][2] >> shift, r22 = sff[2][2] >> shift;
        // adj(R) and det(R), both scaled by 2^-s1 (their ratio is what matters).
        int64_t a00 = r11 * r22 - r12 * r12;
        int64_t a01 = r02 * r12 - r01 * r22;
        int64_t a02 = r01 * r12 - r02 * r11;
        int64_t a11 = r00 * r22 - r02 * r02;
        int64_t a12 = r02 * r01 - r00 * r12;
        int64_t a22 = r00 * r11 - r01 * r01;
        const uint64_t big_adj =
            abs_u64(a00) | abs_u64(a01) | abs_u64(a02) | abs_u64(a11) | abs_u64(a12) | abs_u64(a22);
        const int s1 = bit_length(big_adj) > 30 ? bit_length(big_adj) - 30 : 0;
        a00 >>= s1;
        a01 >>= s1;
        a02 >>= s1;
        a11 >>= s1;
        a12 >>= s1;
        a22 >>= s1;
        det_r = r00 * a00 + r01 * a01 + r02 * a02;
        if (det_r <= 0) return bad;
        // Q adj(R) and adj(R) b_w (column l: sum over j of row j's entries times adj[j][l]).
        const int64_t qa00 = q00 * a00 + q01 * a01 + q02 * a02;
        const int64_t qa01 = q00 * a01 + q01 * a11 + q02 * a12;
        const int64_t qa02 = q00 * a02 + q01 * a12 + q02 * a22;
        const int64_t qa10 = q10 * a00 + q11 * a01 + q12 * a02;
        const int64_t qa11 = q10 * a01 + q11 * a11 + q12 * a12;
        const int64_t qa12 = q10 * a02 + q11 * a12 + q12 * a22;
        const int64_t tb0 = b0 * a00 + b1 * a01 + b2 * a02;
        const int64_t tb1 = b0 * a01 + b1 * a11 + b2 * a12;
        const int64_t tb2 = b0 * a02 + b1 * a12 + b2 * a22;
        const uint64_t big_d = abs_u64(det_r) | abs_u64(qa00) | abs_u64(qa01) | abs_u64(qa02) | abs_u64(qa10) |
                               abs_u64(qa11) | abs_u64(qa12);
        const int s2 = bit_length(big_d) > 30 ? bit_length(big_d) - 30 : 0;
        det_r >>= s2;
        if (det_r <= 0) return bad;
        // M~ = P det(R) - Q adj(R) Q^T, r~ = b_uv det(R) - Q adj(R) b_w (both = det(R) x the true),
        // with det(R) and Q adj(R) scaled by 2^-s2 to 30 bits.
        const int64_t c00 = qa00 >> s2, c01 = qa01 >> s2, c02 = qa02 >> s2;
        const int64_t c10 = qa10 >> s2, c11 = qa11 >> s2, c12 = qa12 >> s2;
        m11 = sxx * det_r - c00 * q00 - c01 * q01 - c02 * q02;
        m12 = sxy * det_r - c00 * q10 - c01 * q11 - c02 * q12;
        m22 = syy * det_r - c10 * q10 - c11 * q11 - c12 * q12;
        r1 = -sxt * det_r - c00 * b0 - c01 * b1 - c02 * b2;
        r2 = -syt * det_r - c10 * b0 - c11 * b1 - c12 * b2;
        wnum = (static_cast<i128>(tb0) * b0 + static_cast<i128>(tb1) * b1 + static_cast<i128>(tb2) * b2) >> s2;
    } else {  // k = 0 or 1
        int64_t q[2][3], rm[3][3], bw[3];
        for (int j = 0; j < K; ++j) {
            q[0][j] = -(sg[0][j] >> shift);
            q[1][j] = -(sg[1][j] >> shift);
            bw[j] = sft[j] >> shift;
            for (int l = 0; l < K; ++l) rm[j][l] = sff[j][l] >> shift;
        }

        // adj(R) and det(R), both scaled by 2^-s1 (their ratio is what matters).
        int64_t adj[3][3] = {};
        det_r = 1;
        if constexpr (K == 1) {
            adj[0][0] = 1;
            det_r = rm[0][0];
        }
        if (det_r <= 0) return bad;
        // M~ = P det(R) - Q adj(R) Q^T,  r~ = b_uv det(R) - Q adj(R) b_w  (both = det(R) x the true),
        // with det(R) and Q adj(R) scaled by 2^-s2 to 30 bits.
        int64_t qa[2][3] = {};
        int64_t tb[3] = {};  // adj(R) b_w, for the residual
        for (int l = 0; l < K; ++l)
            for (int j = 0; j < K; ++j) {
                qa[0][l] += q[0][j] * adj[j][l];
                qa[1][l] += q[1][j] * adj[j][l];
                tb[l] += bw[j] * adj[j][l];
            }
        uint64_t big_d = abs_u64(det_r);
        for (int l = 0; l < K; ++l) big_d |= abs_u64(qa[0][l]) | abs_u64(qa[1][l]);
        const int s2 = bit_length(big_d) > 30 ? bit_length(big_d) - 30 : 0;
        det_r >>= s2;
        if (det_r <= 0) return bad;
        m11 = sxx * det_r;
        m12 = sxy * det_r;
        m22 = syy * det_r;
        r1 = -sxt * det_r;
        r2 = -syt * det_r;
        for (int l = 0; l < K; ++l) {
            const int64_t a0 = qa[0][l] >> s2, a1 = qa[1][l] >> s2;
            m11 -= a0 * q[0][l];
            m12 -= a0 * q[1][l];
            m22 -= a1 * q[1][l];
            r1 -= a0 * bw[l];
            r2 -= a1 * bw[l];
        }
        for (int l = 0; l < K; ++l) wnum += static_cast<i128>(tb[l]) * bw[l];
        wnum >>= s2;
    }
    // Scale M~ and r~ down to 30 bits for the 2x2 solve (the common factor cancels), so that
    // the solve and the eigenvalue run in 64-bit arithmetic.
    const uint64_t big = abs_u64(m11) | abs_u64(m12) | abs_u64(m22) | abs_u64(r1) | abs_u64(r2);
    const int t = bit_length(big) > 30 ? bit_length(big) - 30 : 0;
    const int64_t n11 = m11 >> t, n12 = m12 >> t;
    const int64_t n22 = m22 >> t;
    const int64_t q1 = r1 >> t, q2 = r2 >> t;
    const int64_t det2 = n11 * n22 - n12 * n12;
    if (det2 <= 0 || n11 <= 0) return bad;
    // x = adj(n) q / det2 in Q8; det2 >> 8 keeps the product inside 64 bits.
    const int64_t du_num = n22 * q1 - n12 * q2, dv_num = n11 * q2 - n12 * q1;
    int64_t du, dv;
    if (det2 >= (int64_t{1} << 24)) {
        du = round_div_sym(du_num, det2 >> kQ8);  // det2 >> 8 >= 2^16 > 0
        dv = round_div_sym(dv_num, det2 >> kQ8);
    } else {
        du = round_div_sym(du_num * kOneQ8, det2);  // det2 > 0
        dv = round_div_sym(dv_num * kOneQ8, det2);
    }
    // An increment larger than the step allowed at this level means the linearisation does not
    // hold here (occlusion, a motion boundary): the coarser estimate was already closer.
    if (du > max_step_q8 || du < -max_step_q8 || dv > max_step_q8 || dv < -max_step_q8) return bad;

    const int64_t half_tr = (n11 + n22) / 2;
    const int64_t half_diff = (n11 - n22) / 2;
    const uint64_t disc = static_cast<uint64_t>(half_diff * half_diff + n12 * n12);
    // lmin = det / lmax: no cancellation, unlike tr/2 - sqrt(disc), for a near-aperture patch.
    const int64_t lmax_n = half_tr + static_cast<int64_t>(isqrt_u64(disc));
    if (lmax_n <= 0) return bad;
    const int64_t lmin_n = det2 / lmax_n;
    if (lmin_n <= 0) return bad;
    const int64_t qx = q1 * du + q2 * dv;  // r^T x, in units of n, Q8
    i128 e_det = static_cast<i128>(stt) * det_r - wnum - ((static_cast<i128>(qx) << t) >> kQ8);
    if (e_det < 0) e_det = 0;
    const i128 var_num = e_det + static_cast<i128>(noise) * det_r;
    const i128 var_den = (static_cast<i128>(lmin_n) * n) << t;
    const int sw = bit_length_u128(abs_u128(var_num) | abs_u128(var_den));
    const int drop = sw > 46 ? sw - 46 : 0;  // leave room for the Q16 scale in 64 bits
    const int64_t vden = static_cast<int64_t>(var_den >> drop);
    if (vden <= 0) return {static_cast<int32_t>(du), static_cast<int32_t>(dv), kUnreliable - 1};
    const int64_t var_q16 = (static_cast<int64_t>(var_num >> drop) << 16) / vden;
    if (var_q16 > (int64_t{1} << 40)) return {static_cast<int32_t>(du), static_cast<int32_t>(dv), kUnreliable - 1};
    const int32_t unc = static_cast<int32_t>(isqrt_u64(static_cast<uint64_t>(var_q16)));
    return {static_cast<int32_t>(du), static_cast<int32_t>(dv), unc};
}

Solution solve_pixel(const int64_t* raw, int n, int xc, int yc, const FlowConfig& cfg, int32_t max_step_q8) {
    switch (cfg.illumination) {
        case Illumination::kNone: return solve_pixel_k<0>(raw, n, xc, yc, cfg.constraint_noise_q7, max_step_q8);
        case Illumination::kUniform: return solve_pixel_k<1>(raw, n, xc, yc, cfg.constraint_noise_q7, max_step_q8);
        default: return solve_pixel_k<3>(raw, n, xc, yc, cfg.constraint_noise_q7, max_step_q8);
    }
}

struct LevelContext {
    const PyramidRing* ring;
    const FlowConfig* cfg;
    const Taps* taps_t;
    int level;
    Box a;  // working rectangle at this level
    int32_t max_step_q8;  // largest increment one solve may make at this level
};

// Steps 1 and 2: warped stack, temporal filters, then the separable spatial filters.
// kHalf = 2: the 5-tap pair p = [9 64 110 64 9], d = [-28 -72 0 72 28]; kHalf = 1: the 3-tap
// pair [64 128 64], [-128 0 128] (kTaps5, kTaps3), written out with their symmetry (exact
// integer sums, so the same values as the tap-by-tap loops).
template <int kHalf>
[[gnu::noinline]] void derivatives_t(const LevelContext& c, FlowWorkspace& w) {
    const Box& a = c.a;
    const int aw = a.w();
    ImageView<const int16_t> img[5];
    for (int k = -kHalf; k <= kHalf; ++k) img[k + kHalf] = c.ring->at(k).level(c.level);
    for (int y = a.y0; y < a.y1; ++y) {
        int32_t* srow = w.smooth_t.data() + static_cast<long>(y - a.y0) * aw - a.x0;
        int32_t* trow = w.deriv_t.data() + static_cast<long>(y - a.y0) * aw - a.x0;
        const int32_t* urow = w.warp_u.data() + static_cast<long>(y - a.y0) * aw - a.x0;
        const int32_t* vrow = w.warp_v.data() + static_cast<long>(y - a.y0) * aw - a.x0;
        const int16_t* crow = img[kHalf].row(y);
        const int32_t yq = y << kQ8;
        for (int x = a.x0; x < a.x1; ++x) {
            const int32_t xq = x << kQ8;
            const int32_t u = urow[x], v = vrow[x];
            const int32_t s0 = crow[x];
            const int32_t sm1 = sample_q7(img[kHalf - 1], xq - u, yq - v);
            const int32_t sp1 = sample_q7(img[kHalf + 1], xq + u, yq + v);
            int32_t sa, ta;
            if constexpr (kHalf == 2) {
                const int32_t sm2 = sample_q7(img[0], xq - 2 * u, yq - 2 * v);
                const int32_t sp2 = sample_q7(img[4], xq + 2 * u, yq + 2 * v);
                sa = 9 * (sm2 + sp2) + 64 * (sm1 + sp1) + 110 * s0;
                ta = 28 * (sp2 - sm2) + 72 * (sp1 - sm1);
            } else {
                sa = 64 * (sm1 + sp1) + 128 * s0;
                ta = 128 * (sp1 - sm1);
            }
            srow[x] = (sa + 128) >> 8;
            trow[x] = round_shift_sym32(ta, 8);
        }
    }
    // The spatial passes run in 32 bits: their inputs are filtered pixel_q7 samples (below 2^16
    // in magnitude, cubic overshoot included) and each tap set sums to at most 256 in magnitude,
    // so no sum reaches 2^25.
    const Taps& sp = kTaps5;
    const int ah = a.h();
    auto shift8 = [](int32_t v) { return round_shift_sym32(v, 8); };
    static_assert(kTaps5.p[0] == 9 && kTaps5.p[1] == 64 && kTaps5.p[2] == 110 && kTaps5.p[3] == 64 &&
                  kTaps5.p[4] == 9 && kTaps5.d[0] == -28 && kTaps5.d[1] == -72 && kTaps5.d[2] == 0 &&
                  kTaps5.d[3] == 72 && kTaps5.d[4] == 28, "pre5 and der5 are kTaps5");
    auto pre5 = [](int32_t a0, int32_t a1, int32_t a2, int32_t a3, int32_t a4) {
        return 9 * (a0 + a4) + 64 * (a1 + a3) + 110 * a2;
    };
    auto der5 = [](int32_t a0, int32_t a1, int32_t a3, int32_t a4) { return 28 * (a4 - a0) + 72 * (a3 - a1); };
    // Horizontal pass (replicating the working rectangle's edge).
    for (int y = 0; y < ah; ++y) {
        const int32_t* srow = w.smooth_t.data() + static_cast<long>(y) * aw;
        const int32_t* trow = w.deriv_t.data() + static_cast<long>(y) * aw;
        int32_t* o1 = w.hx_s.data() + static_cast<long>(y) * aw;
        int32_t* o2 = w.hdx_s.data() + static_cast<long>(y) * aw;
        int32_t* o3 = w.hx_t.data() + static_cast<long>(y) * aw;
        auto at_edge = [&](int x) {
            int32_t ps = 0, ds = 0, pt = 0;
            for (int i = -2; i <= 2; ++i) {
                const int xi = clampi(x + i, 0, aw - 1);
                ps += sp.p[i + 2] * srow[xi];
                ds += sp.d[i + 2] * srow[xi];
                pt += sp.p[i + 2] * trow[xi];
            }
            o1[x] = shift8(ps);
            o2[x] = shift8(ds);
            o3[x] = shift8(pt);
        };
        const int inner_end = aw - 2 > 2 ? aw - 2 : 2;
        for (int x = 0; x < 2 && x < aw; ++x) at_edge(x);
        for (int x = 2; x < inner_end; ++x) {
            const int32_t* s5 = srow + x - 2;
            const int32_t* t5 = trow + x - 2;
            o1[x] = shift8(pre5(s5[0], s5[1], s5[2], s5[3], s5[4]));
            o2[x] = shift8(der5(s5[0], s5[1], s5[3], s5[4]));
            o3[x] = shift8(pre5(t5[0], t5[1], t5[2], t5[3], t5[4]));
        }
        for (int x = inner_end; x < aw; ++x) at_edge(x);
    }
    // Vertical pass.
    for (int y = 0; y < ah; ++y) {
        const int32_t* r1[5];
        const int32_t* r2[5];
        const int32_t* r3[5];
        for (int j = -2; j <= 2; ++j) {
            const long off = static_cast<long>(clampi(y + j, 0, ah - 1)) * aw;
            r1[j + 2] = w.hx_s.data() + off;
            r2[j + 2] = w.hdx_s.data() + off;
            r3[j + 2] = w.hx_t.data() + off;
        }
        int32_t* of = w.f.data() + static_cast<long>(y) * aw;
        int32_t* ofx = w.fx.data() + static_cast<long>(y) * aw;
        int32_t* ofy = w.fy.data() + static_cast<long>(y) * aw;
        int32_t* oft = w.ft.data() + static_cast<long>(y) * aw;
        for (int x = 0; x < aw; ++x) {
            of[x] = shift8(pre5(r1[0][x], r1[1][x], r1[2][x], r1[3][x], r1[4][x]));
            ofx[x] = shift8(pre5(r2[0][x], r2[1][x], r2[2][x], r2[3][x], r2[4][x]));
            ofy[x] = shift8(der5(r1[0][x], r1[1][x], r1[3][x], r1[4][x]));
            oft[x] = shift8(pre5(r3[0][x], r3[1][x], r3[2][x], r3[3][x], r3[4][x]));
        }
    }
}

void derivatives(const LevelContext& c, FlowWorkspace& w) {
    static_assert(kTaps3.half == 1 && kTaps3.p[0] == 64 && kTaps3.p[1] == 128 && kTaps3.p[2] == 64 &&
                  kTaps3.d[0] == -128 && kTaps3.d[1] == 0 && kTaps3.d[2] == 128 && kTaps5.half == 2,
                  "derivatives_t writes these taps out");
    if (c.taps_t->half == 2)
        derivatives_t<2>(c, w);
    else
        derivatives_t<1>(c, w);
}

// The flow the stack is warped with: the current estimate smoothed with the binomial
// [1 4 6 4 1]/16 in x and y. Warping with a rough field would put the roughness's own
// derivatives into fx, fy and ft and make each iteration noisier than the last; solving for
// the increment over a smooth warp keeps the iterations converging.
[[gnu::noinline]] void smooth_warp(const LevelContext& c, ImageView<const int32_t> u, ImageView<const int32_t> v,
                 FlowWorkspace& w) {
    const Box& a = c.a;
    const int aw = a.w(), ah = a.h();
    // [1 4 6 4 1] in 64 bits (exact sums: the same value whatever the grouping).
    auto b5 = [](int64_t a0, int64_t a1, int64_t a2, int64_t a3, int64_t a4) {
        return static_cast<int32_t>(round_shift_sym64(a0 + a4 + 4 * (a1 + a3) + 6 * a2, 4));
    };
    const int inner_end = aw - 2 > 2 ? aw - 2 : 2;
    for (int pass = 0; pass < 2; ++pass) {
        ImageView<const int32_t> src = pass == 0 ? u : v;
        int32_t* tmp = w.hx_s.data();
        int32_t* out = pass == 0 ? w.warp_u.data() : w.warp_v.data();
        for (int y = 0; y < ah; ++y) {
            const int32_t* r = src.row(a.y0 + y) + a.x0;
            int32_t* t = tmp + static_cast<long>(y) * aw;
            auto at_edge = [&](int x) {
                return b5(r[clampi(x - 2, 0, aw - 1)], r[clampi(x - 1, 0, aw - 1)], r[x], r[clampi(x + 1, 0, aw - 1)],
                          r[clampi(x + 2, 0, aw - 1)]);
            };
            for (int x = 0; x < 2 && x < aw; ++x) t[x] = at_edge(x);
            for (int x = 2; x < inner_end; ++x) t[x] = b5(r[x - 2], r[x - 1], r[x], r[x + 1], r[x + 2]);
            for (int x = inner_end; x < aw; ++x) t[x] = at_edge(x);
        }
        for (int y = 0; y < ah; ++y) {
            const int32_t* t[5];
            for (int j = -2; j <= 2; ++j) t[j + 2] = tmp + static_cast<long>(clampi(y + j, 0, ah - 1)) * aw;
            int32_t* o = out + static_cast<long>(y) * aw;
            for (int x = 0; x < aw; ++x) o[x] = b5(t[0][x], t[1][x], t[2][x], t[3][x], t[4][x]);
        }
    }
}

// Column sums: the ten products, and with the affine model their five moments in y. A moment in
// x needs no column sum of its own: over one column x is a constant, so its column sum is x
// times the product's (fx f x = x * fx f, f^2 x y = x * f^2 y, ...), formed as the box slides.
// All sums are exact integers, so the box sums are the same whichever way they are formed.
template <bool kAffineTerms, bool kAdd>
void accumulate_row(FlowWorkspace& w, int row, int aw) {
    const long off = static_cast<long>(row) * aw;
    const int32_t* f = w.f.data() + off;
    const int32_t* fx = w.fx.data() + off;
    const int32_t* fy = w.fy.data() + off;
    const int32_t* ft = w.ft.data() + off;
    auto& cs = w.column_sums;
    const int64_t y = row;
    auto upd = [](int64_t& s, int64_t v) {
        if constexpr (kAdd)
            s += v;
        else
            s -= v;
    };
    for (int x = 0; x < aw; ++x) {
        const int64_t a = fx[x], b = fy[x], g = f[x], t = ft[x];
        const std::size_t i = static_cast<std::size_t>(x);
        const int64_t xf = a * g, yf = b * g, ff = g * g, ftf = g * t;
        upd(cs[i][kXX], a * a);
        upd(cs[i][kXY], a * b);
        upd(cs[i][kYY], b * b);
        upd(cs[i][kXF], xf);
        upd(cs[i][kYF], yf);
        upd(cs[i][kFF], ff);
        upd(cs[i][kXT], a * t);
        upd(cs[i][kYT], b * t);
        upd(cs[i][kFT], ftf);
        upd(cs[i][kTT], t * t);
        if constexpr (kAffineTerms) {
            const int64_t ffy = ff * y;
            upd(cs[i][kXFy], xf * y);
            upd(cs[i][kYFy], yf * y);
            upd(cs[i][kFFy], ffy);
            upd(cs[i][kFTy], ftf * y);
            upd(cs[i][kFFyy], ffy * y);
        }
    }
}

// Adds (kAdd) or removes column c of the column sums to the box sums.
template <bool kAffineTerms, bool kAdd>
inline void slide_column(const FlowWorkspace& w, int c, int64_t* box) {
    const auto& cs = w.column_sums;
    const std::size_t i = static_cast<std::size_t>(c);
    auto upd = [&box](int k, int64_t v) {
        if constexpr (kAdd)
            box[k] += v;
        else
            box[k] -= v;
    };
    for (int k = 0; k < kBaseTerms; ++k) upd(k, cs[i][static_cast<std::size_t>(k)]);
    if constexpr (kAffineTerms) {
        const int64_t X = c;
        const int64_t xff = X * cs[i][kFF];
        upd(kXFy, cs[i][kXFy]);
        upd(kYFy, cs[i][kYFy]);
        upd(kFFy, cs[i][kFFy]);
        upd(kFTy, cs[i][kFTy]);
        upd(kFFyy, cs[i][kFFyy]);
        upd(kXFx, X * cs[i][kXF]);
        upd(kYFx, X * cs[i][kYF]);
        upd(kFFx, xff);
        upd(kFTx, X * cs[i][kFT]);
        upd(kFFxx, X * xff);
        upd(kFFxy, X * cs[i][kFFy]);
    }
}

// Step 3: box sums of the products over L x M, and the per-pixel solve into du, dv, unc.
template <int K>
[[gnu::noinline]] void solve_level_k(const LevelContext& c, FlowWorkspace& w) {
    constexpr bool affine = K == 3;
    const int aw = c.a.w(), ah = c.a.h();
    const int rl = c.cfg->nbhd_l / 2, rm = c.cfg->nbhd_m / 2;
    const int32_t noise_q7 = c.cfg->constraint_noise_q7;
    for (int x = 0; x < aw; ++x) w.column_sums[static_cast<std::size_t>(x)] = {};
    for (int y = 0; y <= rm && y < ah; ++y) accumulate_row<affine, true>(w, y, aw);
    for (int y = 0; y < ah; ++y) {
        if (y > 0) {
            if (y + rm < ah) accumulate_row<affine, true>(w, y + rm, aw);
            if (y - rm - 1 >= 0) accumulate_row<affine, false>(w, y - rm - 1, aw);
        }
        const int rows = (y + rm < ah ? y + rm : ah - 1) - (y - rm > 0 ? y - rm : 0) + 1;
        int64_t box[FlowWorkspace::kTerms] = {};
        for (int x = 0; x <= rl && x < aw; ++x) slide_column<affine, true>(w, x, box);
        for (int x = 0; x < aw; ++x) {
            if (x > 0) {
                if (x + rl < aw) slide_column<affine, true>(w, x + rl, box);
                if (x - rl - 1 >= 0) slide_column<affine, false>(w, x - rl - 1, box);
            }
            const int cols = (x + rl < aw ? x + rl : aw - 1) - (x - rl > 0 ? x - rl : 0) + 1;
            const Solution s = solve_pixel_k<K>(box, rows * cols, x, y, noise_q7, c.max_step_q8);

            const long i = static_cast<long>(y) * aw + x;
            w.du[static_cast<std::size_t>(i)] = s.du_q8;
            w.dv[static_cast<std::size_t>(i)] = s.dv_q8;
            w.unc[static_cast<std::size_t>(i)] = s.unc_q8;
        }
    }
}

void solve_level(const LevelContext& c, FlowWorkspace& w) {
    switch (c.cfg->illumination) {
        case Illumination::kNone: solve_level_k<0>(c, w); break;
        case Illumination::kUniform: solve_level_k<1>(c, w); break;
        default: solve_level_k<3>(c, w); break;
    }
}

// Step 4: apply reliable increments; replace unreliable vectors from reliable neighbours.
[[gnu::noinline]] void correct_level(const LevelContext& c, FlowWorkspace& w, ImageView<int32_t> u, ImageView<int32_t> v,
                   ImageView<int32_t> unc) {
    const Box& a = c.a;
    const int aw = a.w(), ah = a.h();
    const int32_t limit = reliability_limit_q8(*c.cfg, c.level);
    // Totals of reliable pixels into du/dv (in place); unreliable keep their increment unused.
    for (int y = 0; y < ah; ++y)
        for (int x = 0; x < aw; ++x) {
            const std::size_t i = static_cast<std::size_t>(y * aw + x);
            unc.at(a.x0 + x, a.y0 + y) = w.unc[i];
            if (w.unc[i] <= limit) {
                w.du[i] += w.warp_u[i];
                w.dv[i] += w.warp_v[i];
            }
        }
    // Each unreliable pixel takes the rounded mean of the reliable ones among its 5x5 neighbours
    // (clipped to the box). The sums come from per-column sums over the 5 rows (kept in the
    // column_sums scratch: [x][0] du, [1] dv, [2] count), formed only for rows with an unreliable
    // pixel: exact integer sums, the same as adding the neighbours one by one. The planes u, v
    // are only written here and du, dv, unc only read, so reliable pixels are written in the same
    // pass.
    auto& cs = w.column_sums;
    for (int y = 0; y < ah; ++y) {
        const int32_t* urow = w.unc.data() + static_cast<long>(y) * aw;
        bool any = false;
        for (int x = 0; x < aw; ++x) any |= urow[x] > limit;
        if (any) {
            const int ya = y - 2 > 0 ? y - 2 : 0, yb = y + 2 < ah - 1 ? y + 2 : ah - 1;
            for (int x = 0; x < aw; ++x) {
                int64_t su = 0, sv = 0, n = 0;
                for (int yy = ya; yy <= yb; ++yy) {
                    const std::size_t q = static_cast<std::size_t>(yy * aw + x);
                    const bool ok = w.unc[q] <= limit;
                    su += ok ? w.du[q] : 0;
                    sv += ok ? w.dv[q] : 0;
                    n += ok ? 1 : 0;
                }
                cs[static_cast<std::size_t>(x)][0] = su;
                cs[static_cast<std::size_t>(x)][1] = sv;
                cs[static_cast<std::size_t>(x)][2] = n;
            }
        }
        for (int x = 0; x < aw; ++x) {
            const std::size_t i = static_cast<std::size_t>(y * aw + x);
            if (w.unc[i] <= limit) {
                u.at(a.x0 + x, a.y0 + y) = w.du[i];
                v.at(a.x0 + x, a.y0 + y) = w.dv[i];
                continue;
            }
            int64_t su = 0, sv = 0;
            int n = 0;
            const int xa = x - 2 > 0 ? x - 2 : 0, xb = x + 2 < aw - 1 ? x + 2 : aw - 1;
            for (int xx = xa; xx <= xb; ++xx) {
                su += cs[static_cast<std::size_t>(xx)][0];
                sv += cs[static_cast<std::size_t>(xx)][1];
                n += static_cast<int>(cs[static_cast<std::size_t>(xx)][2]);
            }
            if (n > 0) {
                u.at(a.x0 + x, a.y0 + y) = static_cast<int32_t>(round_div_sym(su, n));
                v.at(a.x0 + x, a.y0 + y) = static_cast<int32_t>(round_div_sym(sv, n));
            } else {  // no reliable neighbour: keep the (smoothed) previous estimate
                u.at(a.x0 + x, a.y0 + y) = w.warp_u[i];
                v.at(a.x0 + x, a.y0 + y) = w.warp_v[i];
            }
        }
    }
}


}  // namespace

namespace detail {
NormalSolution solve_normal_equations(const int64_t* sums, int n, int xc, int yc, const FlowConfig& config,
                                      int32_t max_step_q8) {
    return solve_pixel(sums, n, xc, yc, config, max_step_q8);
}
}  // namespace detail

namespace {

// Copies a plane's working rectangle to a packed buffer, or back.
void save_box(ImageView<const int32_t> plane, const Box& a, int32_t* out) {
    for (int y = a.y0; y < a.y1; ++y)
        for (int x = a.x0; x < a.x1; ++x) *out++ = plane.at(x, y);
}
void load_box(const int32_t* in, const Box& a, ImageView<int32_t> plane) {
    for (int y = a.y0; y < a.y1; ++y)
        for (int x = a.x0; x < a.x1; ++x) plane.at(x, y) = *in++;
}

// Where the packed candidate (cu, cv, cunc) is more reliable than the plane's, it replaces it.
void keep_more_reliable(const Box& a, const int32_t* cu, const int32_t* cv, const int32_t* cunc, ImageView<int32_t> u,
                        ImageView<int32_t> v, ImageView<int32_t> unc) {
    for (int y = a.y0; y < a.y1; ++y)
        for (int x = a.x0; x < a.x1; ++x, ++cu, ++cv, ++cunc)
            if (*cunc < unc.at(x, y)) {
                u.at(x, y) = *cu;
                v.at(x, y) = *cv;
                unc.at(x, y) = *cunc;
            }
}

// A start for the coarsest level from an exhaustive integer search: per pixel the velocity d in
// [-R, R]^2 px/frame whose 5x5 blocks of frames t-1 at x - d and t+1 at x + d differ least (sum
// of absolute differences after removing the blocks' mean difference, so that a brightness
// change does not pull the match). Gradient steps at the coarsest level reach about a pixel;
// the search reaches R, within half a pixel, whatever the texture.
// Writes the box packed row by row (as save_box does) into out_u, out_v.
// Per candidate d, the difference image D = next(x + d) - prev(x - d) (clamped reads, as the
// blocks read them) is formed once over the box and its block margin, in the workspace's hx_s;
// the best cost so far per pixel waits in hdx_s. Both are free scratch here (every pass that
// reads them writes them first), and the coarsest level is at most level 1 (the engine has at
// least 2 levels), so (w + 4) x (h + 4) fits a level-0 plane. The candidates are visited in the
// same order with the same strict comparison, so ties go the same way. The cost fits 32 bits:
// |diff| < 2^16, so |diff - mean| < 2^17, 25 of them < 2^22, times 64 plus 8 below 2^29.
[[gnu::noinline]] void block_search_start(const PyramidRing& ring, int level, const Box& a, FlowWorkspace& work,
                                          int32_t* out_u, int32_t* out_v) {
    constexpr int kR = 2, kB = 2, kN = (2 * kB + 1) * (2 * kB + 1);
    const ImageView<const int16_t> prev = ring.at(-1).level(level), next = ring.at(1).level(level);
    const int w = prev.width, h = prev.height;
    const int aw = a.w(), ah = a.h();
    const int dw = aw + 2 * kB, dh = ah + 2 * kB;
    int32_t* d = work.hx_s.data();
    int32_t* best = work.hdx_s.data();
    for (int i = 0; i < aw * ah; ++i) best[i] = INT32_MAX;
    for (int dv = -kR; dv <= kR; ++dv)
        for (int du = -kR; du <= kR; ++du) {
            for (int Y = 0; Y < dh; ++Y) {
                const int y = a.y0 - kB + Y;
                const int16_t* pr = prev.row(clampi(y - dv, 0, h - 1));
                const int16_t* nr = next.row(clampi(y + dv, 0, h - 1));
                int32_t* drow = d + static_cast<long>(Y) * dw;
                for (int X = 0; X < dw; ++X) {
                    const int x = a.x0 - kB + X;
                    drow[X] = static_cast<int32_t>(nr[clampi(x + du, 0, w - 1)]) - pr[clampi(x - du, 0, w - 1)];
                }
            }
            const int32_t tie = du * du + dv * dv;  // ties go to the smaller motion (a flat patch matches everywhere)
            for (int y = 0; y < ah; ++y)
                for (int x = 0; x < aw; ++x) {
                    const int32_t* blk = d + static_cast<long>(y) * dw + x;
                    int32_t sum = 0;
                    for (int j = 0; j < 2 * kB + 1; ++j)
                        for (int k = 0; k < 2 * kB + 1; ++k) sum += blk[j * dw + k];
                    const int32_t mean = sum / kN;
                    int32_t cost = 0;
                    for (int j = 0; j < 2 * kB + 1; ++j)
                        for (int k = 0; k < 2 * kB + 1; ++k) {
                            const int32_t diff = blk[j * dw + k];
                            cost += diff > mean ? diff - mean : mean - diff;
                        }
                    cost = cost * 64 + tie;
                    const int i = y * aw + x;
                    if (cost < best[i]) {
                        best[i] = cost;
                        out_u[i] = du * kOneQ8;
                        out_v[i] = dv * kOneQ8;
                    }
                }
        }
}

}  // namespace

void estimate_flow(const PyramidRing& ring, const FlowConfig& config, int levels, int stop_level,
                   Rect region, FlowPyramid& flow, FlowWorkspace& work) {
    const Taps& taps_t = config.nbhd_n == 3 ? kTaps3 : kTaps5;
    const int rb = (config.nbhd_l > config.nbhd_m ? config.nbhd_l : config.nbhd_m) / 2;
    const ImageView<const int16_t> l0 = ring.at(0).level(0);
    const bool full = region.x <= 0 && region.y <= 0 && region.w >= l0.width && region.h >= l0.height;
    const int coarsest = levels - 1;
    // With the affine model the coarsest level is also solved with the uniform one. There a
    // neighbourhood spans much of the hand, and a small object moving fast looks like a local
    // brightness change that the affine w explains away; the uniform w cannot, but it misreads
    // strong uneven lighting changes that the affine one handles. Both fields are refined at the
    // next level with the uniform model, and each pixel keeps the more reliable result: judged
    // by the affine model, a wrong field would look as reliable as the right one, since the
    // affine w absorbs its misregistration too.
    const bool two_models = config.illumination == Illumination::kAffine && coarsest - 1 >= stop_level &&
                            coarsest - 1 >= 1;
    FlowConfig uniform_config = config;
    uniform_config.illumination = Illumination::kUniform;
    Box coarser{};
    for (int l = coarsest; l >= stop_level; --l) {
        const ImageView<const int16_t> img = ring.at(0).level(l);
        const int iters = l == coarsest ? config.iterations_coarsest : config.iterations;
        const int margin = 2 + (rb + 2) * iters;
        // Below the coarsest level the estimate arrives within a pixel; a larger step is a
        // breakdown of the linearisation, not motion.
        const int32_t max_step = l == coarsest ? 2 * kOneQ8 : kOneQ8;
        LevelContext c{&ring, &config, &taps_t, l, level_box(region, l, margin, img.width, img.height, full), max_step};
        ImageView<int32_t> u = flow.u(l), v = flow.v(l), unc = flow.uncertainty(l);
        auto iterate = [&] {
            for (int it = 0; it < iters; ++it) {
                // The coarsest level's first pass uses frames t-1..t+1 only: half the
                // displacement of the 5-frame stencil, so twice the capture range from a cold start.
                c.taps_t = (l == coarsest && it == 0 && config.nbhd_n == 5) ? &kTaps3 : &taps_t;
                smooth_warp(c, as_const(u), as_const(v), work);
                derivatives(c, work);
                solve_level(c, work);
                correct_level(c, work, u, v, unc);
            }
        };
        auto start_from_coarser = [&] {  // twice the coarser flow
            for (int y = c.a.y0; y < c.a.y1; ++y)
                for (int x = c.a.x0; x < c.a.x1; ++x) {
                    u.at(x, y) = upsample_q8(as_const(flow.u(l + 1)), coarser, x, y);
                    v.at(x, y) = upsample_q8(as_const(flow.v(l + 1)), coarser, x, y);
                }
        };
        // The best field so far waits in alt_* while another start is iterated.
        auto stash = [&] {
            save_box(as_const(u), c.a, work.alt_u.data());
            save_box(as_const(v), c.a, work.alt_v.data());
            save_box(as_const(unc), c.a, work.alt_unc.data());
        };
        auto keep_stash_where_better = [&] {
            keep_more_reliable(c.a, work.alt_u.data(), work.alt_v.data(), work.alt_unc.data(), u, v, unc);
        };
        if (l == coarsest) {
            // Three starts: the previous frame's flow (still in the planes; gestures change speed
            // smoothly, so this captures motion beyond the pyramid's reach), zero (for a move
            // that starts abruptly) and an integer block search (for one that starts fast).
            // Each pixel keeps the most reliable.
            save_box(as_const(u), c.a, work.prev_u.data());
            save_box(as_const(v), c.a, work.prev_v.data());
            auto three_starts = [&] {
                for (int y = c.a.y0; y < c.a.y1; ++y)
                    for (int x = c.a.x0; x < c.a.x1; ++x) u.at(x, y) = v.at(x, y) = 0;
                iterate();
                stash();
                load_box(work.prev_u.data(), c.a, u);
                load_box(work.prev_v.data(), c.a, v);
                iterate();
                keep_stash_where_better();
                stash();
                load_box(work.search_u.data(), c.a, u);
                load_box(work.search_v.data(), c.a, v);
                iterate();
                keep_stash_where_better();
            };
            block_search_start(ring, l, c.a, work, work.search_u.data(), work.search_v.data());
            three_starts();
            if (two_models) {
                save_box(as_const(u), c.a, work.model_u.data());
                save_box(as_const(v), c.a, work.model_v.data());
                c.cfg = &uniform_config;
                three_starts();
            }
        } else if (l == coarsest - 1 && two_models) {
            // The planes above hold the uniform model's field, model_u/v the affine one's; both
            // are refined here with the uniform model (see two_models).
            const Box above = coarser;
            c.cfg = &uniform_config;
            start_from_coarser();
            iterate();
            stash();
            load_box(work.model_u.data(), above, flow.u(l + 1));
            load_box(work.model_v.data(), above, flow.v(l + 1));
            start_from_coarser();
            iterate();
            keep_stash_where_better();
        } else if (l >= 1 && flow.has_previous()) {
            // Two starts: twice the coarser flow, and this level's flow of the previous frame
            // (still in the planes). Where a moving shadow's edge crosses the hand, the coarser
            // levels see it as sharp as the hand's own edges and their field follows the shadow;
            // the hand's motion of the frame before, refined here, stays on the hand (gestures
            // change speed smoothly). The previous frame's result is kept only where it is the
            // more reliable: on ties (pixels unreliable either way keep their start, or a fill)
            // it would hold a motion that has passed, frame after frame (a real pendulum's
            // deceleration read 13 px/frame for five frames where it fell from 11 to 7). A
            // stream's first flow has no frame before. Level 0 has one start: the stash holds at
            // most a level-1 box.
            iterate();
            stash();
            start_from_coarser();
            iterate();
            keep_stash_where_better();
        } else {
            start_from_coarser();
            iterate();
        }
        coarser = c.a;
    }
    flow.mark_computed();
}

}  // namespace easecam::algo
