#include "easecam/algo/analysis.h"

#include "easecam/algo/fixed_point.h"

namespace easecam::algo {

namespace {

// Pass 1 keeps the locator's best box per frame; the hand is where the strongest coherent
// motion first rises to a quarter of its peak (early in the move, so the hand has not travelled
// far; late enough that the box sits on the hand, not on noise).
constexpr int32_t kMinLocateScoreQ8 = 38;  // 0.15 px/frame: below this nothing moved
constexpr int kMaxStrayFrames = 2;          // frames the walk back steps over off the mover
constexpr int kMinPauseFrames = 3;          // frames of pause the walk back always crosses

struct Placement {
    bool found = false;
    int32_t frame = -1;
    PointQ8 position;
};

Status locate_pass(SpeedEngine& engine, FrameSource& source, const EngineConfig& config,
                   TakeAnalysis& out, Placement& where) {
    EngineConfig locate = config;
    locate.tracker.marker_given = false;
    if (Status s = engine.configure(locate); !s) return s;
    // Reuse the output arrays as scratch for the per-frame scores and positions.
    const int n = source.frame_count();
    int32_t best = -1;
    int best_t = -1;
    for (int i = 0; i < n; ++i) {
        GrayFrame f;
        if (Status s = source.frame(i, f); !s) return s;
        if (Status s = engine.push_locate(f, out.speed_q8[static_cast<std::size_t>(i)],
                                          out.marker[static_cast<std::size_t>(i)]);
            !s)
            return s;
        const int32_t sc = out.speed_q8[static_cast<std::size_t>(i)];
        if (sc > best) {
            best = sc;
            best_t = i;
        }
    }
    if (best < kMinLocateScoreQ8 || best_t < 0) return Status::success();
    // Start from the first frame that reaches half the peak, not from the peak: the marker is
    // placed from frame 0 on, so where the designer tried the move twice it must be on the first
    // try (placed on the second, the window waits where the first ends and misses its start).
    for (int i = 0; i < best_t; ++i)
        if (out.speed_q8[static_cast<std::size_t>(i)] >= best / 2) {
            best_t = i;
            break;
        }
    // Walk back to where the motion first reached a quarter of its peak, following the best box:
    // a box more than half a window from the last one followed is another mover (a shadow's
    // edge while the hand still starts slowly). One or two such frames are stepped over (the
    // box flickers to the forearm or a shadow and back); a third in a row ends the walk.
    int win_w = 0, win_h = 0;
    resolve_window_size(config, win_w, win_h);
    const auto same_mover = [&](const PointQ8& a, const PointQ8& b) {
        const int32_t dx = a.x_q8 - b.x_q8, dy = a.y_q8 - b.y_q8;
        return (dx < 0 ? -dx : dx) <= (win_w << kQ8) / 2 && (dy < 0 ? -dy : dy) <= (win_h << kQ8) / 2;
    };
    // The walk also crosses a pause (frames under a quarter of the peak) up to twice as long as
    // the stretch placed so far (at least kMinPauseFrames), into an earlier stage of the same
    // mover: a two-stage move whose second stage is the faster one has its best box there, and a
    // marker placed where that stage starts misses the first (it is placed from frame 0 on). An
    // earlier stage moves the placement only if it reaches half the peak somewhere; tremor at
    // rest before the move does not.
    int t = best_t;       // the last frame followed
    int placed = best_t;  // the earliest frame followed in a stage that reached half the peak
    bool strong = true;   // the stage being followed reached half the peak
    int strays = 0, paused = 0;
    for (int u = best_t - 1; u >= 0; --u) {
        const int32_t score = out.speed_q8[static_cast<std::size_t>(u)];
        if (score < best / 4) {
            const int allowed = 2 * (best_t - placed);
            if (++paused > (allowed > kMinPauseFrames ? allowed : kMinPauseFrames)) break;
            continue;
        }
        if (!same_mover(out.marker[static_cast<std::size_t>(u)], out.marker[static_cast<std::size_t>(t)])) {
            if (++strays > kMaxStrayFrames) break;
            continue;
        }
        if (paused > 0) strong = false;  // going back, an earlier stage starts here
        if (score >= best / 2) strong = true;
        t = u;
        strays = paused = 0;
        if (strong) placed = t;
    }
    where.found = true;
    where.frame = placed - kStackFrames / 2;  // scores were stored at push index; centre frame is 2 behind
    where.position = out.marker[static_cast<std::size_t>(placed)];
    return Status::success();
}

}  // namespace

Status analyse_timing(const AnalysisConfig& config, TakeAnalysis& out) {
    const SpeedSeries series = out.series();
    out.offset_automatic = !config.offset_given;
    if (config.offset_given) {
        out.offset_q8 = config.offset_q8;
    } else if (Status s = estimate_rest_offset(series, out.offset_q8); !s) {
        out.offset_q8 = 0;
    }
    out.gesture_count = find_gestures(series, out.offset_q8, out.gestures);
    out.segment_found = false;
    out.timing_count = 0;
    if (config.segment_given) {
        out.segment = config.segment;
    } else if (Status s = find_main_gesture(series, out.offset_q8, out.segment); !s) {
        return Status::success();  // no gesture: not an error, segment_found stays false
    }
    const Status s = timing_curve(series, out.offset_q8, out.segment,
                                  std::span<int32_t>(out.timing_q30.data(), out.timing_q30.size()));
    if (!s) {
        if (config.segment_given) return s;
        return Status::success();
    }
    out.segment_found = true;
    out.timing_count = out.segment.frames();
    return Status::success();
}

Status analyse_take(SpeedEngine& engine, FrameSource& source, const AnalysisConfig& config,
                    TakeAnalysis& out) {
    const int n = source.frame_count();
    if (n > kMaxTakeFrames) return {StatusCode::kCapacityExceeded, "take longer than EASECAM_MAX_TAKE_FRAMES"};
    if (n < kStackFrames) return {StatusCode::kNotReady, "a take needs at least 5 frames"};
    if (config.segment_given &&
        (config.segment.ts < 0 || config.segment.te >= n || config.segment.te <= config.segment.ts))
        return {StatusCode::kInvalidArgument, "segment must satisfy 0 <= ts < te < frames"};
    out.frames = n;
    out.marker_automatic = !config.engine.tracker.marker_given;
    out.marker_frame = -1;

    EngineConfig run = config.engine;
    if (!run.tracker.marker_given) {
        Placement where;
        if (Status s = locate_pass(engine, source, config.engine, out, where); !s) return s;
        run.tracker.marker_given = true;
        if (where.found) {
            run.tracker.marker = where.position;
            out.marker_frame = where.frame;
        } else {
            run.tracker.marker = {(run.width / 2) << kQ8, (run.height / 2) << kQ8};
        }
    }
    if (Status s = engine.configure(run); !s) return s;
    for (int t = 0; t < n; ++t) {
        out.speed_q8[static_cast<std::size_t>(t)] = 0;
        out.speed_valid[static_cast<std::size_t>(t)] = 0;
    }
    PointQ8 first{}, last{};
    bool any = false;
    for (int i = 0; i < n; ++i) {
        GrayFrame f;
        if (Status s = source.frame(i, f); !s) return s;
        FrameOutput o;
        if (Status s = engine.push(f, o); !s) return s;
        if (!o.has_speed || o.frame < 0) continue;
        const std::size_t t = static_cast<std::size_t>(o.frame);
        out.speed_q8[t] = o.speed_q8;
        out.speed_valid[t] = 1;
        out.marker[t] = o.marker;
        if (!any) first = o.marker;
        any = true;
        last = o.marker;
    }
    // Frames without a speed (first and last two) carry the nearest marker.
    for (int t = 0; t < n; ++t) {
        if (out.speed_valid[static_cast<std::size_t>(t)]) continue;
        out.marker[static_cast<std::size_t>(t)] = t < n / 2 ? first : last;
    }
    return analyse_timing(config, out);
}

}  // namespace easecam::algo
