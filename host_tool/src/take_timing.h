// Recomputing a take's timing curve from its stored speed series with other choices of rest
// offset and segment, through algo/'s integer timing maths (the same code as the appliance).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "easecam/common/expected.h"
#include "take_input.h"

namespace easecam::host {

struct TimingRecompute {
    TimingCurve p;
    FrameSpan segment;
    double offset_px_per_frame = 0;
    bool offset_automatic = false;
    std::vector<FrameSpan> gestures;   // found with that offset
};

// offset: nullopt = the take's stored offset, "auto" = algo's estimate, else px/frame.
// segment: explicit, or the 1-based `gesture` among those found, or algo's main gesture.
Expected<TimingRecompute> recompute_timing(const TakeInput& take, const std::optional<std::string>& offset,
                                           const std::optional<FrameSpan>& segment,
                                           std::optional<int> gesture);

}  // namespace easecam::host
