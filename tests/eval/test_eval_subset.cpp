// The evaluation's fast subset (docs/evaluation.md), so its numbers cannot silently rot: Yosemite's flow
// against its ground truth, two half swings of the real pendulum against the pendulum law, and a
// rendered gesture (always available). Thresholds sit a little above what the engine measured
// when they were set (docs/evaluation.md has the full run); a regression crosses them.
// Needs ../shared/data and ffmpeg for the first two; each skips loudly without them.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "easecam/algo/engine.h"
#include "eval/flow_eval.h"
#include "eval/media_cache.h"
#include "eval/pendulum_eval.h"
#include "eval/synthetic_eval.h"
#include "support/engine_with_dense.h"

#include <CppUTest/TestHarness.h>

namespace {

using namespace easecam;

std::string data_dir() { return eval::default_data_dir(EASECAM_SOURCE_DIR); }
std::string cache_dir() { return std::string(EASECAM_BUILD_DIR) + "/eval-cache"; }

// Prints why and returns true when a data file or ffmpeg is missing.
bool skip_without(const std::string& path) {
    if (!std::filesystem::exists(path)) {
        std::printf("\nSKIPPED: %s is absent (the evaluation data, ../shared/data)\n", path.c_str());
        return true;
    }
    if (!eval::find_program("ffmpeg")) {
        std::printf("\nSKIPPED: ffmpeg not on PATH (scripts/install-deps.sh --with-eval)\n");
        return true;
    }
    return false;
}

}  // namespace

TEST_GROUP(EvalSubset) {
    std::unique_ptr<test::EngineWithDense> engine;
    void setup() override { engine = std::make_unique<test::EngineWithDense>(); }
    void teardown() override { engine.reset(); }
};

TEST(EvalSubset, YosemiteFlowAgainstGroundTruth) {
    const std::string dir = data_dir() + "/yosemite-gt";
    if (skip_without(dir + "/correct_yos.flo")) TEST_EXIT;
    auto frames = eval::cache_image_sequence(dir + "/yos%d.tif", 7, 5, cache_dir(), "flow-Yosemite");
    CHECK_TEXT(frames.ok(), frames.ok() ? "" : frames.error().message.c_str());
    auto r = eval::evaluate_flow_case({"Yosemite", frames->path, dir + "/correct_yos.flo", true, ""}, **engine, false, 1);
    CHECK_TEXT(r.ok(), r.ok() ? "" : r.error().message.c_str());
    CHECK_EQUAL(20721L, r->masked_pixels);  // the sky, as SOURCE.md counts it
    CHECK(r->window_placed);
    const eval::MethodFlow& window = r->methods.at(0);
    const eval::MethodFlow& full = r->methods.at(1);
    std::printf("\nYosemite: window EPE %.3f px, AE %.2f deg; full frame EPE %.3f px, AE %.2f deg\n", window.window.epe,
                window.window.angular_deg, full.whole.epe, full.whole.angular_deg);
    // Measured 0.162 / 2.37 (window) and 0.195 / 3.56 (full frame) on 1b6e5cb (the window's
    // figures were 0.305 / 2.75 when the thresholds were first set, two flow changes before).
    CHECK(window.window.epe < 0.20);
    CHECK(window.window.angular_deg < 2.8);
    CHECK(full.whole.epe < 0.23);
    CHECK(full.whole.angular_deg < 4.0);
}

TEST(EvalSubset, PendulumHalfSwingsFollowTheLaw) {
#ifdef EASECAM_SANITIZED
    std::printf("\nSKIPPED: the pendulum subset takes minutes under the sanitizers; the native run covers it\n");
    TEST_EXIT;
#endif
    const std::string mp4 = data_dir() + "/pendulum-real-known-period/pendulum.mp4";
    if (skip_without(mp4)) TEST_EXIT;
    // Half size (320x176) and the first 116 frames (two half swings and the turning point after them) keep this to seconds.
    auto y4m = eval::cache_video(mp4, cache_dir(), "pendulum-test", true);
    CHECK_TEXT(y4m.ok(), y4m.ok() ? "" : y4m.error().message.c_str());
    auto r = eval::evaluate_pendulum(y4m->path, **engine, false, 116);
    CHECK_TEXT(r.ok(), r.ok() ? "" : r.error().message.c_str());
    const eval::PendulumMethod& ours = r->methods.at(0);
    CHECK(ours.r_zero_offset.size() >= 2);
    for (std::size_t k = 0; k < ours.r_zero_offset.size(); ++k) {
        std::printf("\npendulum half swing %d..%d: r = %.4f", r->truth.swings[k].ts, r->truth.swings[k].te,
                    ours.r_zero_offset[k]);
        CHECK(ours.r_zero_offset[k] >= 0.98);
    }
    std::printf("\npendulum period from the speed: %.3f s (physics %.3f s); profile error %.1f %%\n", ours.period_s,
                r->truth.period_s, 100 * ours.profile_error);
    CHECK(std::fabs(ours.period_s - r->truth.period_s) < 0.015 * r->truth.period_s);
    CHECK(ours.profile_error < 0.08);
}

TEST(EvalSubset, RenderedGestureSpeedAndTiming) {
    eval::SyntheticCase c = eval::synthetic_suite().front();  // ease-in-out at 160x120
    c.spec.rest_before = c.spec.rest_after = 10;
    const eval::SyntheticResult r = eval::evaluate_synthetic(c, **engine, false);
    const eval::SyntheticMethod& ours = r.methods.at(0);
    std::printf("\nrendered %s: speed error %.2f %%, r %.4f (true segment), %.4f (automatic)\n", r.description.c_str(),
                100 * ours.speed_error, ours.r_true_segment, ours.r_auto_segment);
    CHECK(ours.speed_error < 0.035);  // measured 2.83 % when set
    CHECK(ours.r_true_segment >= 0.98);
    CHECK(ours.r_auto_segment >= 0.98);
}
