#include "take_input.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "easecam/common/fd.h"
#include "easecam/common/take_store.h"
#include "host_paths.h"
#include "link_client.h"

namespace easecam::host {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A curve JSON of kMaxCurveFrames frames (two lists of numbers, as `curve --json-out` writes
// them) is tens of MB; an analysis.json, a few MB.
constexpr std::size_t kMaxTakeInputBytes = 128u << 20;

Error bad(const std::string& path, const std::string& what) { return make_error(path + ": " + what); }

Expected<double> number_at(const json& j, const char* key, const std::string& path) {
    if (!j.contains(key)) return bad(path, std::string("key '") + key + "' is missing");
    if (!j[key].is_number()) return bad(path, std::string("key '") + key + "' is not a number");
    const double v = j[key].get<double>();
    if (!std::isfinite(v)) return bad(path, std::string("key '") + key + "' is not finite");
    return v;
}

Expected<TimingCurve> timing_at(const json& j, const std::string& path) {
    if (!j.contains("timing") || !j["timing"].is_array())
        return bad(path, "key 'timing' is missing or not a list of p(i)");
    TimingCurve p;
    for (std::size_t i = 0; i < j["timing"].size(); ++i) {
        const json& v = j["timing"][i];
        if (!v.is_number()) return bad(path, "timing[" + std::to_string(i) + "] is not a number");
        p.push_back(v.get<double>());
    }
    if (!p.empty())
        if (auto st = check_timing_curve(p, 1e-6); !st) return bad(path, st.error().message);
    return p;
}

Expected<std::optional<FrameSpan>> span_at(const json& v, const std::string& path, const std::string& key) {
    if (v.is_null()) return std::optional<FrameSpan>{};
    if (!v.is_object() || !v.contains("ts") || !v.contains("te") || !v["ts"].is_number_integer() ||
        !v["te"].is_number_integer())
        return bad(path, "'" + key + "' is not {\"ts\": int, \"te\": int} or null");
    FrameSpan s{v["ts"].get<int>(), v["te"].get<int>()};
    if (s.te <= s.ts) return bad(path, "'" + key + "' has te <= ts");
    return std::optional<FrameSpan>{s};
}

std::string stem_name(const fs::path& p) {
    return p.filename() == "analysis.json" ? p.parent_path().filename().string() : p.stem().string();
}

Expected<TakeInput> from_analysis(const json& j, const std::string& path) {
    TakeInput t;
    t.kind = TakeInput::Kind::analysis;
    t.path = path;
    auto fps = number_at(j, "fps", path);
    if (!fps) return fps.error();
    if (!(*fps > 0)) return bad(path, "'fps' must be positive");
    t.fps = *fps;
    if (!j.contains("frames") || !j["frames"].is_number_integer())
        return bad(path, "key 'frames' is missing or not an integer");
    t.frames = j["frames"].get<int>();
    if (!j.contains("speed") || !j["speed"].is_array())
        return bad(path, "key 'speed' is missing or not a list");
    for (std::size_t i = 0; i < j["speed"].size(); ++i) {
        const json& v = j["speed"][i];
        if (v.is_null()) t.speed_px_per_frame.emplace_back();
        else if (v.is_number() && v.get<double>() >= 0 && v.get<double>() <= 65536) t.speed_px_per_frame.emplace_back(v.get<double>());
        else return bad(path, "speed[" + std::to_string(i) + "] is neither a speed in 0..65536 px/frame nor null");
    }
    if (static_cast<int>(t.speed_px_per_frame.size()) != t.frames)
        return bad(path, "'speed' has " + std::to_string(t.speed_px_per_frame.size()) +
                             " values but 'frames' is " + std::to_string(t.frames));
    if (j.contains("marker")) {
        const json& m = j["marker"];
        // A position inside any frame this build could hold, with room to spare (q8 must fit).
        const auto finite = [](const json& v) { return v.is_number() && std::fabs(v.get<double>()) <= 65536; };
        if (!m.is_array() || static_cast<int>(m.size()) != t.frames)
            return bad(path, "'marker' is not a list of one [x, y] per frame");
        for (std::size_t i = 0; i < m.size(); ++i) {
            if (!m[i].is_array() || m[i].size() != 2 || !finite(m[i][0]) || !finite(m[i][1]))
                return bad(path, "marker[" + std::to_string(i) + "] is not [x, y] within +-65536 px");
            t.marker_px.push_back({m[i][0].get<double>(), m[i][1].get<double>()});
        }
    }
    auto offset = number_at(j, "offset", path);
    if (!offset) return offset.error();
    t.offset_px_per_frame = *offset;
    t.offset_auto = j.value("offset_auto", false);
    auto seg = span_at(j.value("segment", json()), path, "segment");
    if (!seg) return seg.error();
    t.segment = *seg;
    for (std::size_t g = 0; g < j.value("gestures", json::array()).size(); ++g) {
        auto s = span_at(j["gestures"][g], path, "gestures[" + std::to_string(g) + "]");
        if (!s) return s.error();
        if (*s) t.gestures.push_back(**s);
    }
    auto timing = timing_at(j, path);
    if (!timing) return timing.error();
    t.timing = std::move(*timing);
    if (t.segment && !t.timing.empty() && t.segment->frames() != static_cast<int>(t.timing.size()))
        return bad(path, "'timing' has " + std::to_string(t.timing.size()) + " values but the segment spans " +
                             std::to_string(t.segment->frames()) + " frames");
    t.take = j.value("take", json());
    t.name = stem_name(fs::path(path));
    if (t.take.is_object() && t.take.contains("id") && t.take["id"].is_string())
        t.name = t.take["id"].get<std::string>();
    return t;
}

Expected<TakeInput> from_curve(const json& j, const std::string& path) {
    TakeInput t;
    t.kind = TakeInput::Kind::curve;
    t.path = path;
    auto fps = number_at(j, "fps", path);
    if (!fps) return fps.error();
    if (!(*fps > 0)) return bad(path, "'fps' must be positive");
    t.fps = *fps;
    auto timing = timing_at(j, path);
    if (!timing) return timing.error();
    if (timing->empty()) return bad(path, "'timing' is empty");
    t.timing = std::move(*timing);
    t.frames = static_cast<int>(t.timing.size());
    t.derivation = j.value("derivation", json());
    t.name = j.value("name", stem_name(fs::path(path)));
    return t;
}

// CSV: a header naming a "p" column, or bare numbers one per line; '#' lines are comments.
Expected<TakeInput> from_csv(const std::string& text, const std::string& path) {
    std::istringstream in(text);
    std::string line;
    int column = -1;
    TimingCurve p;
    int line_no = 0;
    while (std::getline(in, line)) {
        ++line_no;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty() || line[0] == '#') continue;
        std::vector<std::string> cells;
        std::stringstream ls(line);
        for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
        auto is_num = [](const std::string& s) {
            char* end = nullptr;
            std::strtod(s.c_str(), &end);
            return !s.empty() && end != s.c_str() && *end == '\0';
        };
        if (column < 0 && !cells.empty() && !is_num(cells[0])) {
            for (std::size_t c = 0; c < cells.size(); ++c)
                if (cells[c] == "p") column = static_cast<int>(c);
            if (column < 0) return bad(path, "CSV header has no 'p' column");
            continue;
        }
        const std::size_t c = column < 0 ? 0 : static_cast<std::size_t>(column);
        if (c >= cells.size() || !is_num(cells[c]))
            return bad(path, "line " + std::to_string(line_no) + ": no number in the p column");
        p.push_back(std::strtod(cells[c].c_str(), nullptr));
    }
    if (p.empty()) return bad(path, "no timing values found");
    for (std::size_t i = 0; i < p.size(); ++i)
        if (p[i] < 0) return bad(path, "p(" + std::to_string(i + 1) + ") is negative");
    // Hand-keyed references rarely sum to 1 exactly; timing is independent of scale.
    p = normalised(std::move(p));
    if (auto st = check_timing_curve(p); !st) return bad(path, st.error().message);
    TakeInput t;
    t.kind = TakeInput::Kind::curve;
    t.path = path;
    t.timing = std::move(p);
    t.frames = static_cast<int>(t.timing.size());
    t.name = stem_name(fs::path(path));
    return t;
}

// The ids of the takes in LIBRARY/takes/, ascending.
std::vector<uint32_t> library_take_ids(const fs::path& takes_dir) {
    std::vector<uint32_t> ids;
    std::error_code ec;
    for (fs::directory_iterator it(takes_dir, ec), end; !ec && it != end; it.increment(ec))
        if (auto id = store::parse_take_dir_name(it->path().filename().string())) ids.push_back(*id);
    std::sort(ids.begin(), ids.end());
    return ids;
}

// "take-000006, take-000008": up to four of `ids`, nearest to `wanted` first.
std::string nearest_takes(std::vector<uint32_t> ids, uint32_t wanted) {
    const auto gap = [wanted](uint32_t id) { return id > wanted ? id - wanted : wanted - id; };
    std::stable_sort(ids.begin(), ids.end(), [&](uint32_t a, uint32_t b) { return gap(a) < gap(b); });
    std::string text;
    for (std::size_t i = 0; i < ids.size() && i < 4; ++i) text += (i ? ", " : "") + store::take_dir_name(ids[i]);
    return text;
}

}  // namespace

