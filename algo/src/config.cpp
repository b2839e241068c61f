#include "easecam/algo/config.h"

#include "easecam/algo/capacity.h"
#include "easecam/algo/fixed_point.h"

namespace easecam::algo {

namespace {

bool odd_in(int v, int lo, int hi) { return v >= lo && v <= hi && (v % 2) == 1; }

}  // namespace

Status validate(const EngineConfig& c) {
    if (c.width < 16 || c.height < 12)
        return {StatusCode::kInvalidArgument, "frame size must be at least 16x12"};
    if (c.width > kMaxWidth || c.height > kMaxHeight)
        return {StatusCode::kCapacityExceeded,
                "frame size exceeds the engine capacity (EASECAM_MAX_WIDTH x EASECAM_MAX_HEIGHT)"};
    if (c.flow.levels < 0 || c.flow.levels > kMaxLevels)
        return {StatusCode::kInvalidArgument, "flow.levels must be 0 (automatic) or 1..6"};
    if (c.flow.levels > 0 && ((c.width >> (c.flow.levels - 1)) < 4 ||
                              (c.height >> (c.flow.levels - 1)) < 4))
        return {StatusCode::kInvalidArgument, "flow.levels too many for the frame size"};
    if (!odd_in(c.flow.nbhd_l, 1, kMaxNeighbourhood) || !odd_in(c.flow.nbhd_m, 1, kMaxNeighbourhood))
        return {StatusCode::kInvalidArgument, "neighbourhood L and M must be odd, 1..9"};
    if (c.flow.nbhd_n != 3 && c.flow.nbhd_n != 5)
        return {StatusCode::kInvalidArgument, "neighbourhood N (frames) must be 3 or 5"};
    if (c.flow.iterations_coarsest < 1 || c.flow.iterations_coarsest > 8 ||
        c.flow.iterations < 1 || c.flow.iterations > 8)
        return {StatusCode::kInvalidArgument, "flow iterations must be 1..8"};
    if (c.flow.max_uncertainty_q8 <= 0)
        return {StatusCode::kInvalidArgument, "flow.max_uncertainty must be positive"};
    if (c.flow.constraint_noise_q7 < 0)
        return {StatusCode::kInvalidArgument, "flow.constraint_noise must not be negative"};
    const TrackerConfig& t = c.tracker;
    if (t.window_w < 0 || t.window_h < 0)
        return {StatusCode::kInvalidArgument, "window size must not be negative"};
    if ((t.window_w != 0 && t.window_w < 8) || (t.window_h != 0 && t.window_h < 8))
        return {StatusCode::kInvalidArgument, "window must be at least 8x8 pixels"};
    if (t.window_w > c.width || t.window_h > c.height)
        return {StatusCode::kInvalidArgument, "window larger than the frame"};
    if (t.speed_cell < 0 || t.speed_cell > 64)
        return {StatusCode::kInvalidArgument, "speed cell must be 0 (automatic) or 1..64 pixels"};
    if (t.marker_given && (t.marker.x_q8 < 0 || t.marker.y_q8 < 0 ||
                           t.marker.x_q8 > (c.width - 1) * kOneQ8 ||
                           t.marker.y_q8 > (c.height - 1) * kOneQ8))
        return {StatusCode::kInvalidArgument, "marker outside the frame"};
    return Status::success();
}

void resolve_window_size(const EngineConfig& c, int& window_w, int& window_h) {
    // Default Wx: 0.3 x width, even, at least 16 (48x48 at the paper's 160x120), so that wrist
    // to fingertips stay inside the window over the five frames (paper §3.2 step 3).
    int w = c.tracker.window_w;
    if (w == 0) w = ((c.width * 3 / 10) + 1) & ~1;
    if (w < 16) w = 16;
    int h = c.tracker.window_h != 0 ? c.tracker.window_h : w;
    if (w > c.width) w = c.width;
    if (h > c.height) h = c.height;
    window_w = w;
    window_h = h;
}

int resolve_speed_cell(const EngineConfig& c) {
    if (c.tracker.speed_cell > 0) return c.tracker.speed_cell;
    // Per-pixel flow estimates share most of their L x M data with their neighbours, so the 9
    // largest of thousands of pixels are the noise tail, not the hand. Cells of a quarter of the
    // window still resolve the fastest part of a hand (fingers) and average that tail away.
    // But a flat palm measures nothing: the motion is read in bands of fixed width in pixels
    // beside the hand's edges, so a wider cell mixes in more static background and reads low
    // (a vertical move at 320x240 with 24 px cells: 14-23 % low). Hence at most kMaxAutoSpeedCell.
    int w = 0, h = 0;
    resolve_window_size(c, w, h);
    int cell = (w < h ? w : h) / 4;
    if (cell > kMaxAutoSpeedCell) cell = kMaxAutoSpeedCell;
    return cell < 4 ? 4 : (cell & ~1);
}

int resolve_levels(const EngineConfig& c) {
    if (c.flow.levels > 0) return c.flow.levels;
    // Enough levels that the coarsest is about 16x12 or more: each level halves the motion, so
    // 12 px/frame at 160x120 (4 levels) is 1.5 px/frame at the coarsest.
    int levels = 1;
    while (levels < kMaxLevels && (c.width >> levels) >= 16 && (c.height >> levels) >= 12) ++levels;
    return levels;
}

}  // namespace easecam::algo
