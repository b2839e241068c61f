// Float-side timing-curve maths of the host tool (SPEC §2-3): the cumulative curve P_k, the
// designer's smoothing (step 7), retiming to another length, the paper's zero padding, and a few
// descriptive figures. A timing curve is p(1..F) stored as p[0..F-1]: never negative, sum 1.
#pragma once

#include <string>
#include <vector>

#include "easecam/common/expected.h"

namespace easecam::host {

using TimingCurve = std::vector<double>;

// The largest curve the host derives or writes (docs/cli.md, "Limits"): every package it
// exports to plays a frame rate up to 1000 fps and a million frames (Blender stops at frame
// 1,048,574), and a curve this long costs tens of MB, not gigabytes.
inline constexpr double kMaxSceneFps = 1000;
inline constexpr int kMaxCurveFrames = 1'000'000;

// Checks that p is a timing curve: at least one value, finite, none negative, sum 1 within
// `tolerance`. The message names the first offending index.
Status check_timing_curve(const TimingCurve& p, double tolerance = 1e-6);

// Scales a non-negative curve to sum exactly 1 (float rounding aside). Needs a positive sum.
TimingCurve normalised(TimingCurve p);

// P_0 = 0, P_k = p(1) + ... + p(k), P_F = 1: F+1 values, the fraction of the move done by
// frame k. The last value is forced to exactly 1 so parameter curves end on the key value.
std::vector<double> cumulative(const TimingCurve& p);

// Inverse of cumulative(): p(k) = P_k - P_{k-1}.
TimingCurve from_cumulative(const std::vector<double>& cum);

// Smoothing of step 7. The binomial filter convolves p with [1 2 1]/4 `passes` times (a
// discrete Gaussian of variance passes/2 frames^2); what would fall off either end is reflected
// back into the end value, so every pass keeps sum p = 1 and p >= 0 exactly (up to rounding).
enum class SmoothingFilter { none, binomial };
struct Smoothing {
    SmoothingFilter filter = SmoothingFilter::none;
    int passes = 0;
};
// Parses "none", "binomial" (= 1 pass) or "binomial:N".
Expected<Smoothing> parse_smoothing(const std::string& text);
std::string describe(const Smoothing& s);
TimingCurve smooth(const TimingCurve& p, const Smoothing& s);

// Retiming to `frames` values by resampling the cumulative curve: P is interpolated over
// normalised time u = k/F with a monotone cubic (Fritsch-Carlson), sampled at u = j/frames and
// differenced. Monotone interpolation keeps every p >= 0; the ends stay 0 and 1, so the sum
// stays 1 and the shape (P against normalised time) is kept.
TimingCurve retime(const TimingCurve& p, int frames);

// Paper §4 zero padding: the move is kept frame for frame and `frames - F` zero frames are
// added before it (PadSide::start: the move ends on the last frame) or after it
// (PadSide::end: the move starts on the first frame). frames >= F.
enum class PadSide { start, end };
Expected<TimingCurve> pad_zeros(const TimingCurve& p, int frames, PadSide side);

// The cumulative curve evaluated at normalised time u in [0, 1] with the same monotone cubic
// that retime() uses (plots and fits evaluate the curve between frames with it).
double cumulative_at(const std::vector<double>& cum, double u);

// Descriptive figures printed by `easecam curve`.
struct CurveFigures {
    int frames = 0;
    int peak_frame = 0;       // i (1-based) of the largest p(i)
    double peak = 0;          // largest p(i)
    double centroid = 0;      // mass centre in normalised time (0.5 = symmetric)
    double half_time = 0;     // normalised time at which P reaches 0.5
    std::string shape;        // "ease-in" (accelerates), "ease-out", "ease-in-out", "linear"
};
CurveFigures describe_curve(const TimingCurve& p);

}  // namespace easecam::host
