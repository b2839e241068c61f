// easecam_count: one method's per-frame work on the benchmark's gesture at one size, with the
// steady-state frames marked so that an instruction counter counts exactly those frames:
//  - valgrind --tool=callgrind --instr-atstart=no --collect-atstart=no: callgrind's client
//    requests switch instrumentation and collection on and off around them (x86-64 here, or
//    any host valgrind runs on);
//  - qemu-aarch64 -plugin with tests/bench/qemu_insn_count.cpp: that plugin counts between the
//    two calls to easecam_count_mark() (the aarch64 build).
// Natively it just runs them (the ctest smoke test). scripts/count-instructions.sh drives it.
//
// Methods (the rows of easecam_bench):
//  - window: SpeedEngine::push() in window mode with a given marker, as the bench sets it up,
//    with the flow evaluated per patch or densely (--flow; default: the engine's default);
//    counted from the first push with a full ring (frame kStackFrames - 1), as the bench times.
//  - dis: OpenCV's DIS ULTRAFAST on two-frame pairs t -> t+1 through eval::PeerFlow::compute()
//    (one thread, the bench's call, its copy of the flow included); the first pair is a
//    warm-up (buffer allocation) and is not counted.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench/bench_gesture.h"
#include "easecam/algo/engine.h"
#include "easecam/common/y4m.h"
#include "eval/dense_flow.h"
#include "eval/peer_flow.h"
#include "support/engine_with_dense.h"

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define EASECAM_HAVE_CALLGRIND 1
#else
#define EASECAM_HAVE_CALLGRIND 0
#endif

// The qemu plugin finds this function by its symbol and counts between its first and second call.
// noinline + the asm keep the calls and the function's own body.
extern "C" void easecam_count_mark(int on);
extern "C" __attribute__((noinline, used)) void easecam_count_mark(int on) {
    asm volatile("" : : "r"(on) : "memory");
}

namespace {

using namespace easecam;

void start_counting() {
#if EASECAM_HAVE_CALLGRIND
    CALLGRIND_START_INSTRUMENTATION;
    CALLGRIND_TOGGLE_COLLECT;
#endif
    easecam_count_mark(1);
}

void stop_counting() {
    easecam_count_mark(0);
#if EASECAM_HAVE_CALLGRIND
    CALLGRIND_TOGGLE_COLLECT;
    CALLGRIND_STOP_INSTRUMENTATION;
#endif
}

// Frames [first, end) of n are counted: `limit` of them at most (0: all).
struct Span {
    int first, end;
};
Span counted_span(int first, int n, int limit) {
    return {first, limit > 0 ? std::min(n, first + limit) : n};
}

int count_window(const synth::Gesture& g, int limit, const std::string& flow) {
    test::EngineWithDense engine;
    algo::EngineConfig cfg;
    if (flow == "patch") cfg.flow.evaluation = algo::FlowEvaluation::kPatch;
    if (flow == "dense") cfg.flow.evaluation = algo::FlowEvaluation::kDense;
    cfg.width = g.width;
    cfg.height = g.height;
    cfg.tracker.marker_given = true;
    cfg.tracker.marker = {static_cast<int32_t>(std::lround(g.x[0] * 256)), static_cast<int32_t>(std::lround(g.y[0] * 256))};
    if (algo::Status s = engine->configure(cfg); !s) {
        std::fprintf(stderr, "easecam_count: configure failed: %s\n", s.message());
        return -1;
    }
    media::MemoryFrameSource source(g.width, g.height);
    for (const synth::Frame& f : g.frames) source.add(f);
    const Span span = counted_span(algo::kStackFrames - 1, source.frame_count(), limit);
    algo::FrameOutput out;
    int32_t speed_sum = 0;
    for (int i = 0; i < span.end; ++i) {
        algo::GrayFrame frame;
        if (algo::Status s = source.frame(i, frame); !s) return -1;
        if (i == span.first) start_counting();
        if (algo::Status s = engine->push(frame, out); !s) {
            std::fprintf(stderr, "easecam_count: push(%d) failed: %s\n", i, s.message());
            return -1;
        }
        if (out.has_speed) speed_sum += out.speed_q8;
    }
    stop_counting();
    // The pipeline is integer, so this is the same on every architecture: a check that an aarch64
    // count and an x86-64 count are of the same work.
    std::printf("window mode: sum of v(t) %.2f px/frame\n", speed_sum / 256.0);
    return span.end - span.first;
}

int count_dis(const synth::Gesture& g, int limit) {
    if (!eval::peers_available()) {
        std::fprintf(stderr, "easecam_count: dis: %s\n", eval::peers_unavailable_reason().c_str());
        return -1;
    }
    eval::PeerFlow peer(eval::Peer::kDisUltrafast);
    eval::DenseFlow flow;
    const int pairs = static_cast<int>(g.frames.size()) - 1;
    const Span span = counted_span(1, pairs, limit);
    for (int t = 0; t < span.end; ++t) {
        if (t == span.first) start_counting();
        peer.compute(g.frames[static_cast<std::size_t>(t)], g.frames[static_cast<std::size_t>(t) + 1], g.width, g.height,
                     flow);
    }
    stop_counting();
    return span.end - span.first;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"easecam_count: the benchmark's per-frame work with its steady-state frames marked for an "
                 "instruction counter (scripts/count-instructions.sh)"};
    std::string size = "160x120", method = "window", flow = "default";
    int frames = 0;
    app.add_option("--size", size, "Frame size WxH")->capture_default_str();
    app.add_option("--method", method, "window (SpeedEngine::push, window mode) or dis (OpenCV DIS ULTRAFAST)")
        ->capture_default_str()
        ->check(CLI::IsMember({"window", "dis"}));
    app.add_option("--flow", flow, "Window mode's flow evaluation: patch, dense or the engine's default")
        ->capture_default_str()
        ->check(CLI::IsMember({"default", "patch", "dense"}));
    app.add_option("--frames", frames, "Count at most this many steady-state frames (0: all of the gesture's)")
        ->capture_default_str()
        ->check(CLI::Range(0, 1000));
    CLI11_PARSE(app, argc, argv);
    int width = 0, height = 0;
    if (std::sscanf(size.c_str(), "%dx%d", &width, &height) != 2 || width < 16 || height < 12 ||
        width > algo::kMaxWidth || height > algo::kMaxHeight) {
        std::fprintf(stderr, "easecam_count: --size %s: expected WxH within 16x12..%dx%d\n", size.c_str(),
                     algo::kMaxWidth, algo::kMaxHeight);
        return 2;
    }
    const synth::Gesture g = synth::render_gesture(bench::bench_gesture_spec(width, height));
    const int counted = method == "window" ? count_window(g, frames, flow) : count_dis(g, frames);
    if (counted <= 0) return 1;
    // scripts/count-instructions.sh reads this line.
    std::printf("counted: %d frames, method %s, flow %s, %dx%d, %zu frames rendered, callgrind requests %s\n",
                counted, method.c_str(), method == "window" ? flow.c_str() : "-", width, height, g.frames.size(),
                EASECAM_HAVE_CALLGRIND ? "built in" : "absent");
    return 0;
}
