// The paper's judgement of a timing curve (§4-5): Pearson correlation r between two timing
// curves; when the lengths differ the shorter is padded with zeros, ease-out curves aligned at
// their first frame and ease-in curves at their last.
#pragma once

#include <string>

#include "curve_timing.h"
#include "easecam/common/expected.h"

namespace easecam::host {

enum class Alignment { automatic, start, end, resample };
Expected<Alignment> parse_alignment(const std::string& text);  // auto|start|end|resample
std::string to_string(Alignment a);

struct Comparison {
    double r = 0;                      // Pearson correlation of the aligned curves
    Alignment alignment = Alignment::start;  // the one used (never automatic)
    std::string why;                   // how automatic chose, or "stated"
    int frames_a = 0, frames_b = 0, frames_compared = 0;
};

// automatic: start-aligned when the reference (b) is an ease-out (its mass centre lies in the
// first half), end-aligned otherwise; `resample` (ours, not the paper's) retimes a onto b's
// length instead of padding. Fails when either aligned curve is constant (r undefined).
Expected<Comparison> compare_curves(const TimingCurve& a, const TimingCurve& b, Alignment how);

// Pearson r of two equal-length series; fails when either has zero variance.
Expected<double> pearson(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace easecam::host
