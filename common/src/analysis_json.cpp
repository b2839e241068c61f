#include "easecam/common/analysis_json.h"

#include <vector>

#include "easecam/algo/fixed_point.h"
#include "easecam/algo/timing.h"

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
    // Each gesture with its own p(i), so a take tried twice keeps both tries' timing.
    json gestures = json::array();
    std::vector<int32_t> p_q30(static_cast<std::size_t>(a.frames));
    for (int g = 0; g < a.gesture_count; ++g) {
        const algo::Segment& seg = a.gestures[static_cast<std::size_t>(g)];
        json each = {{"ts", seg.ts}, {"te", seg.te}};
        json p = json::array();
        if (algo::timing_curve(a.series(), a.offset_q8, seg, p_q30))
            for (int i = 0; i < seg.frames(); ++i) p.push_back(q30_to_double(p_q30[static_cast<std::size_t>(i)]));
        each["timing"] = std::move(p);
        gestures.push_back(std::move(each));
    }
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
