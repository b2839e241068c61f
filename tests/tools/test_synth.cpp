// The synthetic sequence generator: its truth is what the engine's accuracy tests trust, so it
// is checked against the definitions, against itself (shifts, determinism) and against the
// stated illumination and noise amounts.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <vector>

#include "support/synth.h"

#include <CppUTest/TestHarness.h>

using namespace easecam::synth;

namespace {

const Ease kAllEases[] = {Ease::kLinear,    Ease::kEaseIn,    Ease::kEaseOut,
                          Ease::kEaseInOut, Ease::kOvershoot, Ease::kTwoStage};

GestureSpec quiet_spec() {
    GestureSpec s;
    s.rest_before = 6;
    s.move_frames = 30;
    s.rest_after = 6;
    return s;
}

// For tests of the truth only: a small frame renders fast.
GestureSpec small_spec() {
    GestureSpec s = quiet_spec();
    s.width = 64;
    s.height = 48;
    s.dx = 24;
    return s;
}

// Largest |a(x+dx, y+dy) - b(x, y)| over the interior (margin px from every border).
int max_shift_difference(const Frame& a, const Frame& b, int w, int h, int dx, int dy, int margin) {
    int worst = 0;
    for (int y = margin; y < h - margin; ++y)
        for (int x = margin; x < w - margin; ++x)
            worst = std::max(worst, std::abs(int(a[std::size_t((y + dy) * w + x + dx)]) -
                                             int(b[std::size_t(y * w + x)])));
    return worst;
}

double mean(const std::vector<double>& v) {
    return std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}

double stddev(const std::vector<double>& v) {
    const double m = mean(v);
    double s = 0;
    for (double x : v) s += (x - m) * (x - m);
    return std::sqrt(s / double(v.size()));
}

}  // namespace

TEST_GROUP(SynthEase){};

TEST(SynthEase, EndpointsAndVelocityMatchPosition) {
    for (Ease e : kAllEases) {
        DOUBLES_EQUAL(0.0, ease_position(e, 0.0), 1e-15);
        DOUBLES_EQUAL(1.0, ease_position(e, 1.0), 1e-15);
        for (double s = 0.01; s < 0.995; s += 0.0137) {
            const double h = 1e-6;
            const double numeric = (ease_position(e, s + h) - ease_position(e, s - h)) / (2 * h);
            DOUBLES_EQUAL(numeric, ease_velocity(e, s), 1e-5);
        }
        CHECK(parse_ease(ease_name(e)) == e);
    }
    CHECK(!parse_ease("sideways").has_value());
}

TEST(SynthEase, ShapesAreWhatTheirNamesSay) {
    CHECK(ease_velocity(Ease::kEaseIn, 0.1) < ease_velocity(Ease::kEaseIn, 0.9));
    CHECK(ease_velocity(Ease::kEaseOut, 0.1) > ease_velocity(Ease::kEaseOut, 0.9));
    DOUBLES_EQUAL(0.0, ease_velocity(Ease::kEaseInOut, 0.0), 1e-12);
    DOUBLES_EQUAL(1.5, ease_velocity(Ease::kEaseInOut, 0.5), 1e-12);
    double peak = 0;
    for (double s = 0; s <= 1; s += 0.001) peak = std::max(peak, ease_position(Ease::kOvershoot, s));
    DOUBLES_EQUAL(1.12, peak, 1e-4);
    DOUBLES_EQUAL(0.6, ease_position(Ease::kTwoStage, 0.5), 1e-12);
}

TEST_GROUP(SynthTruth){};

