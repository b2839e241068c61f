#include "config.h"

#include <ini.h>
#include <sys/stat.h>

#include <algorithm>
#include <charconv>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>

#include "easecam/algo/fixed_point.h"
#include "easecam/common/fd.h"

namespace easecam::firmware {

namespace {

using Setter = Status (*)(Config&, std::string_view);
using Getter = std::string (*)(const Config&);

struct Entry {
    const char* key;
    ConfigApply apply;
    const char* help;
    Setter set;
    Getter get;
};

Error bad(std::string_view what, std::string_view value) {
    return make_error(std::string(what) + ", not '" + std::string(value) + "'");
}

bool to_int(std::string_view s, long long& out) {
    if (s.empty()) return false;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && p == s.data() + s.size();
}

Status int_in(std::string_view v, long long lo, long long hi, int& out) {
    long long x = 0;
    if (!to_int(v, x) || x < lo || x > hi)
        return bad("must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi), v);
    out = static_cast<int>(x);
    return {};
}

Status u64_in(std::string_view v, long long hi, uint64_t& out) {
    long long x = 0;
    if (!to_int(v, x) || x < 0 || x > hi) return bad("must be an integer from 0 to " + std::to_string(hi), v);
    out = static_cast<uint64_t>(x);
    return {};
}

Status boolean(std::string_view v, bool& out) {
    if (v == "true" || v == "yes" || v == "on" || v == "1") out = true;
    else if (v == "false" || v == "no" || v == "off" || v == "0") out = false;
    else return bad("must be true or false", v);
    return {};
}

// Well-formed UTF-8 without control characters (tab allowed). Every value goes into each
// take's analysis.json, and a JSON writer cannot write other bytes: easecamd died on its first
// take with such a path (a fuzz finding).
bool printable_utf8(std::string_view s) {
    std::size_t i = 0;
    while (i < s.size()) {
        const auto c = static_cast<unsigned char>(s[i]);
        if (c < 0x80) {
            if ((c < 0x20 && c != '\t') || c == 0x7f) return false;
            ++i;
            continue;
        }
        std::size_t extra = 0;
        uint32_t cp = 0, least = 0;
        if (c >= 0xc2 && c <= 0xdf) {
            extra = 1, cp = c & 0x1fu, least = 0x80;
        } else if (c >= 0xe0 && c <= 0xef) {
            extra = 2, cp = c & 0x0fu, least = 0x800;
        } else if (c >= 0xf0 && c <= 0xf4) {
            extra = 3, cp = c & 0x07u, least = 0x10000;
        } else {
            return false;
        }
        if (s.size() - i <= extra) return false;
        for (std::size_t k = 1; k <= extra; ++k) {
            const auto d = static_cast<unsigned char>(s[i + k]);
            if ((d & 0xc0) != 0x80) return false;
            cp = (cp << 6) | (d & 0x3fu);
        }
        // No overlong forms, no surrogates, nothing past U+10FFFF.
        if (cp < least || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return false;
        i += extra + 1;
    }
    return true;
}

Status any_text(std::string_view v, std::string& out) {
    if (!printable_utf8(v)) return make_error("must be UTF-8 text without control characters");
    out = std::string(v);
    return {};
}

Status text(std::string_view v, std::string& out) {
    if (v.empty()) return make_error("must not be empty");
    return any_text(v, out);
}

template <class E, std::size_t N>
Status one_of(std::string_view v, const std::pair<const char*, E> (&names)[N], E& out) {
    std::string list;
    for (const auto& [name, e] : names) {
        if (v == name) {
            out = e;
            return {};
        }
        list += list.empty() ? name : std::string(", ") + name;
    }
    return bad("must be one of " + list, v);
}

template <class E, std::size_t N>
std::string name_of(const std::pair<const char*, E> (&names)[N], E e) {
    for (const auto& [name, x] : names)
        if (x == e) return name;
    return "?";
}

constexpr std::pair<const char*, CameraBackend> kCameraBackends[] = {
    {"v4l2", CameraBackend::kV4l2}, {"libcamera", CameraBackend::kLibcamera}, {"recorded", CameraBackend::kRecorded}};
constexpr std::pair<const char*, ButtonBackend> kButtonBackends[] = {
    {"gpio", ButtonBackend::kGpio}, {"script", ButtonBackend::kScript}, {"none", ButtonBackend::kNone}};
constexpr std::pair<const char*, LedBackend> kLedBackends[] = {
    {"gpio", LedBackend::kGpio}, {"sim", LedBackend::kSim}, {"none", LedBackend::kNone}};
constexpr std::pair<const char*, LinkBackend> kLinkBackends[] = {
    {"serial", LinkBackend::kSerial}, {"pty", LinkBackend::kPty}, {"none", LinkBackend::kNone}};
constexpr std::pair<const char*, log::Level> kLogLevels[] = {{"error", log::Level::kError},
                                                             {"warning", log::Level::kWarning},
                                                             {"info", log::Level::kInfo},
                                                             {"debug", log::Level::kDebug}};

// "AxB" or "AxBxC" of positive integers up to `hi`.
bool dims(std::string_view s, int* out, int count, int hi) {
    for (int i = 0; i < count; ++i) {
        const std::size_t x = i == count - 1 ? s.size() : s.find('x');
        if (x == std::string_view::npos) return false;
        long long v = 0;
        if (!to_int(s.substr(0, x), v) || v <= 0 || v > hi) return false;
        out[i] = static_cast<int>(v);
        s.remove_prefix(std::min(s.size(), x + 1));
    }
    return true;
}

bool real(std::string_view s, double& out) {
    const std::string str(s);
    char* end = nullptr;
    out = std::strtod(str.c_str(), &end);
    return !str.empty() && end && *end == '\0' && std::isfinite(out);
}

std::string q8_text(int32_t v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", static_cast<double>(v) / algo::kOneQ8);
    return buf;
}

std::string join_ints(const std::vector<int32_t>& v) {
    std::string s;
    for (int32_t x : v) s += (s.empty() ? "" : ",") + std::to_string(x);
    return s;
}

// One row per key: its name; when a change over the link applies; its one-line help
// (docs/configuration.md); how to set it from text; how to print it.
const Entry kEntries[] = {
    {"camera.backend", ConfigApply::kRestart, "camera: v4l2, libcamera or recorded (a Y4M file)",
     [](Config& c, std::string_view v) { return one_of(v, kCameraBackends, c.camera.backend); },
     [](const Config& c) { return name_of(kCameraBackends, c.camera.backend); }},
    {"camera.device", ConfigApply::kRestart, "V4L2 device node",
     [](Config& c, std::string_view v) { return text(v, c.camera.device); },
     [](const Config& c) { return c.camera.device; }},
    {"camera.id", ConfigApply::kRestart, "libcamera camera id (empty: the first)",
     [](Config& c, std::string_view v) { return any_text(v, c.camera.id); },
     [](const Config& c) { return c.camera.id; }},
    {"camera.pixel_format", ConfigApply::kRestart, "V4L2 format: auto, GREY, YUYV, NV12, YU12",
     [](Config& c, std::string_view v) -> Status {
         if (v != "auto" && v != "GREY" && v != "YUYV" && v != "NV12" && v != "YU12")
             return bad("must be one of auto, GREY, YUYV, NV12, YU12", v);
         c.camera.pixel_format = std::string(v);
         return {};
     },
     [](const Config& c) { return c.camera.pixel_format; }},
    {"camera.size", ConfigApply::kRestart, "frame size WIDTHxHEIGHT, both even (up to 640x480)",
     [](Config& c, std::string_view v) -> Status {
         int wh[2];
         if (!dims(v, wh, 2, 4096) || wh[0] % 2 || wh[1] % 2)
             return bad("must be WIDTHxHEIGHT, both even (e.g. 160x120)", v);
         if (wh[0] > algo::kMaxWidth || wh[1] > algo::kMaxHeight)
             return bad("is larger than this build handles (" + std::to_string(algo::kMaxWidth) + "x" +
                            std::to_string(algo::kMaxHeight) + ")",
                        v);
         c.camera.width = wh[0];
         c.camera.height = wh[1];
         return {};
     },
     [](const Config& c) { return std::to_string(c.camera.width) + "x" + std::to_string(c.camera.height); }},
    {"camera.fps", ConfigApply::kRestart, "frame rate, N or N/D, 1-240 Hz",
     [](Config& c, std::string_view v) -> Status {
         const std::size_t slash = v.find('/');
         long long num = 0, den = 1;
         const bool ok = slash == std::string_view::npos
                             ? to_int(v, num)
                             : to_int(v.substr(0, slash), num) && to_int(v.substr(slash + 1), den);
         if (!ok || num <= 0 || den <= 0 || num > 1000000 || den > 1000000 || num / den > 240 || num < den)
             return bad("must be a frame rate from 1 to 240, as N or N/D (e.g. 30 or 30000/1001)", v);
         c.camera.fps_num = static_cast<int>(num);
         c.camera.fps_den = static_cast<int>(den);
         return {};
     },
     [](const Config& c) {
         return c.camera.fps_den == 1 ? std::to_string(c.camera.fps_num)
                                      : std::to_string(c.camera.fps_num) + "/" + std::to_string(c.camera.fps_den);
     }},
    {"camera.buffers", ConfigApply::kRestart, "capture buffers, 2-16",
     [](Config& c, std::string_view v) { return int_in(v, 2, 16, c.camera.buffers); },
     [](const Config& c) { return std::to_string(c.camera.buffers); }},
    {"camera.frames", ConfigApply::kRestart, "recorded: the Y4M file",
     [](Config& c, std::string_view v) { return text(v, c.camera.frames); },
     [](const Config& c) { return c.camera.frames; }},
    {"camera.realtime", ConfigApply::kRestart, "recorded: play at the recorded rate (true/false)",
     [](Config& c, std::string_view v) { return boolean(v, c.camera.realtime); },
     [](const Config& c) { return std::string(c.camera.realtime ? "true" : "false"); }},
    {"camera.drop", ConfigApply::kRestart, "recorded: file frames to lose, e.g. 4,9,10",
     [](Config& c, std::string_view v) -> Status {
         auto d = hal::parse_drop_list(std::string(v));
         if (!d) return d.error();
         c.camera.drop = std::move(d.value());
         return {};
     },
     [](const Config& c) { return join_ints(c.camera.drop); }},
    {"camera.stall", ConfigApply::kRestart, "recorded: FRAME:MS delays",
     [](Config& c, std::string_view v) -> Status {
         auto s = hal::parse_stall_list(std::string(v));
         if (!s) return s.error();
         c.camera.stall = std::move(s.value());
         return {};
     },
     [](const Config& c) {
         std::string s;
         for (const auto& st : c.camera.stall)
             s += (s.empty() ? "" : ",") + std::to_string(st.before_frame) + ":" + std::to_string(st.ms);
         return s;
     }},
    {"take.max_seconds", ConfigApply::kNextTake, "a take stops by itself after this long, 1-600 s",
     [](Config& c, std::string_view v) { return int_in(v, 1, 600, c.take.max_seconds); },
     [](const Config& c) { return std::to_string(c.take.max_seconds); }},
    {"take.min_frames", ConfigApply::kNextTake, "shorter takes are discarded, 5-1000 frames",
     [](Config& c, std::string_view v) { return int_in(v, algo::kStackFrames, 1000, c.take.min_frames); },
     [](const Config& c) { return std::to_string(c.take.min_frames); }},
    {"take.long_press_ms", ConfigApply::kNextTake,
     "a press this long while idle rejects the last take, 300-10000 ms",
     [](Config& c, std::string_view v) { return int_in(v, 300, 10000, c.take.long_press_ms); },
     [](const Config& c) { return std::to_string(c.take.long_press_ms); }},
    {"analysis.window", ConfigApply::kNextTake, "speed window WxH in pixels, or auto",
     [](Config& c, std::string_view v) -> Status {
         int wh[2] = {0, 0};
         if (v != "auto" && !dims(v, wh, 2, algo::kMaxWidth)) return bad("must be auto or WxH in pixels", v);
         c.analysis.engine.tracker.window_w = wh[0];
         c.analysis.engine.tracker.window_h = wh[1];
         return {};
     },
     [](const Config& c) {
         const auto& t = c.analysis.engine.tracker;
         return t.window_w == 0 ? std::string("auto") : std::to_string(t.window_w) + "x" + std::to_string(t.window_h);
     }},
    {"analysis.levels", ConfigApply::kNextTake, "pyramid levels, 0 (automatic) to 6",
     [](Config& c, std::string_view v) { return int_in(v, 0, algo::kMaxLevels, c.analysis.engine.flow.levels); },
     [](const Config& c) { return std::to_string(c.analysis.engine.flow.levels); }},
    {"analysis.nbhd", ConfigApply::kNextTake, "flow neighbourhood LxMxN (e.g. 5x5x5)",
     [](Config& c, std::string_view v) -> Status {
         int lmn[3];
         if (!dims(v, lmn, 3, algo::kMaxNeighbourhood)) return bad("must be LxMxN (e.g. 5x5x5)", v);
         c.analysis.engine.flow.nbhd_l = lmn[0];
         c.analysis.engine.flow.nbhd_m = lmn[1];
         c.analysis.engine.flow.nbhd_n = lmn[2];
         return {};
     },
     [](const Config& c) {
         const auto& f = c.analysis.engine.flow;
         return std::to_string(f.nbhd_l) + "x" + std::to_string(f.nbhd_m) + "x" + std::to_string(f.nbhd_n);
     }},
    {"analysis.speed_cell", ConfigApply::kNextTake,
     "speed sample cell in pixels, 0 (automatic) to 64",
     [](Config& c, std::string_view v) { return int_in(v, 0, 64, c.analysis.engine.tracker.speed_cell); },
     [](const Config& c) { return std::to_string(c.analysis.engine.tracker.speed_cell); }},
    {"analysis.region", ConfigApply::kNextTake, "flow around the marker (window) or full_frame",
     [](Config& c, std::string_view v) -> Status {
         constexpr std::pair<const char*, algo::RegionMode> kModes[] = {{"window", algo::RegionMode::kWindow},
                                                                        {"full_frame", algo::RegionMode::kFullFrame}};
         return one_of(v, kModes, c.analysis.engine.tracker.mode);
     },
     [](const Config& c) {
         return std::string(c.analysis.engine.tracker.mode == algo::RegionMode::kWindow ? "window" : "full_frame");
     }},
    {"analysis.illumination", ConfigApply::kNextTake, "brightness model: none, uniform or affine",
     [](Config& c, std::string_view v) -> Status {
         // algo's models (easecam extract --illumination); a boolean as in older files
         constexpr std::pair<const char*, algo::Illumination> kModels[] = {
             {"affine", algo::Illumination::kAffine}, {"uniform", algo::Illumination::kUniform},
             {"none", algo::Illumination::kNone}};
         if (v != "affine" && v != "uniform" && v != "none") {
             bool on = true;
             if (boolean(v, on)) {
                 c.analysis.engine.flow.illumination = on ? algo::Illumination::kAffine : algo::Illumination::kNone;
                 return {};
             }
         }
         return one_of(v, kModels, c.analysis.engine.flow.illumination);
     },
     [](const Config& c) {
         switch (c.analysis.engine.flow.illumination) {
             case algo::Illumination::kNone: return std::string("none");
             case algo::Illumination::kUniform: return std::string("uniform");
             case algo::Illumination::kAffine: break;
         }
         return std::string("affine");
     }},
    {"analysis.offset", ConfigApply::kNextTake, "rest offset v0: auto or px/frame",
     [](Config& c, std::string_view v) -> Status {
         double x = 0;
         if (v == "auto") {
             c.analysis.offset_given = false;
             c.analysis.offset_q8 = 0;
             return {};
         }
         if (!real(v, x) || x < 0 || x > 1000) return bad("must be auto or a speed in px/frame (e.g. 0.35)", v);
         c.analysis.offset_given = true;
         c.analysis.offset_q8 = static_cast<int32_t>(std::lround(x * algo::kOneQ8));
         return {};
     },
     [](const Config& c) { return c.analysis.offset_given ? q8_text(c.analysis.offset_q8) : std::string("auto"); }},
    {"analysis.marker", ConfigApply::kNextTake, "marker start: auto or X,Y in pixels",
     [](Config& c, std::string_view v) -> Status {
         auto& t = c.analysis.engine.tracker;
         if (v == "auto") {
             t.marker_given = false;
             return {};
         }
         const std::size_t comma = v.find(',');
         double x = 0, y = 0;
         if (comma == std::string_view::npos || !real(v.substr(0, comma), x) || !real(v.substr(comma + 1), y))
             return bad("must be auto or X,Y in pixels", v);
         // Within the largest frame this build analyses: anything further wrapped around in Q8
         // (16777296,60 became 80,60).
         if (x < 0 || y < 0 || x > algo::kMaxWidth || y > algo::kMaxHeight)
             return bad("must be auto or X,Y in pixels with X from 0 to " + std::to_string(algo::kMaxWidth) +
                            " and Y from 0 to " + std::to_string(algo::kMaxHeight),
                        v);
         t.marker_given = true;
         t.marker = {static_cast<int32_t>(std::lround(x * algo::kOneQ8)), static_cast<int32_t>(std::lround(y * algo::kOneQ8))};
         return {};
     },
     [](const Config& c) {
         const auto& t = c.analysis.engine.tracker;
         return t.marker_given ? q8_text(t.marker.x_q8) + "," + q8_text(t.marker.y_q8) : std::string("auto");
     }},
    {"analysis.flow", ConfigApply::kNextTake, "where the flow estimator is solved: patch or dense",
     [](Config& c, std::string_view v) -> Status {
         constexpr std::pair<const char*, algo::FlowEvaluation> kEvaluations[] = {
             {"patch", algo::FlowEvaluation::kPatch}, {"dense", algo::FlowEvaluation::kDense}};
         return one_of(v, kEvaluations, c.analysis.engine.flow.evaluation);
     },
     [](const Config& c) {
         return std::string(c.analysis.engine.flow.evaluation == algo::FlowEvaluation::kDense ? "dense" : "patch");
     }},
    {"analysis.threads", ConfigApply::kRestart,
     "threads for the flow, 0 (one per core, up to 4) to 16",
     [](Config& c, std::string_view v) { return int_in(v, 0, 16, c.analysis_threads); },
     [](const Config& c) { return std::to_string(c.analysis_threads); }},
    {"button.backend", ConfigApply::kRestart, "button: gpio, script or none",
     [](Config& c, std::string_view v) { return one_of(v, kButtonBackends, c.button.backend); },
     [](const Config& c) { return name_of(kButtonBackends, c.button.backend); }},
    {"button.chip", ConfigApply::kRestart, "button GPIO chip",
     [](Config& c, std::string_view v) { return text(v, c.button.line.chip); },
     [](const Config& c) { return c.button.line.chip; }},
    {"button.line", ConfigApply::kRestart, "button GPIO line, 0-1023",
     [](Config& c, std::string_view v) -> Status {
         int x = 0;
         if (Status s = int_in(v, 0, 1023, x); !s) return s;
         c.button.line.offset = static_cast<unsigned>(x);
         return {};
     },
     [](const Config& c) { return std::to_string(c.button.line.offset); }},
    {"button.active_low", ConfigApply::kRestart, "pressed reads low (true/false)",
     [](Config& c, std::string_view v) { return boolean(v, c.button.line.active_low); },
     [](const Config& c) { return std::string(c.button.line.active_low ? "true" : "false"); }},
    {"button.pull_up", ConfigApply::kRestart, "enable the line's pull-up (true/false)",
     [](Config& c, std::string_view v) { return boolean(v, c.button.line.pull_up); },
     [](const Config& c) { return std::string(c.button.line.pull_up ? "true" : "false"); }},
    {"button.debounce_ms", ConfigApply::kRestart, "debounce time, 0-200 ms",
     [](Config& c, std::string_view v) { return int_in(v, 0, 200, c.button.debounce_ms); },
     [](const Config& c) { return std::to_string(c.button.debounce_ms); }},
    {"button.script", ConfigApply::kRestart, "script: the button timeline file",
     [](Config& c, std::string_view v) { return text(v, c.button.script); },
     [](const Config& c) { return c.button.script; }},
    {"button.fifo", ConfigApply::kRestart, "script: a control FIFO",
     [](Config& c, std::string_view v) { return text(v, c.button.fifo); },
     [](const Config& c) { return c.button.fifo; }},
    {"led.backend", ConfigApply::kRestart, "status LED: gpio, sim or none",
     [](Config& c, std::string_view v) { return one_of(v, kLedBackends, c.led.backend); },
     [](const Config& c) { return name_of(kLedBackends, c.led.backend); }},
    {"led.chip", ConfigApply::kRestart, "LED GPIO chip",
     [](Config& c, std::string_view v) { return text(v, c.led.line.chip); },
     [](const Config& c) { return c.led.line.chip; }},
    {"led.line", ConfigApply::kRestart, "LED GPIO line, 0-1023",
     [](Config& c, std::string_view v) -> Status {
         int x = 0;
         if (Status s = int_in(v, 0, 1023, x); !s) return s;
         c.led.line.offset = static_cast<unsigned>(x);
         return {};
     },
     [](const Config& c) { return std::to_string(c.led.line.offset); }},
    {"led.active_low", ConfigApply::kRestart, "the LED lights when the line is low (true/false)",
     [](Config& c, std::string_view v) { return boolean(v, c.led.line.active_low); },
     [](const Config& c) { return std::string(c.led.line.active_low ? "true" : "false"); }},
    {"store.path", ConfigApply::kFileOnly, "the take store folder",
     [](Config& c, std::string_view v) { return text(v, c.store.path); },
     [](const Config& c) { return c.store.path; }},
    {"store.budget_mb", ConfigApply::kRestart, "most the store may hold, MiB (0: the filesystem's)",
     [](Config& c, std::string_view v) { return u64_in(v, 1ll << 30, c.store.budget_mb); },
     [](const Config& c) { return std::to_string(c.store.budget_mb); }},
    {"store.min_free_mb", ConfigApply::kRestart, "filesystem space always left free, MiB",
     [](Config& c, std::string_view v) { return u64_in(v, 1ll << 30, c.store.min_free_mb); },
     [](const Config& c) { return std::to_string(c.store.min_free_mb); }},
    {"link.backend", ConfigApply::kFileOnly, "link: serial, pty or none",
     [](Config& c, std::string_view v) { return one_of(v, kLinkBackends, c.link.backend); },
     [](const Config& c) { return name_of(kLinkBackends, c.link.backend); }},
    {"link.device", ConfigApply::kFileOnly, "serial port (the USB gadget's)",
     [](Config& c, std::string_view v) { return text(v, c.link.device); },
     [](const Config& c) { return c.link.device; }},
    {"link.baud", ConfigApply::kFileOnly, "serial rate, 9600-921600",
     [](Config& c, std::string_view v) -> Status {
         int b = 0;
         if (Status s = int_in(v, 9600, 921600, b); !s) return s;
         constexpr int kRates[] = {9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600};
         if (std::find(std::begin(kRates), std::end(kRates), b) == std::end(kRates))
             return bad("must be a standard rate (9600 ... 921600)", v);
         c.link.baud = b;
         return {};
     },
     [](const Config& c) { return std::to_string(c.link.baud); }},
    {"link.symlink", ConfigApply::kFileOnly, "pty: a symlink to the peer",
     [](Config& c, std::string_view v) { return text(v, c.link.symlink); },
     [](const Config& c) { return c.link.symlink; }},
    {"log.level", ConfigApply::kNow, "error, warning, info or debug",
     [](Config& c, std::string_view v) { return one_of(v, kLogLevels, c.log_level); },
     [](const Config& c) { return name_of(kLogLevels, c.log_level); }},
    {"service.watchdog_ms", ConfigApply::kRestart, "watchdog period, ms (0: as systemd asks)",
     [](Config& c, std::string_view v) { return int_in(v, 0, 600000, c.watchdog_ms); },
     [](const Config& c) { return std::to_string(c.watchdog_ms); }},
    {"service.settings_file", ConfigApply::kFileOnly,
     "where config set keeps its changes: auto, none or a path",
     [](Config& c, std::string_view v) { return text(v, c.settings_file); },
     [](const Config& c) { return c.settings_file; }},
};

const Entry* find_entry(std::string_view key) {
    for (const Entry& e : kEntries)
        if (key == e.key) return &e;
    return nullptr;
}

// inih reads through this, so every handler call knows its line number.
struct Reader {
    std::string_view text;
    std::size_t pos = 0;
    int line = 0;
    std::vector<int> too_long;
};

char* read_line(char* str, int num, void* stream) {
    auto* r = static_cast<Reader*>(stream);
    if (r->pos >= r->text.size()) return nullptr;
    ++r->line;
    std::size_t end = r->text.find('\n', r->pos);
    end = end == std::string_view::npos ? r->text.size() : end + 1;
    std::size_t n = end - r->pos;
    if (n > static_cast<std::size_t>(num - 1)) {
        r->too_long.push_back(r->line);
        n = 0;  // handed to inih as an empty line; reported below
    }
    std::memcpy(str, r->text.data() + r->pos, n);
    str[n] = '\0';
    r->pos = end;
    return str;
}

struct ParseState {
    Config config;
    Reader reader;
    std::string name;
    bool settings_file = false;  // the settings file: keys kept in the configuration file only are refused
    std::vector<std::pair<std::string, std::string>>* pairs = nullptr;  // every key = value read
    std::vector<std::pair<int, std::string>> errors;  // line, message
    std::map<std::string, int> seen;                  // key -> line
};

int on_pair(void* user, const char* section, const char* name, const char* value) {
    auto* st = static_cast<ParseState*>(user);
    const int line = st->reader.line;
    const auto fail = [&](const std::string& why) {
        st->errors.emplace_back(line, why);
        return 1;  // keep going: every error of the file is reported at once
    };
    if (!*section) return fail(std::string("'") + name + "' is outside any [section]");
    const std::string key = std::string(section) + "." + name;
    const Entry* e = find_entry(key);
    if (!e) {
        bool known_section = false;
        for (const Entry& x : kEntries)
            known_section = known_section || std::string_view(x.key).substr(0, std::strlen(section) + 1) == std::string(section) + ".";
        return fail(known_section ? "unknown key '" + std::string(name) + "' in [" + section + "]"
                                  : "unknown section [" + std::string(section) + "]");
    }
    if (auto it = st->seen.find(key); it != st->seen.end())
        return fail("'" + key + "' is set twice (first on line " + std::to_string(it->second) + ")");
    st->seen[key] = line;
    if (st->settings_file && config_apply(key) == ConfigApply::kFileOnly)
        return fail(key + " cannot be set in the settings file, only in the configuration file");
    if (Status s = e->set(st->config, value); !s) return fail(key + " " + s.error().message);
    if (st->pairs) st->pairs->emplace_back(key, value);
    return 1;
}

}  // namespace

Status apply_setting(Config& config, std::string_view key, std::string_view value) {
    const Entry* e = find_entry(key);
    if (!e) return make_error("unknown key '" + std::string(key) + "'");
    if (Status s = e->set(config, value); !s) return make_error(std::string(key) + " " + s.error().message);
    return {};
}

namespace {

// Parses into `config`; returns all messages ("" when fine). Combinations are checked by the
// caller, once every source of settings has been applied.
std::string parse_into(std::string_view text, const std::string& name, Config& config, bool settings_file = false,
                       std::vector<std::pair<std::string, std::string>>* pairs = nullptr) {
    // inih's knobs (process-wide): no continuation lines, '#' and ';' comments after a space.
    ini_allow_multiline = false;
    ini_allow_inline_comments = true;
    static char kInline[] = "#;";
    ini_inline_comment_prefixes = kInline;
    ParseState st;
    st.config = std::move(config);
    st.reader.text = text;
    st.name = name;
    st.settings_file = settings_file;
    st.pairs = pairs;
    const int first_error = ini_parse_stream(read_line, &st.reader, on_pair, &st);
    for (int l : st.reader.too_long) st.errors.emplace_back(l, "line too long (at most about 200 characters)");
    if (first_error > 0 && std::none_of(st.errors.begin(), st.errors.end(),
                                        [&](const auto& e) { return e.first == first_error; }))
        st.errors.emplace_back(first_error, "syntax error (expected 'key = value' or '[section]')");
    if (first_error < 0) st.errors.emplace_back(0, "cannot be parsed");
    config = std::move(st.config);
    std::stable_sort(st.errors.begin(), st.errors.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::string msg;
    for (const auto& [line, why] : st.errors)
        msg += (msg.empty() ? "" : "\n") + name + ":" + std::to_string(line) + ": " + why;
    return msg;
}

}  // namespace

Expected<std::string> read_config_text(const std::string& path) {
    return read_regular_file(path, kMaxConfigFileBytes);
}

Expected<Config> parse_config(std::string_view text, const std::string& name, Config base) {
    std::string errors = parse_into(text, name, base);
    if (!errors.empty()) return make_error(errors);
    if (Status s = check_config(base); !s) return make_error(name + ": " + s.error().message);
    return base;
}

Config load_config_lenient(const std::string& path, Config base, std::string& errors) {
    auto text = read_config_text(path);
    if (!text) {
        errors = text.error().message;
        return base;
    }
    errors = parse_into(text.value(), path, base);
    return base;
}

Expected<Config> load_config(const std::string& path, Config base) {
    auto text = read_config_text(path);
    if (!text) return text.error();
    return parse_config(text.value(), path, std::move(base));
}

Status check_config(const Config& c) {
    if (c.camera.backend == CameraBackend::kRecorded && c.camera.frames.empty())
        return make_error("camera.backend = recorded needs camera.frames (a Y4M file)");
    if (c.button.backend == ButtonBackend::kScript && c.button.script.empty() && c.button.fifo.empty())
        return make_error("button.backend = script needs button.script or button.fifo");
    if (c.button.backend == ButtonBackend::kGpio && c.led.backend == LedBackend::kGpio &&
        c.button.line.chip == c.led.line.chip && c.button.line.offset == c.led.line.offset)
        return make_error("button.line and led.line are the same GPIO line");
    // A take longer than take.max_seconds stops; one shorter than take.min_frames is dropped.
    const int32_t max_frames = take_max_frames(c);
    if (max_frames < c.take.min_frames)
        return make_error("take.max_seconds = " + std::to_string(c.take.max_seconds) + " stops a take at " +
                          std::to_string(max_frames) + " frames (camera.fps = " + find_entry("camera.fps")->get(c) +
                          "), fewer than take.min_frames = " + std::to_string(c.take.min_frames) +
                          ": every take would be discarded as too short");
    const algo::AnalysisConfig a = analysis_for(c, c.camera.width, c.camera.height);
    if (algo::Status s = algo::validate(a.engine); !s)
        return make_error(std::string("[analysis] does not fit camera.size: ") + s.message());
    return {};
}

int32_t take_max_frames(const Config& c) {
    return static_cast<int32_t>(
        std::min<int64_t>(algo::kMaxTakeFrames, int64_t{c.take.max_seconds} * c.camera.fps_num / c.camera.fps_den));
}

algo::AnalysisConfig analysis_for(const Config& c, int width, int height) {
    algo::AnalysisConfig a = c.analysis;
    a.engine.width = width;
    a.engine.height = height;
    return a;
}

nlohmann::json config_to_json(const Config& c) {
    nlohmann::json j = nlohmann::json::object();
    for (const Entry& e : kEntries) j[e.key] = e.get(c);
    return j;
}

std::vector<std::string> config_keys() {
    std::vector<std::string> keys;
    for (const Entry& e : kEntries) keys.emplace_back(e.key);
    return keys;
}

ConfigApply config_apply(std::string_view key) {
    const Entry* e = find_entry(key);
    return e ? e->apply : ConfigApply::kFileOnly;
}

std::string_view config_help(std::string_view key) {
    const Entry* e = find_entry(key);
    return e ? e->help : "";
}

std::string settings_path_for(const Config& c) {
    if (c.settings_file == "none") return {};
    if (c.settings_file != "auto") return c.settings_file;
    // Beside the take store: the one place the service may write (board/systemd/easecamd.service).
    std::string store = c.store.path;
    while (store.size() > 1 && store.back() == '/') store.pop_back();
    const std::size_t slash = store.find_last_of('/');
    const std::string parent = slash == std::string::npos ? "." : slash == 0 ? "" : store.substr(0, slash);
    return parent + "/easecamd-settings.conf";
}

namespace {

Status apply_all(Config& c, const std::vector<Setting>& settings) {
    for (const Setting& s : settings)
        if (Status st = apply_setting(c, s.key, s.value); !st) return make_error(s.origin + ": " + st.error().message);
    return {};
}

// The settings file's text: every key in the order of kEntries, under its section.
std::string format_settings(const std::vector<std::pair<std::string, std::string>>& pairs) {
    std::string out =
        "# easecamd settings: the changes made over the link with `easecam config set`.\n"
        "# Written by easecamd (docs/configuration.md), read after its configuration file.\n";
    std::string section;
    for (const Entry& e : kEntries) {
        const auto it = std::find_if(pairs.begin(), pairs.end(), [&](const auto& p) { return p.first == e.key; });
        if (it == pairs.end()) continue;
        const std::string key = e.key;
        const std::size_t dot = key.find('.');
        if (key.substr(0, dot) != section) {
            section = key.substr(0, dot);
            out += "\n[" + section + "]\n";
        }
        out += key.substr(dot + 1) + " = " + it->second + "\n";
    }
    return out;
}

}  // namespace

namespace {

// A settings file's text: "" when there is none.
Expected<std::string> read_settings_text(const std::string& path) {
    struct stat info {};
    if (::stat(path.c_str(), &info) != 0) {
        if (errno == ENOENT) return std::string();
        return errno_error("cannot read", path);
    }
    return read_config_text(path);
}

}  // namespace

Expected<ConfigStack> ConfigStack::assemble(const std::vector<Setting>& presets, const std::string& file_path,
                                            const std::vector<Setting>& overrides, std::string& file_errors,
                                            Config& partial, SettingsSource source) {
    ConfigStack st;
    file_errors.clear();
    Config c;
    if (Status s = apply_all(c, presets); !s) return s.error();
    if (!file_path.empty()) {
        c = load_config_lenient(file_path, c, file_errors);
        partial = c;
        if (!file_errors.empty()) return make_error(file_errors);
    }
    st.after_file_ = c;
    st.overrides_ = overrides;
    // Where the settings file is follows from everything but itself.
    Config probe = c;
    if (Status s = apply_all(probe, overrides); !s) return s.error();
    st.settings_path_ = settings_path_for(probe);
    st.source_ = source;
    if (!st.settings_path_.empty()) {
        auto text = read_settings_text(st.settings_path_);
        if (!text && source == SettingsSource::kSaved) {
            file_errors = text.error().message;
            return text.error();
        }
        if (text) st.saved_text_ = std::move(text.value());
        if (source == SettingsSource::kSaved) {
            st.settings_text_ = st.saved_text_;
        } else {
            // No such file: no start has worked yet, so there is nothing to fall back to.
            const std::string last_path = st.last_working_path();
            struct stat info {};
            if (::stat(last_path.c_str(), &info) != 0) return errno_error("no last working settings", last_path);
            auto last = read_config_text(last_path);
            if (!last) return last.error();
            st.settings_text_ = std::move(last.value());
        }
    }
    // The settings file is parsed like the configuration file, then the command line wins.
    Config full = c;
    if (std::string errors = parse_into(st.settings_text_, st.settings_path_, full, true); !errors.empty()) {
        file_errors = errors;
        partial = full;
        return make_error(errors);
    }
    if (Status s = apply_all(full, overrides); !s) return s.error();
    if (Status s = check_config(full); !s) return s.error();
    st.config_ = full;
    return st;
}

ConfigStack ConfigStack::fixed(const Config& config) {
    ConfigStack st;
    st.after_file_ = config;
    st.config_ = config;
    return st;
}

Expected<Config> ConfigStack::with_settings(std::string_view settings_text) const {
    Config c = after_file_;
    if (std::string errors = parse_into(settings_text, settings_path_, c, true); !errors.empty())
        return make_error(errors);
    if (Status s = apply_all(c, overrides_); !s) return s.error();
    if (Status s = check_config(c); !s) return s.error();
    return c;
}

ConfigChange ConfigStack::change(std::string_view key, std::string_view value) const {
    ConfigChange ch;
    ch.key = std::string(key);
    const auto refuse = [&](ConfigRefusal why, std::string message) {
        ch.refusal = why;
        ch.message = std::move(message);
        return ch;
    };
    const Entry* e = find_entry(key);
    if (!e) return refuse(ConfigRefusal::kUnknownKey, "no configuration key '" + ch.key + "'");
    ch.apply = config_apply(key);
    if (ch.apply == ConfigApply::kFileOnly)
        return refuse(ConfigRefusal::kNotOverLink,
                      ch.key + " is not changed over the link (a wrong value could cut the link off or lose the "
                               "takes); change it in easecamd's configuration file");
    if (settings_path_.empty())
        return refuse(ConfigRefusal::kNotOverLink,
                      "easecamd keeps no settings file (service.settings_file = none), so it cannot save changes");
    if (value.find_first_of("\r\n") != std::string_view::npos ||
        (!value.empty() && (std::isspace(static_cast<unsigned char>(value.front())) ||
                            std::isspace(static_cast<unsigned char>(value.back())))))
        return refuse(ConfigRefusal::kBadValue, ch.key + " must be one line without spaces around it");
    // The value alone, with the message a file would get for it ...
    Config probe = config_;
    if (Status s = apply_setting(probe, key, value); !s) return refuse(ConfigRefusal::kBadValue, s.error().message);
    ch.value = e->get(probe);
    // ... then the whole new settings file, assembled as a start would.
    std::vector<std::pair<std::string, std::string>> pairs;
    Config scratch = after_file_;
    (void)parse_into(settings_text_, settings_path_, scratch, true, &pairs);
    auto it = std::find_if(pairs.begin(), pairs.end(), [&](const auto& p) { return p.first == key; });
    if (it != pairs.end()) it->second = ch.value;
    else pairs.emplace_back(ch.key, ch.value);
    ch.settings_text = format_settings(pairs);
    auto next = with_settings(ch.settings_text);
    if (!next) return refuse(ConfigRefusal::kBadValue, ch.key + " = " + ch.value + ": " + next.error().message);
    if (e->get(next.value()) != ch.value) {
        for (auto o = overrides_.rbegin(); o != overrides_.rend(); ++o)
            if (o->key == key)
                return refuse(ConfigRefusal::kNotOverLink, ch.key + " is set on easecamd's command line (" + o->origin +
                                                               "), which overrides the settings file");
        return refuse(ConfigRefusal::kBadValue, ch.key + " = " + ch.value + " cannot be kept in a settings file");
    }
    ch.config = std::move(next.value());
    return ch;
}

void ConfigStack::accept(const ConfigChange& change) {
    settings_text_ = change.settings_text;
    saved_text_ = change.settings_text;
    source_ = SettingsSource::kSaved;  // the file now holds what is in force, plus the change
    config_ = change.config;
}

std::string ConfigStack::last_working_path() const {
    return settings_path_.empty() ? std::string() : settings_path_ + ".last-good";
}

Status ConfigStack::save_last_working() const {
    const std::string path = last_working_path();
    if (path.empty() || is_fallback()) return {};
    struct stat info {};
    if (::stat(path.c_str(), &info) == 0)
        if (auto there = read_config_text(path); there && there.value() == settings_text_) return {};
    // Also when empty: a start without saved settings worked, and is what to fall back to.
    return write_file_atomic(path, settings_text_);
}

std::vector<Setting> ConfigStack::saved_but_not_in_force() const {
    std::vector<Setting> out;
    if (!is_fallback()) return out;
    std::vector<std::pair<std::string, std::string>> pairs;
    Config scratch = after_file_;
    (void)parse_into(saved_text_, settings_path_, scratch, true, &pairs);
    for (const auto& [key, value] : pairs) {
        const Entry* e = find_entry(key);
        Config probe = config_;
        if (!e || !apply_setting(probe, key, value)) continue;
        if (e->get(probe) != e->get(config_)) out.push_back({key, e->get(probe), settings_path_});
    }
    return out;
}

}  // namespace easecam::firmware
