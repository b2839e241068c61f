// The gesture the benchmark programs render at a given size: a diagonal ease-in-out across about
// half the frame (peak 2.7 px/frame at 160x120, 11 px/frame at 640x480), sensor noise 1 grey
// level. easecam_count uses it; it is the spec of easecam_bench.cpp's bench_gesture(), so the
// instruction counts and the timings are of the same frames.
#pragma once

#include "support/synth.h"

namespace easecam::bench {

inline synth::GestureSpec bench_gesture_spec(int width, int height) {
    synth::GestureSpec spec;
    spec.width = width;
    spec.height = height;
    spec.rest_before = 8;
    spec.move_frames = 40;
    spec.rest_after = 8;
    spec.ease = synth::Ease::kEaseInOut;
    spec.dx = 0.45 * width;
    spec.dy = 0.10 * height;
    spec.noise_sigma = 1.0;
    spec.seed = 7;
    return spec;
}

}  // namespace easecam::bench
