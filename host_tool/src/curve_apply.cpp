#include "curve_apply.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <system_error>

namespace easecam::host {

Expected<std::vector<double>> parse_value_list(const std::string& text, const std::string& what) {
    std::vector<double> out;
    std::size_t pos = 0;
    while (true) {
        const std::size_t comma = text.find(',', pos);
        const std::string item =
            text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
        double v = 0;
        const auto* first = item.data();
        const auto* last = item.data() + item.size();
        const auto [ptr, ec] = std::from_chars(first, last, v);
        if (item.empty() || ec != std::errc{} || ptr != last || !std::isfinite(v))
            return make_error(what + " value '" + item + "' is not a number (use e.g. 0 or 0,1.5,2)");
        if (std::abs(v) > kMaxKeyValue)
            return make_error(what + " value '" + item + "' is outside the limit of +-1e15 (docs/cli.md, \"Limits\")");
        out.push_back(v);
        if (comma == std::string::npos) break;
        pos = comma + 1;
    }
    return out;
}

Expected<ParameterCurve> apply_timing(const TimingCurve& p, const KeyValues& keys, double fps,
                                      int start_frame) {
    if (keys.from.empty() || keys.from.size() != keys.to.size())
        return make_error("--from has " + std::to_string(keys.from.size()) + " value(s) but --to has " +
                          std::to_string(keys.to.size()) + "; give one per channel on both");
    if (!(fps > 0)) return make_error("frame rate must be positive");
    if (auto st = check_timing_curve(p, 1e-6); !st) return st.error();
    constexpr int64_t kMaxFrameNumber = std::numeric_limits<int32_t>::max();
    if (start_frame < -kMaxFrameNumber || int64_t{start_frame} + static_cast<int64_t>(p.size()) > kMaxFrameNumber)
        return make_error("--start " + std::to_string(start_frame) + " with " + std::to_string(p.size()) +
                          " frames leaves the 32-bit frame numbers (up to " + std::to_string(kMaxFrameNumber) +
                          ") that animation files hold (docs/cli.md, \"Limits\")");
    ParameterCurve c;
    c.fps = fps;
    c.start_frame = start_frame;
    c.keys = keys;
    c.cumulative = cumulative(p);
    c.values.reserve(c.cumulative.size());
    for (const double pk : c.cumulative) {
        std::vector<double> row(keys.from.size());
        for (std::size_t ch = 0; ch < row.size(); ++ch)
            row[ch] = keys.from[ch] + (keys.to[ch] - keys.from[ch]) * pk;
        c.values.push_back(std::move(row));
    }
    // The end keys carry exactly the operator's values ("retime, never re-value").
    c.values.front() = keys.from;
    c.values.back() = keys.to;
    return c;
}

}  // namespace easecam::host
