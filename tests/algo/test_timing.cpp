// Timing maths in integers (docs/algorithm.md, "Per take"): rest offset, segments, the timing curve.
#include <cmath>
#include <vector>

#include "easecam/algo/fixed_point.h"
#include "easecam/algo/timing.h"

#include <CppUTest/TestHarness.h>

using namespace easecam::algo;

namespace {

struct Series {
    std::vector<int32_t> speed;
    std::vector<uint8_t> valid;
    SpeedSeries view() const { return {speed, valid}; }
    void add(double px_per_frame) {
        speed.push_back(static_cast<int32_t>(std::lround(px_per_frame * kOneQ8)));
        valid.push_back(1);
    }
};

// rest (with a little measured jitter), a bell-shaped move of `frames`, rest.
Series bell(int rest, int frames, double peak, double rest_level) {
    Series s;
    for (int i = 0; i < rest; ++i) s.add(rest_level + 0.02 * ((i * 7) % 5 - 2));
    for (int i = 1; i < frames; ++i) s.add(rest_level + peak * std::sin(M_PI * i / frames));
    for (int i = 0; i < rest; ++i) s.add(rest_level + 0.02 * ((i * 3) % 5 - 2));
    return s;
}

// The speed the 5-frame stencil reports at frame t for a smoothstep move of `travel` px from
// frame ts to te: each frame sees the interval displacements around it with weights 28, 100,
// 100, 28 /256.
double smoothstep_seen(int ts, int te, double travel, int t) {
    auto smoothstep = [](double x) { return x <= 0 ? 0.0 : x >= 1 ? 1.0 : x * x * (3 - 2 * x); };
    auto d = [&](int i) {  // displacement between frames i and i+1
        return travel * (smoothstep((i + 1.0 - ts) / (te - ts)) - smoothstep((i - double(ts)) / (te - ts)));
    };
    return (28 * d(t - 2) + 100 * d(t - 1) + 100 * d(t) + 28 * d(t + 1)) / 256;
}

}  // namespace

TEST_GROUP(Timing){};

TEST(Timing, CurveSumsToExactlyOneAndIsNeverNegative) {
    const Series s = bell(20, 40, 3.0, 0.3);
    std::vector<int32_t> p(40);
    CHECK(timing_curve(s.view(), 77, Segment{20, 60}, p).is_ok());
    int64_t sum = 0;
    for (int32_t v : p) {
        CHECK(v >= 0);
        sum += v;
    }
    CHECK_EQUAL(int64_t{kOneQ30}, sum);
}

TEST(Timing, ConstantSpeedGivesALinearCurve) {
    Series s;
    for (int i = 0; i < 30; ++i) s.add(2.0);
    std::vector<int32_t> p(20);
    CHECK(timing_curve(s.view(), 0, Segment{5, 25}, p).is_ok());
    for (int32_t v : p) CHECK(std::abs(v - kOneQ30 / 20) <= 2);
}

// A move at a constant 4 px/frame from frame 10 to 30, as the 5-frame stencil reports it: the
// frames at the ends straddle rest and motion and read half the speed, the frames outside show
// a small echo. Every interval is 4 px, so p must be flat, the end intervals included (an
// interpolation through the half-speed end frames made them about 23 % short).
TEST(Timing, MoveThatStartsAndStopsAtSpeedKeepsItsEndIntervals) {
    Series s;
    for (int t = 0; t < 40; ++t) {
        double v = 0.0;
        if (t > 10 && t < 30) v = 4.0;
        if (t == 10 || t == 30) v = 2.0;
        if (t == 9 || t == 31) v = 0.4;
        s.add(v);
    }
    std::vector<int32_t> p(20);
    CHECK(timing_curve(s.view(), 0, Segment{10, 30}, p).is_ok());
    const double flat = 1.0 / 20;
    for (int i = 0; i < 20; ++i) DOUBLES_EQUAL(flat, p[static_cast<std::size_t>(i)] / double(kOneQ30), 0.02 * flat);
}

