// Timing against a physical ground truth: the real pendulum clip (data folder
// pendulum-real-known-period). Each half swing, turning point to turning point, is an
// ease-in-out whose exact timing curve follows from the pendulum law; we report r per half swing
// (the paper's rules) and the period recovered from each method's speed series.
//
// The truth, and where each number comes from (SOURCE.md of the clip):
//  - period T from physics: L = 1.7 m, g = 9.81 m/s^2, amplitude 15 degrees,
//    T = 2 pi sqrt(L/g) (1 + th^2/16 + 11 th^4/3072) = 2.627 s;
//  - phase from the data curator's centroid track of the red ball (upward zero crossings at
//    1.629, 4.258, 6.884, 9.511 s): an independent measurement, not our flow; turning points are
//    the crossings -+ T/4;
//  - within a half swing from turning time tau the arc position is -cos(2 pi (t - tau) / T), so
//    the true p(i) is the share of that between frames ts+i-1 and ts+i (ts, te: the frames
//    nearest the turning points). Frame t is at t / fps (the clip is constant-rate).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "easecam/algo/analysis.h"
#include "easecam/algo/engine.h"
#include "easecam/common/expected.h"

namespace easecam::eval {

struct HalfSwing {
    double tau_s = 0;            // the turning time the swing starts at
    int ts = 0, te = 0;          // the frames nearest the two turning times
    std::vector<double> truth;   // p(i)
};

struct PendulumTruth {
    double period_s = 0;
    double phase_s = 0;           // an upward zero crossing (bottom of the swing)
    std::vector<HalfSwing> swings;  // the half swings whose speeds are all defined
};
PendulumTruth pendulum_truth(double fps, int frames);

// The period recovered from a speed series (seconds; NaN if none is found): the autocorrelation
// gives a rough half period, then the turning points (speed minima, parabola-refined) are
// regressed against their count; their spacing is half a period.
double period_from_speed(const std::vector<double>& speed, double fps);

struct PendulumMethod {
    std::string method;
    std::vector<double> r_zero_offset;  // per half swing, offset v0 = 0 (never at rest)
    std::vector<double> r_auto_offset;  // per half swing, the automatic rest offset
    double auto_offset = 0;             // px/frame
    double period_s = 0;
    double profile_error = 0;           // median |v - a sin| / (a sin), a fitted per half swing
    double peak_speed = 0;              // median over half swings of the fitted peak, px/frame
    double ms_per_frame = 0;
    std::vector<double> speed;          // the series (for plots)
    std::vector<std::vector<double>> timing;  // p(i) per half swing, offset 0
};

struct PendulumResult {
    PendulumTruth truth;
    int frames = 0, width = 0, height = 0;
    double fps = 0;
    algo::Rect first_window;
    std::vector<PendulumMethod> methods;   // easecam first
    std::unique_ptr<algo::TakeAnalysis> analysis;  // easecam's whole analysis (marker, segment)
};

// easecam: analyse_take at its defaults (automatic marker, offset and segment). Peers (when
// `with_peers`): their two-frame flows in easecam's window at each frame.
Expected<PendulumResult> evaluate_pendulum(const std::string& y4m, algo::SpeedEngine& engine, bool with_peers,
                                           int max_frames = 0);

}  // namespace easecam::eval
