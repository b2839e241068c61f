// easecam_bench: what one frame of the per-frame pipeline costs at 160x120, 320x240 and 640x480
// (SpeedEngine::push in window mode with a given marker, per patch (the default) and per pixel
// (the dense reference), in full-frame mode, at the dense method's floor (floor_config), and
// the whole take's analysis as `easecam extract` runs it), the engine's
// static footprint, and, when OpenCV is present, its dense flows (DIS ULTRAFAST/FAST/MEDIUM,
// Farneback; one thread) on the same frames in the same run, with each method's speed error on
// the same synthetic gesture. A program, not a test: scripts/bench.sh builds and runs it.
//
// Timing: every repetition runs every method once over the same frames, interleaved, so a noisy
// machine slows them alike; the table gives the median over repetitions of each method's mean
// time per frame, and each ratio is the median of the per-repetition ratios (same run).
//
// Speed error: each method's v(t) against the synthetic truth, median relative error over the
// frames whose true speed is >= 0.5 px/frame.
//  - easecam: v(t) as push() reports it (its own marker tracking, started at the true hand
//    position), against the exact instantaneous speed at frame t.
//  - peers: two-frame flow t -> t+1 over the whole frame, then the engine's cell rule
//    (eval::window_speed: C x C half-overlapping cells, median of the 9 largest cell speeds, the
//    engine's window and cell size) in the window centred on the TRUE hand position at t,
//    against the true displacement between t and t+1 (what a two-frame flow measures). Both
//    choices favour the peers.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "easecam/algo/engine.h"
#include "easecam/common/band_workers.h"
#include "easecam/common/y4m.h"
#include "eval/dense_flow.h"
#include "eval/machine.h"
#include "eval/peer_flow.h"
#include "eval/speed_runs.h"
#include "support/synth.h"
#include "support/engine_with_dense.h"

