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

int locator_level(int levels) { return levels - 1 < 2 ? (levels - 1 < 1 ? 1 : levels - 1) : 2; }

}  // namespace

Status SpeedEngine::configure(const EngineConfig& config) {
    if (Status s = validate(config); !s) return s;
    config_ = config;
    resolve_window_size(config_, window_w_, window_h_);
    levels_ = resolve_levels(config_);
    speed_cell_ = resolve_speed_cell(config_);
    if (levels_ < 2) return {StatusCode::kInvalidArgument, "the engine needs at least 2 pyramid levels"};
    flow_.shape(config_.width, config_.height, levels_);
    locator_.configure(locator_level(levels_), window_w_, window_h_);
    reset();
    return Status::ok();
}

void SpeedEngine::reset() {
    ring_.reset();
    flow_.clear();
    pushed_ = 0;
    marker_placed_ = config_.tracker.marker_given;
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
    const FlowField f = flow_.level(0);
    // The kTopSpeeds largest cell speeds, kept sorted descending (insertion into a tiny array).
    int32_t top[kTopSpeeds];
    int count = 0;
    auto offer = [&](int32_t s) {
        if (count == kTopSpeeds && s <= top[kTopSpeeds - 1]) return;
        int i = count < kTopSpeeds ? count++ : kTopSpeeds - 1;
        while (i > 0 && top[i - 1] < s) {
            top[i] = top[i - 1];
            --i;
        }
        top[i] = s;
    };
    int reliable = 0;
    for (int y = win.y; y < win.y + win.h; ++y)
        for (int x = win.x; x < win.x + win.w; ++x)
            if (f.uncertainty_q8.at(x, y) <= config_.flow.max_uncertainty_q8) ++reliable;
    const int cell = speed_cell_ < win.w && speed_cell_ < win.h ? speed_cell_ : 1;
    const int step = cell > 1 ? cell / 2 : 1;
    for (int y0 = win.y; y0 + cell <= win.y + win.h; y0 += step)
        for (int x0 = win.x; x0 + cell <= win.x + win.w; x0 += step) {
            // The cell's flow is the mean of its pixels weighted by their reliability (inverse
            // predicted variance): well-textured pixels decide, flat or corrected ones barely count.
            int64_t su = 0, sv = 0, sw = 0;
            for (int y = y0; y < y0 + cell; ++y)
                for (int x = x0; x < x0 + cell; ++x) {
                    const int64_t unc = f.uncertainty_q8.at(x, y) > 4096 ? 4096 : f.uncertainty_q8.at(x, y);
                    const int64_t w = (int64_t{1} << 30) / (unc * unc + 64);
                    su += w * f.u_q8.at(x, y);
                    sv += w * f.v_q8.at(x, y);
                    sw += w;
                }
            offer(hypot_q(static_cast<int32_t>(su / sw), static_cast<int32_t>(sv / sw)));
        }
    const int area = win.w * win.h;
    reliable_permille = area > 0 ? static_cast<int32_t>((reliable * 1000LL) / area) : 0;
    const int32_t speed = count == 0 ? 0 : top[count / 2];

    // The hand's motion: mean flow of the pixels moving at least half as fast as v(t), and
    // their centroid (to keep the window centred on the hand).
    marker_flow = {};
    if (speed < kTrackMinSpeedQ8) return speed;
    const int32_t half = speed / 2;
    int64_t su = 0, sv = 0, sx = 0, sy = 0;
    int n = 0;
    for (int y = win.y; y < win.y + win.h; ++y)
        for (int x = win.x; x < win.x + win.w; ++x) {
            const int32_t u = f.u_q8.at(x, y), v = f.v_q8.at(x, y);
            if (hypot_q(u, v) < half) continue;
            su += u;
            sv += v;
            sx += x;
            sy += y;
            ++n;
        }
    if (n == 0) return speed;
    marker_flow.u_q8 = static_cast<int32_t>(su / n);
    marker_flow.v_q8 = static_cast<int32_t>(sv / n);
    if (speed >= kRecentreMinSpeedQ8 && !config_.tracker.window_fixed) {
        const int32_t cx_q8 = static_cast<int32_t>((sx << kQ8) / n);
        const int32_t cy_q8 = static_cast<int32_t>((sy << kQ8) / n);
        marker_flow.u_q8 += (cx_q8 - marker_.x_q8) / 8;
        marker_flow.v_q8 += (cy_q8 - marker_.y_q8) / 8;
    }
    return speed;
}

Status SpeedEngine::push_locate(const GrayFrame& frame, int32_t& score_q8, PointQ8& position) {
    if (frame.width != config_.width || frame.height != config_.height || frame.data == nullptr)
        return {StatusCode::kInvalidArgument, "frame size differs from the configured size"};
    ring_.push(frame, levels_);
    ++pushed_;
    score_q8 = 0;
    position = marker_;
    if (!ring_.full()) return Status::ok();
    region_ = {0, 0, config_.width, config_.height};
    estimate_flow(ring_, config_.flow, levels_, locator_.level(), region_, flow_, work_);
    const LocatorResult r = locator_.evaluate(flow_.level(locator_.level()));
    score_q8 = r.score_q8;
    position = r.position;
    return Status::ok();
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
        return Status::ok();
    }
    const Rect full{0, 0, config_.width, config_.height};
    if (!marker_placed_) {
        region_ = full;
        estimate_flow(ring_, config_.flow, levels_, locator_.level(), full, flow_, work_);
        const LocatorResult r = locator_.evaluate(flow_.level(locator_.level()));
        if (r.score_q8 >= kPlaceScoreQ8) place_marker(r.position);
        out.marker = marker_;
        out.window = window_at(marker_);
        out.marker_placed = marker_placed_;
        if (!marker_placed_) return Status::ok();
    }
    const Rect win = window_at(marker_);
    region_ = config_.tracker.mode == RegionMode::kFullFrame ? full : win;
    estimate_flow(ring_, config_.flow, levels_, 0, region_, flow_, work_);
    out.has_speed = true;
    out.marker = marker_;
    out.window = win;
    out.marker_placed = true;
    out.speed_q8 = window_speed(win, out.marker_flow, out.reliable_permille);
    if (!config_.tracker.window_fixed) {
        marker_.x_q8 = clamp_i32(marker_.x_q8 + out.marker_flow.u_q8, 0, (config_.width - 1) << kQ8);
        marker_.y_q8 = clamp_i32(marker_.y_q8 + out.marker_flow.v_q8, 0, (config_.height - 1) << kQ8);
    }
    return Status::ok();
}

}  // namespace easecam::algo
