// The designer's choices that turn a TAKE into the timing curve to use, shared by every command
// that reads a take (curve, apply, export, compare, plot), so they all mean the same thing.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "curve_timing.h"
#include "easecam/common/expected.h"
#include "take_input.h"

namespace easecam::host {

struct CurveChoices {
    std::optional<std::string> offset;  // "auto" or px/frame; unset = as stored in the take
    std::optional<int> ts, te;          // explicit segment (video frames)
    std::optional<int> gesture;         // 1-based gesture of the take
    std::string smooth = "none";        // parse_smoothing()
    std::optional<int> frames;          // target length in scene frames
    std::string retime = "resample";    // resample | pad-start | pad-end
    std::optional<double> fps;          // scene frame rate; unset = the take's
};

// Parses a scene frame rate: a number ("25", "29.97") or a ratio ("30000/1001", NTSC), positive,
// finite and at most kMaxSceneFps. The message names `what` (the option) and the limit.
Expected<double> parse_frame_rate(const std::string& text, const std::string& what);

// Adds --offset --ts --te --gesture --smooth --frames --retime --fps to `cmd`.
void add_curve_options(CLI::App& cmd, CurveChoices& choices);

struct DerivedCurve {
    TimingCurve p;              // the curve to use: sum 1, never negative
    double fps = 0;             // scene frame rate the curve's frames play at
    std::string name;           // take name
    std::optional<FrameSpan> segment;  // video frames of the move (analysis takes)
    double offset_px_per_frame = 0;
    int source_frames = 0;      // length before retiming
    nlohmann::json derivation;  // every choice, for files and summaries
};

// Applies the choices in order: segment and offset, smoothing, retiming (to --frames, or when
// only --fps differs from the take's rate to the same duration at the scene rate).
Expected<DerivedCurve> derive_curve(const TakeInput& take, const CurveChoices& choices);

// Reads a TAKE (a path, or a take id looked up in `library`: load_take) and derives its curve; a
// failure is reported as `easecam <cmd>: <message>` on stderr and returns nullopt (the caller
// exits with kExitUsage).
std::optional<DerivedCurve> load_and_derive(const std::string& command, const std::string& take_arg,
                                            const std::string& library, const CurveChoices& choices,
                                            TakeInput* take_out = nullptr);

}  // namespace easecam::host
