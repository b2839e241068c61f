// The parameter curve of SPEC eq. (4): keyframe values xs -> xe (one or more channels) applied
// through a timing curve, x(t0 + k) = xs + (xe - xs) * P_k, k = 0..F, in scene frames.
#pragma once

#include <string>
#include <vector>

#include "curve_timing.h"
#include "easecam/common/expected.h"

namespace easecam::host {

struct KeyValues {
    std::vector<double> from;   // xs per channel
    std::vector<double> to;     // xe per channel
};

// The largest key value written (docs/cli.md, "Limits"): xe - xs and every value between stay
// finite and inside the float range of the formats that store floats (glTF, FBX's readers).
inline constexpr double kMaxKeyValue = 1e15;

// Parses "--from"/"--to" text: one number or a comma list ("0,1.5,-2"), C locale.
Expected<std::vector<double>> parse_value_list(const std::string& text, const std::string& what);

struct ParameterCurve {
    double fps = 0;                       // scene frames per second
    int start_frame = 0;                  // frame of the first sample (the xs key)
    std::vector<double> cumulative;       // P_k, k = 0..F (F+1 values)
    std::vector<std::vector<double>> values;  // values[k][c]: channel c at frame start+k
    KeyValues keys;
    int frames() const { return static_cast<int>(cumulative.size()) - 1; }  // F
    int samples() const { return static_cast<int>(cumulative.size()); }    // F + 1
    int channels() const { return static_cast<int>(keys.from.size()); }
    double frame(int k) const { return start_frame + k; }
    double seconds(int k) const { return frame(k) / fps; }
};

// Applies p to the key values (same channel count on both sides, fps > 0). The scene frames
// start_frame .. start_frame + F must fit a 32-bit frame number, as the formats' readers hold.
Expected<ParameterCurve> apply_timing(const TimingCurve& p, const KeyValues& keys, double fps,
                                      int start_frame);

}  // namespace easecam::host
