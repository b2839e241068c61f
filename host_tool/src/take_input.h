// The one loader for every command's TAKE argument (docs/cli.md "TAKE arguments"):
//   - a take folder (appliance store / host library): reads <folder>/analysis.json;
//   - an analysis JSON file (`easecam extract --json` shape, optionally with a "take" object);
//   - a curve JSON written by `easecam curve --json-out` ("format": "easecam-curve");
//   - a CSV with a "p" column (e.g. a reference curve keyed by hand), or one number per line.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "curve_timing.h"
#include "easecam/common/expected.h"

namespace easecam::host {

struct FrameSpan {
    int ts = 0;
    int te = 0;
    int frames() const { return te - ts; }
};

struct TakeInput {
    enum class Kind { analysis, curve };
    Kind kind = Kind::analysis;
    std::string path;     // the file actually read
    std::string name;     // for summaries and plot titles: take id, or the file/folder stem
    double fps = 0;       // capture frames per second (0 when a CSV did not say)
    int frames = 0;       // video frames (analysis) or curve length (curve)
    std::vector<std::optional<double>> speed_px_per_frame;  // analysis only; nullopt = undefined
    // The marker [x, y] at each frame (px), which tells a second try from a two-stage move when
    // gestures are found again; empty when the file has none (then every pause is one move).
    std::vector<std::array<double, 2>> marker_px;
    double offset_px_per_frame = 0;
    bool offset_auto = false;
    std::optional<FrameSpan> segment;
    std::vector<FrameSpan> gestures;
    TimingCurve timing;          // p(i) as stored (may be empty when no gesture was found)
    nlohmann::json take;         // the "take" metadata object, or null
    nlohmann::json derivation;   // curve files: how the curve was derived, or null
    bool has_speed() const { return !speed_px_per_frame.empty(); }
};

// Where a TAKE argument is read from (docs/cli.md, "TAKE arguments"): the path itself when a
// file or folder of that name exists, so paths keep working unchanged; otherwise, when it reads
// as a take id ("take-000001", or the number alone: "1"), that take's folder in
// LIBRARY/takes/ (`library_dir` empty: the default library). Ids are numbers, so one never
// matches two takes; an unknown one is an error listing the library's takes nearest to it.
Expected<std::string> resolve_take_argument(const std::string& arg, const std::string& library_dir);

// Reads and checks a TAKE argument (resolved as above). Errors name the file and key.
Expected<TakeInput> load_take(const std::string& arg, const std::string& library_dir = {});

// An analysis document (analysis.json, `extract --json`) already parsed, checked as load_take
// checks a file; `path` names it in errors.
Expected<TakeInput> take_from_analysis(const nlohmann::json& j, const std::string& path);

// The JSON of a derived curve (what `easecam curve --json-out` writes and load_take reads back).
nlohmann::json curve_to_json(const TimingCurve& p, double fps, const std::string& name,
                             const nlohmann::json& derivation);

}  // namespace easecam::host