// The end rule must not invent motion: a segment that starts before the move (a frame of rest
// inside it) gets nothing for the rest interval, and a smooth start from rest (speed rising
// linearly) keeps its exact small first interval.
TEST(Timing, EndIntervalsOfRestAndOfASmoothStart) {
    Series s;
    for (int t = 0; t < 40; ++t) s.add(t > 10 && t < 30 ? 0.5 * (t - 10) : 0.0);
    std::vector<int32_t> p(21);
    CHECK(timing_curve(s.view(), 0, Segment{9, 30}, p).is_ok());
    CHECK_EQUAL(0, p[0]);
    // Interval 10 -> 11 of the ramp is 0.25 px; the whole move is the area under the ramp.
    double total = 0;
    for (int t = 11; t < 30; ++t) total += 0.5 * (t - 10);
    DOUBLES_EQUAL(0.25 / total, p[1] / double(kOneQ30), 0.15 * 0.25 / total);
}

// The speeds the 5-frame stencil reports for a smoothstep move of 40 frames from frame 20 (each
// frame sees the interval displacements around it with weights 28, 100, 100, 28 /256), over a
// rest that jitters like a hand's tremor. The frame at ts already reads a third of the next
// frame's speed and the tremor raises the rest threshold, so thresholds alone put the ends a
// frame off; the ramp rule must find both exactly.
TEST(Timing, SmoothEndsAreFoundOnTheirFrame) {
    for (double travel : {20.0, 60.0, 120.0}) {
        const int ts = 20, te = 60, n = 80;
        Series s;
        for (int t = 0; t < n; ++t) {
            const double tremor = (t < ts - 6 || t > te + 6) ? 0.04 * ((t * 7) % 5 - 2) : 0.0;
            s.add(0.05 + std::fabs(tremor) + smoothstep_seen(ts, te, travel, t));
        }
        int32_t v0 = 0;
        CHECK(estimate_rest_offset(s.view(), v0).is_ok());
        Segment g;
        CHECK(find_main_gesture(s.view(), v0, g).is_ok());
        CHECK_EQUAL(ts, g.ts);
        CHECK_EQUAL(te, g.te);
    }
}

// A move that stops at speed (an ease-in): the frame after the stop reads only the stencil's echo
// of the last interval, 28/128 of it at most, but blur and the flow's response at 5 px/frame make
// it read a little more (here 10 %), which put the end a frame late by the echo rule alone. The
// kernel fit of the stop puts it on its frame, and the start of the same move played backwards.
TEST(Timing, AStopAtSpeedIsFoundOnItsFrameByTheKernelFit) {
    const int ts = 20, te = 35, n = 50;
    auto d = [&](int j) { return j >= ts && j < te ? 0.2 + 5.1 * (j - ts) / (te - 1 - ts) : 0.0; };
    std::vector<double> v(n);
    for (int t = 0; t < n; ++t) v[static_cast<std::size_t>(t)] = (28 * d(t - 2) + 100 * d(t - 1) + 100 * d(t) + 28 * d(t + 1)) / 256;
    v[te + 1] *= 1.1;
    for (const bool backwards : {false, true}) {
        Series s;
        for (int t = 0; t < n; ++t) s.add(v[static_cast<std::size_t>(backwards ? n - 1 - t : t)]);
        Segment g;
        CHECK(find_main_gesture(s.view(), 0, g).is_ok());
        CHECK_EQUAL(backwards ? n - 1 - te : ts, g.ts);
        CHECK_EQUAL(backwards ? n - 1 - ts : te, g.te);
    }
}

