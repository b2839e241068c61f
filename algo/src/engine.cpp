#include "easecam/algo/engine.h"

#include "easecam/algo/fixed_point.h"

namespace easecam::algo {

namespace {

// Marker search (live mode): the hand is declared found when the mean coherent motion in a
// window-sized box exceeds this (px/frame x 256, full resolution).
constexpr int32_t kPlaceScoreQ8 = 64;  // 0.25 px/frame
// Below this window speed the marker does not move: at rest the flow is noise.
constexpr int32_t kTrackMinSpeedQ8 = 26;  // 0.1 px/frame
// Above this the marker is also pulled towards the centroid of the moving pixels.
constexpr int32_t kRecentreMinSpeedQ8 = 128;  // 0.5 px/frame

// Above this hand speed the next frame's cells are gated by the hand's last flow: a cell is
// the hand's only if its flow is within half the hand's speed (at least kGateMinToleranceQ8)
// across the hand's direction, and along it between standing still and twice the speed. A moving shadow edge or spotlight makes cells whose apparent motion has nothing to do with
// the hand's, and, being faster, they would otherwise win the speed and drag the marker away.
constexpr int32_t kGateMinSpeedQ8 = 256;     // 1 px/frame
constexpr int32_t kGateMinToleranceQ8 = 128;  // 0.5 px/frame
// The prediction counts once the hand has moved above the gate speed this many frames in a row:
// the first frame of a move straddles rest and motion, and its flow is no direction to hold to.
constexpr int32_t kGateMinMovingFrames = 2;
// Fewer gated cells than this: the prediction no longer holds (the hand stopped or turned at
// once), and all cells count.
constexpr int kGateMinCells = 3;

// The marker search runs on level 1 (the engine has at least 2 levels). At level 2 and coarser a
// soft moving shadow's edge is as sharp as a hand's and its vectors pass as reliable motion; at
// level 1 the affine illumination term explains most of it (the --shadow synthetic gestures).
constexpr int kLocatorLevel = 1;

// A flow vector's weight in a cell's mean: its inverse predicted variance (well-textured
// vectors decide, flat or corrected ones barely count), bounded at both ends.
int64_t reliability_weight(int32_t unc_q8) {
    const int64_t unc = unc_q8 > 4096 ? 4096 : unc_q8;
    return (int64_t{1} << 30) / (unc * unc + 64);
}

}  // namespace

bool uses_patch_flow(const EngineConfig& config) {
    // Patches serve even cells of 2 x kMinPatch..2 x kMaxPatch px that fit the window; other
    // cells (1 = the paper's per-pixel rule) need the per-pixel evaluation.
    int window_w = 0, window_h = 0;
    resolve_window_size(config, window_w, window_h);
    const int cell = resolve_speed_cell(config);
    return config.flow.evaluation == FlowEvaluation::kPatch && cell >= 2 * kMinPatch && cell <= 2 * kMaxPatch &&
           cell % 2 == 0 && cell < window_w && cell < window_h;
}

Status SpeedEngine::configure(const EngineConfig& config) {
    if (Status s = validate(config); !s) return s;
    config_ = config;
    resolve_window_size(config_, window_w_, window_h_);
    levels_ = resolve_levels(config_);
    speed_cell_ = resolve_speed_cell(config_);
    if (levels_ < 2) return {StatusCode::kInvalidArgument, "the engine needs at least 2 pyramid levels"};
    patch_mode_ = uses_patch_flow(config_);
    if (!patch_mode_ && dense_ == nullptr)
        return {StatusCode::kInvalidArgument,
                "this configuration needs the dense evaluation (--flow dense, or a speed cell other than 8-16 px), "
                "and the engine has no storage for it"};
    static_assert(kLocatorLevel == 1, "locator_flow_ is sized for level 1");
    locator_flow_.shape(config_.width, config_.height);
    if (dense_) dense_->flow.shape(config_.width, config_.height, levels_);
    locator_.configure(kLocatorLevel, window_w_, window_h_,
                       reliability_limit_q8(config_.flow, kLocatorLevel));
    reset();
    return Status::success();
}

void SpeedEngine::reset() {
    ring_.reset();
    if (dense_) dense_->flow.clear();
    locator_flow_.clear();
    patches_.clear();
    spread_pending_ = false;
    pushed_ = 0;
    marker_placed_ = config_.tracker.marker_given;
    hand_flow_ = {};
    moving_frames_ = 0;
    marker_ = config_.tracker.marker_given
                  ? config_.tracker.marker
                  : PointQ8{(config_.width / 2) << kQ8, (config_.height / 2) << kQ8};
    region_ = {};
}

void SpeedEngine::place_marker(PointQ8 marker) {
    marker_ = marker;
    marker_placed_ = true;
}

Rect SpeedEngine::window_at(PointQ8 m) const {
    Rect r;
    r.w = window_w_;
    r.h = window_h_;
    r.x = clamp_i32(((m.x_q8 + 128) >> kQ8) - window_w_ / 2, 0, config_.width - window_w_);
    r.y = clamp_i32(((m.y_q8 + 128) >> kQ8) - window_h_ / 2, 0, config_.height - window_h_);
    return r;
}

int32_t SpeedEngine::window_speed(const Rect& win, FlowQ8& marker_flow, int32_t& reliable_permille) {
    // The kTopSpeeds fastest cells, kept sorted by speed, descending (insertion into a tiny
    // array), with their mean flow and centre: the marker follows the cells that give v(t).
    struct Cell {
        int32_t speed_q8, u_q8, v_q8, cx, cy;
    };
    struct TopCells {
        Cell top[kTopSpeeds]{};
        int count = 0;
        void offer(const Cell& c) {
            if (count == kTopSpeeds && c.speed_q8 <= top[kTopSpeeds - 1].speed_q8) return;
            int i = count < kTopSpeeds ? count++ : kTopSpeeds - 1;
            while (i > 0 && top[i - 1].speed_q8 < c.speed_q8) {
                top[i] = top[i - 1];
                --i;
            }
            top[i] = c;
        }
    };
    TopCells all, gated;
    const int32_t hand_speed = hypot_q(hand_flow_.u_q8, hand_flow_.v_q8);
    const bool gate = hand_speed >= kGateMinSpeedQ8 && moving_frames_ >= kGateMinMovingFrames;
    // Along the hand's direction the flow may change fast (a move that starts at speed reads
    // half, then all of it; a stop reads nothing); across it, only by the tolerance.
    const int64_t hs = hand_speed;
    const int64_t across = hs / 2 > kGateMinToleranceQ8 ? hs / 2 : kGateMinToleranceQ8;
    auto consistent_with_hand = [&](int64_t u, int64_t v) {
        const int64_t along_x_hs = u * hand_flow_.u_q8 + v * hand_flow_.v_q8;   // along * |hand|
        const int64_t across_x_hs = u * hand_flow_.v_q8 - v * hand_flow_.u_q8;  // across * |hand|
        const int64_t abs_across = across_x_hs < 0 ? -across_x_hs : across_x_hs;
        return abs_across <= across * hs && along_x_hs >= -kGateMinToleranceQ8 * hs &&
               along_x_hs <= (3 * hs + kOneQ8) * hs;
    };
    const int32_t limit = reliability_limit_q8(config_.flow, 0);
    auto offer = [&](const Cell& c) {
        all.offer(c);
        if (gate && consistent_with_hand(c.u_q8, c.v_q8)) gated.offer(c);
    };
    int reliable = 0;
    int area = win.w * win.h;
    if (patch_mode_) {
        // A cell is 2 x 2 level-0 patches; its flow is their mean weighted as the per-pixel rule
        // weighs pixels, and a cell without a reliable patch is no speed sample.
        const PatchGrid& g = patches_.current(0);
        const int cell = 2 * g.size;
        area = 0;
        for (int j = 0; j + 1 < g.rows; ++j)
            for (int i = 0; i + 1 < g.cols; ++i) {
                const int x0 = g.x0 + i * g.step, y0 = g.y0 + j * g.step;
                if (x0 < win.x || y0 < win.y || x0 + cell > win.x + win.w || y0 + cell > win.y + win.h) continue;
                int64_t su = 0, sv = 0, sw = 0;
                int reliable_in_cell = 0;
                for (int q = 0; q < 4; ++q) {
                    const int k = g.index(i + (q & 1), j + (q >> 1));
                    reliable_in_cell += g.unc_q8[k] <= limit;
                    const int64_t w = reliability_weight(g.unc_q8[k]);
                    su += w * g.u_q8[k];
                    sv += w * g.v_q8[k];
                    sw += w;
                }
                if (reliable_in_cell == 0) continue;
                const int32_t u = static_cast<int32_t>(su / sw), v = static_cast<int32_t>(sv / sw);
                offer({hypot_q(u, v), u, v, x0 + cell / 2, y0 + cell / 2});
            }
        // Reliable share over the window's patches.
        for (int j = 0; j < g.rows; ++j)
            for (int i = 0; i < g.cols; ++i) {
                const int x0 = g.x0 + i * g.step, y0 = g.y0 + j * g.step;
                if (x0 < win.x || y0 < win.y || x0 + g.size > win.x + win.w || y0 + g.size > win.y + win.h) continue;
                ++area;
                reliable += g.unc_q8[g.index(i, j)] <= limit;
            }
    } else {
    const FlowField f = dense_->flow.level(0);
    for (int y = win.y; y < win.y + win.h; ++y)
        for (int x = win.x; x < win.x + win.w; ++x)
            if (f.uncertainty_q8.at(x, y) <= limit) ++reliable;
    const int cell = speed_cell_ < win.w && speed_cell_ < win.h ? speed_cell_ : 1;
    const int step = cell > 1 ? cell / 2 : 1;
    for (int y0 = win.y; y0 + cell <= win.y + win.h; y0 += step)
        for (int x0 = win.x; x0 + cell <= win.x + win.w; x0 += step) {
            // The cell's flow is the mean of its pixels weighted by their reliability (inverse
            // predicted variance): well-textured pixels decide, flat or corrected ones barely count.
            // A cell without a single reliable pixel (a plain wall) holds only filled-in or stale
            // flow: it is not a speed sample.
            int64_t su = 0, sv = 0, sw = 0;
            int reliable_in_cell = 0;
            for (int y = y0; y < y0 + cell; ++y)
                for (int x = x0; x < x0 + cell; ++x) {
                    const int32_t unc_q8 = f.uncertainty_q8.at(x, y);
                    if (unc_q8 <= limit) ++reliable_in_cell;
                    const int64_t w = reliability_weight(unc_q8);
                    su += w * f.u_q8.at(x, y);
                    sv += w * f.v_q8.at(x, y);
                    sw += w;
                }
            if (reliable_in_cell == 0) continue;
            const int32_t u = static_cast<int32_t>(su / sw), v = static_cast<int32_t>(sv / sw);
            offer({hypot_q(u, v), u, v, x0 + cell / 2, y0 + cell / 2});
        }
    }
    const TopCells& chosen = gate && gated.count >= kGateMinCells ? gated : all;
    const Cell* top = chosen.top;
    const int count = chosen.count;
    reliable_permille = area > 0 ? static_cast<int32_t>((reliable * 1000LL) / area) : 0;
    const int32_t speed = count == 0 ? 0 : top[count / 2].speed_q8;

    // The hand's motion: the mean flow of the fastest cells that move at least half as fast as
    // v(t), and their centroid (to keep the window centred on the hand). Pixel-wise means
    // would mix in the hand's blurred edges and the forearm, and the window would fall behind.
    marker_flow = {};
    hand_flow_ = {};
    const int32_t was_moving = moving_frames_;
    moving_frames_ = 0;
    if (speed < kTrackMinSpeedQ8) return speed;
    int64_t su = 0, sv = 0, sx = 0, sy = 0;
    int n = 0;
    for (int i = 0; i < count; ++i) {
        if (top[i].speed_q8 < speed / 2) continue;
        su += top[i].u_q8;
        sv += top[i].v_q8;
        sx += top[i].cx;
        sy += top[i].cy;
        ++n;
    }
    if (n == 0) return speed;
    marker_flow.u_q8 = static_cast<int32_t>(su / n);
    marker_flow.v_q8 = static_cast<int32_t>(sv / n);
    hand_flow_ = marker_flow;
    if (hypot_q(hand_flow_.u_q8, hand_flow_.v_q8) >= kGateMinSpeedQ8) moving_frames_ = was_moving + 1;
    if (speed >= kRecentreMinSpeedQ8 && !config_.tracker.window_fixed) {
        const int32_t cx_q8 = static_cast<int32_t>((sx << kQ8) / n);
        const int32_t cy_q8 = static_cast<int32_t>((sy << kQ8) / n);
        marker_flow.u_q8 += (cx_q8 - marker_.x_q8) / 4;
        marker_flow.v_q8 += (cy_q8 - marker_.y_q8) / 4;
    }
    return speed;
}

void SpeedEngine::flow_to(int stop_level, Rect region, Rect window) {
    spread_pending_ = false;
    if (!patch_mode_) {
        estimate_flow(ring_, config_.flow, levels_, stop_level, region, dense_->flow, dense_->work);
        return;
    }
    estimate_patch_flow(ring_, config_.flow, levels_, stop_level, region, speed_cell_ / 2, window.x, window.y, patches_,
                        runner_);
    // The locator reads a per-pixel field; window mode reads the grid, and flow() spreads it.
    if (stop_level == kLocatorLevel)
        spread_patch_flow(patches_, stop_level, region, locator_flow_.u(), locator_flow_.v(),
                          locator_flow_.uncertainty());
    else
        spread_pending_ = true;
}

FlowField SpeedEngine::located_flow() const {
    return patch_mode_ ? locator_flow_.field() : dense_->flow.level(kLocatorLevel);
}

FlowField SpeedEngine::flow() {
    if (dense_ == nullptr) return {};
    if (spread_pending_) {
        spread_patch_flow(patches_, 0, region_, dense_->flow.u(0), dense_->flow.v(0), dense_->flow.uncertainty(0));
        spread_pending_ = false;
    }
    return dense_->flow.level(0);
}

Status SpeedEngine::push_locate(const GrayFrame& frame, int32_t& score_q8, PointQ8& position) {
    if (frame.width != config_.width || frame.height != config_.height || frame.data == nullptr)
        return {StatusCode::kInvalidArgument, "frame size differs from the configured size"};
    ring_.push(frame, levels_);
    ++pushed_;
    score_q8 = 0;
    position = marker_;
    if (!ring_.full()) return Status::success();
    region_ = {0, 0, config_.width, config_.height};
    flow_to(locator_.level(), region_, region_);
    const LocatorResult r = locator_.evaluate(located_flow());
    score_q8 = r.score_q8;
    position = r.position;
    return Status::success();
}

Status SpeedEngine::push(const GrayFrame& frame, FrameOutput& out) {
    if (frame.width != config_.width || frame.height != config_.height || frame.data == nullptr)
        return {StatusCode::kInvalidArgument, "frame size differs from the configured size"};
    ring_.push(frame, levels_);
    ++pushed_;
    out = FrameOutput{};
    out.frame = pushed_ - 1 - kStackFrames / 2;
    if (!ring_.full()) {
        out.marker = marker_;
        out.window = window_at(marker_);
        return Status::success();
    }
    const Rect full{0, 0, config_.width, config_.height};
    if (!marker_placed_) {
        region_ = full;
        flow_to(locator_.level(), full, full);
        const LocatorResult r = locator_.evaluate(located_flow());
        if (r.score_q8 >= kPlaceScoreQ8) place_marker(r.position);
        out.marker = marker_;
        out.window = window_at(marker_);
        out.marker_placed = marker_placed_;
        if (!marker_placed_) return Status::success();
    }
    const Rect win = window_at(marker_);
    region_ = config_.tracker.mode == RegionMode::kFullFrame ? full : win;
    flow_to(0, region_, win);
    out.has_speed = true;
    out.marker = marker_;
    out.window = win;
    out.marker_placed = true;
    out.speed_q8 = window_speed(win, out.marker_flow, out.reliable_permille);
    if (!config_.tracker.window_fixed) {
        marker_.x_q8 = clamp_i32(marker_.x_q8 + out.marker_flow.u_q8, 0, (config_.width - 1) << kQ8);
        marker_.y_q8 = clamp_i32(marker_.y_q8 + out.marker_flow.v_q8, 0, (config_.height - 1) << kQ8);
    }
    return Status::success();
}

}  // namespace easecam::algo
