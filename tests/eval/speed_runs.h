// Speed series of easecam and of the peers over the same frames, and the timing maths applied to
// either, so every comparison in the benchmark and the evaluation goes through one code path.
//
// Conventions (docs/evaluation.md "Method"):
//  - easecam's speed[t] is v(t) as SpeedEngine::push() reports it: the velocity AT frame t from
//    the 5-frame stencil t-2..t+2. Its timing curve is algo::timing_curve (four-point interval
//    rule, algo/src/timing.cpp).
//  - a peer's speed[t] is the window speed of its two-frame flow t -> t+1: the displacement
//    BETWEEN t and t+1. Its timing curve uses that directly: p(i) ~ max(speed[ts+i-1] - v0, 0).
//    Each method is thus judged on what it measures.
#pragma once

#include <functional>
#include <vector>

#include "easecam/algo/analysis.h"
#include "easecam/algo/engine.h"
#include "eval/dense_flow.h"
#include "eval/peer_flow.h"

namespace easecam::eval {

struct SpeedRun {
    std::vector<double> speed;          // px/frame per frame; NaN where undefined
    std::vector<algo::Rect> window;     // the window each speed was taken in
    double ms_per_frame = 0;            // mean time of one frame's work (see the .cpp)
};

// easecam streaming over the source: push() per frame. ms_per_frame: mean push() time once the
// ring is full.
SpeedRun engine_speeds(algo::SpeedEngine& engine, const algo::EngineConfig& config, algo::FrameSource& source);

// The whole take as `easecam extract` analyses it (algo::analyse_take: the marker search pass,
// the tracking pass and the timing curve) with the automatic marker. ms_per_frame: the whole
// analysis's time over the take's frames.
SpeedRun take_speeds(algo::SpeedEngine& engine, const algo::EngineConfig& config, algo::FrameSource& source);

// A peer's two-frame flow t -> t+1 over the whole frame, reduced by the engine's cell rule in
// window_at(t). ms_per_frame: mean calc() time.
SpeedRun peer_speeds(PeerFlow& peer, algo::FrameSource& source, int width, int height,
                     const std::function<algo::Rect(int t)>& window_at, int cell);

// Median of |measured - truth| / truth over frames with truth >= min_truth and a measured value.
double median_relative_error(const std::vector<double>& measured, const std::vector<double>& truth,
                             double min_truth = 0.5, int* frames_used = nullptr);

// algo's automatic rest offset (estimate_rest_offset) on any series, px/frame; 0 if it cannot.
double automatic_offset(const std::vector<double>& speed);

// The timing curve of frames ts..te, p(i) at index i-1, sum 1 (all zero if no motion).
std::vector<double> engine_timing(const std::vector<double>& speed, double offset, int ts, int te);
std::vector<double> two_frame_timing(const std::vector<double>& speed, double offset, int ts, int te);

}  // namespace easecam::eval
