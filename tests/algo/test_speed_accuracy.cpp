// Speed and timing accuracy of the whole pipeline on sequences with exactly known motion
// (docs/algorithm.md states the method; these tests hold it to its figures).
#include <algorithm>
#include <cstdarg>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "easecam/algo/analysis.h"
#include "easecam/algo/engine.h"
#include "easecam/algo/fixed_point.h"
#include "easecam/common/y4m.h"
#include "support/synth.h"
#include "support/engine_with_dense.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::algo;

namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? NAN : v[v.size() / 2];
}

// Median relative speed error of a rigid translation at `speed` px/frame (30 degrees off the x
// axis), measured in the window at the image centre.
double translation_error(double speed, const synth::Illumination& light, Illumination model) {
    test::EngineWithDense engine;
    std::vector<double> errors;
    for (uint32_t seed = 1; seed <= 3; ++seed) {
        synth::TranslationSpec spec;
        spec.u = speed * std::cos(0.5236);
        spec.v = speed * std::sin(0.5236);
        spec.light = light;
        spec.seed = seed;
        spec.frames = 9;
        const auto frames = synth::render_translation(spec);
        EngineConfig c;
        c.width = spec.width;
        c.height = spec.height;
        c.flow.illumination = model;
        c.tracker.marker_given = true;
        c.tracker.window_fixed = true;
        c.tracker.marker = {(spec.width / 2) << kQ8, (spec.height / 2) << kQ8};
        CHECK(engine->configure(c).is_ok());
        for (const auto& f : frames) {
            FrameOutput o;
            CHECK(engine->push(GrayFrame{f.data(), spec.width, spec.height, spec.width}, o).is_ok());
            if (o.has_speed) errors.push_back(std::fabs(o.speed_q8 / 256.0 - speed) / speed);
        }
    }
    return median(errors);
}

struct GestureResult {
    double r_given = NAN;
    double r_auto = NAN;
    double speed_error = NAN;
};

// The automatic configuration for a rendered take's size.
AnalysisConfig automatic_config(const synth::Gesture& g) {
    AnalysisConfig config;
    config.engine.width = g.width;
    config.engine.height = g.height;
    return config;
}

// The whole take analysis of a rendered take with `config`, as the appliance runs it.
std::unique_ptr<TakeAnalysis> analyse_rendered(const synth::Gesture& g, const AnalysisConfig& config) {
    test::EngineWithDense engine;
    auto analysis = std::make_unique<TakeAnalysis>();
    media::MemoryFrameSource source(g.width, g.height);
    for (const auto& f : g.frames) source.add(f);
    CHECK(analyse_take(*engine, source, config, *analysis).is_ok());
    return analysis;
}

// The whole take analysis on a rendered take, scored with the paper's alignment `align`.
GestureResult run_rendered(const synth::Gesture& g, synth::Align align) {
    AnalysisConfig config = automatic_config(g);
    auto analysis = analyse_rendered(g, config);
    GestureResult r;
    auto timing = [&](const TakeAnalysis& a) {
        std::vector<double> p;
        for (int i = 0; i < a.timing_count; ++i) p.push_back(a.timing_q30[static_cast<std::size_t>(i)] / double(kOneQ30));
        return p;
    };
    if (analysis->segment_found) r.r_auto = synth::timing_r(timing(*analysis), g.timing_abs, align);
    std::vector<double> errors;
    for (int t = 0; t < analysis->frames; ++t)
        if (analysis->speed_valid[static_cast<std::size_t>(t)] && g.speed[static_cast<std::size_t>(t)] >= 0.5)
            errors.push_back(std::fabs(analysis->speed_q8[static_cast<std::size_t>(t)] / 256.0 - g.speed[static_cast<std::size_t>(t)]) /
                             g.speed[static_cast<std::size_t>(t)]);
    r.speed_error = median(errors);
    config.segment_given = true;
    config.segment = {g.ts, g.te};
    CHECK(analyse_timing(config, *analysis).is_ok());
    r.r_given = synth::timing_r(timing(*analysis), g.timing_abs, align);
    return r;
}

GestureResult run_gesture(const synth::GestureSpec& spec) {
    return run_rendered(synth::render_gesture(spec), synth::paper_alignment(spec.ease));
}

