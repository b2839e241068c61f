// The curve every export test writes: a 6-frame bell on two channels (y: 0 -> 7, z: 1 -> -2)
// at 30 fps from frame 0, baked or fitted. Golden files and reader checks use the same one.
#pragma once

#include <cmath>
#include <optional>
#include <string>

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

}  // namespace easecam::host::testing
