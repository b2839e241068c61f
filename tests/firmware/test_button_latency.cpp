// The button is served promptly while the camera delivers frames: easecamd on a real-time
// recorded camera whose frames each take longer than a frame period (a loaded board, or the
// kernel-in-the-loop tier under emulation), so the camera always has the next frame ready, and a
// GPIO line whose edges arrive as the kernel delivers them: queued with their own timestamps,
// a whole click at once when the daemon was busy for longer than the click.
// Before the fix, such a click was read only after a turn of up to 8 frames and the debouncer,
// judging by the time it read the edges, dropped press + release as a glitch: the stop came
// late or never (the kernel tier's flaky stop).
#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <deque>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "daemon.h"
#include "easecam/common/fd.h"
#include "easecam/common/log.h"
#include "easecam/common/take_store.h"
#include "easecam/common/y4m.h"
#include "easecam/hal/clock.h"
#include "easecam/hal/gpio.h"
#include "support/scratch_dir.h"
#include "support/gesture_y4m.h"
#include "support/synth.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::firmware;

namespace {

// One input line, edges queued with timestamps; the descriptor is readable while any wait.
class QueuedGpio final : public hal::GpioSys {
public:
    QueuedGpio() : fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {}
    int request_input(const std::string&, unsigned, const char*, bool, bool) override { return 0; }
    int request_output(const std::string&, unsigned, const char*, bool, int) override { return errno = ENODEV, -1; }
    int event_fd(int) override { return fd_.get(); }
    int read_events(int, Event* out, unsigned max) override {
        unsigned n = 0;
        while (n < max && !pending_.empty()) {
            out[n++] = pending_.front();
            pending_.pop_front();
        }
        if (pending_.empty()) {
            uint64_t v = 0;
            (void)!::read(fd_.get(), &v, sizeof v);
        }
        if (n > 0) frames_at_read.push_back(frames_handled);
        if (n == 0) return errno = EAGAIN, -1;
        return static_cast<int>(n);
    }
    int get_value(int) override { return 0; }  // released
    int set_value(int, int) override { return 0; }
    void release(int) override {}

    // A click that ended `ago_ms` ago after `held_ms` (what the kernel queued meanwhile).
    void click(int held_ms, int ago_ms) {
        const int64_t now = clock_.now_ns();
        pending_.push_back({true, now - int64_t{ago_ms + held_ms} * hal::kNsPerMs});
        pending_.push_back({false, now - int64_t{ago_ms} * hal::kNsPerMs});
        const uint64_t one = 1;
        (void)!::write(fd_.get(), &one, sizeof one);
        frames_at_click.push_back(frames_handled);
    }

    long frames_handled = 0;
    std::vector<long> frames_at_click, frames_at_read;

private:
    UniqueFd fd_;
    std::deque<Event> pending_;
    hal::MonotonicClock clock_;
};

// Clicks to start once idle, and to stop at take frame `stop_at`; every recorded frame costs
// `frame_ms` (more than the 33 ms frame period: the camera is always ahead).
class SlowFrames final : public FrameProbe {
public:
    SlowFrames(QueuedGpio& gpio, int stop_at, int frame_ms) : gpio_(gpio), stop_at_(stop_at), frame_ms_(frame_ms) {}
    void before_frame() override {
        if (recording_) std::this_thread::sleep_for(std::chrono::milliseconds(frame_ms_));
    }
    void after_frame(State, State after, int32_t take_frames) override {
        ++gpio_.frames_handled;
        recording_ = after == State::kRecording;
        if (!started_ && after == State::kIdle && gpio_.frames_handled >= 3) {
            started_ = true;
            gpio_.click(100, 30);
        }
        if (recording_ && !stopped_ && take_frames == stop_at_) {
            stopped_ = true;
            gpio_.click(100, 30);
        }
    }

private:
    QueuedGpio& gpio_;
    int stop_at_, frame_ms_;
    bool recording_ = false, started_ = false, stopped_ = false;
};

}  // namespace

TEST_GROUP(ButtonLatency){};

TEST(ButtonLatency, ClicksAreServedBeforeTheNextFrameWhileFramesAreSlow) {
    test::ScratchDir dir("easecam-button");
    synth::GestureSpec spec;
    spec.rest_before = 10;
    spec.move_frames = 20;
    spec.rest_after = 20;
    const synth::Gesture seq = synth::render_gesture(spec);
    CHECK(synth::write_gesture_y4m(dir / "g.y4m", seq).ok());

    Config c;
    for (auto [k, v] : {std::pair<const char*, std::string>{"camera.backend", "recorded"},
                        {"camera.frames", dir / "g.y4m"},
                        {"camera.realtime", "true"},
                        {"button.backend", "gpio"},
                        {"led.backend", "none"},
                        {"link.backend", "none"},
                        {"store.path", dir / "store"},
                        {"store.min_free_mb", "0"},
                        {"log.level", "warning"}})
        CHECK_TRUE_TEXT(apply_setting(c, k, v).ok(), k);

    constexpr int kStopAt = 15;
    QueuedGpio gpio;
    SlowFrames probe(gpio, kStopAt, 45);
    RunOptions run;
    run.sim = true;  // ends once the recording has played and the take is stored
    run.probe = &probe;
    run.gpio = &gpio;
    int rc = -1;
    {
        auto daemon = Daemon::create(c, run);
        CHECK_TRUE_TEXT(daemon.ok(), daemon.ok() ? "" : daemon.error().message.c_str());
        rc = daemon.value()->run();
    }
    log::set_level(log::Level::kInfo);
    CHECK_EQUAL(0, rc);

    // Both clicks were read before the daemon handled another frame.
    CHECK_EQUAL(2u, gpio.frames_at_click.size());
    CHECK_EQUAL(2u, gpio.frames_at_read.size());
    for (std::size_t i = 0; i < gpio.frames_at_read.size() && i < gpio.frames_at_click.size(); ++i)
        CHECK_EQUAL(gpio.frames_at_click[i], gpio.frames_at_read[i]);

    // The stop click ended the take right there.
    auto store = store::TakeStore::open(dir / "store", {.read_only = true});
    CHECK_TRUE_TEXT(store.ok(), store.ok() ? "" : store.error().message.c_str());
    auto take = store->read(1, store::Verify::kAll);
    CHECK_TRUE_TEXT(take.ok(), take.ok() ? "" : take.error().message.c_str());
    STRCMP_EQUAL("button", take->meta.stop_reason.c_str());
    CHECK_EQUAL(kStopAt, take->meta.frames);
}