// A shadow edge or a spotlight crossing the window reads as a one- or two-frame burst of speed.
// A moving hand cannot make one (the stencil spreads each interval over four frames), so the
// timing maths count such a frame as the median of its five: the curve is the clean one's, and
// a burst during the rest is no gesture.
TEST(Timing, OneAndTwoFrameBurstsAreLightNotMotion) {
    const Series clean = bell(25, 40, 3.0, 0.1);
    Series noisy = clean;
    noisy.speed[35] += 3 * kOneQ8;                                  // one frame, mid-move
    noisy.speed[50] += 2 * kOneQ8, noisy.speed[51] += 2 * kOneQ8;  // two frames
    noisy.speed[8] += 2 * kOneQ8;                                   // during the rest
    std::vector<int32_t> p_clean(40), p_noisy(40);
    CHECK(timing_curve(clean.view(), 26, Segment{25, 65}, p_clean).is_ok());
    CHECK(timing_curve(noisy.view(), 26, Segment{25, 65}, p_noisy).is_ok());
    for (int i = 0; i < 40; ++i)
        DOUBLES_EQUAL(p_clean[static_cast<std::size_t>(i)] / double(kOneQ30), p_noisy[static_cast<std::size_t>(i)] / double(kOneQ30),
                      0.004);
    std::vector<Segment> found(8);
    CHECK_EQUAL(1, find_gestures(noisy.view(), 26, found));
}

// A hand that trembles at rest: the speed there rises and falls in bursts of a few frames up to
// a quarter of the gesture's peak (a smoothstep move of 60 px over 45 frames, peak 2 px/frame,
// as the stencil reports it), and falls to the sensor's floor only now and then. The rest
// offset is the tremor's typical speed, and the gesture is the move alone, not the move and
// the tremor around it.
TEST(Timing, TremorAtRestIsRestNotGesture) {
    const int ts = 20, te = 65, n = 85;
    Series s;
    for (int t = 0; t < n; ++t) {
        const bool at_rest = t < ts - 4 || t > te + 4;
        const double tremor = at_rest ? 0.25 + 0.25 * std::sin(2 * M_PI * t / 6.3 + 0.7 * std::sin(1.3 * t)) : 0.0;
        s.add(0.03 + tremor + smoothstep_seen(ts, te, 60, t));
    }
    int32_t v0 = 0;
    CHECK(estimate_rest_offset(s.view(), v0).is_ok());
    CHECK(v0 >= static_cast<int32_t>(0.15 * kOneQ8) && v0 <= static_cast<int32_t>(0.40 * kOneQ8));
    Segment g;
    CHECK(find_main_gesture(s.view(), v0, g).is_ok());
    CHECK(std::abs(g.ts - ts) <= 2);
    CHECK(std::abs(g.te - te) <= 2);
}

// v(t) measured on a rendered two-stage move at 60 fps under a moving shadow (random take t65 of
// scripts/random-takes.py --seed 23; the hand leaves rest at speed at frame 40, the second stage
// ends at 70). Before the move the shadow's edge crosses the window: 0.1-0.3 px/frame, rising and
// falling. Widening the move down to the rest threshold ran through that activity to frame 34
// (r -0.26 with the automatic segment). An ease never rises again on its way into rest, so the
// widening stops at the knee, frame 39.
TEST(Timing, MotionThatRisesAgainBeforeTheMoveIsNotItsEase) {
    const double measured[] = {
        0.02, 0.02, 0.02, 0.01, 0.02, 0.02, 0.02, 0.02, 0.03, 0.02, 0.01, 0.01, 0.02, 0.02, 0.02,  // 2..16
        0.02, 0.02, 0.02, 0.02, 0.03, 0.05, 0.05, 0.11, 0.10, 0.08, 0.09, 0.18, 0.17, 0.20, 0.16,  // 17..31
        0.09, 0.11, 0.14, 0.13, 0.20, 0.30, 0.26, 0.21, 0.43, 1.04, 1.84, 2.40, 2.87, 3.23, 3.53,  // 32..46
        3.55, 3.44, 3.19, 2.66, 2.10, 1.36, 0.63, 0.21, 0.12, 0.17, 0.41, 0.91, 1.41, 1.75, 2.07,  // 47..61
        2.23, 2.30, 2.29, 2.19, 1.98, 1.61, 1.19, 0.71, 0.40, 0.18, 0.12, 0.16, 0.16, 0.20, 0.19,  // 62..76
        0.10, 0.06, 0.10, 0.12, 0.09, 0.07, 0.05, 0.05, 0.04, 0.04, 0.03, 0.02, 0.04, 0.02, 0.02,  // 77..91
        0.02, 0.02, 0.02, 0.02, 0.03, 0.02, 0.02, 0.03, 0.02, 0.04, 0.04, 0.03, 0.03, 0.02, 0.03,  // 92..106
        0.02};                                                                                      // 107
    Series s;
    s.speed = {0, 0};
    s.valid = {0, 0};  // frames 0 and 1 have no speed (the stencil needs t-2)
    for (const double v : measured) s.add(v);
    s.speed.insert(s.speed.end(), {0, 0});
    s.valid.insert(s.valid.end(), {0, 0});
    int32_t v0 = 0;
    CHECK(estimate_rest_offset(s.view(), v0).is_ok());
    Segment g;
    CHECK(find_main_gesture(s.view(), v0, g).is_ok());
    CHECK(g.ts >= 38 && g.ts <= 40);
    CHECK(g.te >= 70 && g.te <= 72);
}

