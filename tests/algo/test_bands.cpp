// The engine's bands (algo::BandRunner) change nothing but where the work runs: with worker
// threads (easecam::BandWorkers, 2 to 4 of them) or with bands run in reverse order, every
// frame's output and the final flow field equal the single-threaded ones bit for bit.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "easecam/algo/engine.h"
#include "easecam/common/band_workers.h"
#include "support/synth.h"
#include "support/engine_with_dense.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::algo;

namespace {

// Runs the bands one after another, last first: any dependence on order would show.
class ReverseBands final : public BandRunner {
public:
    void run(int bands, Job job, void* context) override {
        for (int b = bands - 1; b >= 0; --b) job(context, b);
        ++runs;
    }
    int concurrency() const override { return 3; }
    int runs = 0;
};

struct Run {
    std::vector<FrameOutput> outputs;
    std::vector<int32_t> flow;  // u, v, uncertainty of the last frame inside last_region()
};

Run run_engine(const synth::Gesture& g, FlowEvaluation evaluation, BandRunner* runner) {
    test::EngineWithDense engine;
    EngineConfig config;
    config.width = g.width;
    config.height = g.height;
    config.flow.evaluation = evaluation;
    CHECK(engine->configure(config).is_ok());
    engine->set_band_runner(runner);
    Run r;
    for (const auto& f : g.frames) {
        FrameOutput o;
        CHECK(engine->push(GrayFrame{f.data(), g.width, g.height, g.width}, o).is_ok());
        r.outputs.push_back(o);
    }
    const FlowField flow = engine->flow();
    const Rect box = engine->last_region();
    for (int y = box.y; y < box.y + box.h; ++y)
        for (int x = box.x; x < box.x + box.w; ++x) {
            r.flow.push_back(flow.u_q8.at(x, y));
            r.flow.push_back(flow.v_q8.at(x, y));
            r.flow.push_back(flow.uncertainty_q8.at(x, y));
        }
    return r;
}

void check_same(const Run& a, const Run& b, const char* what) {
    CHECK_EQUAL(a.outputs.size(), b.outputs.size());
    for (std::size_t i = 0; i < a.outputs.size(); ++i) {
        const FrameOutput &x = a.outputs[i], &y = b.outputs[i];
        const bool same = x.has_speed == y.has_speed && x.frame == y.frame && x.speed_q8 == y.speed_q8 &&
                          x.marker.x_q8 == y.marker.x_q8 && x.marker.y_q8 == y.marker.y_q8 &&
                          x.window.x == y.window.x && x.window.y == y.window.y && x.marker_placed == y.marker_placed &&
                          x.marker_flow.u_q8 == y.marker_flow.u_q8 && x.marker_flow.v_q8 == y.marker_flow.v_q8 &&
                          x.reliable_permille == y.reliable_permille;
        if (!same) FAIL((std::string(what) + ": frame " + std::to_string(i) + " differs").c_str());
    }
    CHECK_TEXT(a.flow == b.flow, what);
}

synth::Gesture test_gesture() {
    synth::GestureSpec spec;
    spec.rest_before = 12;
    spec.move_frames = 30;
    spec.rest_after = 8;
    spec.dx = 70;
    spec.dy = -20;
    spec.noise_sigma = 1.5;
    return synth::render_gesture(spec);
}

}  // namespace

TEST_GROUP(Bands){};

TEST(Bands, WorkerThreadsGiveTheSameBitsAsOneThread) {
    const synth::Gesture g = test_gesture();
    const Run one = run_engine(g, FlowEvaluation::kPatch, nullptr);
    int moving = 0;
    for (const FrameOutput& o : one.outputs) moving += o.has_speed && o.speed_q8 > 256;
    CHECK(moving > 10);  // the gesture really moved the flow
    for (int threads : {2, 3, 4}) {
        BandWorkers workers(threads);
        CHECK_EQUAL(threads, workers.concurrency());
        check_same(one, run_engine(g, FlowEvaluation::kPatch, &workers), ("threads " + std::to_string(threads)).c_str());
    }
    ReverseBands reverse;
    check_same(one, run_engine(g, FlowEvaluation::kPatch, &reverse), "bands in reverse order");
    CHECK(reverse.runs > 100);  // the runner was really used, level by level
    std::printf("\n  %zu frames: 2, 3 and 4 threads and reversed bands equal one thread bit for bit\n", one.outputs.size());
}

TEST(Bands, OneThreadRunsInline) {
    BandWorkers one(1), clamped(0);
    CHECK_EQUAL(1, one.concurrency());
    CHECK_EQUAL(1, clamped.concurrency());
    int seen[4] = {};
    struct Ctx {
        int* seen;
    } ctx{seen};
    one.run(4, [](void* c, int band) { ++static_cast<Ctx*>(c)->seen[band]; }, &ctx);
    for (int b = 0; b < 4; ++b) CHECK_EQUAL(1, seen[b]);
}

TEST(Bands, EveryBandRunsOnceOnThePool) {
    BandWorkers workers(3);
    for (int round = 0; round < 2000; ++round) {
        int seen[7] = {};
        struct Ctx {
            int* seen;
        } ctx{seen};
        const int bands = 1 + round % 7;
        workers.run(bands, [](void* c, int band) { ++static_cast<Ctx*>(c)->seen[band]; }, &ctx);
        for (int b = 0; b < 7; ++b) CHECK_EQUAL(b < bands ? 1 : 0, seen[b]);
    }
}
