// The flow estimator evaluated per patch (FlowEvaluation::kPatch): the least squares of
// fx*u + fy*v + ft - f*w over a patch's P x P pixels x N frames, solved once per patch on a grid
// coarse to fine, each patch's stack warped by the patch's own flow. At level 0 the patches tile
// the speed cells of the window (docs/algorithm.md, step 4), so a cell's flow is the
// reliability-weighted mean of four patch solutions instead of C x C per-pixel solutions.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "easecam/algo/band_runner.h"
#include "easecam/algo/capacity.h"
#include "easecam/algo/config.h"
#include "easecam/algo/flow.h"
#include "easecam/algo/image.h"
#include "easecam/algo/pyramid.h"

namespace easecam::algo {

// Level 0's patches tile each speed cell 2 x 2 (a cell of C px holds four C/2 patches, and the
// half-overlapping cells share them); above level 0 patches are kCoarsePatch px, spaced
// coarse_patch_step(). Patch sizes stay near the dense L x M (5 x 5): over a much larger patch
// the affine illumination term no longer absorbs a soft shadow's edge, and the edge reads as
// motion. The small levels are sampled densely: a patch there spans the whole hand, and only
// some positions sit on it.
inline constexpr int kMinPatch = 4;      // smallest level-0 patch, px (a speed cell of 8)
inline constexpr int kMaxPatch = 8;      // largest level-0 patch, px (a speed cell of 16)
inline constexpr int kCoarsePatch = 6;   // patch size above level 0, px
constexpr int coarse_patch_step(int level) { return level == 1 ? 4 : 2; }

// Patches a grid of one level can hold: its smallest spacing over the level's capacity, plus
// the patches that overhang its edges.
constexpr std::size_t patch_capacity(int l) {
    const int step = l == 0 ? kMinPatch : coarse_patch_step(l);
    return static_cast<std::size_t>(level_capacity_w(l) / step + 3) * (level_capacity_h(l) / step + 3);
}
constexpr std::size_t patch_pool_capacity() {
    std::size_t n = 0;
    for (int l = 0; l < kMaxLevels; ++l) n += patch_capacity(l);
    return n;
}
constexpr std::size_t max_patch_capacity() {
    std::size_t n = 0;
    for (int l = 0; l < kMaxLevels; ++l) n = patch_capacity(l) > n ? patch_capacity(l) : n;
    return n;
}

// The flow of one level at patch centres. Patch (i, j) covers level pixels
// [x0 + i*step, x0 + i*step + size) x [y0 + j*step, ...); its flow is in px/frame x 256 at that
// level's scale, its reliability index as in FlowField (kUnreliable when singular).
struct PatchGrid {
    int x0 = 0, y0 = 0;
    int step = 0, size = 0;
    int cols = 0, rows = 0;  // 0: not computed this frame
    int32_t* u_q8 = nullptr;
    int32_t* v_q8 = nullptr;
    int32_t* unc_q8 = nullptr;
    std::size_t capacity = 0;

    int count() const { return cols * rows; }
    int index(int i, int j) const { return j * cols + i; }
    // Centre of patch i (column) or j (row), level pixels x 256.
    int32_t centre_x_q8(int i) const { return (x0 + i * step) * 256 + (size - 1) * 128; }  // x0 may be < 0
    int32_t centre_y_q8(int j) const { return (y0 + j * step) * 256 + (size - 1) * 128; }
    // The flow at a level position (x 256): bilinear between the nearest patch centres,
    // clamped to the grid; with unc_q8_out, also the nearest patch's reliability index.
    FlowQ8 sample(int32_t x_q8, int32_t y_q8, int32_t* unc_q8_out = nullptr) const;
};

// The patch grids of the pyramid levels, for this frame and the one before (the previous
// frame's flow is one of each level's starts).
class PatchPyramid {
public:
    PatchPyramid() = default;
    PatchPyramid(const PatchPyramid&) = delete;
    PatchPyramid& operator=(const PatchPyramid&) = delete;

    // Forgets every estimate (a new stream).
    void clear();
    // Makes this frame's grids the previous ones and empties the current ones.
    void next_frame();
    PatchGrid& current(int level) { return grids_[cur_][level]; }
    const PatchGrid& current(int level) const { return grids_[cur_][level]; }
    const PatchGrid& previous(int level) const { return grids_[1 - cur_][level]; }
    // Room for one grid's u and v while it is corrected.
    int32_t* scratch_u() { return scratch_u_.data(); }
    int32_t* scratch_v() { return scratch_v_.data(); }

private:
    void bind();
    static constexpr std::size_t kPool = patch_pool_capacity();
    std::array<int32_t, 2 * 3 * kPool> data_{};
    std::array<int32_t, max_patch_capacity()> scratch_u_{};
    std::array<int32_t, max_patch_capacity()> scratch_v_{};
    PatchGrid grids_[2][kMaxLevels]{};
    int cur_ = 0;
    bool bound_ = false;
};

// Computes the flow at the centre frame of `ring` on levels levels-1 down to stop_level, per
// patch, covering `region` (full-resolution coordinates), into `patches`' current grids. Level
// 0's patches are `level0_patch` px (kMinPatch..kMaxPatch) and as far apart, aligned so that
// one starts at (anchor_x, anchor_y) (the speed window's corner). With a runner, each level's
// patch rows are cut into bands that it may run in parallel (the same result bit for bit).
void estimate_patch_flow(const PyramidRing& ring, const FlowConfig& config, int levels, int stop_level, Rect region,
                         int level0_patch, int anchor_x, int anchor_y, PatchPyramid& patches,
                         BandRunner* runner = nullptr);
// Spreads the current grid of `level` over that level's planes inside `region`
// (PatchGrid::sample at every pixel), for the readers of a per-pixel field.
void spread_patch_flow(const PatchPyramid& patches, int level, Rect region, ImageView<int32_t> u,
                       ImageView<int32_t> v, ImageView<int32_t> uncertainty);

namespace detail {

// For the tests: the patch warp of an n x n region (n = 8, 10 or 12; out has rows of 16) with
// the vector backend or the scalar reference (both replicate the edge pixels; `pad`: columns
// beyond each edge of the images' rows that hold copies of the edge pixel, as in Pyramid); the sums of the
// normal equations of a patch of size p (kMinPatch..kMaxPatch) at (px, py) over five frames
// (t-2..t+2; the outer two unused unless five_frames) warped by k x (u, v), vector or scalar
// reference (detail::Term order, detail::kTermCount of them). And the vector backend's name.
void warp_patch_region(ImageView<const int16_t> img, int pad, int rx, int ry, int n, int32_t dx_q8, int32_t dy_q8,
                       int32_t* out, bool vector);
void patch_normal_sums(const ImageView<const int16_t> (&frames)[5], int pad, int px, int py, int p, bool five_frames,
                       int32_t u_q8, int32_t v_q8, int64_t* sums, bool vector);
const char* patch_simd_backend();

}  // namespace detail

}  // namespace easecam::algo