TEST(SynthTruth, TimingSumsToOneAndFollowsTheEase) {
    for (Ease e : kAllEases) {
        GestureSpec spec = small_spec();
        spec.ease = e;
        const Gesture g = render_gesture(spec);
        CHECK_EQUAL(spec.rest_before, g.ts);
        CHECK_EQUAL(spec.rest_before + spec.move_frames, g.te);
        CHECK_EQUAL(spec.rest_before + spec.move_frames + spec.rest_after, int(g.frames.size()));
        CHECK_EQUAL(g.te - g.ts, int(g.timing.size()));
        CHECK_EQUAL(g.te - g.ts, int(g.timing_abs.size()));
        DOUBLES_EQUAL(1.0, std::accumulate(g.timing.begin(), g.timing.end(), 0.0), 1e-12);
        DOUBLES_EQUAL(1.0, std::accumulate(g.timing_abs.begin(), g.timing_abs.end(), 0.0), 1e-12);
        const double f = spec.move_frames;
        for (int i = 1; i <= g.te - g.ts; ++i) {
            const double expected = ease_position(e, i / f) - ease_position(e, (i - 1) / f);
            DOUBLES_EQUAL(expected, g.timing[std::size_t(i - 1)], 1e-12);
            // The positions agree with the timing: x(ts+i) - x(ts+i-1) = dx p(i).
            DOUBLES_EQUAL(spec.dx * expected,
                          g.x[std::size_t(g.ts + i)] - g.x[std::size_t(g.ts + i - 1)], 1e-9);
        }
        if (e != Ease::kOvershoot) {
            for (std::size_t i = 0; i < g.timing.size(); ++i)
                DOUBLES_EQUAL(g.timing[i], g.timing_abs[i], 1e-9);
        }
    }
    GestureSpec spec = small_spec();
    spec.ease = Ease::kOvershoot;
    const Gesture g = render_gesture(spec);
    CHECK(*std::min_element(g.timing.begin(), g.timing.end()) < 0);   // the way back
    CHECK(*std::min_element(g.timing_abs.begin(), g.timing_abs.end()) >= 0);
}

TEST(SynthTruth, SpeedIsTheDerivativeOfThePositions) {
    GestureSpec spec = small_spec();
    spec.dx = 20;
    spec.dy = -8;
    const Gesture g = render_gesture(spec);
    const double travel = std::hypot(spec.dx, spec.dy);
    for (int t = 1; t + 1 < int(g.x.size()); ++t) {
        const std::size_t i = std::size_t(t);
        const double fd = std::hypot(g.x[i + 1] - g.x[i - 1], g.y[i + 1] - g.y[i - 1]) / 2;
        const double exact = travel / spec.move_frames *
                             ease_velocity(spec.ease, double(t - g.ts) / spec.move_frames);
        DOUBLES_EQUAL(exact, g.speed[i], 1e-6);
        // Central differences of a smooth curve are off by O(1/F^2) only (not across the jump
        // in acceleration at ts and te).
        if (t != g.ts && t != g.te) DOUBLES_EQUAL(fd, g.speed[i], 0.01 * travel / spec.move_frames);
    }
    DOUBLES_EQUAL(0.0, g.speed.front(), 1e-9);
    DOUBLES_EQUAL(0.0, g.speed.back(), 1e-9);
}

TEST(SynthTruth, LinearKinkSpeedIsTheMeanOfBothSides) {
    GestureSpec spec = small_spec();
    spec.ease = Ease::kLinear;
    const Gesture g = render_gesture(spec);
    const double v = spec.dx / spec.move_frames;
    DOUBLES_EQUAL(v / 2, g.speed[std::size_t(g.ts)], 1e-6);
    DOUBLES_EQUAL(v, g.speed[std::size_t(g.ts + 1)], 1e-6);
    DOUBLES_EQUAL(v / 2, g.speed[std::size_t(g.te)], 1e-6);
}

TEST(SynthTruth, RestJitterHasTheStatedRmsAndStopsDuringTheMove) {
    GestureSpec spec = small_spec();
    spec.rest_before = 120;
    spec.rest_jitter = 0.3;
    spec.textured_background = false;
    const Gesture g = render_gesture(spec);
    // x and y deviations around their own means (the start position differs per axis).
    std::vector<double> xs(g.x.begin(), g.x.begin() + g.ts - 6), ys(g.y.begin(), g.y.begin() + g.ts - 6);
    const double rms = std::sqrt((stddev(xs) * stddev(xs) + stddev(ys) * stddev(ys)) / 2);
    DOUBLES_EQUAL(0.3, rms, 0.08);
    double rest_speed = mean(std::vector<double>(g.speed.begin(), g.speed.begin() + g.ts - 6));
    CHECK(rest_speed > 0.1 && rest_speed < 1.0);
    const Gesture still = render_gesture([&] { GestureSpec s = spec; s.rest_jitter = 0; return s; }());
    for (int t = g.ts; t <= g.te; ++t) {
        DOUBLES_EQUAL(still.x[std::size_t(t)], g.x[std::size_t(t)], 1e-12);
        DOUBLES_EQUAL(still.y[std::size_t(t)], g.y[std::size_t(t)], 1e-12);
    }
}