namespace {

using namespace easecam;

struct Size {
    int width, height;
};

// One method's figures over the repetitions.
struct MethodResult {
    std::string name;
    std::vector<double> ms_per_frame;  // one per repetition
    double speed_error = NAN;          // median relative error (fraction)
    int error_frames = 0;
};

// The gesture every method sees at this size: a diagonal ease-in-out across about half the
// frame (peak 2.7 px/frame at 160x120, 11 px/frame at 640x480), sensor noise 1 grey level.
synth::Gesture bench_gesture(Size s) {
    synth::GestureSpec spec;
    spec.width = s.width;
    spec.height = s.height;
    spec.rest_before = 8;
    spec.move_frames = 40;
    spec.rest_after = 8;
    spec.ease = synth::Ease::kEaseInOut;
    spec.dx = 0.45 * s.width;
    spec.dy = 0.10 * s.height;
    spec.noise_sigma = 1.0;
    spec.seed = 7;
    return synth::render_gesture(spec);
}

// The method's floor: window mode with every knob at its cheapest (one warping pass a level,
// a 3x3 neighbourhood over 3 frames, no illumination term, a 16 px window). Not a usable
// setting, since it fails the light-change and shadow tests and the window is smaller than a
// hand. It is what the dense per-pixel solve costs with its structure alone (pyramid, the
// coarsest level's starts, margins), against the target of DIS ULTRAFAST's time (docs/performance.md).
algo::EngineConfig floor_config(algo::EngineConfig c) {
    c.flow.evaluation = algo::FlowEvaluation::kDense;
    c.flow.iterations_coarsest = 1;
    c.flow.iterations = 1;
    c.flow.nbhd_l = c.flow.nbhd_m = c.flow.nbhd_n = 3;
    c.flow.illumination = algo::Illumination::kNone;
    c.tracker.window_w = c.tracker.window_h = 16;
    return c;
}

// The median over repetitions of a's time over b's (same-run ratios: a busy machine slows both).
double median_ratio(const MethodResult& a, const MethodResult& b) {
    std::vector<double> ratio;
    for (std::size_t k = 0; k < a.ms_per_frame.size(); ++k) ratio.push_back(a.ms_per_frame[k] / b.ms_per_frame[k]);
    return eval::median(ratio);
}

void print_size(Size s, int reps, bool with_peers) {
    const synth::Gesture g = bench_gesture(s);
    test::EngineWithDense engine;

    algo::EngineConfig window_cfg;
    window_cfg.width = s.width;
    window_cfg.height = s.height;
    window_cfg.tracker.marker_given = true;
    window_cfg.tracker.marker = {static_cast<int32_t>(std::lround(g.x[0] * 256)),
                                 static_cast<int32_t>(std::lround(g.y[0] * 256))};
    algo::EngineConfig full_cfg = window_cfg;
    full_cfg.tracker.mode = algo::RegionMode::kFullFrame;
    const algo::EngineConfig floor_cfg = floor_config(window_cfg);
    algo::EngineConfig dense_cfg = window_cfg;  // the reference: the estimator at every pixel
    dense_cfg.flow.evaluation = algo::FlowEvaluation::kDense;
    int window_w = 0, window_h = 0;
    algo::resolve_window_size(window_cfg, window_w, window_h);
    const int cell = algo::resolve_speed_cell(window_cfg);

    std::vector<MethodResult> results;
    results.push_back({"easecam window", {}, NAN, 0});
    results.push_back({"easecam full frame", {}, NAN, 0});
    results.push_back({"easecam floor", {}, NAN, 0});
    results.push_back({"easecam window, dense", {}, NAN, 0});
    results.push_back({"easecam extract (whole take)", {}, NAN, 0});
    results.push_back({"easecam window, 2 threads", {}, NAN, 0});
    results.push_back({"easecam extract (whole take), 2 threads", {}, NAN, 0});
    constexpr std::size_t kFloorRow = 2;
    constexpr std::size_t kTakeRow = 4;
    constexpr std::size_t kThreadsRow = 5;
    constexpr std::size_t kEngineRows = 7;  // the rows above: easecam's own v(t) against the exact speed
    BandWorkers two_threads(2);  // the caller's thread and one worker (easecam::BandWorkers)
    std::vector<std::unique_ptr<eval::PeerFlow>> peers;
    if (with_peers)
        for (eval::Peer p : eval::all_peers()) {
            peers.push_back(std::make_unique<eval::PeerFlow>(p));
            results.push_back({eval::peer_name(p), {}, NAN, 0});
        }
    media::MemoryFrameSource source(g.width, g.height);
    for (const synth::Frame& f : g.frames) source.add(f);
    // What a two-frame flow measures at t: the true displacement between t and t+1.
    std::vector<double> step_truth(g.frames.size(), 0.0);
    for (std::size_t t = 0; t + 1 < g.frames.size(); ++t) step_truth[t] = std::hypot(g.x[t + 1] - g.x[t], g.y[t + 1] - g.y[t]);
    const auto true_window = [&](int t) {
        return eval::window_around(g.x[static_cast<std::size_t>(t)], g.y[static_cast<std::size_t>(t)], window_w,
                                   window_h, g.width, g.height);
    };
    // A warm-up pass (caches, page faults of the engine and its dense storage), then the timed repetitions.
    for (int rep = -1; rep < reps; ++rep) {
        std::vector<eval::SpeedRun> runs;
        runs.push_back(eval::engine_speeds(*engine, window_cfg, source));
        runs.push_back(eval::engine_speeds(*engine, full_cfg, source));
        runs.push_back(eval::engine_speeds(*engine, floor_cfg, source));
        runs.push_back(eval::engine_speeds(*engine, dense_cfg, source));
        runs.push_back(eval::take_speeds(*engine, window_cfg, source));
        engine->set_band_runner(&two_threads);
        runs.push_back(eval::engine_speeds(*engine, window_cfg, source));
        runs.push_back(eval::take_speeds(*engine, window_cfg, source));
        engine->set_band_runner(nullptr);
        for (auto& peer : peers) runs.push_back(eval::peer_speeds(*peer, source, g.width, g.height, true_window, cell));
        if (rep < 0) continue;
        for (std::size_t i = 0; i < results.size(); ++i) {
            results[i].ms_per_frame.push_back(runs[i].ms_per_frame);
            results[i].speed_error = eval::median_relative_error(runs[i].speed, i < kEngineRows ? g.speed : step_truth, 0.5,
                                                                 &results[i].error_frames);
        }
    }

    const double mpix = s.width * s.height / 1e6;
    std::printf("\n### %dx%d (%zu frames, window %dx%d, cell %d, %d repetitions, engine footprint %zu bytes)\n\n",
                s.width, s.height, g.frames.size(), window_w, window_h, cell, reps, algo::SpeedEngine::footprint_bytes());
    std::printf("| method | ms/frame | Mpixel/s | easecam window / method | easecam full / method | speed error |\n");
    std::printf("|---|---:|---:|---:|---:|---:|\n");
    for (const MethodResult& r : results) {
        const double ms = eval::median(r.ms_per_frame);
        std::printf("| %s | %.3f | %.1f | %.3f | %.3f | %.2f %% (%d frames) |\n", r.name.c_str(), ms, mpix / (ms / 1000),
                    median_ratio(results[0], r), median_ratio(results[1], r), 100 * r.speed_error, r.error_frames);
    }
    for (std::size_t i = kEngineRows; i < results.size(); ++i)
        if (results[i].name == "DIS ULTRAFAST")
        {
            std::printf("\neasecam floor / DIS ULTRAFAST: %.3f (same run)\n", median_ratio(results[kFloorRow], results[i]));
            std::printf("easecam extract (whole take) / DIS ULTRAFAST: %.3f (same run)\n",
                        median_ratio(results[kTakeRow], results[i]));
            std::printf("easecam window, 2 threads / DIS ULTRAFAST: %.3f (same run; one thread: %.3f)\n",
                        median_ratio(results[kThreadsRow], results[i]), median_ratio(results[0], results[i]));
            std::printf("easecam extract (whole take), 2 threads / DIS ULTRAFAST: %.3f (same run)\n",
                        median_ratio(results[kThreadsRow + 1], results[i]));
        }
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"easecam_bench: per-frame cost and speed error of the pipeline against OpenCV's flows"};
    int reps = 5;
    std::vector<std::string> sizes{"160x120", "320x240", "640x480"};
    bool no_peers = false;
    app.add_option("--reps", reps, "Timed repetitions per size (medians are reported)")->capture_default_str()->check(
        CLI::Range(1, 100));
    app.add_option("--sizes", sizes, "Frame sizes WxH")->capture_default_str();
    app.add_flag("--no-peers", no_peers, "Skip the OpenCV peers even when built with them");
    CLI11_PARSE(app, argc, argv);

