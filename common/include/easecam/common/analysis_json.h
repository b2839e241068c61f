// The JSON shape (nlohmann::json) shared by `easecam extract --json` and `easecam show --json` (docs/cli.md).
#pragma once

#include <nlohmann/json.hpp>

#include "easecam/algo/analysis.h"

namespace easecam {

struct StreamFacts {
    double fps = 0;
    int width = 0;
    int height = 0;
};

// Keys: fps, width, height, frames, speed (px/frame, null where undefined), marker ([x, y] per
// frame, pixels), offset (px/frame), segment ({ts, te} or null), timing (p(i) list), plus
// gestures, offset_auto, marker_auto, marker_frame, window, levels.
nlohmann::json analysis_to_json(const algo::TakeAnalysis& a, const algo::EngineConfig& engine,
                                const StreamFacts& facts);

double q8_to_double(int32_t v);
double q30_to_double(int32_t v);

}  // namespace easecam
