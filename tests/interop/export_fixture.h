// The curve every export test writes: a 6-frame bell on two channels (y: 0 -> 7, z: 1 -> -2)
// at 30 fps from frame 0, baked or fitted. Golden files and reader checks use the same one.
#pragma once

#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "curve_fit.h"
#include "export_formats.h"

namespace easecam::host::testing {

inline ExportRequest fixture_request(bool fitted, int start_frame = 0) {
    const TimingCurve p{0.05, 0.15, 0.3, 0.3, 0.15, 0.05};
    ExportRequest r;
    r.curve = apply_timing(p, KeyValues{{0, 1}, {7, -2}}, 30, start_frame).value();
    r.axes = {1, 2};
    r.node = "Mover";
    r.take_name = "golden";
    if (fitted) r.fit = fit_keys(r.curve.cumulative, 1e-3);
    return r;
}

// The fixture with eased keys, handles as the format takes them (free, or glTF's 1/3 of a span).
inline ExportRequest eased_request(HandleLength handles, int start_frame = 0) {
    ExportRequest r = fixture_request(false, start_frame);
    r.eased = fit_eased_keys(r.curve.cumulative, 1e-3, handles);
    return r;
}

// An overshooting move (Penner's easeInOutBack over 24 frames, x 0 -> 2): P dips below 0 and
// rises above 1, which no take makes but an edited curve may; every format must keep it.
inline ExportRequest overshoot_request(std::optional<HandleLength> handles, int start_frame = 0) {
    ExportRequest r;
    r.curve.fps = 24;
    r.curve.start_frame = start_frame;
    r.curve.keys = KeyValues{{0}, {2}};
    constexpr int kFrames = 24;
    const double s = 1.70158 * 1.525;
    for (int k = 0; k <= kFrames; ++k) {
        const double u = static_cast<double>(k) / kFrames;
        const double P = u < 0.5 ? std::pow(2 * u, 2) * ((s + 1) * 2 * u - s) / 2
                                 : (std::pow(2 * u - 2, 2) * ((s + 1) * (u * 2 - 2) + s) + 2) / 2;
        r.curve.cumulative.push_back(k == kFrames ? 1.0 : P);
        r.curve.values.push_back({2 * r.curve.cumulative.back()});
    }
    r.axes = {0};
    r.node = "Mover";
    r.take_name = "overshoot";
    if (handles) r.eased = fit_eased_keys(r.curve.cumulative, 1e-3, *handles);
    return r;
}

// An After Effects key as an ae-jsx script sets it: comp frame, value, each side's ease.
struct AeKey {
    double frame, value;
    AeEase in, out;
};

// The curve After Effects plays through Bezier keys with temporal ease, as a Bezier in (frame,
// value): each side's handle spans influence % of its segment and rises speed / fps per frame
// (the inverse of ae_ease(); evaluate it with evaluate_eased()).
inline EasedFit ae_curve(const std::vector<AeKey>& keys, double fps) {
    EasedFit fit;
    for (std::size_t i = 0; i < keys.size(); ++i) {
        const AeKey& k = keys[i];
        const double before = i > 0 ? k.frame - keys[i - 1].frame : 0;
        const double after = i + 1 < keys.size() ? keys[i + 1].frame - k.frame : 0;
        fit.keys.push_back({k.frame, k.value, k.in.influence / 100 * before, k.in.speed / fps,
                            k.out.influence / 100 * after, k.out.speed / fps});
    }
    return fit;
}

// The keys of each channel in an ae-jsx script's `channels:` table, as written:
// `[frame, value]` (baked) or `[frame, value, in speed, in influence, out speed, out influence]`.
inline std::vector<std::vector<AeKey>> ae_jsx_channels(const std::string& script) {
    std::vector<std::vector<AeKey>> out;
    const auto at = script.find("channels: [");
    if (at == std::string::npos) return out;
    // Depth 1: the channel list, 2: `[component, keys]`, 3: the keys, 4: one key.
    int depth = 0;
    std::string key;
    for (std::size_t i = at + 10; i < script.size(); ++i) {
        const char ch = script[i];
        if (ch == '[') {
            if (++depth == 2) out.emplace_back();
            if (depth == 4) key.clear();
        } else if (ch == ']') {
            if (depth == 4) {
                for (char& k : key)
                    if (k == ',') k = ' ';
                std::stringstream numbers(key);
                std::vector<double> v;
                for (double x; numbers >> x;) v.push_back(x);
                if (v.size() == 6) out.back().push_back({v[0], v[1], {v[2], v[3]}, {v[4], v[5]}});
                else if (v.size() == 2) out.back().push_back({v[0], v[1], {}, {}});
            }
            if (--depth == 0) break;
        } else if (depth == 4) {
            key += ch;
        }
    }
    return out;
}

}  // namespace easecam::host::testing
