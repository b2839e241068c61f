// No heap in algo/: every malloc (and so every operator new, which calls it) made between engine
// set-up and teardown of 300 frames is counted, and the per-frame calls must make none.
//
// The counter interposes malloc/calloc/realloc/free in this executable and forwards to glibc's
// __libc_* entry points. AddressSanitizer owns malloc itself, so under ASan this test skips with
// a message (the native build in CI runs it); `nm -u` on the library (scripts/
// check-algo-purity.sh) proves the same thing statically for every build.
#include <atomic>
#include <cstddef>
#include <cstdio>
#include <memory>
#include <vector>

#include "easecam/algo/analysis.h"
#include "easecam/algo/engine.h"
#include "easecam/common/band_workers.h"
#include "easecam/common/y4m.h"
#include "support/synth.h"

#include <CppUTest/TestHarness.h>

#if defined(__SANITIZE_ADDRESS__)
#define EASECAM_COUNT_MALLOC 0
#else
#define EASECAM_COUNT_MALLOC 1
#endif

namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_allocations{0};
}  // namespace

#if EASECAM_COUNT_MALLOC
extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void __libc_free(void*);

void* malloc(size_t n) {
    if (g_armed.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
    return __libc_malloc(n);
}
void* calloc(size_t a, size_t b) {
    if (g_armed.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
    return __libc_calloc(a, b);
}
void* realloc(void* p, size_t n) {
    if (g_armed.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
    return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
}
#endif

using namespace easecam;
using namespace easecam::algo;

TEST_GROUP(NoHeap){};

TEST(NoHeap, CounterSeesAnAllocation) {
#if EASECAM_COUNT_MALLOC
    g_allocations = 0;
    g_armed = true;
    void* p = malloc(16);
    g_armed = false;
    free(p);
    CHECK_EQUAL(1L, g_allocations.load());
#else
    std::printf("\n  SKIPPED: malloc counting is not possible under AddressSanitizer (native build runs it)\n");
#endif
}

TEST(NoHeap, ThreeHundredFramesAllocateNothing) {
#if EASECAM_COUNT_MALLOC
    // Frames and engine are made before counting starts: that is the caller's set-up.
    synth::GestureSpec spec;
    spec.rest_before = 40;
    spec.move_frames = 220;
    spec.rest_after = 44;
    spec.dx = 80;
    const synth::Gesture g = synth::render_gesture(spec);
    auto engine = std::make_unique<SpeedEngine>();
    auto analysis = std::make_unique<TakeAnalysis>();
    media::MemoryFrameSource source(g.width, g.height);
    for (const auto& f : g.frames) source.add(f);
    AnalysisConfig config;
    config.engine.width = g.width;
    config.engine.height = g.height;

    g_allocations = 0;
    g_armed = true;
    const algo::Status configured = engine->configure(config.engine);
    const long after_setup = g_allocations.load();
    int frames = 0;
    for (const auto& f : g.frames) {
        FrameOutput o;
        if (!engine->push(GrayFrame{f.data(), g.width, g.height, g.width}, o)) break;
        ++frames;
    }
    const long per_frame = g_allocations.load() - after_setup;
    const algo::Status analysed = analyse_take(*engine, source, config, *analysis);
    const long analysis_allocs = g_allocations.load() - after_setup - per_frame;
    // The same frames with worker threads lent to the engine (started before counting).
    g_armed = false;
    BandWorkers workers(2);
    engine->set_band_runner(&workers);
    engine->reset();
    const long before_threads = g_allocations.load();
    g_armed = true;
    for (const auto& f : g.frames) {
        FrameOutput o;
        if (!engine->push(GrayFrame{f.data(), g.width, g.height, g.width}, o)) break;
    }
    const long threaded = g_allocations.load() - before_threads;
    g_armed = false;
    std::printf("\n  set-up: %ld allocations; %d frames: %ld; whole-take analysis: %ld; %d frames on 2 threads: %ld\n",
                after_setup, frames, per_frame, analysis_allocs, frames, threaded);
    CHECK_EQUAL(0L, threaded);
    CHECK(configured.is_ok());
    CHECK(analysed.is_ok());
    CHECK_EQUAL(304, frames);
    CHECK_EQUAL(0L, after_setup);
    CHECK_EQUAL(0L, per_frame);
    CHECK_EQUAL(0L, analysis_allocs);
#else
    std::printf("\n  SKIPPED: malloc counting is not possible under AddressSanitizer (native build runs it)\n");
#endif
}
