// The flow estimator evaluated per patch (FlowEvaluation::kPatch): the least squares of
// fx*u + fy*v + ft - f*w over a patch's P x P pixels x N frames, solved once per patch on a grid
// of spacing P/2, coarse to fine, each patch's stack warped by the patch's own flow. At level 0
// the patches are the speed cells of the window (docs/algorithm.md, step 4), so v(t) reads the
// estimator's solution for each cell directly instead of a mean of per-pixel solutions.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "easecam/algo/capacity.h"
#include "easecam/algo/config.h"
#include "easecam/algo/flow.h"
#include "easecam/algo/image.h"
#include "easecam/algo/pyramid.h"

namespace easecam::algo {

inline constexpr int kMinPatch = 8;     // smallest patch, px (even): grids are spaced >= 4 px
inline constexpr int kMaxPatch = 16;    // largest patch, px (even)
inline constexpr int kCoarsePatch = 8;  // patch size at the levels above 0

// Patches a grid of one level can hold: spacing >= kMinPatch / 2 over the level's capacity,
// plus the patches that overhang its edges.
constexpr std::size_t patch_capacity(int l) {
    constexpr int kMinStep = kMinPatch / 2;
    return static_cast<std::size_t>(level_capacity_w(l) / kMinStep + 3) * (level_capacity_h(l) / kMinStep + 3);
}
constexpr std::size_t patch_pool_capacity() {
    std::size_t n = 0;
    for (int l = 0; l < kMaxLevels; ++l) n += patch_capacity(l);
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
    int32_t centre_x_q8(int i) const { return ((x0 + i * step) << 8) + ((size - 1) << 7); }
    int32_t centre_y_q8(int j) const { return ((y0 + j * step) << 8) + ((size - 1) << 7); }
    // The flow at a level position (x 256): bilinear between the nearest patch centres,
    // clamped to the grid.
    FlowQ8 sample(int32_t x_q8, int32_t y_q8) const;
    int32_t sample_uncertainty(int32_t x_q8, int32_t y_q8) const;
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
    // Room for one grid's u and v while it is corrected (a level-0 grid is the largest).
    int32_t* scratch_u() { return scratch_u_.data(); }
    int32_t* scratch_v() { return scratch_v_.data(); }

private:
    void bind();
    static constexpr std::size_t kPool = patch_pool_capacity();
    std::array<int32_t, 2 * 3 * kPool> data_{};
    std::array<int32_t, patch_capacity(0)> scratch_u_{};
    std::array<int32_t, patch_capacity(0)> scratch_v_{};
    PatchGrid grids_[2][kMaxLevels]{};
    int cur_ = 0;
    bool bound_ = false;
};

// Computes the flow at the centre frame of `ring` on levels levels-1 down to stop_level, per
// patch, covering `region` (full-resolution coordinates). Level 0's patches are
// `level0_patch` px (kMinPatch..kMaxPatch, even), aligned so that one starts at (anchor_x,
// anchor_y) (the speed window's corner). The grid of stop_level is also spread over `flow`'s plane of that
// level inside the region (bilinear), for the readers of a per-pixel field.
void estimate_patch_flow(const PyramidRing& ring, const FlowConfig& config, int levels, int stop_level, Rect region,
                         int level0_patch, int anchor_x, int anchor_y, PatchPyramid& patches, FlowPyramid& flow);

}  // namespace easecam::algo
