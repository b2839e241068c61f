// The curve every export test writes: a 6-frame bell on two channels (y: 0 -> 7, z: 1 -> -2)
// at 30 fps from frame 0, baked or fitted. Golden files and reader checks use the same one.
#pragma once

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

}  // namespace easecam::host::testing
