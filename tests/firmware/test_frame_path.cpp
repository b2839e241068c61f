// The per-frame path of easecamd allocates nothing once a take has started: the real daemon
// runs a simulated take (with injected drops, so the drop bookkeeping runs too) under a counting
// allocator, and every frame between the take's second frame and its end is checked.
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "daemon.h"
#include "easecam/common/log.h"
#include "easecam/common/take_store.h"
#include "easecam/common/y4m.h"
#include "support/scratch_dir.h"
#include "support/gesture_y4m.h"
#include "support/synth.h"

#include <CppUTest/TestHarness.h>
#include <CppUTest/TestMemoryAllocator.h>

using namespace easecam;
using namespace easecam::firmware;

namespace {

// Counts operator new / new[] calls and hands them to the allocator it replaced.
class CountingAllocator final : public TestMemoryAllocator {
public:
    explicit CountingAllocator(TestMemoryAllocator* real)
        : TestMemoryAllocator(real->name(), real->alloc_name(), real->free_name()), real_(real) {}
    char* alloc_memory(size_t size, const char* file, size_t line) override {
        ++count;
        return real_->alloc_memory(size, file, line);
    }
    void free_memory(char* memory, size_t size, const char* file, size_t line) override {
        real_->free_memory(memory, size, file, line);
    }
    TestMemoryAllocator* actualAllocator() override { return real_->actualAllocator(); }
    long count = 0;

private:
    TestMemoryAllocator* real_;
};

class Probe final : public FrameProbe {
public:
    explicit Probe(CountingAllocator& counter) : counter_(counter) {}
    void before_frame() override { start_ = counter_.count; }
    void after_frame(State before, State after, int32_t take_frames) override {
        if (before == State::kRecording && after == State::kRecording && take_frames >= 2) {
            ++frames_checked;
            allocations += counter_.count - start_;
        }
    }
    long frames_checked = 0;
    long allocations = 0;

private:
    CountingAllocator& counter_;
    long start_ = 0;
};

}  // namespace

TEST_GROUP(FramePath){};

TEST(FramePath, NoAllocationPerFrameDuringATake) {
    test::ScratchDir dir("easecam-framepath");
    // A gesture recording and a script that records almost all of it.
    synth::GestureSpec spec;
    const synth::Gesture seq = synth::render_gesture(spec);
    CHECK(synth::write_gesture_y4m(dir / "g.y4m", seq).ok());
    test::spit(dir / "b.btn", "f0 press\nf1 release\n");

    Config c;
    for (auto [k, v] : {std::pair<const char*, std::string>{"camera.backend", "recorded"},
                        {"camera.frames", dir / "g.y4m"},
                        {"camera.drop", "40,41,60"},
                        {"button.backend", "script"},
                        {"button.script", dir / "b.btn"},
                        {"led.backend", "sim"},
                        {"link.backend", "none"},
                        {"store.path", dir / "store"},
                        {"store.min_free_mb", "0"},
                        {"log.level", "warning"}})
        CHECK_TRUE_TEXT(apply_setting(c, k, v).ok(), k);

    CountingAllocator counter(getCurrentNewAllocator());
    TestMemoryAllocator* saved_array = getCurrentNewArrayAllocator();
    Probe probe(counter);
    RunOptions run;
    run.sim = true;
    run.probe = &probe;
    int rc = -1;
    {
        auto daemon = Daemon::create(c, run);
        CHECK_TRUE_TEXT(daemon.ok(), daemon.ok() ? "" : daemon.error().message.c_str());
        TestMemoryAllocator* saved = getCurrentNewAllocator();
        setCurrentNewAllocator(&counter);
        setCurrentNewArrayAllocator(&counter);
        rc = daemon.value()->run();
        setCurrentNewAllocator(saved);
        setCurrentNewArrayAllocator(saved_array);
    }
    log::set_level(log::Level::kInfo);
    CHECK_EQUAL(0, rc);
    CHECK(counter.count > 0);  // the counter does see the daemon's allocations (analysis, storing)
    CHECK_TRUE_TEXT(probe.frames_checked > 50, std::to_string(probe.frames_checked).c_str());
    LONGS_EQUAL(0, probe.allocations);
    auto store = store::TakeStore::open(dir / "store", {.read_only = true});
    auto take = store->read(1, store::Verify::kAll);
    CHECK_TRUE_TEXT(take.ok(), take.ok() ? "" : take.error().message.c_str());
    CHECK_EQUAL(3, take->meta.drops);
    CHECK_EQUAL(2u, take->meta.drop_events.size());
    UT_PRINT(("per-frame path: " + std::to_string(probe.frames_checked) + " recorded frames, 0 allocations").c_str());
}