TEST(Timing, RestOffsetIsTheSpeedAtRest) {
    const Series s = bell(25, 40, 3.0, 0.35);
    int32_t v0 = 0;
    CHECK(estimate_rest_offset(s.view(), v0).is_ok());
    CHECK(std::abs(v0 - static_cast<int32_t>(0.35 * kOneQ8)) <= 8);
}

TEST(Timing, MainGestureIsFoundAtTheBell) {
    const Series s = bell(25, 40, 3.0, 0.3);
    int32_t v0 = 0;
    CHECK(estimate_rest_offset(s.view(), v0).is_ok());
    Segment g;
    CHECK(find_main_gesture(s.view(), v0, g).is_ok());
    CHECK(std::abs(g.ts - 25) <= 2);
    CHECK(std::abs(g.te - 64) <= 2);
}

TEST(Timing, TwoGesturesFarApartAreTwoAndTheLargerIsMain) {
    Series s = bell(20, 30, 1.0, 0.1);
    const Series b = bell(20, 30, 4.0, 0.1);
    s.speed.insert(s.speed.end(), b.speed.begin(), b.speed.end());
    s.valid.insert(s.valid.end(), b.valid.begin(), b.valid.end());
    std::vector<Segment> found(8);
    CHECK_EQUAL(2, find_gestures(s.view(), 26, found));
    Segment main;
    CHECK(find_main_gesture(s.view(), 26, main).is_ok());
    CHECK(main.ts > 60);
}

TEST(Timing, NoGestureInRestIsNotFoundWithAMessage) {
    Series s;
    for (int i = 0; i < 50; ++i) s.add(0.2 + 0.01 * (i % 3));
    Segment g;
    const Status st = find_main_gesture(s.view(), 51, g);
    CHECK(st.code() == StatusCode::kNotFound);
    CHECK(st.message() != nullptr);
}

TEST(Timing, BadSegmentsAreRefused) {
    const Series s = bell(10, 20, 2.0, 0.1);
    std::vector<int32_t> p(100);
    CHECK(timing_curve(s.view(), 0, Segment{5, 5}, p).code() == StatusCode::kInvalidArgument);
    CHECK(timing_curve(s.view(), 0, Segment{-1, 5}, p).code() == StatusCode::kInvalidArgument);
    CHECK(timing_curve(s.view(), 0, Segment{5, 1000}, p).code() == StatusCode::kInvalidArgument);
    std::vector<int32_t> small(3);
    CHECK(timing_curve(s.view(), 0, Segment{5, 20}, small).code() == StatusCode::kCapacityExceeded);
}
