#include "easecam/common/analysis_json.h"

#include "easecam/algo/fixed_point.h"

namespace easecam {

double q8_to_double(int32_t v) { return static_cast<double>(v) / algo::kOneQ8; }
double q30_to_double(int32_t v) { return static_cast<double>(v) / algo::kOneQ30; }

nlohmann::json analysis_to_json(const algo::TakeAnalysis& a, const algo::EngineConfig& engine,
                                const StreamFacts& facts) {
    using nlohmann::json;
    json j;
    j["fps"] = facts.fps;
    j["width"] = facts.width;
    j["height"] = facts.height;
    j["frames"] = a.frames;
    json speed = json::array();
    json marker = json::array();
    for (int t = 0; t < a.frames; ++t) {
        const auto i = static_cast<std::size_t>(t);
        speed.push_back(a.speed_valid[i] ? json(q8_to_double(a.speed_q8[i])) : json(nullptr));
        marker.push_back(json::array({q8_to_double(a.marker[i].x_q8), q8_to_double(a.marker[i].y_q8)}));
    }
    j["speed"] = std::move(speed);
    j["marker"] = std::move(marker);
    j["offset"] = q8_to_double(a.offset_q8);
    j["offset_auto"] = a.offset_automatic;
    if (a.segment_found) {
        j["segment"] = {{"ts", a.segment.ts}, {"te", a.segment.te}};
    } else {
        j["segment"] = nullptr;
    }
    json timing = json::array();
    for (int i = 0; i < a.timing_count; ++i)
        timing.push_back(q30_to_double(a.timing_q30[static_cast<std::size_t>(i)]));
    j["timing"] = std::move(timing);
    json gestures = json::array();
    for (int g = 0; g < a.gesture_count; ++g)
        gestures.push_back({{"ts", a.gestures[static_cast<std::size_t>(g)].ts},
                            {"te", a.gestures[static_cast<std::size_t>(g)].te}});
    j["gestures"] = std::move(gestures);
    j["marker_auto"] = a.marker_automatic;
    j["marker_frame"] = a.marker_frame;
    int ww = 0, wh = 0;
    algo::resolve_window_size(engine, ww, wh);
    j["window"] = {{"w", ww}, {"h", wh}};
    j["levels"] = algo::resolve_levels(engine);
    return j;
}

}  // namespace easecam
