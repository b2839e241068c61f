// Rendered gestures with exactly known motion (tests/support/synth.h): speed error and timing r
// of easecam (the whole take analysis, as `easecam extract` runs it) and of the peers (their
// two-frame flows in the window around the TRUE hand position, the engine's cell rule, algo's
// automatic rest offset; see speed_runs.h).
#pragma once

#include <string>
#include <vector>

#include "easecam/algo/engine.h"
#include "support/synth.h"

namespace easecam::eval {

struct SyntheticCase {
    std::string name;
    synth::GestureSpec spec;
};
// The suite: eases, peak speeds from 0.7 to 10 px/frame, 160x120 and 320x240, noise, flicker,
// non-uniform light change, a moving shadow and a spotlight.
std::vector<SyntheticCase> synthetic_suite();

struct SyntheticMethod {
    std::string method;
    double speed_error = 0;     // median relative error, frames with true speed >= 0.5 px/frame
    int error_frames = 0;
    double r_true_segment = 0;  // timing r on the true segment ts..te (automatic offset)
    double r_auto_segment = 0;  // easecam only: its own segment and offset (NaN for peers)
};

struct SyntheticResult {
    std::string name;
    std::string description;
    double peak_speed = 0;
    std::vector<SyntheticMethod> methods;  // easecam first
};

SyntheticResult evaluate_synthetic(const SyntheticCase& c, algo::SpeedEngine& engine, bool with_peers);

}  // namespace easecam::eval