TEST_GROUP(SynthRender){};

TEST(SynthRender, TranslationByWholePixelsIsAShift) {
    struct Case { double u, v; int step, dx, dy; };
    for (const Case c : {Case{1, 0, 1, 1, 0}, Case{0, -2, 1, 0, -2}, Case{0.5, -0.5, 2, 1, -1},
                         Case{0.25, 0.75, 4, 1, 3}}) {
        TranslationSpec spec;
        spec.u = c.u;
        spec.v = c.v;
        const auto frames = render_translation(spec);
        CHECK_EQUAL(spec.frames, int(frames.size()));
        for (int t = 0; t + c.step < spec.frames; ++t) {
            // Frame t+step shows the texture moved by (dx, dy): its pixel (x+dx, y+dy) is
            // frame t's pixel (x, y).
            CHECK(max_shift_difference(frames[std::size_t(t + c.step)], frames[std::size_t(t)],
                                       spec.width, spec.height, c.dx, c.dy, 4) <= 1);
        }
        // ...and it is not trivially constant.
        CHECK(max_shift_difference(frames[1], frames[0], spec.width, spec.height, 0, 0, 4) > 5);
    }
}

TEST(SynthRender, BackgroundIsBandLimitedWithModerateContrast) {
    TranslationSpec spec;
    spec.frames = 1;
    const Frame f = render_translation(spec)[0];
    std::vector<double> v(f.begin(), f.end());
    DOUBLES_EQUAL(100.0, mean(v), 6.0);
    CHECK(stddev(v) > 12 && stddev(v) < 30);
    // Band limit: neighbours differ far less than the overall spread.
    std::vector<double> grad;
    for (std::size_t i = 0; i + 1 < f.size(); ++i) grad.push_back(double(f[i + 1]) - f[i]);
    CHECK(stddev(grad) < 0.6 * stddev(v));
}

TEST(SynthRender, HandShiftedByOnePixelIsTheShiftedImage) {
    GestureSpec a = quiet_spec();
    a.textured_background = false;
    a.start_x = 50;
    a.start_y = 70;
    GestureSpec b = a;
    b.start_x = 51;
    b.start_y = 69;
    const Gesture ga = render_gesture(a), gb = render_gesture(b);
    for (std::size_t t = 0; t < ga.frames.size(); t += 7)
        CHECK(max_shift_difference(gb.frames[t], ga.frames[t], a.width, a.height, 1, -1, 2) <= 1);
}

TEST(SynthRender, HandLooksLikeAHandAndMovesBySubPixelAmounts) {
    GestureSpec spec = quiet_spec();
    spec.textured_background = false;
    spec.forearm = false;
    spec.dx = 47.3;
    const Gesture g = render_gesture(spec);
    const int w = g.width;
    // Skin is brighter than the background; the fingertips are ~30 px above the palm centre.
    const Frame& f0 = g.frames[0];
    const int cx = int(std::lround(g.x[0])), cy = int(std::lround(g.y[0]));
    CHECK(f0[std::size_t(cy * w + cx)] > 140);
    int top = g.height;
    for (int y = 0; y < g.height && top == g.height; ++y)
        for (int x = 0; x < w; ++x)
            if (std::abs(int(f0[std::size_t(y * w + x)]) - 100) > 10) { top = y; break; }
    CHECK(g.y[0] - top > 26 && g.y[0] - top < 33);
    // The centroid of the hand's contrast follows x(t) to a few hundredths of a pixel.
    auto centroid_x = [&](const Frame& f) {
        double s = 0, sx = 0;
        for (int y = 0; y < g.height; ++y)
            for (int x = 0; x < w; ++x) {
                const double c = double(f[std::size_t(y * w + x)]) - 100;
                s += c;
                sx += c * x;
            }
        return sx / s;
    };
    const double c0 = centroid_x(g.frames[0]);
    for (std::size_t t = 0; t < g.frames.size(); ++t)
        DOUBLES_EQUAL(g.x[t] - g.x[0], centroid_x(g.frames[t]) - c0, 0.03);
}

