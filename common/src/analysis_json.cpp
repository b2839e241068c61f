// analysis.json, both directions: the analysis object (easecam::analysis_to_json, also what
// `easecam extract --json` prints) and the take's metadata, and reading them back.
#include "easecam/common/analysis_json.h"

#include <cmath>
#include <cstdio>
#include <ctime>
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

namespace easecam::store {

using nlohmann::json;

namespace {

// Typed access to the members of a JSON object, with messages naming the key.
struct JsonFields {
    const json& j;
    const std::string& where;

    Error missing(const char* key, const char* type) const {
        return make_error(where + ": key '" + key + "' is missing or not " + type);
    }
    template <class T>
    Status integer(const char* key, T& out) const {
        auto it = j.find(key);
        if (it == j.end() || !it->is_number_integer()) return missing(key, "an integer");
        out = it->get<T>();
        return {};
    }
    Status text(const char* key, std::string& out) const {
        auto it = j.find(key);
        if (it == j.end() || !it->is_string()) return missing(key, "a string");
        out = it->get<std::string>();
        return {};
    }
    Status boolean(const char* key, bool& out) const {
        auto it = j.find(key);
        if (it == j.end() || !it->is_boolean()) return missing(key, "true or false");
        out = it->get<bool>();
        return {};
    }
};

}  // namespace

// ---- metadata -------------------------------------------------------------------------------

json meta_to_json(const TakeMeta& m) {
    json drops = json::array();
    for (const DropEvent& d : m.drop_events) drops.push_back({d.before_frame, d.count});
    const double fps = m.fps_den > 0 ? static_cast<double>(m.fps_num) / m.fps_den : 0.0;
    return {
        {"format", kFormatVersion},
        {"id", m.id},
        {"time", m.time_utc},
        {"width", m.width},
        {"height", m.height},
        {"fps_num", m.fps_num},
        {"fps_den", m.fps_den},
        {"fps", fps},
        {"frames", m.frames},
        {"duration_s", fps > 0 ? m.frames / fps : 0.0},
        {"drops", m.drops},
        {"drop_events", std::move(drops)},
        {"rejected", m.rejected},
        {"stop_reason", m.stop_reason},
        {"camera", m.camera},
        {"firmware", m.firmware},
        {"durations", {{"recording_ms", m.recording_ms}, {"analysis_ms", m.analysis_ms}}},
        {"config", m.config},
    };
}

Expected<TakeMeta> meta_from_json(const json& j, const std::string& where) {
    if (!j.is_object()) return make_error(where + ": \"take\" is not an object");
    const JsonFields f{j, where};
    TakeMeta m;
    int format = 0;
    if (Status s = f.integer("format", format); !s) return s.error();
    if (format < 1 || format > kFormatVersion)
        return make_error(where + ": take format " + std::to_string(format) +
                          " is not supported (this build reads up to " +
                          std::to_string(kFormatVersion) + ")");
    for (Status s : {f.integer("id", m.id), f.text("time", m.time_utc), f.integer("width", m.width),
                     f.integer("height", m.height), f.integer("fps_num", m.fps_num),
                     f.integer("fps_den", m.fps_den), f.integer("frames", m.frames),
                     f.integer("drops", m.drops), f.boolean("rejected", m.rejected),
                     f.text("stop_reason", m.stop_reason), f.text("camera", m.camera),
                     f.text("firmware", m.firmware)})
        if (!s) return s.error();
    auto drops = j.find("drop_events");
    if (drops == j.end() || !drops->is_array()) return f.missing("drop_events", "an array");
    for (const json& d : *drops) {
        if (!d.is_array() || d.size() != 2 || !d[0].is_number_integer() || !d[1].is_number_integer())
            return make_error(where + ": drop_events holds an entry that is not [frame, count]");
        m.drop_events.push_back({d[0].get<int32_t>(), d[1].get<int32_t>()});
    }
    auto durations = j.find("durations");
    if (durations == j.end() || !durations->is_object()) return f.missing("durations", "an object");
    const JsonFields fd{*durations, where};
    for (Status s : {fd.integer("recording_ms", m.recording_ms), fd.integer("analysis_ms", m.analysis_ms)})
        if (!s) return s.error();
    auto config = j.find("config");
    if (config == j.end() || !config->is_object()) return f.missing("config", "an object");
    m.config = *config;
    return m;
}

json make_analysis_document(json analysis, const TakeMeta& meta) {
    analysis["take"] = meta_to_json(meta);
    return analysis;
}

std::string dump_document(const json& document) { return document.dump() + "\n"; }

namespace {

// A value of analysis.json that is not what the firmware writes (the file may come from anywhere).
struct BadValue {
    std::string message;
};

// A q8 or q30 fraction written as a JSON number: it must fit the integer it came from.
int32_t fixed_from(const json& v, double scale, const char* what) {
    if (!v.is_number()) throw BadValue{std::string(what) + " is not a number"};
    const double x = v.get<double>() * scale;
    if (!std::isfinite(x) || x < INT32_MIN || x > INT32_MAX) throw BadValue{std::string(what) + " is out of range"};
    return static_cast<int32_t>(std::llround(x));
}

// A frame index: an integer in 0..frames-1.
int32_t frame_from(const json& v, int32_t frames, const char* what) {
    const bool in_range = v.is_number_unsigned()  ? v.get<uint64_t>() < static_cast<uint64_t>(frames)
                          : v.is_number_integer() ? v.get<int64_t>() >= 0 && v.get<int64_t>() < frames
                                                  : false;
    if (!in_range) throw BadValue{std::string(what) + " is not a frame of the take"};
    return static_cast<int32_t>(v.get<int64_t>());
}

// Frames ts..te of a segment, ts < te, both frames of the take.
algo::Segment segment_from(const json& v, int32_t frames, const char* what) {
    if (!v.is_object()) throw BadValue{std::string(what) + " is not {ts, te}"};
    const algo::Segment seg{frame_from(v.at("ts"), frames, what), frame_from(v.at("te"), frames, what)};
    if (seg.te <= seg.ts) throw BadValue{std::string(what) + " ends before it starts"};
    return seg;
}

}  // namespace

Status analysis_from_json(const json& j, algo::TakeAnalysis& out) {
    const std::string where = "analysis";
    try {
        if (!j.is_object()) return make_error("analysis: not a JSON object");
        const JsonFields f{j, where};
        int32_t frames = 0;
        if (Status s = f.integer("frames", frames); !s) return s;
        if (frames < 0 || frames > algo::kMaxTakeFrames)
            return make_error("analysis: frames " + std::to_string(frames) + " is out of range 0.." +
                              std::to_string(algo::kMaxTakeFrames));
        const json& speed = j.at("speed");
        const json& marker = j.at("marker");
        if (!speed.is_array() || static_cast<int32_t>(speed.size()) != frames ||
            !marker.is_array() || static_cast<int32_t>(marker.size()) != frames)
            return make_error("analysis: speed and marker must hold one entry per frame");
        out.frames = frames;
        for (int32_t t = 0; t < frames; ++t) {
            const auto i = static_cast<std::size_t>(t);
            const json& v = speed[i];
            out.speed_valid[i] = v.is_null() ? 0 : 1;
            out.speed_q8[i] = v.is_null() ? 0 : fixed_from(v, algo::kOneQ8, "a speed");
            const json& m = marker[i];
            if (!m.is_array() || m.size() != 2) return make_error("analysis: a marker is not [x, y]");
            out.marker[i] = {fixed_from(m[0], algo::kOneQ8, "a marker"), fixed_from(m[1], algo::kOneQ8, "a marker")};
        }
        out.offset_q8 = fixed_from(j.at("offset"), algo::kOneQ8, "offset");
        if (Status s = f.boolean("offset_auto", out.offset_automatic); !s) return s;
        const json& seg = j.at("segment");
        out.segment_found = !seg.is_null();
        out.segment = out.segment_found ? segment_from(seg, frames, "segment") : algo::Segment{};
        const json& timing = j.at("timing");
        if (!timing.is_array() || timing.size() > static_cast<std::size_t>(algo::kMaxTakeFrames))
            return make_error("analysis: timing is not an array of at most kMaxTakeFrames values");
        out.timing_count = static_cast<int32_t>(timing.size());
        for (std::size_t i = 0; i < timing.size(); ++i)
            out.timing_q30[i] = fixed_from(timing[i], algo::kOneQ30, "a timing value");
        const json& gestures = j.at("gestures");
        if (!gestures.is_array() || gestures.size() > static_cast<std::size_t>(algo::kMaxGestures))
            return make_error("analysis: gestures is not an array of at most kMaxGestures segments");
        out.gesture_count = static_cast<int32_t>(gestures.size());
        for (std::size_t g = 0; g < gestures.size(); ++g) out.gestures[g] = segment_from(gestures[g], frames, "a gesture");
        if (Status s = f.boolean("marker_auto", out.marker_automatic); !s) return s;
        if (Status s = f.integer("marker_frame", out.marker_frame); !s) return s;
    } catch (const json::exception& e) {
        return make_error(std::string("analysis: ") + e.what());
    } catch (const BadValue& e) {
        return make_error("analysis: " + e.message);
    }
    return {};
}

std::string utc_timestamp_now() {
    timespec ts{};
    ::clock_gettime(CLOCK_REALTIME, &ts);
    std::tm tm{};
    ::gmtime_r(&ts.tv_sec, &tm);
    char buf[40];
    const std::size_t n = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
    std::snprintf(buf + n, sizeof buf - n, ".%03ldZ", ts.tv_nsec / 1000000);
    return buf;
}

}  // namespace easecam::store