// The take played backwards: the hand makes the reverse move (a two-stage move whose first
// stage is the shorter one, an ease-in for an ease-out); the truth is reversed with it.
synth::Gesture reversed(synth::Gesture g) {
    const int n = static_cast<int>(g.frames.size());
    std::reverse(g.frames.begin(), g.frames.end());
    std::reverse(g.x.begin(), g.x.end());
    std::reverse(g.y.begin(), g.y.end());
    std::reverse(g.speed.begin(), g.speed.end());
    std::reverse(g.timing.begin(), g.timing.end());
    std::reverse(g.timing_abs.begin(), g.timing_abs.end());
    const int ts = n - 1 - g.te, te = n - 1 - g.ts;
    g.ts = ts;
    g.te = te;
    return g;
}

// A short take: 10 frames of rest around the move, sensor noise 1 grey level.
synth::GestureSpec short_take(synth::Ease ease, double dx, double dy, int move_frames) {
    synth::GestureSpec spec;
    spec.ease = ease;
    spec.dx = dx;
    spec.dy = dy;
    spec.move_frames = move_frames;
    spec.rest_before = spec.rest_after = 10;
    spec.noise_sigma = 1;
    return spec;
}

// One line per gesture: "  <label>: r (given segment) ..., r (auto segment) ..., speed error ...".
__attribute__((format(printf, 2, 3))) void print_result(const GestureResult& r, const char* label_format, ...) {
    char label[160];
    va_list args;
    va_start(args, label_format);
    std::vsnprintf(label, sizeof label, label_format, args);
    va_end(args);
    std::printf("  %s: r (given segment) %.4f, r (auto segment) %.4f, speed error %.2f %%\n", label, r.r_given,
                r.r_auto, 100 * r.speed_error);
}

// The targets for one gesture: r >= 0.98 with the true and with the automatic segment, and
// speed error <= 5 %. (A failure names this line; the gesture is the one printed just above.)
void check_targets(const GestureResult& r) {
    CHECK(r.r_given >= 0.98);
    CHECK(r.r_auto >= 0.98);
    CHECK(r.speed_error <= 0.05);
}

}  // namespace

TEST_GROUP(SpeedAccuracy){};

TEST(SpeedAccuracy, TranslationsFromQuarterPixelToTwelve) {
    std::printf("\n");
    for (double s : {0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 12.0}) {
        // From a cold start: the whole image moves at s from the first frame (the coarsest
        // level's block-search start is what reaches 12 px/frame).
        const double e = translation_error(s, {}, Illumination::kAffine);
        std::printf("  translation %5.2f px/frame: median speed error %.2f %%\n", s, 100 * e);
        if (s >= 0.5) CHECK(e <= 0.03);
        else CHECK(e <= 0.10);
    }
}

TEST(SpeedAccuracy, NonUniformIlluminationChangeAndTheTermThatHandlesIt) {
    synth::Illumination light;
    light.gain_change_per_frame = 0.10;
    std::printf("\n");
    for (double s : {0.5, 2.0, 6.0}) {
        const double with_w = translation_error(s, light, Illumination::kAffine);
        const double uniform_w = translation_error(s, light, Illumination::kUniform);
        const double without = translation_error(s, light, Illumination::kNone);
        std::printf("  +-10 %%/frame light, %.1f px/frame: error %.2f %% (affine w), %.2f %% (uniform w), %.2f %% (no w)\n",
                    s, 100 * with_w, 100 * uniform_w, 100 * without);
        CHECK(with_w <= 0.05);
        CHECK(uniform_w < without);   // the paper's w helps ...
        CHECK(without > 2 * with_w);  // ... and the term (as easecam models it) earns its place
    }
}

TEST(SpeedAccuracy, GesturesTimingCorrelationAtLeast098) {
    std::printf("\n");
    for (synth::Ease ease : {synth::Ease::kEaseInOut, synth::Ease::kEaseIn, synth::Ease::kEaseOut}) {
        synth::GestureSpec spec;
        spec.ease = ease;
        spec.dx = 70;
        spec.dy = ease == synth::Ease::kEaseIn ? 20 : 0;
        const GestureResult r = run_gesture(spec);
        print_result(r, "gesture %s", synth::ease_name(ease));
        CHECK(r.r_given >= 0.98);
        CHECK(r.speed_error <= 0.05);
    }
    synth::GestureSpec spec;
    const GestureResult r = run_gesture(spec);
    CHECK(r.r_auto >= 0.98);  // ease-in-out: both ends at rest, the segment is found exactly enough
}