    std::printf("# easecam_bench\n\nmachine: %s\n", eval::machine_summary().c_str());
    std::printf("engine footprint: %zu bytes (SpeedEngine::footprint_bytes(); static, sized by this build's %dx%d "
                "capacity, the same at every frame size; the dense evaluation's storage, %zu bytes more, is the "
                "caller's and only for the dense rows; per capacity: ctest -R footprint_tests -V)\n",
                algo::SpeedEngine::footprint_bytes(), algo::kMaxWidth, algo::kMaxHeight,
                sizeof(algo::DenseFlowStorage));
    const bool with_peers = !no_peers && eval::peers_available();
    if (!with_peers)
        std::printf("peers: SKIPPED: %s\n",
                    no_peers ? "--no-peers given" : eval::peers_unavailable_reason().c_str());
    for (const std::string& text : sizes) {
        Size s{0, 0};
        if (std::sscanf(text.c_str(), "%dx%d", &s.width, &s.height) != 2 || s.width < 16 || s.height < 12 ||
            s.width > algo::kMaxWidth || s.height > algo::kMaxHeight) {
            std::fprintf(stderr, "easecam_bench: --sizes %s: expected WxH within 16x12..%dx%d\n", text.c_str(),
                         algo::kMaxWidth, algo::kMaxHeight);
            return 2;
        }
        print_size(s, reps, with_peers);
        std::fflush(stdout);
    }
    std::printf("\nms/frame: median over repetitions of the mean time of one push() with a full ring (easecam) or "
                "one two-frame calc() (peers). Ratios < 1: easecam is faster. Mpixel/s counts the input frame. "
                "easecam window and full frame: the default (the estimator solved per patch); easecam window, "
                "dense: the reference (solved at every pixel). easecam floor: the dense reference with every "
                "setting at its cheapest (1 warping iteration a level, 3x3x3 neighbourhood, no illumination term, "
                "16x16 window; not a usable setting). easecam extract (whole take): analyse_take() as `easecam "
                "extract` runs it (automatic marker: the search pass and the tracking pass), its time over the "
                "take's frames. 2 threads: the same with the engine's bands on two threads (the caller's and one "
                "worker, easecam::BandWorkers; the outputs are the same bit for bit), on a machine with the cores "
                "listed above.\n");
    return 0;
}