Expected<std::string> resolve_take_argument(const std::string& arg, const std::string& library_dir) {
    std::error_code ec;
    const auto id = parse_take_id(arg);
    if (!id || fs::exists(fs::symlink_status(arg, ec))) return arg;  // a path (or not an id): read as given
    const std::string library = library_or_default(library_dir);
    const fs::path takes = fs::path(library) / "takes";
    const fs::path folder = takes / store::take_dir_name(*id);
    if (fs::is_directory(folder, ec)) return folder.string();
    const std::vector<uint32_t> ids = library_take_ids(takes);
    const std::string what = "'" + arg + "' is no file or folder here, and the library " + library;
    if (ids.empty())
        return make_error(what + " holds no takes (copy them from the appliance with `easecam pull`, or name "
                                 "another library with -L/--library)");
    return make_error(what + " has no " + store::take_dir_name(*id) + " (its " + std::to_string(ids.size()) +
                      " take" + (ids.size() == 1 ? "" : "s") + " nearest to it: " + nearest_takes(ids, *id) + ")");
}

Expected<TakeInput> load_take(const std::string& arg, const std::string& library_dir) {
    auto resolved = resolve_take_argument(arg, library_dir);
    if (!resolved) return resolved.error();
    fs::path p(*resolved);
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
        p /= "analysis.json";
        if (!fs::exists(p, ec)) return make_error(arg + ": a take folder must hold analysis.json");
    }
    // Regular files only (a FIFO or /dev/zero named as a TAKE), of bounded size.
    auto read = read_regular_file(p.string(), kMaxTakeInputBytes);
    if (!read) return read.error();
    const std::string text = std::move(read.value());
    if (p.extension() == ".csv") return from_csv(text, p.string());
    json j = json::parse(text, nullptr, false);
    if (j.is_discarded()) return make_error(p.string() + ": not valid JSON");
    if (!j.is_object()) return make_error(p.string() + ": top level is not a JSON object");
    // Keys of an unexpected JSON type make nlohmann throw; report them as bad input.
    try {
        const bool curve = j.contains("format") && j["format"] == "easecam-curve";
        return curve ? from_curve(j, p.string()) : from_analysis(j, p.string());
    } catch (const nlohmann::json::exception& e) {
        return make_error(p.string() + ": unexpected JSON shape (" + e.what() + ")");
    }
}

Expected<TakeInput> take_from_analysis(const json& j, const std::string& path) {
    if (!j.is_object()) return make_error(path + ": top level is not a JSON object");
    try {
        return from_analysis(j, path);
    } catch (const nlohmann::json::exception& e) {
        return make_error(path + ": unexpected JSON shape (" + e.what() + ")");
    }
}

json curve_to_json(const TimingCurve& p, double fps, const std::string& name, const json& derivation) {
    json j;
    j["format"] = "easecam-curve";
    j["version"] = 1;
    j["name"] = name;
    j["fps"] = fps;
    j["frames"] = p.size();
    j["timing"] = p;
    j["cumulative"] = cumulative(p);
    j["derivation"] = derivation;
    return j;
}

}  // namespace easecam::host
