// analysis.json, the one JSON document of a take, both directions (docs/take-store.md): the
// analysis object, shared by `easecam extract --json` and `easecam show --json` (docs/cli.md),
// and the "take" object of what the device knew, with their readers.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "easecam/algo/analysis.h"
#include "easecam/common/expected.h"
#include "easecam/common/take_format.h"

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

namespace easecam::store {

// Frames lost by the camera (sequence-number gaps): `count` frames were missing just before
// stored frame `before_frame`.
struct DropEvent {
    int32_t before_frame = 0;
    int32_t count = 0;
};

// The "take" object of analysis.json: what the device knew about the take.
struct TakeMeta {
    TakeId id = 0;
    std::string time_utc;       // start of recording, ISO 8601 UTC ("2024-05-01T12:00:00.250Z")
    int width = 0;
    int height = 0;
    int fps_num = 0;            // frame rate granted by the camera, fps_num / fps_den Hz
    int fps_den = 1;
    int32_t frames = 0;         // frames stored (frames.y4m)
    int32_t drops = 0;          // frames the camera lost during the take (sum of drop_events)
    std::vector<DropEvent> drop_events;
    bool rejected = false;      // the designer's long press: "not this one"
    std::string stop_reason;    // button, max_length, camera_end, camera_lost, host, shutdown
    std::string camera;         // the source, e.g. "v4l2:/dev/video0", "recorded:gesture.y4m"
    std::string firmware;       // easecamd version
    int64_t recording_ms = 0;   // wall time from first to last frame
    int64_t analysis_ms = 0;    // time analyse_take() took
    nlohmann::json config = nlohmann::json::object();  // configuration in force (key: value)
};

nlohmann::json meta_to_json(const TakeMeta& meta);
Expected<TakeMeta> meta_from_json(const nlohmann::json& j, const std::string& where);

// analysis.json: the object of easecam::analysis_to_json() plus {"take": meta}.
nlohmann::json make_analysis_document(nlohmann::json analysis, const TakeMeta& meta);
// The one serialisation of a document on disk (compact JSON and a newline).
std::string dump_document(const nlohmann::json& document);
// The inverse of easecam::analysis_to_json() for what algo/ needs (speed, marker, offset,
// segment, gestures, timing): exact, since every value is a q8 or q30 fraction.
Status analysis_from_json(const nlohmann::json& j, algo::TakeAnalysis& out);

// Wall-clock time as the store writes it ("2024-05-01T12:00:00.250Z").
std::string utc_timestamp_now();

}  // namespace easecam::store
