#include "take_timing.h"

#include <array>
#include <cstdint>
#include <cmath>
#include <cstdlib>

#include "easecam/algo/capacity.h"
#include "easecam/algo/fixed_point.h"
#include "easecam/algo/timing.h"

namespace easecam::host {

namespace {

int32_t to_q8(double v) { return static_cast<int32_t>(std::lround(v * algo::kOneQ8)); }
double from_q8(int32_t v) { return static_cast<double>(v) / algo::kOneQ8; }

}  // namespace

Expected<TimingRecompute> recompute_timing(const TakeInput& take, const std::optional<std::string>& offset,
                                           const std::optional<FrameSpan>& segment,
                                           std::optional<int> gesture) {
    if (!take.has_speed())
        return make_error(take.path + ": holds a timing curve only, no speed series: --offset, --ts/--te "
                                      "and --gesture need a take");
    std::vector<int32_t> speed_q8;
    std::vector<uint8_t> valid;
    for (const auto& v : take.speed_px_per_frame) {
        speed_q8.push_back(v ? to_q8(*v) : 0);
        valid.push_back(v ? 1 : 0);
    }
    std::vector<algo::PointQ8> marker_q8;
    for (const auto& m : take.marker_px) marker_q8.push_back({to_q8(m[0]), to_q8(m[1])});
    const algo::SpeedSeries series{speed_q8, valid, marker_q8};
    TimingRecompute r;
    int32_t offset_q8 = to_q8(take.offset_px_per_frame);
    if (offset && *offset == "auto") {
        if (auto st = algo::estimate_rest_offset(series, offset_q8); !st.is_ok())
            return make_error(take.path + ": automatic rest offset failed: " + st.message());
        r.offset_automatic = true;
    } else if (offset) {
        char* end = nullptr;
        const double v = std::strtod(offset->c_str(), &end);
        if (offset->empty() || *end != '\0' || !std::isfinite(v) || v < 0)
            return make_error("--offset '" + *offset + "' is neither 'auto' nor a speed >= 0 in px/frame");
        offset_q8 = to_q8(v);
    } else {
        r.offset_automatic = take.offset_auto;
    }
    r.offset_px_per_frame = from_q8(offset_q8);

    std::array<algo::Segment, algo::kMaxGestures> found{};
    const int n = algo::find_gestures(series, offset_q8, found);
    for (int g = 0; g < n; ++g)
        r.gestures.push_back({found[static_cast<std::size_t>(g)].ts, found[static_cast<std::size_t>(g)].te});

    algo::Segment seg{};
    if (segment) {
        if (segment->ts < 0 || segment->te > take.frames || segment->te <= segment->ts)
            return make_error("segment " + std::to_string(segment->ts) + ".." + std::to_string(segment->te) +
                              " is not inside the take's frames 0.." + std::to_string(take.frames) +
                              " with te > ts");
        seg = {segment->ts, segment->te};
    } else if (gesture) {
        if (*gesture < 1 || *gesture > n)
            return make_error("--gesture " + std::to_string(*gesture) + ": the take has " + std::to_string(n) +
                              " gesture(s) at this offset");
        seg = found[static_cast<std::size_t>(*gesture - 1)];
    } else if (auto st = algo::find_main_gesture(series, offset_q8, seg); !st.is_ok()) {
        return make_error(take.path + ": no gesture found at offset " + std::to_string(r.offset_px_per_frame) +
                          " px/frame (" + st.message() + "); give --ts/--te");
    }
    std::vector<int32_t> p_q30(static_cast<std::size_t>(seg.frames()));
    if (auto st = algo::timing_curve(series, offset_q8, seg, p_q30); !st.is_ok())
        return make_error("timing curve of frames " + std::to_string(seg.ts) + ".." + std::to_string(seg.te) +
                          ": " + st.message());
    for (const int32_t v : p_q30) r.p.push_back(static_cast<double>(v) / algo::kOneQ30);
    r.segment = {seg.ts, seg.te};
    return r;
}

}  // namespace easecam::host
