// Curve library of the host tool: timing-curve operations, fit, named eases, correlation, and
// the TAKE loader.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#include "curve_compare.h"
#include "curve_ease.h"
#include "curve_fit.h"
#include "curve_timing.h"
#include "curve_options.h"
#include "take_input.h"

#include <CppUTest/TestHarness.h>

using namespace easecam::host;

namespace {

double sum(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

// A bell (ease-in-out) timing curve of n frames, from sin^2.
TimingCurve bell(int n) {
    TimingCurve p;
    for (int i = 1; i <= n; ++i) p.push_back(std::pow(std::sin(M_PI * (i - 0.5) / n), 2));
    return normalised(p);
}

// p of an ease function sampled on n frames: p(i) = E(i/n) - E((i-1)/n).
TimingCurve from_ease(int n, double (*e)(double)) {
    TimingCurve p;
    for (int i = 1; i <= n; ++i) p.push_back(e(static_cast<double>(i) / n) - e(static_cast<double>(i - 1) / n));
    return p;
}
double quad_in(double u) { return u * u; }
double smoothstep(double u) { return u * u * (3 - 2 * u); }

// The ease catalogue is built once on first use; build it before CppUTest's leak checks start.
const bool kCatalogueBuilt = !named_eases().empty();

std::string fixture(const char* name) { return std::string(EASECAM_SOURCE_DIR "/tests/host/fixtures/") + name; }

}  // namespace

TEST_GROUP(TimingCurve){};

TEST(TimingCurve, CumulativeEndsAtZeroAndOne) {
    const auto cum = cumulative({0.25, 0.5, 0.25});
    CHECK_EQUAL(4, static_cast<int>(cum.size()));
    DOUBLES_EQUAL(0.0, cum[0], 0);
    DOUBLES_EQUAL(0.75, cum[2], 1e-15);
    DOUBLES_EQUAL(1.0, cum[3], 0);
}

TEST(TimingCurve, CheckRejectsNegativeAndBadSumWithIndex) {
    auto neg = check_timing_curve({0.5, -0.1, 0.6});
    CHECK_FALSE(neg.ok());
    STRCMP_CONTAINS("p(2)", neg.error().message.c_str());
    CHECK_FALSE(check_timing_curve({0.5, 0.4}).ok());
    CHECK(check_timing_curve({0.5, 0.5}).ok());
}

TEST(TimingCurve, BinomialSmoothingKeepsSumAndSignAndSpreadsASpike) {
    TimingCurve spike(11, 0.0);
    spike[0] = 0.5;   // mass at an end must stay inside
    spike[5] = 0.5;
    auto s = parse_smoothing("binomial:3");
    CHECK(s.ok());
    const TimingCurve out = smooth(spike, *s);
    DOUBLES_EQUAL(1.0, sum(out), 1e-12);
    for (double v : out) CHECK(v >= 0);
    CHECK(out[5] < 0.5 && out[5] > out[4] && out[4] > out[3]);
    DOUBLES_EQUAL(out[4], out[6], 1e-15);  // symmetric around the spike
    CHECK_EQUAL(std::string("binomial:3"), describe(*s));
}

TEST(TimingCurve, SmoothingNamesAreChecked) {
    CHECK_FALSE(parse_smoothing("gauss:2").ok());
    CHECK_FALSE(parse_smoothing("binomial:x").ok());
    CHECK(parse_smoothing("none")->passes == 0);
}

TEST(TimingCurve, RetimeKeepsTheShapeOfTheCumulativeCurve) {
    const TimingCurve p = from_ease(60, smoothstep);
    for (int frames : {17, 60, 90, 240}) {
        const TimingCurve q = retime(p, frames);
        CHECK_EQUAL(frames, static_cast<int>(q.size()));
        DOUBLES_EQUAL(1.0, sum(q), 1e-12);
        const auto cq = cumulative(q);
        for (int j = 0; j <= frames; ++j) {
            CHECK(j == 0 || q[static_cast<std::size_t>(j - 1)] >= 0);
            DOUBLES_EQUAL(smoothstep(static_cast<double>(j) / frames), cq[static_cast<std::size_t>(j)], 2e-4);
        }
    }
}

TEST(TimingCurve, RetimeOfAStepStaysNonNegative) {
    TimingCurve p(10, 0.0);
    p[3] = 1.0;
    const TimingCurve q = retime(p, 37);
    for (double v : q) CHECK(v >= 0);
    DOUBLES_EQUAL(1.0, sum(q), 1e-12);
}

TEST(TimingCurve, ZeroPaddingPutsTheMoveAtTheChosenEnd) {
    auto start = pad_zeros({0.5, 0.5}, 4, PadSide::start);
    CHECK(start.ok());
    DOUBLES_EQUAL(0.0, (*start)[0], 0);
    DOUBLES_EQUAL(0.5, (*start)[3], 0);
    auto end = pad_zeros({0.5, 0.5}, 4, PadSide::end);
    DOUBLES_EQUAL(0.5, (*end)[0], 0);
    DOUBLES_EQUAL(0.0, (*end)[3], 0);
    CHECK_FALSE(pad_zeros({0.5, 0.5}, 1, PadSide::end).ok());
}

TEST(TimingCurve, FiguresNameTheShape) {
    CHECK_EQUAL(std::string("linear"), describe_curve(TimingCurve(20, 0.05)).shape);
    CHECK_EQUAL(std::string("ease-in"), describe_curve(from_ease(30, quad_in)).shape);
    TimingCurve out = from_ease(30, quad_in);
    std::reverse(out.begin(), out.end());
    CHECK_EQUAL(std::string("ease-out"), describe_curve(out).shape);
    const CurveFigures f = describe_curve(bell(40));
    CHECK_EQUAL(std::string("ease-in-out"), f.shape);
    DOUBLES_EQUAL(0.5, f.half_time, 1e-9);
}

TEST_GROUP(CurveFit){};

TEST(CurveFit, ACubicNeedsOnlyTheTwoEndKeys) {
    const auto cum = cumulative(from_ease(48, smoothstep));
    const CurveFit fit = fit_keys(cum, 1e-6);
    CHECK(fit.within_tolerance);
    CHECK_EQUAL(2, static_cast<int>(fit.keys.size()));
    DOUBLES_EQUAL(0.0, fit.keys[0].slope, 1e-9);  // smoothstep starts and ends at rest
    DOUBLES_EQUAL(0.5, evaluate_fit(fit, 24), 1e-9);
}

TEST(CurveFit, MeetsTheToleranceWithFewKeysAndTightensWithMore) {
    const auto cum = cumulative(bell(90));
    const CurveFit loose = fit_keys(cum, 0.01);
    const CurveFit tight = fit_keys(cum, 1e-4);
    CHECK(loose.within_tolerance && tight.within_tolerance);
    CHECK(loose.max_error <= 0.01);
    CHECK(tight.max_error <= 1e-4);
    CHECK(loose.keys.size() < tight.keys.size());
    CHECK(tight.keys.size() < 12);
    DOUBLES_EQUAL(0.0, tight.keys.front().value, 0);
    DOUBLES_EQUAL(1.0, tight.keys.back().value, 0);
    for (std::size_t k = 0; k < cum.size(); ++k)
        DOUBLES_EQUAL(cum[k], evaluate_fit(tight, static_cast<double>(k)), 1e-4 + 1e-12);
}

TEST(CurveFit, SlopesNeverNegativeOnAMonotoneCurve) {
    TimingCurve p(12, 0.0);
    p[2] = 0.7;
    p[9] = 0.3;
    const CurveFit fit = fit_keys(cumulative(p), 0.01);
    // A fit without keys would pass the loop below: at least the two end keys must be there.
    CHECK(fit.keys.size() >= 2);
    for (const FitKey& k : fit.keys) CHECK(k.slope >= 0);
}

TEST(CurveFit, BezierHandlesSitAtOneThird) {
    const SpanHandles h = span_handles({0, 0, 0.3}, {9, 1, 0});
    DOUBLES_EQUAL(3.0, h.out_frame, 1e-12);
    DOUBLES_EQUAL(0.9, h.out_value, 1e-12);
    DOUBLES_EQUAL(6.0, h.in_frame, 1e-12);
    DOUBLES_EQUAL(1.0, h.in_value, 1e-12);
}

TEST_GROUP(NamedEase){};

TEST(NamedEase, CubicBezierEvaluatesKnownCurves) {
    DOUBLES_EQUAL(0.3, evaluate(CubicBezier{0, 0, 1, 1}, 0.3), 1e-9);           // linear
    DOUBLES_EQUAL(smoothstep(0.3), evaluate(CubicBezier{1.0 / 3, 0, 2.0 / 3, 1}, 0.3), 1e-9);
    CHECK_EQUAL(std::string("cubic-bezier(0.42, 0, 0.58, 1)"), css_text({0.42, 0, 0.58, 1}));
}

TEST(NamedEase, MatchFindsTheEaseItWasMadeFrom) {
    const auto quad = match_named_eases(cumulative(from_ease(60, quad_in)));
    CHECK_EQUAL(std::string("penner:easeInQuad"), quad.front().name);
    CHECK_EQUAL(std::string("QUAD/EASE_IN"), quad.front().blender);
    DOUBLES_EQUAL(0.0, quad.front().max_error, 1e-12);
    const auto easy = match_named_eases(cumulative(from_ease(60, smoothstep)));
    CHECK_EQUAL(std::string("ae:easy-ease"), easy.front().name);
}

TEST(NamedEase, PennerFormsHaveTheirKnownValues) {
    const auto& list = named_eases();
    auto at = [&](const std::string& name, double u) {
        for (std::size_t i = 0; i < list.size(); ++i)
            if (list[i].name == name) return evaluate_named(i, u);
        FAIL(("no ease " + name).c_str());
        return 0.0;
    };
    DOUBLES_EQUAL(0.125, at("penner:easeInCubic", 0.5), 1e-12);
    DOUBLES_EQUAL(0.875, at("penner:easeOutCubic", 0.5), 1e-12);
    DOUBLES_EQUAL(0.5, at("penner:easeInOutSine", 0.5), 1e-12);
    DOUBLES_EQUAL(1 - std::cos(M_PI / 8), at("penner:easeInSine", 0.25), 1e-12);
    DOUBLES_EQUAL(1.0, at("penner:easeOutBounce", 1.0), 1e-12);
    CHECK(at("penner:easeInBack", 0.2) < 0);  // overshoots backwards first
}

TEST(NamedEase, CubicBezierFitRecoversCssEaseIn) {
    const CubicBezier css_in{0.42, 0, 1, 1};
    std::vector<double> cum;
    for (int k = 0; k <= 60; ++k) cum.push_back(evaluate(css_in, k / 60.0));
    const EaseMatch m = fit_cubic_bezier(cum);
    CHECK(m.max_error < 1e-3);
}

TEST_GROUP(Compare){};

TEST(Compare, IdenticalCurvesCorrelatePerfectly) {
    auto c = compare_curves(bell(30), bell(30), Alignment::automatic);
    CHECK(c.ok());
    DOUBLES_EQUAL(1.0, c->r, 1e-12);
}

TEST(Compare, PaddingFollowsThePaperRules) {
    TimingCurve ease_out = from_ease(20, quad_in);
    std::reverse(ease_out.begin(), ease_out.end());
    // A shorter copy of the reference: start-aligned (ease-out), the tail padded with zeros.
    TimingCurve shorter(ease_out.begin(), ease_out.end() - 5);
    auto c = compare_curves(normalised(shorter), ease_out, Alignment::automatic);
    CHECK(c.ok());
    CHECK(c->alignment == Alignment::start);
    CHECK_EQUAL(20, c->frames_compared);
    auto wrong = compare_curves(normalised(shorter), ease_out, Alignment::end);
    CHECK(wrong.ok());
    CHECK(c->r > 0.95);
    CHECK(wrong->r < c->r);
    auto ease_in = compare_curves(from_ease(15, quad_in), from_ease(20, quad_in), Alignment::automatic);
    CHECK(ease_in->alignment == Alignment::end);
}

TEST(Compare, PearsonMatchesAHandComputedValue) {
    auto r = pearson({1, 2, 3, 4}, {1, 3, 2, 4});
    DOUBLES_EQUAL(0.8, *r, 1e-12);
    CHECK_FALSE(pearson({1, 1, 1}, {1, 2, 3}).ok());
    CHECK_FALSE(compare_curves(TimingCurve(10, 0.1), TimingCurve(10, 0.1), Alignment::start).ok());
}

TEST_GROUP(TakeInput){};

TEST(TakeInput, ReadsATakeFolder) {
    auto t = load_take(fixture("take-0007"));
    CHECK_TEXT(t.ok(), t.ok() ? "" : t.error().message.c_str());
    CHECK(t->kind == TakeInput::Kind::analysis);
    CHECK_EQUAL(std::string("take-0007"), t->name);
    DOUBLES_EQUAL(30.0, t->fps, 0);
    CHECK_EQUAL(120, t->frames);
    CHECK(t->segment.has_value());
    CHECK_EQUAL(60, t->segment->frames());
    CHECK_EQUAL(60, static_cast<int>(t->timing.size()));
    CHECK_FALSE(t->speed_px_per_frame[0].has_value());
    CHECK(t->speed_px_per_frame[2].has_value());
}

TEST(TakeInput, ReadsACsvReferenceAndNormalisesIt) {
    auto t = load_take(fixture("reference-bell.csv"));
    CHECK_TEXT(t.ok(), t.ok() ? "" : t.error().message.c_str());
    CHECK(t->kind == TakeInput::Kind::curve);
    CHECK_EQUAL(60, static_cast<int>(t->timing.size()));
    DOUBLES_EQUAL(1.0, sum(t->timing), 1e-12);
}

TEST(TakeInput, CurveJsonRoundTrips) {
    const std::string path = EASECAM_BUILD_DIR "/test_curve_roundtrip.json";
    const TimingCurve p = bell(12);
    std::ofstream(path) << curve_to_json(p, 25, "mine", nullptr).dump();
    auto t = load_take(path);
    CHECK(t.ok());
    CHECK_EQUAL(std::string("mine"), t->name);
    DOUBLES_EQUAL(25.0, t->fps, 0);
    for (std::size_t i = 0; i < p.size(); ++i) DOUBLES_EQUAL(p[i], t->timing[i], 1e-15);
}

TEST(TakeInput, ErrorsNameTheFileAndKey) {
    const std::string path = EASECAM_BUILD_DIR "/test_bad_take.json";
    std::ofstream(path) << R"({"fps": 30, "frames": 2, "speed": [1, 2], "timing": []})";
    auto t = load_take(path);
    CHECK_FALSE(t.ok());
    STRCMP_CONTAINS("test_bad_take.json", t.error().message.c_str());
    STRCMP_CONTAINS("'offset'", t.error().message.c_str());
    CHECK_FALSE(load_take(EASECAM_BUILD_DIR "/no-such-take").ok());
    std::ofstream(path) << R"({"fps": 30, "frames": 1, "speed": [1], "offset": 0, "offset_auto": "yes",
                               "segment": null, "timing": [], "gestures": {"ts": 1}})";
    auto typed = load_take(path);
    CHECK_FALSE(typed.ok());
    STRCMP_CONTAINS("test_bad_take.json: unexpected JSON shape", typed.error().message.c_str());
}

