// Timing maths of docs/algorithm.md's "Per take" on a speed series, in integers: rest offset v0, the
// offset-free speed V(t) = max(v(t) - v0, 0), gesture segments, and the timing curve p(i).
#pragma once

#include <cstdint>
#include <span>

#include "easecam/algo/image.h"
#include "easecam/algo/status.h"

namespace easecam::algo {

// A speed series: speed_q8[t] is v(t) in px/frame x 256, defined where valid[t] != 0; marker[t]
// the window's position at frame t, which tells a move from the way back (empty: not known).
struct SpeedSeries {
    std::span<const int32_t> speed_q8;
    std::span<const uint8_t> valid;
    std::span<const PointQ8> marker = {};
    int size() const { return static_cast<int>(speed_q8.size()); }
    bool defined(int t) const { return t >= 0 && t < size() && valid[t] != 0; }
};

// Frames ts..te of one gesture; the move happens between ts and te (te > ts).
struct Segment {
    int32_t ts = 0;
    int32_t te = 0;
    int32_t frames() const { return te - ts; }
};

// Automatic rest offset v0: the typical speed measured while the hand is meant to be still,
// taken from the frames outside the motion (see timing.cpp for the rule).
Status estimate_rest_offset(const SpeedSeries& series, int32_t& offset_q8);

// Gestures found by the offset-free speed rising out of rest and falling back into it, in time
// order. Returns how many were written to `out` (0 when there is none).
int find_gestures(const SpeedSeries& series, int32_t offset_q8, std::span<Segment> out);

// The gesture to use by default: the one with the largest travelled distance.
Status find_main_gesture(const SpeedSeries& series, int32_t offset_q8, Segment& segment);

// The timing curve of a segment: p_q30[i-1] = p(i), i = 1..te-ts, the fraction of the move made
// between frames ts+i-1 and ts+i (SPEC eq. 2 with the interval rule in timing.cpp). The values
// are never negative and sum to exactly 2^30. `p_q30` must hold te-ts values.
Status timing_curve(const SpeedSeries& series, int32_t offset_q8, Segment segment,
                    std::span<int32_t> p_q30);

}  // namespace easecam::algo
