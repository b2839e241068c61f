// Compile-time capacities of the engine. Every buffer in algo/ is sized from these; nothing is
// allocated at run time. Set the frame capacity for the whole build with CMake's
// EASECAM_CAPACITY=WxH (algo/CMakeLists.txt; never per file: the whole project must agree).
// docs/performance.md, "Footprint", lists what each capacity costs.
#pragma once

#ifndef EASECAM_MAX_WIDTH
#define EASECAM_MAX_WIDTH 640
#endif
#ifndef EASECAM_MAX_HEIGHT
#define EASECAM_MAX_HEIGHT 480
#endif
#ifndef EASECAM_MAX_TAKE_FRAMES
#define EASECAM_MAX_TAKE_FRAMES 7200  // 60 s at 120 Hz
#endif

namespace easecam::algo {

inline constexpr int kMaxWidth = EASECAM_MAX_WIDTH;
inline constexpr int kMaxHeight = EASECAM_MAX_HEIGHT;
inline constexpr int kMaxLevels = 6;            // pyramid levels including full resolution
inline constexpr int kStackFrames = 5;          // frames t-2..t+2 kept in the ring
inline constexpr int kMaxNeighbourhood = 9;     // largest odd L or M of the flow neighbourhood
inline constexpr int kTopSpeeds = 9;            // v(t) = median of this many largest speeds
inline constexpr int kMaxTakeFrames = EASECAM_MAX_TAKE_FRAMES;
inline constexpr int kMaxGestures = 16;         // gestures a segment search reports

static_assert(kMaxWidth % 2 == 0 && kMaxHeight % 2 == 0, "capacities must be even");

}  // namespace easecam::algo