// A shadow band and a spotlight sweep across while the hand eases out. Their edges make cells
// whose apparent motion is faster than the hand's and crosses it: without the gate on the
// hand's last flow they won v(t) for frames at a time and dragged the marker off the hand (r with
// the true segment was 0.966 and 0.83 on these seeds, 0.01 on seed 54).
TEST(SpeedAccuracy, ShadowAndSpotlightDoNotWinTheSpeedOrTheMarker) {
    std::printf("\n");
    for (uint32_t seed : {8u, 56u}) {
        synth::GestureSpec spec;
        spec.ease = synth::Ease::kEaseOut;
        spec.dx = 70;
        spec.dy = 10;
        spec.move_frames = 40;
        spec.rest_before = spec.rest_after = 10;
        spec.noise_sigma = 2;
        spec.light.moving_shadow = true;
        spec.light.moving_spotlight = true;
        spec.seed = seed;
        const GestureResult r = run_gesture(spec);
        print_result(r, "shadow + spotlight, seed %u", seed);
        check_targets(r);
    }
}

// Moving along the forearm (down the image) leaves the palm's faint texture and the forearm's
// edges nothing to measure; only the fingertips' and knuckles' edges carry the speed. With
// cells of a quarter of the window (24 px at 320x240) the background they mix in made v(t)
// read 14-15 % low here; the automatic cell is capped at kMaxAutoSpeedCell for this.
TEST(SpeedAccuracy, MovesAlongTheForearmAt320x240KeepTheirSpeed) {
    std::printf("\n");
    struct Case {
        synth::Ease ease;
        double dx, dy;
    };
    for (const Case& c : {Case{synth::Ease::kEaseIn, 0, 60}, Case{synth::Ease::kEaseInOut, 0, -80}}) {
        synth::GestureSpec spec = short_take(c.ease, c.dx, c.dy, 40);
        spec.width = 320;
        spec.height = 240;
        const GestureResult r = run_gesture(spec);
        print_result(r, "320x240 %s (%.0f, %.0f) px", synth::ease_name(c.ease), c.dx, c.dy);
        check_targets(r);
    }
}

// Short fast eases leave or reach rest at full speed (9.5 and 10 px/frame here). Their largest
// interval is the one at the jump, where the 5-frame stencil reads about half the speed (r was
// 0.981 and 0.956 before the end intervals were extrapolated from inside the segment).
TEST(SpeedAccuracy, FastEasesThatStartOrStopAtSpeed) {
    std::printf("\n");
    struct Case {
        synth::Ease ease;
        double dx;
        int frames;
    };
    for (const Case& c : {Case{synth::Ease::kEaseOut, 100, 20}, Case{synth::Ease::kEaseIn, 80, 15}}) {
        const GestureResult r = run_gesture(short_take(c.ease, c.dx, 0, c.frames));
        print_result(r, "fast %s %.0f px in %d frames", synth::ease_name(c.ease), c.dx, c.frames);
        CHECK(r.r_given >= 0.99);
        CHECK(r.r_auto >= 0.98);
    }
}

// A soft shadow band sweeping across the frame while the hand rests and moves: the automatic
// marker must land on the moving hand, not on the shadow (searched at pyramid level 2, the
// shadow won in seeds 3, 4 and 5 and the speed error was ~97 %). In seed 20 the locator's box
// flickers to the forearm for two frames mid-move: a walk back that stopped there placed the
// marker late, ahead of the hand (r 0.968).
TEST(SpeedAccuracy, MovingShadowDoesNotCaptureTheAutomaticMarker) {
    std::printf("\n");
    for (uint32_t seed : {3u, 4u, 5u, 20u}) {
        synth::GestureSpec spec;
        spec.light.moving_shadow = true;
        spec.seed = seed;
        const GestureResult r = run_gesture(spec);
        std::printf("  moving shadow, seed %u: r (given segment) %.4f, speed error %.2f %%\n", seed, r.r_given,
                    100 * r.speed_error);
        CHECK(r.speed_error <= 0.05);
        CHECK(r.r_given >= 0.98);
    }
}