TEST(SynthRender, DeterministicPerSeed) {
    GestureSpec spec = quiet_spec();
    spec.noise_sigma = 2;
    spec.rest_jitter = 0.3;
    spec.light.flicker = 0.05;
    const Gesture a = render_gesture(spec), b = render_gesture(spec);
    CHECK(a.frames == b.frames);
    CHECK(a.x == b.x);
    spec.seed = 2;
    const Gesture c = render_gesture(spec);
    CHECK(a.frames[0] != c.frames[0]);
}

TEST(SynthRender, MotionBlurSmearsOnlyWhatMoves) {
    GestureSpec sharp = quiet_spec();
    sharp.ease = Ease::kLinear;
    sharp.dx = 90;  // 3 px/frame
    GestureSpec blurred = sharp;
    blurred.exposure = 1.0;
    const Gesture a = render_gesture(sharp), b = render_gesture(blurred);
    CHECK(a.frames[0] == b.frames[0]);                // at rest: identical
    CHECK(a.frames.back() == b.frames.back());
    auto edge_energy = [&](const Frame& f) {
        double e = 0;
        for (std::size_t i = 0; i + 1 < f.size(); ++i) e += std::abs(int(f[i + 1]) - int(f[i]));
        return e;
    };
    auto diff_energy = [&](const Frame& f, const Frame& bg) {
        double e = 0;
        for (std::size_t i = 0; i < f.size(); ++i) e += std::abs(int(f[i]) - int(bg[i]));
        return e;
    };
    const std::size_t mid = std::size_t(a.ts + 15);
    CHECK(a.frames[mid] != b.frames[mid]);
    // Blur lowers the horizontal gradient energy, and keeps the blurred hand where it was.
    CHECK(edge_energy(b.frames[mid]) < edge_energy(a.frames[mid]));
    CHECK(diff_energy(b.frames[mid], a.frames[mid]) < 0.3 * diff_energy(a.frames[mid], a.frames[0]));
}

TEST_GROUP(SynthLight){};

TEST(SynthLight, GainChangePerFrameReachesButDoesNotExceedTheStatedAmount) {
    Illumination light;
    light.gain_change_per_frame = 0.10;
    const int w = 160, h = 120, n = 20;
    std::vector<double> prev = illumination_gain(light, w, h, n, 0, 7);
    for (int t = 1; t < n; ++t) {
        const std::vector<double> cur = illumination_gain(light, w, h, n, t, 7);
        double hi = 0, lo = 10;
        std::vector<double> ratio;
        for (std::size_t p = 0; p < cur.size(); ++p) {
            ratio.push_back(cur[p] / prev[p]);
            hi = std::max(hi, ratio.back());
            lo = std::min(lo, ratio.back());
        }
        CHECK(hi <= 1.10 + 1e-9);
        CHECK(lo >= 1 / 1.10 - 1e-9);
        CHECK(hi > 1.09 || lo < 1 / 1.09);  // the bound is reached somewhere
        CHECK(stddev(ratio) > 0.02);         // and the change is not uniform
        prev = cur;
    }
}