TEST(TakeInput, DeriveSmoothsAndRetimesInThatOrder) {
    auto t = load_take(fixture("take-0007"));
    CurveChoices c;
    c.smooth = "binomial:2";
    c.frames = 90;
    auto d = derive_curve(*t, c);
    CHECK_TEXT(d.ok(), d.ok() ? "" : d.error().message.c_str());
    CHECK_EQUAL(90, static_cast<int>(d->p.size()));
    CHECK_EQUAL(60, d->source_frames);
    DOUBLES_EQUAL(1.0, sum(d->p), 1e-9);
    CHECK_EQUAL(std::string("binomial:2"), d->derivation["smoothing"].get<std::string>());
    // Only a different scene rate: same duration at that rate.
    CurveChoices at24;
    at24.fps = 24;
    auto d24 = derive_curve(*t, at24);
    CHECK_EQUAL(48, static_cast<int>(d24->p.size()));
    DOUBLES_EQUAL(24.0, d24->fps, 0);
    CurveChoices both;
    both.ts = 10;
    CHECK_FALSE(derive_curve(*t, both).ok());  // --ts without --te
}

TEST(TakeInput, RecomputesFromTheSpeedSeriesThroughAlgo) {
    auto t = load_take(fixture("take-0007"));
    CurveChoices seg;
    seg.ts = 25;
    seg.te = 95;
    auto d = derive_curve(*t, seg);
    CHECK_TEXT(d.ok(), d.ok() ? "" : d.error().message.c_str());
    CHECK_EQUAL(70, static_cast<int>(d->p.size()));
    DOUBLES_EQUAL(1.0, sum(d->p), 1e-9);
    CHECK(d->derivation["recomputed"].get<bool>());
    CurveChoices automatic;
    automatic.offset = "auto";
    auto a = derive_curve(*t, automatic);
    CHECK(a.ok());
    CHECK(a->segment.has_value());
    DOUBLES_EQUAL(0.3, a->offset_px_per_frame, 0.05);  // the fixture's rest level
    CHECK(std::abs(a->segment->ts - 30) <= 5 && std::abs(a->segment->te - 90) <= 5);
    CurveChoices too_far;
    too_far.gesture = 2;
    auto g = derive_curve(*t, too_far);
    CHECK_FALSE(g.ok());
    STRCMP_CONTAINS("1 gesture(s)", g.error().message.c_str());
    CurveChoices bad;
    bad.offset = "fast";
    CHECK_FALSE(derive_curve(*t, bad).ok());
    auto csv = load_take(fixture("reference-bell.csv"));
    CHECK_FALSE(derive_curve(*csv, automatic).ok());  // a curve file has no speed series
}