// A slow upward ease-in under a sweeping shadow: while the hand still creeps (0.3 px/frame),
// the shadow's edge makes the strongest coherent motion for a frame, and walking back from the
// peak to a quarter of it placed the marker there, 44 px off the hand (speed error 98 %, r
// -0.81). The walk back now follows the best box and ends where it leaves for three frames
// (r 0.95); the finer levels' start from the frame before keeps the hand's motion while the
// shadow crosses it (r 0.980).
TEST(SpeedAccuracy, SlowStartUnderAShadowPlacesTheMarkerOnTheHand) {
    std::printf("\n");
    synth::GestureSpec spec;
    spec.ease = synth::Ease::kEaseIn;
    spec.dx = 0;
    spec.dy = -40;
    spec.noise_sigma = 2;
    spec.light.moving_shadow = true;
    spec.seed = 4;
    const GestureResult r = run_gesture(spec);
    print_result(r, "slow upward ease-in, moving shadow");
    CHECK(r.speed_error <= 0.05);
    CHECK(r.r_given >= 0.975);
    CHECK(r.r_auto >= 0.975);
}

// A shadow's edge crossing the hand while it moves. At the coarse levels the soft edge is as
// sharp as the hand's, and the field that came down from them followed the shadow: the hand's
// speed read a fifth for a frame or two, the window slid off the hand, and the curve broke
// (r 0.917, -0.02 and 0.960 on these three takes with the true segment). Each level above 0
// now also starts from its own flow of the frame before (flow.cpp, estimate_flow).
TEST(SpeedAccuracy, ShadowCrossingTheMovingHandKeepsTheHandsSpeed) {
    std::printf("\n");
    struct Case {
        const char* label;
        synth::GestureSpec spec;
    };
    std::vector<Case> cases;
    {
        synth::GestureSpec s;  // two-stage move of 100 px across a 160x120 frame
        s.ease = synth::Ease::kTwoStage;
        s.move_frames = 35;
        s.dx = 100;
        s.noise_sigma = 1;
        s.seed = 1003;
        cases.push_back({"160x120 two-stage 100 px", s});
    }
    {
        synth::GestureSpec s;  // a small quick overshoot at 320x240, spotlight as well
        s.width = 320;
        s.height = 240;
        s.ease = synth::Ease::kOvershoot;
        s.move_frames = 15;
        s.dx = 17;
        s.light.moving_spotlight = true;
        s.seed = 1000;
        cases.push_back({"320x240 overshoot 17 px, spotlight", s});
    }
    {
        synth::GestureSpec s;  // 60 fps ease-out with motion blur and an uneven light change
        s.fps = 60;
        s.rest_before = s.rest_after = 40;
        s.move_frames = 30;
        s.ease = synth::Ease::kEaseOut;
        s.dx = 100;
        s.noise_sigma = 1;
        s.exposure = 0.5;
        s.light.gain_change_per_frame = 0.05;
        s.seed = 1043;
        cases.push_back({"160x120 60 fps ease-out 100 px, blur, light change", s});
    }
    for (Case& c : cases) {
        c.spec.light.moving_shadow = true;
        const GestureResult r = run_gesture(c.spec);
        print_result(r, "moving shadow, %s", c.label);
        check_targets(r);
    }
}

// A hand that trembles at rest (0.3 px rms per axis; the tremor fades out before the move and in
// after it). At rest the window's speed rises and falls in bursts of up to a quarter of the
// move's peak. The automatic segment is the move, not the move with the tremor around it: the
// rest estimate taken from the slowest fifth of the take held only the tremor's stillest
// moments, and both segments swallowed the rest (they started 18 and 26 frames early; r with
// the automatic segment 0.02 and -0.12).
TEST(SpeedAccuracy, TremorAtRestIsNotPartOfTheAutomaticSegment) {
    std::printf("\n");
    synth::GestureSpec diagonal;  // 30 fps, diagonal ease-in-out, sensor noise, uneven light change
    diagonal.dx = -43;
    diagonal.dy = -43;
    diagonal.noise_sigma = 2;
    diagonal.light.gain_change_per_frame = 0.05;
    diagonal.seed = 1033;
    synth::GestureSpec slow = diagonal;  // 60 fps, the other diagonal, flicker
    slow.fps = 60;
    slow.rest_before = slow.rest_after = 40;
    slow.move_frames = 50;
    slow.dx = 43;
    slow.noise_sigma = 0;
    slow.light.gain_change_per_frame = 0;
    slow.light.flicker = 0.05;
    slow.seed = 1007;
    for (synth::GestureSpec* spec : {&diagonal, &slow}) {
        spec->rest_jitter = 0.3;
        const GestureResult r = run_gesture(*spec);
        print_result(r, "tremor at rest, %.0f fps ease-in-out (%+.0f, %+.0f) px", spec->fps, spec->dx, spec->dy);
        check_targets(r);
    }
}