TEST(SynthLight, FramesChangeByTheStatedAmounts) {
    TranslationSpec base;
    base.u = 0;
    base.frames = 12;
    const auto clean = render_translation(base);
    auto ratios = [&](const Frame& f, const Frame& ref) {
        std::vector<double> r;
        for (std::size_t p = 0; p < f.size(); ++p)
            if (ref[p] > 60 && f[p] < 250) r.push_back(double(f[p]) / ref[p]);
        return r;
    };

    TranslationSpec changing = base;
    changing.light.gain_change_per_frame = 0.10;
    const auto lit = render_translation(changing);
    double worst = 0;
    for (std::size_t t = 1; t < lit.size(); ++t) {
        for (double r : ratios(lit[t], lit[t - 1])) worst = std::max(worst, std::abs(std::log(r)));
    }
    CHECK(worst > std::log(1.08) && worst < std::log(1.125));  // 10 % +- rounding

    TranslationSpec flickering = base;
    flickering.light.flicker = 0.2;
    const auto fl = render_translation(flickering);
    double spread = 0;
    for (std::size_t t = 0; t < fl.size(); ++t) {
        const auto r = ratios(fl[t], clean[t]);
        CHECK(stddev(r) < 0.01);                  // global
        CHECK(std::abs(mean(r) - 1) < 0.2 + 0.01);
        spread = std::max(spread, std::abs(mean(r) - 1));
    }
    CHECK(spread > 0.08);

    TranslationSpec shadowed = base;
    shadowed.light.moving_shadow = true;
    const auto sh = render_translation(shadowed);
    double darkest = 1;
    int darkest_frame_count = 0;
    for (std::size_t t = 0; t < sh.size(); ++t) {
        const auto r = ratios(sh[t], clean[t]);
        if (r.empty()) continue;
        const double m = *std::min_element(r.begin(), r.end());
        darkest = std::min(darkest, m);
        if (m < 0.6) ++darkest_frame_count;
    }
    DOUBLES_EQUAL(0.55, darkest, 0.03);
    CHECK(darkest_frame_count > 3);

    TranslationSpec spot = base;
    spot.light.moving_spotlight = true;
    const auto sp = render_translation(spot);
    double brightest = 0;
    for (std::size_t t = 0; t < sp.size(); ++t)
        for (std::size_t p = 0; p < sp[t].size(); ++p)
            if (clean[t][p] > 60 && clean[t][p] < 140)
                brightest = std::max(brightest, double(sp[t][p]) / clean[t][p]);
    DOUBLES_EQUAL(1.6, brightest, 0.05);
    // It moves: the brightest spot of the gain field is elsewhere half a take later.
    Illumination only_spot;
    only_spot.moving_spotlight = true;
    const auto g0 = illumination_gain(only_spot, 160, 120, 12, 0, 1);
    const auto g6 = illumination_gain(only_spot, 160, 120, 12, 6, 1);
    const auto i0 = std::max_element(g0.begin(), g0.end()) - g0.begin();
    const auto i6 = std::max_element(g6.begin(), g6.end()) - g6.begin();
    CHECK(std::abs(i0 % 160 - i6 % 160) + std::abs(i0 / 160 - i6 / 160) > 40);
}

TEST(SynthLight, SensorNoiseHasTheStatedSigma) {
    TranslationSpec base;
    base.frames = 3;
    TranslationSpec noisy = base;
    noisy.noise_sigma = 3.0;
    const auto a = render_translation(base), b = render_translation(noisy);
    for (std::size_t t = 0; t < a.size(); ++t) {
        std::vector<double> d;
        for (std::size_t p = 0; p < a[t].size(); ++p) d.push_back(double(b[t][p]) - a[t][p]);
        DOUBLES_EQUAL(0.0, mean(d), 0.1);
        // Rounding both adds 1/12 of variance on each side; sqrt(9 + 1/12) ~ 3.01.
        DOUBLES_EQUAL(3.0, stddev(d), 0.12);
    }
}

TEST_GROUP(SynthStats){};

TEST(SynthStats, PearsonOnKnownVectors) {
    DOUBLES_EQUAL(1.0, pearson_r({1, 2, 3}, {2, 4, 6}), 1e-12);
    DOUBLES_EQUAL(-1.0, pearson_r({1, 2, 3}, {3, 2, 1}), 1e-12);
    DOUBLES_EQUAL(0.8, pearson_r({1, 2, 3, 4, 5}, {2, 1, 4, 3, 5}), 1e-12);
    CHECK(std::isnan(pearson_r({1, 2, 3}, {1, 2})));
    CHECK(std::isnan(pearson_r({1, 1, 1}, {1, 2, 3})));
    CHECK(std::isnan(pearson_r({1}, {1})));
}

