// Whole-take analysis: the one function that turns a take's frames into its speed series,
// marker track, rest offset, segment and timing curve. The firmware (after a take) and the host
// tool (`easecam extract`) both call it, so their results are bit-identical.
//
// Two passes over the frames when the marker is automatic: pass 1 runs a full-frame flow down to
// pyramid level 1 to find where and when the hand starts to move; pass 2 runs the full pipeline with the marker
// placed there from the first frame, so the rest before the gesture is measured on the hand.
#pragma once

#include <array>
#include <cstdint>

#include "easecam/algo/capacity.h"
#include "easecam/algo/config.h"
#include "easecam/algo/engine.h"
#include "easecam/algo/image.h"
#include "easecam/algo/status.h"
#include "easecam/algo/timing.h"

namespace easecam::algo {

// Random access to a take's frames, implemented outside algo/ (file, memory, camera store).
// Not owned through this interface, so no virtual destructor (and no operator delete).
class FrameSource {
public:
    virtual int frame_count() const = 0;
    // Makes frame `index` (0-based) available in `out` until the next call.
    virtual Status frame(int index, GrayFrame& out) = 0;

protected:
    ~FrameSource() = default;
};

struct AnalysisConfig {
    EngineConfig engine;           // width/height must match the source
    bool offset_given = false;     // false: automatic rest offset
    int32_t offset_q8 = 0;
    bool segment_given = false;    // false: the main gesture, found automatically
    Segment segment;
};

struct TakeAnalysis {
    int32_t frames = 0;
    std::array<int32_t, kMaxTakeFrames> speed_q8{};   // v(t), px/frame x 256
    std::array<uint8_t, kMaxTakeFrames> speed_valid{};
    std::array<PointQ8, kMaxTakeFrames> marker{};     // marker at frame t
    int32_t offset_q8 = 0;                            // v0 used
    bool offset_automatic = true;
    bool segment_found = false;
    Segment segment;                                  // used for the timing curve
    int32_t gesture_count = 0;                        // gestures found automatically
    std::array<Segment, kMaxGestures> gestures{};
    int32_t timing_count = 0;                         // te - ts when segment_found
    std::array<int32_t, kMaxTakeFrames> timing_q30{}; // p(i), i = 1..timing_count
    // Pass-1 result when the marker was automatic: where and when it was placed.
    bool marker_automatic = true;
    int32_t marker_frame = -1;

    SpeedSeries series() const {
        return {{speed_q8.data(), static_cast<std::size_t>(frames)},
                {speed_valid.data(), static_cast<std::size_t>(frames)},
                {marker.data(), static_cast<std::size_t>(frames)}};
    }
};

// Runs the analysis. `engine` is reconfigured and used as scratch. A take with no gesture is not
// an error: segment_found is false and the status says why only if the caller asked for a
// segment that does not fit the take.
Status analyse_take(SpeedEngine& engine, FrameSource& source, const AnalysisConfig& config,
                    TakeAnalysis& out);

// Recomputes offset, segment and timing from an existing speed series (used when the designer
// changes only those choices). Fills the same fields of `out` as analyse_take.
Status analyse_timing(const AnalysisConfig& config, TakeAnalysis& out);

}  // namespace easecam::algo