// A two-stage move whose second stage is the longer and faster one (the renderer's two-stage
// move played backwards: 40 % of the travel, a pause, 60 %). The locator's best box is in the
// second stage; the marker, placed from frame 0 on, must be where the first stage starts, so
// the walk back from the best box crosses the pause. Placed where the second stage starts, it
// missed the first (r with the true segment 0.952 and 0.900, with the automatic one 0.31 and
// 0.61). The automatic segment starts a frame early here (the forward take's end is a frame
// late), which costs r about 0.06 under the paper's alignment at the start.
TEST(SpeedAccuracy, TwoStageMoveWithTheLongerSecondStageIsFollowedFromItsStart) {
    std::printf("\n");
    synth::GestureSpec large;  // 320x240, 160 px
    large.width = 320;
    large.height = 240;
    large.ease = synth::Ease::kTwoStage;
    large.move_frames = 35;
    large.dx = 160;
    large.noise_sigma = 1;
    large.seed = 5;
    synth::GestureSpec small = large;  // 160x120, 80 px
    small.width = 160;
    small.height = 120;
    small.dx = 80;
    small.seed = 6;
    for (const synth::GestureSpec* spec : {&large, &small}) {
        const GestureResult r = run_rendered(reversed(synth::render_gesture(*spec)), synth::Align::kStart);
        print_result(r, "%dx%d two-stage %.0f px, second stage longer", spec->width, spec->height, spec->dx);
        CHECK(r.r_given >= 0.98);
        CHECK(r.r_auto >= 0.90);
        CHECK(r.speed_error <= 0.05);
    }
}

// A designer tries the move twice: the hand moves, rests 0.4 s or 1.5 s, and moves back. Both
// tries are gestures of their own, each with its own timing curve (what analysis.json's
// `gestures` carry), and each is as good as a single move's: r >= 0.98 against its own truth.
TEST(SpeedAccuracy, ASecondTryIsASecondGestureWithItsOwnTiming) {
    std::printf("\n");
    for (const double rest_s : {0.4, 1.5}) {
        for (const synth::Ease ease : {synth::Ease::kEaseInOut, synth::Ease::kEaseOut}) {
            synth::GestureSpec spec;
            spec.ease = ease;
            spec.dx = 60;
            spec.move_frames = 25;
            spec.noise_sigma = 1;
            spec.retry_after = static_cast<int>(rest_s * spec.fps);
            spec.seed = 77;
            const synth::Gesture g = synth::render_gesture(spec);
            CHECK_EQUAL(2, static_cast<int>(g.gestures.size()));
            const auto a = analyse_rendered(g, automatic_config(g));
            CHECK_EQUAL(2, a->gesture_count);
            for (int k = 0; k < a->gesture_count && k < 2; ++k) {
                const Segment seg = a->gestures[static_cast<std::size_t>(k)];
                std::vector<int32_t> p_q30(static_cast<std::size_t>(seg.frames()));
                CHECK(timing_curve(a->series(), a->offset_q8, seg, p_q30).is_ok());
                std::vector<double> p;
                for (const int32_t v : p_q30) p.push_back(v / double(kOneQ30));
                const synth::GestureTruth& truth = g.gestures[static_cast<std::size_t>(k)];
                const double r = synth::timing_r(p, truth.timing_abs, synth::paper_alignment(ease));
                std::printf("  try %d of a take with %.1f s between tries, ease %d: frames %d..%d (true %d..%d), r %.4f\n",
                            k + 1, rest_s, static_cast<int>(ease), seg.ts, seg.te, truth.ts, truth.te, r);
                CHECK(r >= 0.98);
            }
        }
    }
}
