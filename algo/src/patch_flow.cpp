// The flow estimator per patch (see patch_flow.h). Per level, coarse to fine, per patch:
//  1. starts: twice the coarser level's flow at the patch centre, and this level's flow of the
//     previous frame there; at the coarsest level zero, the previous frame's flow and an integer
//     block search instead;
//  2. per start and warping iteration: the patch's five frames warped by k x its flow (one
//     displacement for the whole patch, so the cubic weights are the same for all its pixels),
//     the matched 5-tap derivatives of flow.cpp, the sums of the normal equations over the
//     patch's pixels and the same exact solve (detail::solve_normal_equations);
//  3. each patch keeps the start whose result is the more reliable (ties to the later start, as
//     in flow.cpp); an unreliable patch then takes the mean of its reliable neighbours.
#include "easecam/algo/patch_flow.h"

#include <type_traits>

#include "easecam/algo/fixed_point.h"
#include "flow_kernels.h"
#include "simd_i16.h"

namespace easecam::algo {

using namespace kernels;

namespace {

// Two starts closer than this (px/frame x 256 at the level, each component) are one start.
constexpr int32_t kSameStartQ8 = 16;

inline int32_t abs_i32(int32_t v) { return v < 0 ? -v : v; }

// An increment this small (px/frame x 256 at the level, each component) ends a patch's
// warping iterations: the next one would change its flow by less.
constexpr int32_t kConvergedQ8 = 4;

constexpr int kMaxSide = kMaxPatch > kCoarsePatch ? kMaxPatch : kCoarsePatch;
constexpr int kMaxRegion = kMaxSide + 4;  // a patch and the 2-px margin of the spatial filters
constexpr int kRowStride = 16;             // a warped region's row: two blocks of 8 lanes
static_assert(kMaxRegion <= kRowStride, "a region row fits two vector blocks");

// Bilinear weights of a Q8 grid coordinate, clamped to [0, n-1].
struct GridPos {
    int i0, i1;
    int32_t f;  // Q8 fraction towards i1
};
GridPos grid_pos(int32_t coord_q8, int n) {
    const int32_t max_q8 = (n - 1) << kQ8;
    coord_q8 = clamp_i32(coord_q8, 0, max_q8);
    GridPos p;
    p.i0 = coord_q8 >> kQ8;
    p.f = coord_q8 & 0xff;
    p.i1 = p.i0 + 1 < n ? p.i0 + 1 : p.i0;
    return p;
}

// Grid coordinate (x 256) of a level position (x 256) along one axis.
int32_t grid_coord_q8(int32_t pos_q8, int origin, int size, int step) {
    const int32_t first_centre = origin * kOneQ8 + (size - 1) * (kOneQ8 / 2);  // origin may be < 0
    const int64_t d = static_cast<int64_t>(pos_q8) - first_centre;
    // floor division keeps positions left of the first centre below 0 (then clamped)
    const int64_t q = d >= 0 ? d / step : -((-d + step - 1) / step);
    return static_cast<int32_t>(q < -(int64_t{1} << 30) ? -(int64_t{1} << 30) : (q > (int64_t{1} << 30) ? (int64_t{1} << 30) : q));
}

// The nearest patch's index along one axis: reliability does not interpolate (one unreliable
// neighbour would make every pixel between look unreliable, or the other way round).
int nearest(const GridPos& p) { return p.f < 128 ? p.i0 : p.i1; }

int32_t bilinear(const int32_t* plane, int cols, const GridPos& x, const GridPos& y) {
    const int64_t a = plane[y.i0 * cols + x.i0], b = plane[y.i0 * cols + x.i1];
    const int64_t c = plane[y.i1 * cols + x.i0], d = plane[y.i1 * cols + x.i1];
    const int64_t top = a * (kOneQ8 - x.f) + b * x.f;
    const int64_t bottom = c * (kOneQ8 - x.f) + d * x.f;
    return static_cast<int32_t>(round_shift_sym64(top * (kOneQ8 - y.f) + bottom * y.f, 2 * kQ8));
}

}  // namespace

FlowQ8 PatchGrid::sample(int32_t x_q8, int32_t y_q8, int32_t* unc_q8_out) const {
    const GridPos gx = grid_pos(grid_coord_q8(x_q8, x0, size, step), cols);
    const GridPos gy = grid_pos(grid_coord_q8(y_q8, y0, size, step), rows);
    if (unc_q8_out) *unc_q8_out = unc_q8[nearest(gy) * cols + nearest(gx)];
    return {bilinear(u_q8, cols, gx, gy), bilinear(v_q8, cols, gx, gy)};
}

void PatchPyramid::bind() {
    std::size_t off = 0;
    for (int g = 0; g < 2; ++g)
        for (int l = 0; l < kMaxLevels; ++l) {
            PatchGrid& p = grids_[g][l];
            p.capacity = patch_capacity(l);
            p.u_q8 = data_.data() + off;
            p.v_q8 = p.u_q8 + p.capacity;
            p.unc_q8 = p.v_q8 + p.capacity;
            off += 3 * p.capacity;
        }
    bound_ = true;
}

void PatchPyramid::clear() {
    if (!bound_) bind();
    for (auto& frame : grids_)
        for (PatchGrid& g : frame) g.cols = g.rows = 0;
}

void PatchPyramid::next_frame() {
    if (!bound_) bind();
    cur_ = 1 - cur_;
    for (PatchGrid& g : grids_[cur_]) g.cols = g.rows = 0;
}

namespace {

struct LevelImages {
    ImageView<const int16_t> frame[5];  // t-2 .. t+2
    int pad = 0;  // columns readable beyond each edge of a row, copies of the edge pixel (Pyramid::kPad)
};

// out[Y][X] = the level image at (rx + X, ry + Y) + (dx, dy) (Q8), Catmull-Rom, edges replicated.
template <int n>
void warp_region(ImageView<const int16_t> img, int rx, int ry, int32_t dx_q8, int32_t dy_q8,
                 int32_t (*out)[kRowStride]) {
    const int ox = dx_q8 >> kQ8, oy = dy_q8 >> kQ8;  // floor
    const int16_t* wx = kCubic.w[dx_q8 & 0xff];
    const int16_t* wy = kCubic.w[dy_q8 & 0xff];
    // int16 weights times int16 pixels: the widening multiply the vector units have
    const int16_t wx0 = wx[0], wx1 = wx[1], wx2 = wx[2], wx3 = wx[3];
    const int w = img.width, h = img.height;
    int32_t tmp[kMaxRegion + 3][kMaxRegion];
    const int c0 = rx + ox - 1;  // leftmost source column of output column 0
    const bool inside_x = c0 >= 0 && c0 + n + 2 <= w - 1;
    for (int r = 0; r < n + 3; ++r) {
        const int16_t* row = img.row(clampi(ry + oy - 1 + r, 0, h - 1));
        int32_t* t = tmp[r];
        if (inside_x) {
            const int16_t* q = row + c0;
            for (int X = 0; X < n; ++X)
                t[X] = (q[X] * wx0 + q[X + 1] * wx1 + q[X + 2] * wx2 + q[X + 3] * wx3 + 512) >> 10;
        } else {
            for (int X = 0; X < n; ++X) {
                const int c = c0 + X;
                t[X] = (row[clampi(c, 0, w - 1)] * wx0 + row[clampi(c + 1, 0, w - 1)] * wx1 +
                        row[clampi(c + 2, 0, w - 1)] * wx2 + row[clampi(c + 3, 0, w - 1)] * wx3 + 512) >>
                       10;
            }
        }
    }
    const int32_t wy0 = wy[0], wy1 = wy[1], wy2 = wy[2], wy3 = wy[3];
    for (int Y = 0; Y < n; ++Y)
        for (int X = 0; X < n; ++X)
            out[Y][X] = (tmp[Y][X] * wy0 + tmp[Y + 1][X] * wy1 + tmp[Y + 2][X] * wy2 + tmp[Y + 3][X] * wy3 + 512) >> 10;
}

// The vector path below holds a region's rows in int16 less kBias: every value it stores is a
// warped, smoothed or differentiated pixel_q7 and lies in [kWarpedMin, kWarpedMax], so
// less 16384 it fits int16, the vector units' widest multiply input. Rows have kRowStride lanes;
// lanes past the region's n columns are defined (edge pixels) and never reach a sum.
constexpr int32_t kBias = 16384;
using RegionRows = int16_t[kMaxRegion][kRowStride];

// The largest total of the cubic's negative weights over the fractions, Q10 (under 1/8).
constexpr int32_t cubic_overshoot_q10() {
    int32_t most = 0;
    for (const auto& w : kCubic.w) {
        int32_t neg = 0;
        for (int k = 0; k < 4; ++k) neg += w[k] < 0 ? -w[k] : 0;
        most = neg > most ? neg : most;
    }
    return most;
}
// One cubic pass maps [lo, hi] into [lo - o (hi - lo), hi + o (hi - lo)], o the overshoot (plus
// a rounding step); two passes over pixel_q7's 0..32640 stay inside these bounds.
constexpr int32_t kWarpedMin = -9200, kWarpedMax = 41840;
constexpr bool two_passes_fit() {
    constexpr int32_t o = cubic_overshoot_q10();
    int32_t lo = 0, hi = 255 * kPixelOne;
    for (int pass = 0; pass < 2; ++pass) {
        const int32_t span = hi - lo;
        lo -= (o * span + 1023) / 1024 + 1;
        hi += (o * span + 1023) / 1024 + 1;
    }
    return lo >= kWarpedMin && hi <= kWarpedMax;
}
static_assert(two_passes_fit(), "warped pixels stay in [kWarpedMin, kWarpedMax]");
static_assert(kWarpedMin - kBias >= INT16_MIN && kWarpedMax - kBias <= INT16_MAX, "less kBias they fit int16");
// The prefilters' taps are positive and sum to 256, so they keep that range. A derivative is
// 28 (v4 - v0) + 72 (v3 - v1) or 128 (v3 - v1), over 256: at most half the range's span, so it
// fits int16 as is (and so do the prefiltered derivatives).
static_assert((kWarpedMax - kWarpedMin) / 2 + 1 <= INT16_MAX, "derivatives fit int16");

// Source columns c0 .. c0 + span - 1 of `row`: the row itself where they are inside it (with
// its `pad` replicated columns beyond each edge), else copied to `buf` with the edge replicated
// (the clamped reads of warp_region).
template <int span>
const int16_t* row_span(const int16_t* row, int c0, int w, int pad, int16_t* buf) {
    if (c0 >= -pad && c0 + span <= w + pad) return row + c0;
    for (int i = 0; i < span; ++i) buf[i] = row[clampi(c0 + i, 0, w - 1)];
    return buf;
}

// warp_region with the vector unit (simd_i16.h), the same values bit for bit (less kBias): both
// passes are sums of int16 x int16 pairs, and since the weights sum to 1024, a pass over values
// less kBias gives its result less kBias exactly.
template <int n>
void warp_region_vec(ImageView<const int16_t> img, int pad, int rx, int ry, int32_t dx_q8, int32_t dy_q8,
                     RegionRows& out) {
    using namespace simd;
    const int ox = dx_q8 >> kQ8, oy = dy_q8 >> kQ8;  // floor
    const int c0 = rx + ox - 1;
    const int16_t* wx = kCubic.w[dx_q8 & 0xff];
    const int16_t* wy = kCubic.w[dy_q8 & 0xff];
    static_assert(kCubic.w[0][1] == 1024, "the weights sum to 1024 (make_cubic_weights)");
    int16_t tmp[n + 3][kRowStride];
    int16_t edge[kRowStride + 3];  // the last load reads lanes 11..18
    // (h + 512) >> 10, less kBias: kBias x 1024 subtracted before the shift (a multiple of 1024)
    const I32x4 less_bias_q10 = splat(-kBias * 1024);
    const Weights4 wx4 = weights4(wx);
    for (int r = 0; r < n + 3; ++r) {
        const int16_t* row =
            row_span<kRowStride + 3>(img.row(clampi(ry + oy - 1 + r, 0, img.height - 1)), c0, img.width, pad, edge);
        for (int b = 0; b < kRowStride / 8; ++b)
            store(tmp[r] + 8 * b, round_shift_narrow<10>(add(fir4_along(row + 8 * b, wx4), less_bias_q10)));
    }
    // Copies: the vector stores may alias the weight table, which would make every row reload it.
    const int16_t wy0 = wy[0], wy1 = wy[1], wy2 = wy[2], wy3 = wy[3];
    for (int Y = 0; Y < n; ++Y)
        for (int b = 0; b < kRowStride / 8; ++b) {
            const I16x8 a0 = load(tmp[Y] + 8 * b), a1 = load(tmp[Y + 1] + 8 * b);
            const I16x8 a2 = load(tmp[Y + 2] + 8 * b), a3 = load(tmp[Y + 3] + 8 * b);
            store(out[Y] + 8 * b, round_shift_narrow<10>(add(dot_pairs(a0, a1, wy0, wy1), dot_pairs(a2, a3, wy2, wy3))));
        }
}

template <int n>
void copy_region(ImageView<const int16_t> img, int rx, int ry, int32_t (*out)[kRowStride]) {
    for (int Y = 0; Y < n; ++Y) {
        const int16_t* row = img.row(clampi(ry + Y, 0, img.height - 1));
        for (int X = 0; X < n; ++X) out[Y][X] = row[clampi(rx + X, 0, img.width - 1)];
    }
}

template <int n>
void copy_region_vec(ImageView<const int16_t> img, int pad, int rx, int ry, RegionRows& out) {
    using namespace simd;
    int16_t edge[kRowStride];
    const I16x8 bias = splat16(static_cast<int16_t>(kBias));
    for (int Y = 0; Y < n; ++Y) {
        const int16_t* row = row_span<kRowStride>(img.row(clampi(ry + Y, 0, img.height - 1)), rx, img.width, pad, edge);
        for (int b = 0; b < kRowStride / 8; ++b) store(out[Y] + 8 * b, sub(load(row + 8 * b), bias));
    }
}

// The sums of the normal equations (detail::Term order) of the patch at (px, py), size p, its
// frames warped by k x (u, v); positions are x' = 2x - (p - 1), y' likewise, so the centre is 0.
// `g`, `a`, `b`, `tt` are the smoothed frame f and its derivatives fx, fy, ft at the patch's
// pixels, rows of kPatchLanes.
constexpr int kPatchLanes = 8;
static_assert(kMaxSide <= kPatchLanes, "a patch row is one vector of eight lanes");
using PatchPlane = int32_t[kMaxSide][kPatchLanes];

#if defined(EASECAM_SIMD_NEON)
// accumulate_sums with widening multiply-accumulates, eight pixels of a row at a time: every
// moment is a product of two int32 factors, one of them pre-multiplied by its position weights
// (|fx| x 7 x 7 and f x 49 fit int32 easily: the ranges of kWarpedMin..kWarpedMax), so each sum
// is exact and equals the scalar one bit for bit. Lanes past p are zeroed in every factor.
template <int p>
void accumulate_sums_wide(const PatchPlane& g, const PatchPlane& fa, const PatchPlane& fb, const PatchPlane& ft,
                          int64_t* sums) {
    using namespace simd;
    using namespace detail;
    static_assert(kPatchLanes == 8, "two vectors a row");
    constexpr int kHalves = p > 4 ? 2 : 1;  // a row of four pixels is one vector
    static_assert(int64_t{kWarpedMax} * 49 < INT32_MAX && int64_t{kWarpedMax - kWarpedMin} * 49 < INT32_MAX,
                  "weighted factors fit int32");
    int32_t xs[kPatchLanes], keep[kPatchLanes];
    for (int x = 0; x < kPatchLanes; ++x) {
        xs[x] = x < p ? 2 * x - (p - 1) : 0;
        keep[x] = x < p ? -1 : 0;
    }
    // One accumulator a term (21 of the 32 vector registers), both halves of a row into it.
    I64x2 acc[kTermCount];
    for (auto& t : acc) t = zero64();
    for (int y = 0; y < p; ++y) {
        const I32x4 vy = splat(2 * y - (p - 1));
        for (int h = 0; h < kHalves; ++h) {
            const I32x4 xx = load(xs + 4 * h), m = load(keep + 4 * h);
            const I32x4 f = bit_and(load(g[y] + 4 * h), m), a = bit_and(load(fa[y] + 4 * h), m);
            const I32x4 b = bit_and(load(fb[y] + 4 * h), m), t = bit_and(load(ft[y] + 4 * h), m);
            const I32x4 fx = mul(f, xx), fy = mul(f, vy);
            auto mla = [&](int term, I32x4 u, I32x4 v) { acc[term] = mla_wide(acc[term], u, v); };
            mla(kXX, a, a);
            mla(kXY, a, b);
            mla(kYY, b, b);
            mla(kXF, a, f);
            mla(kYF, b, f);
            mla(kFF, f, f);
            mla(kXT, a, t);
            mla(kYT, b, t);
            mla(kFT, f, t);
            mla(kTT, t, t);
            mla(kXFx, a, fx);
            mla(kXFy, a, fy);
            mla(kYFx, b, fx);
            mla(kYFy, b, fy);
            mla(kFFx, f, fx);
            mla(kFFy, f, fy);
            mla(kFTx, t, fx);
            mla(kFTy, t, fy);
            mla(kFFxx, fx, fx);
            mla(kFFxy, fx, fy);
            mla(kFFyy, fy, fy);
        }
    }
    for (int k = 0; k < kTermCount; ++k) sums[k] = sum_lanes(acc[k]);
}
#endif

template <int p>
void accumulate_sums(const PatchPlane& g, const PatchPlane& fa, const PatchPlane& fb, const PatchPlane& ft,
                     int64_t* sums) {
    using namespace detail;
#if defined(EASECAM_SIMD_NEON)
    return accumulate_sums_wide<p>(g, fa, fb, ft, sums);
#endif
    for (int k = 0; k < kTermCount; ++k) sums[k] = 0;
    // Row by row: the products' row totals and x moments, then each row's y moments from its
    // totals (y' is constant along a row), so most moments cost one multiply a row, not a pixel.
    for (int y = 0; y < p; ++y) {
        const int64_t yy = 2 * y - (p - 1);
        int64_t aa = 0, ab = 0, bb = 0, af = 0, bf = 0, ff = 0, at = 0, bt = 0, ftt = 0, tt = 0;
        int64_t af_x = 0, bf_x = 0, ff_x = 0, ft_x = 0, ff_xx = 0;
        for (int x = 0; x < p; ++x) {
            const int64_t f = g[y][x], a = fa[y][x], b = fb[y][x], t = ft[y][x];
            const int64_t xx = 2 * x - (p - 1);
            const int64_t paf = a * f, pbf = b * f, pff = f * f, pft = f * t;
            aa += a * a;
            ab += a * b;
            bb += b * b;
            af += paf;
            bf += pbf;
            ff += pff;
            at += a * t;
            bt += b * t;
            ftt += pft;
            tt += t * t;
            af_x += paf * xx;
            bf_x += pbf * xx;
            ff_x += pff * xx;
            ft_x += pft * xx;
            ff_xx += pff * (xx * xx);
        }
        sums[kXX] += aa;
        sums[kXY] += ab;
        sums[kYY] += bb;
        sums[kXF] += af;
        sums[kYF] += bf;
        sums[kFF] += ff;
        sums[kXT] += at;
        sums[kYT] += bt;
        sums[kFT] += ftt;
        sums[kTT] += tt;
        sums[kXFx] += af_x;
        sums[kXFy] += af * yy;
        sums[kYFx] += bf_x;
        sums[kYFy] += bf * yy;
        sums[kFFx] += ff_x;
        sums[kFFy] += ff * yy;
        sums[kFTx] += ft_x;
        sums[kFTy] += ftt * yy;
        sums[kFFxx] += ff_xx;
        sums[kFFxy] += ff_x * yy;
        sums[kFFyy] += ff * (yy * yy);
    }
}

// accumulate_sums pixel by pixel, every moment from its own products: the reference.
template <int p>
void accumulate_sums_reference(const PatchPlane& g, const PatchPlane& fa, const PatchPlane& fb, const PatchPlane& ft,
                               int64_t* sums) {
    for (int k = 0; k < detail::kTermCount; ++k) sums[k] = 0;
    using namespace detail;
    for (int y = 0; y < p; ++y) {
        const int64_t yy = 2 * y - (p - 1);
        for (int x = 0; x < p; ++x) {
            const int64_t f = g[y][x], a = fa[y][x], b = fb[y][x], tt = ft[y][x];
            const int64_t xx = 2 * x - (p - 1);
            const int64_t xf = a * f, yf = b * f, ff = f * f, ftf = f * tt;
            sums[kXX] += a * a;
            sums[kXY] += a * b;
            sums[kYY] += b * b;
            sums[kXF] += xf;
            sums[kYF] += yf;
            sums[kFF] += ff;
            sums[kXT] += a * tt;
            sums[kYT] += b * tt;
            sums[kFT] += ftf;
            sums[kTT] += tt * tt;
            sums[kXFx] += xf * xx;
            sums[kXFy] += xf * yy;
            sums[kYFx] += yf * xx;
            sums[kYFy] += yf * yy;
            sums[kFFx] += ff * xx;
            sums[kFFy] += ff * yy;
            sums[kFTx] += ftf * xx;
            sums[kFTy] += ftf * yy;
            sums[kFFxx] += ff * xx * xx;
            sums[kFFxy] += ff * xx * yy;
            sums[kFFyy] += ff * yy * yy;
        }
    }
}

// The scalar reference of patch_sums_t, kept for the tests (detail::patch_sums_reference).
template <int p, int kHalf>
void patch_sums_reference_t(const LevelImages& im, int px, int py, int32_t u_q8, int32_t v_q8, int64_t* sums) {
    constexpr int n = p + 4;
    const int rx = px - 2, ry = py - 2;
    int32_t fr[5][kMaxRegion][kRowStride];
    copy_region<n>(im.frame[2], rx, ry, fr[2]);
    for (int k = -kHalf; k <= kHalf; ++k)
        if (k != 0) warp_region<n>(im.frame[k + 2], rx, ry, k * u_q8, k * v_q8, fr[k + 2]);
    int32_t s[kMaxRegion][kMaxRegion], t[kMaxRegion][kMaxRegion];
    for (int Y = 0; Y < n; ++Y)
        for (int X = 0; X < n; ++X) {
            int32_t sa, ta;
            if constexpr (kHalf == 2) {
                sa = 9 * (fr[0][Y][X] + fr[4][Y][X]) + 64 * (fr[1][Y][X] + fr[3][Y][X]) + 110 * fr[2][Y][X];
                ta = 28 * (fr[4][Y][X] - fr[0][Y][X]) + 72 * (fr[3][Y][X] - fr[1][Y][X]);
            } else {
                sa = 64 * (fr[1][Y][X] + fr[3][Y][X]) + 128 * fr[2][Y][X];
                ta = 128 * (fr[3][Y][X] - fr[1][Y][X]);
            }
            s[Y][X] = (sa + 128) >> 8;
            t[Y][X] = round_shift_sym32(ta, 8);
        }
    auto pre5 = [](int32_t a0, int32_t a1, int32_t a2, int32_t a3, int32_t a4) {
        return round_shift_sym32(9 * (a0 + a4) + 64 * (a1 + a3) + 110 * a2, 8);
    };
    auto der5 = [](int32_t a0, int32_t a1, int32_t a3, int32_t a4) {
        return round_shift_sym32(28 * (a4 - a0) + 72 * (a3 - a1), 8);
    };
    int32_t hs[kMaxRegion][kMaxSide], hds[kMaxRegion][kMaxSide], ht[kMaxRegion][kMaxSide];
    for (int Y = 0; Y < n; ++Y)
        for (int x = 0; x < p; ++x) {
            const int32_t* a = s[Y] + x;
            const int32_t* b = t[Y] + x;
            hs[Y][x] = pre5(a[0], a[1], a[2], a[3], a[4]);
            hds[Y][x] = der5(a[0], a[1], a[3], a[4]);
            ht[Y][x] = pre5(b[0], b[1], b[2], b[3], b[4]);
        }
    PatchPlane g, fa, fb, ft;
    for (int y = 0; y < p; ++y)
        for (int x = 0; x < p; ++x) {
            g[y][x] = pre5(hs[y][x], hs[y + 1][x], hs[y + 2][x], hs[y + 3][x], hs[y + 4][x]);
            fa[y][x] = pre5(hds[y][x], hds[y + 1][x], hds[y + 2][x], hds[y + 3][x], hds[y + 4][x]);
            fb[y][x] = der5(hs[y][x], hs[y + 1][x], hs[y + 3][x], hs[y + 4][x]);
            ft[y][x] = pre5(ht[y][x], ht[y + 1][x], ht[y + 2][x], ht[y + 3][x], ht[y + 4][x]);
        }
    accumulate_sums_reference<p>(g, fa, fb, ft, sums);
}

// The 5-tap prefilter and derivative (kTaps5) of eight lanes, along a row (outputs x = 0..7 from
// r[x] .. r[x + 4]) or across five rows.
static_assert(kTaps5.p[0] == 9 && kTaps5.p[1] == 64 && kTaps5.p[2] == 110 && kTaps5.d[3] == 72 && kTaps5.d[4] == 28,
              "the taps written out below");
inline simd::I32x8 pre5_along(const int16_t* r) { return simd::fir_along<9, 64, 110, 64, 9>(r); }
inline simd::I32x8 der5_along(const int16_t* r) { return simd::fir_along<-28, -72, 0, 72, 28>(r); }
inline simd::I32x8 pre5_across(simd::I16x8 r0, simd::I16x8 r1, simd::I16x8 r2, simd::I16x8 r3, simd::I16x8 r4) {
    using namespace simd;
    return add(add(dot_pairs(r0, r4, 9, 9), dot_pairs(r1, r3, 64, 64)), scale(r2, 110));
}
inline simd::I32x8 der5_across(simd::I16x8 r0, simd::I16x8 r1, simd::I16x8 r3, simd::I16x8 r4) {
    using namespace simd;
    return add(dot_pairs(r4, r0, 28, -28), dot_pairs(r3, r1, 72, -72));
}

// patch_sums_reference_t on the vector unit, bit for bit: the same filters, with values less
// kBias where they are pixel-valued. A prefilter's taps sum to 256, so it maps values less kBias
// to its result less 256 x kBias before the shift; the derivatives' taps sum to 0.
template <int p, int kHalf>
void patch_sums_t(const LevelImages& im, int px, int py, int32_t u_q8, int32_t v_q8, int64_t* sums) {
    using namespace simd;
    constexpr int n = p + 4;
    const int rx = px - 2, ry = py - 2;
    static_assert(5 * kMaxRegion * kRowStride * 2 < 8192, "the patch buffers fit a small stack");
    RegionRows fr[5];
    copy_region_vec<n>(im.frame[2], im.pad, rx, ry, fr[2]);
    for (int k = -kHalf; k <= kHalf; ++k)
        if (k != 0) warp_region_vec<n>(im.frame[k + 2], im.pad, rx, ry, k * u_q8, k * v_q8, fr[k + 2]);
    // Temporal pass: s (less kBias) and t, every lane.
    RegionRows s, t;
    const I32x4 pixel_bias = splat(256 * kBias);
    for (int Y = 0; Y < n; ++Y)
        for (int b = 0; b < kRowStride; b += 8) {
            const I16x8 f1 = load(fr[1][Y] + b), f2 = load(fr[2][Y] + b), f3 = load(fr[3][Y] + b);
            I32x8 sa, ta;
            if constexpr (kHalf == 2) {
                const I16x8 f0 = load(fr[0][Y] + b), f4 = load(fr[4][Y] + b);
                sa = pre5_across(f0, f1, f2, f3, f4);
                ta = der5_across(f0, f1, f3, f4);
            } else {
                sa = add(dot_pairs(f1, f3, 64, 64), scale(f2, 128));
                ta = dot_pairs(f3, f1, 128, -128);
            }
            store(s[Y] + b, round_shift_narrow<8>(sa));  // (sa + 128) >> 8, less kBias
            store(t[Y] + b, narrow(round_shift_sym<8>(ta)));
        }
    // Horizontal pass: the patch's columns (eight lanes; those past p unused), n rows.
    int16_t hs[kMaxRegion][kPatchLanes], hds[kMaxRegion][kPatchLanes], ht[kMaxRegion][kPatchLanes];
    const I32x4 less_bias = splat(-kBias);
    for (int Y = 0; Y < n; ++Y) {
        store(hs[Y], narrow(add(round_shift_sym<8>(add(pre5_along(s[Y]), pixel_bias)), less_bias)));
        store(hds[Y], narrow(round_shift_sym<8>(der5_along(s[Y]))));
        store(ht[Y], narrow(round_shift_sym<8>(pre5_along(t[Y]))));
    }
    // Vertical pass: the patch's rows.
    PatchPlane g, fa, fb, ft;
    for (int y = 0; y < p; ++y) {
        const I16x8 h0 = load(hs[y]), h1 = load(hs[y + 1]), h2 = load(hs[y + 2]), h3 = load(hs[y + 3]), h4 = load(hs[y + 4]);
        store(g[y], round_shift_sym<8>(add(pre5_across(h0, h1, h2, h3, h4), pixel_bias)));
        store(fb[y], round_shift_sym<8>(der5_across(h0, h1, h3, h4)));
        store(fa[y], round_shift_sym<8>(pre5_across(load(hds[y]), load(hds[y + 1]), load(hds[y + 2]), load(hds[y + 3]),
                                                      load(hds[y + 4]))));
        store(ft[y], round_shift_sym<8>(pre5_across(load(ht[y]), load(ht[y + 1]), load(ht[y + 2]), load(ht[y + 3]),
                                                      load(ht[y + 4]))));
    }
    accumulate_sums<p>(g, fa, fb, ft, sums);
}

using SumsFn = void (*)(const LevelImages&, int, int, int32_t, int32_t, int64_t*);

// The instance for patch size p (kMinPatch..kMaxPatch) and the temporal taps.
template <bool reference>
SumsFn sums_for(int p, const Taps& taps_t) {
    static_assert(kMinPatch == 4 && kMaxPatch == 8, "the sizes dispatched below: 4..8");
    const bool five = taps_t.half == 2;
#define EASECAM_PATCH_SIZE(P)                                                                 \
    case P:                                                                                   \
        if constexpr (reference) return five ? patch_sums_reference_t<P, 2> : patch_sums_reference_t<P, 1>; \
        else return five ? patch_sums_t<P, 2> : patch_sums_t<P, 1>
    switch (p) {
        EASECAM_PATCH_SIZE(4);
        EASECAM_PATCH_SIZE(5);
        EASECAM_PATCH_SIZE(6);
        EASECAM_PATCH_SIZE(7);
        default: break;
    }
#undef EASECAM_PATCH_SIZE
    if constexpr (reference) return five ? patch_sums_reference_t<8, 2> : patch_sums_reference_t<8, 1>;
    else return five ? patch_sums_t<8, 2> : patch_sums_t<8, 1>;
}

void patch_sums(const LevelImages& im, const Taps& taps_t, int px, int py, int p, int32_t u_q8, int32_t v_q8,
                int64_t* sums) {
    sums_for<false>(p, taps_t)(im, px, py, u_q8, v_q8, sums);
}

struct PatchFit {
    int32_t u_q8 = 0, v_q8 = 0, unc_q8 = kUnreliable;
};

struct LevelFit {
    const LevelImages* im;
    const FlowConfig* cfg;
    const Taps* taps_t;
    int iterations;
    bool coarsest;
    int32_t max_step_q8;
    int32_t limit_q8;
};

// Warping iterations of one patch from a start; stops when an increment is unreliable.
PatchFit fit_patch(const LevelFit& c, int px, int py, int p, int32_t u_q8, int32_t v_q8) {
    PatchFit r{u_q8, v_q8, kUnreliable};
    int64_t sums[detail::kTermCount];
    for (int it = 0; it < c.iterations; ++it) {
        // As in flow.cpp: the coarsest level's first pass uses frames t-1..t+1 only.
        const Taps& taps = c.coarsest && it == 0 && c.taps_t->half == 2 ? kTaps3 : *c.taps_t;
        patch_sums(*c.im, taps, px, py, p, r.u_q8, r.v_q8, sums);
        const detail::NormalSolution s = detail::solve_normal_equations(sums, p * p, 0, 0, *c.cfg, c.max_step_q8);
        r.unc_q8 = s.unc_q8;
        if (s.unc_q8 > c.limit_q8) break;
        r.u_q8 += s.du_q8;
        r.v_q8 += s.dv_q8;
        // Converged: another pass would move the flow by less than kConvergedQ8.
        if (abs_i32(s.du_q8) <= kConvergedQ8 && abs_i32(s.dv_q8) <= kConvergedQ8) break;
    }
    return r;
}

// The integer velocity in [-2, 2]^2 px/frame whose patches of frames t-1 at x - d and t+1 at
// x + d differ least, after removing their mean difference (flow.cpp's block search, per patch).
FlowQ8 search_patch(const LevelImages& im, int px, int py, int p) {
    const ImageView<const int16_t> prev = im.frame[1], next = im.frame[3];
    const int w = prev.width, h = prev.height;
    // Rows py - 2 .. py + p + 1 of both frames, columns px - 2 .. px + p + 1 (clamped as before).
    constexpr int kSpan = kMaxSide + 4;
    const int16_t* prev_rows[kSpan];
    const int16_t* next_rows[kSpan];
    int16_t prev_edge[kSpan][kSpan], next_edge[kSpan][kSpan];
    for (int j = 0; j < p + 4; ++j) {
        const int y = clampi(py + j - 2, 0, h - 1);
        prev_rows[j] = row_span<kSpan>(prev.row(y), px - 2, w, im.pad, prev_edge[j]) + 2;
        next_rows[j] = row_span<kSpan>(next.row(y), px - 2, w, im.pad, next_edge[j]) + 2;
    }
    int32_t best = INT32_MAX;
    FlowQ8 found{};
    for (int dv = -2; dv <= 2; ++dv)
        for (int du = -2; du <= 2; ++du) {
            int32_t diff[kMaxSide * kMaxSide];
            int32_t sum = 0;
            for (int y = 0; y < p; ++y) {
                const int16_t* pr = prev_rows[y - dv + 2] - du;
                const int16_t* nr = next_rows[y + dv + 2] + du;
                for (int x = 0; x < p; ++x) {
                    const int32_t d = static_cast<int32_t>(nr[x]) - pr[x];
                    diff[y * p + x] = d;
                    sum += d;
                }
            }
            const int32_t mean = sum / (p * p);
            int32_t cost = 0;
            for (int i = 0; i < p * p; ++i) cost += diff[i] > mean ? diff[i] - mean : mean - diff[i];
            // |diff - mean| < 2^17, at most 144 of them: below 2^25, times 16 below 2^29
            cost = cost * 16 + du * du + dv * dv;  // ties go to the smaller motion
            if (cost < best) {
                best = cost;
                found = {du * kOneQ8, dv * kOneQ8};
            }
        }
    return found;
}

// Lays out a grid of patches of `size` spaced `step` over `box`, one starting at (ax, ay).
void layout(PatchGrid& g, const Box& box, int size, int step, int ax, int ay) {
    g.size = size;
    g.step = step;
    auto first = [&](int anchor, int lo) {  // the largest anchor - k*step <= lo
        const int back = anchor > lo ? (anchor - lo + g.step - 1) / g.step : -((lo - anchor) / g.step);
        return anchor - back * g.step;
    };
    g.x0 = first(ax, box.x0);
    g.y0 = first(ay, box.y0);
    auto count = [&](int origin, int hi) {  // patches until one reaches hi
        const int span = hi - origin - size;
        return span <= 0 ? 1 : (span + g.step - 1) / g.step + 1;
    };
    g.cols = count(g.x0, box.x1);
    g.rows = count(g.y0, box.y1);
    // The capacity holds a whole level at the smallest spacing; a grid never needs more.
    while (static_cast<std::size_t>(g.cols) * g.rows > g.capacity) {
        if (g.cols > 1) --g.cols;
        if (g.rows > 1) --g.rows;
    }
}


// Unreliable patches take the rounded mean of their reliable neighbours (3 x 3 in the grid);
// with none they keep their own estimate. Reads the grid as it was before the pass.
void correct_grid(PatchGrid& g, int32_t limit_q8, int32_t* scratch_u, int32_t* scratch_v) {
    const int n = g.count();
    for (int i = 0; i < n; ++i) {
        scratch_u[i] = g.u_q8[i];
        scratch_v[i] = g.v_q8[i];
    }
    for (int j = 0; j < g.rows; ++j)
        for (int i = 0; i < g.cols; ++i) {
            const int k = g.index(i, j);
            if (g.unc_q8[k] <= limit_q8) continue;
            int64_t su = 0, sv = 0;
            int count = 0;
            for (int jj = j - 1; jj <= j + 1; ++jj)
                for (int ii = i - 1; ii <= i + 1; ++ii) {
                    if (ii < 0 || jj < 0 || ii >= g.cols || jj >= g.rows) continue;
                    const int q = g.index(ii, jj);
                    if (g.unc_q8[q] > limit_q8) continue;
                    su += scratch_u[q];
                    sv += scratch_v[q];
                    ++count;
                }
            if (count > 0) {
                g.u_q8[k] = static_cast<int32_t>(round_div_sym(su, count));
                g.v_q8[k] = static_cast<int32_t>(round_div_sym(sv, count));
            }
        }
}

// PatchGrid::sample at every pixel of `box`, value for value, with each column's and row's
// grid position found once.
void spread_grid(const PatchGrid& g, const Box& box, ImageView<int32_t> u, ImageView<int32_t> v,
                 ImageView<int32_t> unc) {
    GridPos cols[kMaxWidth];
    for (int x = box.x0; x < box.x1; ++x) cols[x - box.x0] = grid_pos(grid_coord_q8(x << kQ8, g.x0, g.size, g.step), g.cols);
    for (int y = box.y0; y < box.y1; ++y) {
        const GridPos gy = grid_pos(grid_coord_q8(y << kQ8, g.y0, g.size, g.step), g.rows);
        const int j = nearest(gy);
        for (int x = box.x0; x < box.x1; ++x) {
            const GridPos& gx = cols[x - box.x0];
            u.at(x, y) = bilinear(g.u_q8, g.cols, gx, gy);
            v.at(x, y) = bilinear(g.v_q8, g.cols, gx, gy);
            unc.at(x, y) = g.unc_q8[j * g.cols + nearest(gx)];
        }
    }
}

}  // namespace

namespace {

// One level's patch fits, for a band of its grid's rows.
struct LevelJob {
    LevelFit fit;
    const LevelImages* im;
    PatchGrid* grid;
    const PatchGrid* coarser;
    const PatchGrid* before;
    bool have_before;
    int size;
    int bands;
};

void fit_rows(const LevelJob& job, int j0, int j1) {
    const LevelFit& c = job.fit;
    PatchGrid& g = *job.grid;
    for (int j = j0; j < j1; ++j)
        for (int i = 0; i < g.cols; ++i) {
            const int px = g.x0 + i * g.step, py = g.y0 + j * g.step;
            const int32_t cx = g.centre_x_q8(i), cy = g.centre_y_q8(j);
            PatchFit best;
            bool any = false;
            FlowQ8 tried[3];
            int tried_count = 0;
            auto offer = [&](FlowQ8 start) {
                // Starts this close iterate to the same result: the first one stands for both.
                for (int q = 0; q < tried_count; ++q)
                    if (abs_i32(start.u_q8 - tried[q].u_q8) <= kSameStartQ8 &&
                        abs_i32(start.v_q8 - tried[q].v_q8) <= kSameStartQ8)
                        return;
                tried[tried_count++] = start;
                const PatchFit f = fit_patch(c, px, py, job.size, start.u_q8, start.v_q8);
                if (!any || f.unc_q8 <= best.unc_q8) best = f;  // ties to the later start
                any = true;
            };
            if (c.coarsest) {
                offer({0, 0});
                if (job.have_before) offer(job.before->sample(cx, cy));
                offer(search_patch(*job.im, px, py, job.size));
            } else {
                if (job.have_before) offer(job.before->sample(cx, cy));
                const FlowQ8 up = job.coarser->sample(cx / 2, cy / 2);
                offer({2 * up.u_q8, 2 * up.v_q8});
            }
            const int k = g.index(i, j);
            g.u_q8[k] = best.u_q8;
            g.v_q8[k] = best.v_q8;
            g.unc_q8[k] = best.unc_q8;
        }
}

void fit_band(void* context, int band) {
    const LevelJob& job = *static_cast<const LevelJob*>(context);
    const int rows = job.grid->rows;
    fit_rows(job, band * rows / job.bands, (band + 1) * rows / job.bands);
}

}  // namespace

void estimate_patch_flow(const PyramidRing& ring, const FlowConfig& config, int levels, int stop_level, Rect region,
                         int level0_patch, int anchor_x, int anchor_y, PatchPyramid& patches, BandRunner* runner) {
    patches.next_frame();
    const Taps& taps_t = config.nbhd_n == 3 ? kTaps3 : kTaps5;
    const int coarsest = levels - 1;
    for (int l = coarsest; l >= stop_level; --l) {
        LevelImages im;
        for (int k = -2; k <= 2; ++k) im.frame[k + 2] = ring.at(k).level(l);
        im.pad = Pyramid::kPad;
        const int lw = im.frame[2].width, lh = im.frame[2].height;
        const int size = l == 0 ? level0_patch : kCoarsePatch;
        const int step = l == 0 ? level0_patch : coarse_patch_step(l);
        // Coarser levels reach a step beyond the region, so the finer patches at its edge have
        // a coarser patch centre beyond theirs to start from.
        const Box box = level_box(region, l, l == stop_level ? 0 : step, lw, lh, false);
        PatchGrid& g = patches.current(l);
        if (l == 0)
            layout(g, box, size, step, anchor_x, anchor_y);
        else
            layout(g, box, size, step, box.x0, box.y0);
        const PatchGrid& before = patches.previous(l);
        LevelJob job{{&im, &config, &taps_t, l == coarsest ? config.iterations_coarsest : config.iterations,
                      l == coarsest, l == coarsest ? 2 * kOneQ8 : kOneQ8, reliability_limit_q8(config, l)},
                     &im,
                     &g,
                     &patches.current(l + 1 < levels ? l + 1 : l),
                     &before,
                     before.count() > 0 && l >= 1,  // none after PatchPyramid::clear()
                     size,
                     1};
        const int bands = runner ? (runner->concurrency() < g.rows ? runner->concurrency() : g.rows) : 1;
        if (bands > 1) {
            job.bands = bands;
            runner->run(bands, fit_band, &job);
        } else {
            fit_rows(job, 0, g.rows);
        }
        correct_grid(g, job.fit.limit_q8, patches.scratch_u(), patches.scratch_v());
    }
}

void spread_patch_flow(const PatchPyramid& patches, int level, Rect region, ImageView<int32_t> u,
                       ImageView<int32_t> v, ImageView<int32_t> uncertainty) {
    spread_grid(patches.current(level), level_box(region, level, 0, u.width, u.height, false), u, v, uncertainty);
}

namespace detail {

const char* patch_simd_backend() { return simd::kBackend; }

void warp_patch_region(ImageView<const int16_t> img, int pad, int rx, int ry, int n, int32_t dx_q8, int32_t dy_q8,
                       int32_t* out, bool vector) {
    auto* rows = reinterpret_cast<int32_t(*)[kRowStride]>(out);
    auto vec = [&](auto size) {
        constexpr int kN = decltype(size)::value;
        RegionRows r;
        warp_region_vec<kN>(img, pad, rx, ry, dx_q8, dy_q8, r);
        for (int Y = 0; Y < kN; ++Y)
            for (int X = 0; X < kN; ++X) rows[Y][X] = r[Y][X] + kBias;
    };
    switch (n) {
        case 8: return vector ? vec(std::integral_constant<int, 8>{}) : warp_region<8>(img, rx, ry, dx_q8, dy_q8, rows);
        case 10: return vector ? vec(std::integral_constant<int, 10>{}) : warp_region<10>(img, rx, ry, dx_q8, dy_q8, rows);
        case 12: return vector ? vec(std::integral_constant<int, 12>{}) : warp_region<12>(img, rx, ry, dx_q8, dy_q8, rows);
        default: return;
    }
}

void patch_normal_sums(const ImageView<const int16_t> (&frames)[5], int pad, int px, int py, int p, bool five_frames,
                       int32_t u_q8, int32_t v_q8, int64_t* sums, bool vector) {
    LevelImages im;
    for (int k = 0; k < 5; ++k) im.frame[k] = frames[k];
    im.pad = pad;
    const Taps& taps = five_frames ? kTaps5 : kTaps3;
    (vector ? sums_for<false>(p, taps) : sums_for<true>(p, taps))(im, px, py, u_q8, v_q8, sums);
}

}  // namespace detail

}  // namespace easecam::algo