TEST(SynthStats, TimingRPadsTheShorterCurveAtTheStatedEnd) {
    // Ease-out: aligned at the first frame; the measured curve ran one frame short.
    const std::vector<double> out_truth{0.4, 0.3, 0.2, 0.1};
    DOUBLES_EQUAL(1.0, timing_r({0.4, 0.3, 0.2}, {0.4, 0.3, 0.2, 0.0}, Align::kStart), 1e-12);
    CHECK(timing_r({0.4, 0.3, 0.2}, {0.4, 0.3, 0.2, 0.0}, Align::kEnd) < 0.5);
    // Ease-in: aligned at the last frame.
    DOUBLES_EQUAL(1.0, timing_r({0.2, 0.3, 0.5}, {0.0, 0.2, 0.3, 0.5}, Align::kEnd), 1e-12);
    CHECK(timing_r({0.2, 0.3, 0.5}, {0.0, 0.2, 0.3, 0.5}, Align::kStart) < 0.5);
    // Either input may be the shorter one; equal lengths need no padding.
    DOUBLES_EQUAL(1.0, timing_r({0.0, 0.2, 0.3, 0.5}, {0.2, 0.3, 0.5}, Align::kEnd), 1e-12);
    DOUBLES_EQUAL(pearson_r(out_truth, {0.1, 0.2, 0.3, 0.4}),
                  timing_r(out_truth, {0.1, 0.2, 0.3, 0.4}, Align::kStart), 1e-12);
    // Explicit padded value: {0.5, 0.5} against {0.2, 0.3, 0.5} aligned at the start is
    // pearson({0.5, 0.5, 0}, {0.2, 0.3, 0.5}).
    DOUBLES_EQUAL(pearson_r({0.5, 0.5, 0.0}, {0.2, 0.3, 0.5}),
                  timing_r({0.5, 0.5}, {0.2, 0.3, 0.5}, Align::kStart), 1e-12);
    CHECK(paper_alignment(Ease::kEaseIn) == Align::kEnd);
    CHECK(paper_alignment(Ease::kEaseOut) == Align::kStart);
}

TEST(SynthStats, TruthAgainstItselfAndAgainstAnotherEase) {
    GestureSpec spec = small_spec();
    spec.ease = Ease::kEaseOut;
    const Gesture out = render_gesture(spec);
    spec.ease = Ease::kEaseIn;
    const Gesture in = render_gesture(spec);
    DOUBLES_EQUAL(1.0, timing_r(out.timing, out.timing, Align::kStart), 1e-12);
    CHECK(timing_r(out.timing, in.timing, Align::kStart) < -0.9);
}

TEST_GROUP(SynthSpeed){};

TEST(SynthSpeed, HundredFrameGestureRendersQuickly) {
    GestureSpec spec;
    spec.rest_before = 30;
    spec.move_frames = 40;
    spec.rest_after = 30;
    spec.noise_sigma = 2;
    spec.light.gain_change_per_frame = 0.05;
    const auto t0 = std::chrono::steady_clock::now();
    const Gesture g = render_gesture(spec);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    CHECK_EQUAL(100, int(g.frames.size()));
    UT_PRINT(("render_gesture 160x120 x 100 frames: " + std::to_string(int(ms)) + " ms").c_str());
    // Generous: the machine is shared and sanitizer builds are slow (qemu-user: scaled).
    CHECK(ms < 10000.0 * EASECAM_TEST_TIME_SCALE);
}

// Towards the camera: the hand grows about the palm centre by hand_scale_end / hand_scale with
// the move's ease, and the timing truth is the ease's (unsigned) progress.
TEST(SynthRender, HandScaleEndGrowsTheHandWithTheEase) {
    GestureSpec spec = quiet_spec();
    spec.textured_background = false;
    spec.forearm = false;
    spec.dx = 0;
    spec.hand_scale_end = 1.5;
    const Gesture g = render_gesture(spec);
    auto hand_area = [&](const Frame& f) {
        long n = 0;
        for (uint8_t p : f) n += std::abs(int(p) - 100) > 10;
        return double(n);
    };
    const double first = hand_area(g.frames.front()), last = hand_area(g.frames.back());
    const double mid = hand_area(g.frames[std::size_t(g.ts + spec.move_frames / 2)]);
    CHECK(last / first > 1.5 * 1.5 * 0.9 && last / first < 1.5 * 1.5 * 1.1);
    // Ease-in-out: half the scale change at the half-way frame.
    const double half = 1 + 0.5 * 0.5;
    CHECK(mid / first > half * half * 0.9 && mid / first < half * half * 1.1);
    // The palm does not travel; the curve is the ease's progress per interval.
    DOUBLES_EQUAL(g.x.front(), g.x.back(), 1e-9);
    double sum = 0;
    for (std::size_t i = 0; i < g.timing_abs.size(); ++i) {
        sum += g.timing_abs[i];
        DOUBLES_EQUAL(std::fabs(g.timing[i]), g.timing_abs[i], 1e-9);
    }
    DOUBLES_EQUAL(1.0, sum, 1e-9);
}
