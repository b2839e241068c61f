// The take state machine under a fake clock: every transition of a day on set, long press,
// presses while busy, maximum length, short takes, camera loss and storage errors with recovery.
// Also the LED patterns it shows.
#include <string>
#include <vector>

#include "led_pattern.h"
#include "take_machine.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::firmware;
using easecam::hal::kNsPerMs;

namespace {

class FakeEffects final : public TakeEffects {
public:
    std::vector<std::string> log;
    int frames = 0;
    bool storage_full = false;
    bool write_fails = false;
    bool camera_back = false;
    int rejects = 0;
    LedPattern led = LedPattern::kOff;
    State state = State::kIdle;

    Status begin_take(int64_t) override {
        if (storage_full) return make_error("storage full: no room");
        log.push_back("begin");
        frames = 0;
        return {};
    }
    Status record_frame(const hal::CameraFrame&) override {
        if (write_fails) return make_error("write failed");
        ++frames;
        return {};
    }
    void end_take(StopReason r, int64_t) override { log.push_back(std::string("end ") + stop_reason_name(r)); }
    void discard_take(const std::string&) override { log.push_back("discard"); }
    Status reject_last_take() override {
        ++rejects;
        return {};
    }
    Status recover(ErrorKind k) override {
        if (k == ErrorKind::kStorage && storage_full) return make_error("storage full: still");
        if (k == ErrorKind::kCamera && !camera_back) return make_error("no camera");
        return {};
    }
    void show(LedPattern p, int64_t) override { led = p; }
    void state_changed(State s, ErrorKind, const std::string&) override { state = s; }
};

hal::CameraFrame frame_at(int64_t t) {
    hal::CameraFrame f;
    f.timestamp_ns = t;
    return f;
}

}  // namespace

TEST_GROUP(TakeMachine) {
    FakeEffects fx;
    MachineConfig cfg;
    int64_t now = 1000 * kNsPerMs;
    void setup() override {
        cfg.long_press_ns = 1500 * kNsPerMs;
        cfg.max_frames = 50;
        cfg.min_frames = 10;
        cfg.retry_ns = 2000 * kNsPerMs;
    }
    void press(TakeMachine& m, int64_t hold_ms = 100) {
        m.on_button({true, now});
        for (int64_t t = 0; t < hold_ms; t += 10) {
            now += 10 * kNsPerMs;
            m.tick(now);
        }
        m.on_button({false, now});
    }
    void frames(TakeMachine& m, int n) {
        for (int i = 0; i < n; ++i) {
            now += 33 * kNsPerMs;
            m.tick(now);
            m.on_frame(frame_at(now));
        }
    }
};

TEST(TakeMachine, ADayWithTheDevice) {
    TakeMachine m(cfg, fx);
    m.start(now);
    CHECK(m.state() == State::kIdle);
    press(m);  // short press: start
    CHECK(m.state() == State::kRecording);
    CHECK(fx.led == LedPattern::kOn);
    frames(m, 30);
    CHECK_EQUAL(30, fx.frames);
    m.on_button({true, now});  // press down stops at once
    CHECK(m.state() == State::kAnalysing);
    CHECK(fx.led == LedPattern::kBlink);
    CHECK_EQUAL(std::string("end button"), fx.log.back());
    m.on_button({false, now + 80 * kNsPerMs});  // its release does nothing
    frames(m, 5);                                // frames while analysing are not recorded
    CHECK_EQUAL(30, fx.frames);
    m.on_analysis_done({}, true, now);
    CHECK(m.state() == State::kIdle);
    CHECK(fx.led == LedPattern::kStored);
}

TEST(TakeMachine, ATakeWithNoGestureIsStoredWithItsOwnSignal) {
    TakeMachine m(cfg, fx);
    m.start(now);
    press(m);  // start
    frames(m, 30);
    m.on_button({true, now});  // press down stops at once
    CHECK(m.state() == State::kAnalysing);
    m.on_analysis_done({}, false, now);
    CHECK(m.state() == State::kIdle);
    CHECK(fx.led == LedPattern::kNoGesture);
}

TEST(TakeMachine, LongPressWhileIdleRejectsTheLastTake) {
    TakeMachine m(cfg, fx);
    m.start(now);
    m.on_button({true, now});
    now += 1400 * kNsPerMs;
    m.tick(now);
    CHECK_EQUAL(0, fx.rejects);
    CHECK_EQUAL(now + 100 * kNsPerMs, m.next_deadline_ns());
    now += 100 * kNsPerMs;
    m.tick(now);
    CHECK_EQUAL(1, fx.rejects);
    CHECK(fx.led == LedPattern::kRejected);
    now += 500 * kNsPerMs;
    m.on_button({false, now});  // the release after a long press starts nothing
    CHECK(m.state() == State::kIdle);
    CHECK_EQUAL(0u, fx.log.size());
}

TEST(TakeMachine, PressesWhileAnalysingAreIgnored) {
    TakeMachine m(cfg, fx);
    m.start(now);
    press(m);
    frames(m, 20);
    press(m);
    CHECK(m.state() == State::kAnalysing);
    press(m);
    press(m, 2000);  // not even a long press counts
    CHECK(m.state() == State::kAnalysing);
    CHECK_EQUAL(0, fx.rejects);
    CHECK_EQUAL(2u, fx.log.size());
}

TEST(TakeMachine, MaximumLengthEndsTheTake) {
    TakeMachine m(cfg, fx);
    m.start(now);
    press(m);
    frames(m, 60);
    CHECK(m.state() == State::kAnalysing);
    CHECK_EQUAL(50, fx.frames);
    CHECK_EQUAL(std::string("end max_length"), fx.log.back());
}

TEST(TakeMachine, ShortTakeIsDiscarded) {
    TakeMachine m(cfg, fx);
    m.start(now);
    press(m);
    frames(m, 3);
    press(m);
    CHECK(m.state() == State::kIdle);
    CHECK_EQUAL(std::string("discard"), fx.log.back());
    CHECK(fx.led == LedPattern::kOff);
}

TEST(TakeMachine, StorageFullIsAnErrorThatClearsWhenSpaceReturns) {
    TakeMachine m(cfg, fx);
    m.start(now);
    fx.storage_full = true;
    press(m);
    CHECK(m.state() == State::kError);
    CHECK(m.error() == ErrorKind::kStorage);
    CHECK(fx.led == LedPattern::kErrorStorage);
    CHECK(m.error_message().find("storage full") != std::string::npos);
    now += 2100 * kNsPerMs;
    m.tick(now);
    CHECK(m.state() == State::kError);  // still full at the retry
    fx.storage_full = false;            // the host pulled and deleted takes
    now += 2100 * kNsPerMs;
    m.tick(now);
    CHECK(m.state() == State::kIdle);
    CHECK(fx.led == LedPattern::kOff);
    press(m);
    CHECK(m.state() == State::kRecording);
}

TEST(TakeMachine, WriteFailureDropsTheTakeAndShowsTheError) {
    TakeMachine m(cfg, fx);
    m.start(now);
    press(m);
    frames(m, 5);
    fx.write_fails = true;
    frames(m, 1);
    CHECK(m.state() == State::kError);
    CHECK_EQUAL(std::string("discard"), fx.log.back());
}

TEST(TakeMachine, CameraLostMidTakeKeepsTheTakeThenErrorsUntilBack) {
    TakeMachine m(cfg, fx);
    m.start(now);
    press(m);
    frames(m, 20);
    m.on_camera_ended(true, "/dev/video0 vanished", now);
    CHECK(m.state() == State::kAnalysing);
    CHECK_EQUAL(std::string("end camera_lost"), fx.log.back());
    m.on_analysis_done({}, true, now);
    CHECK(m.state() == State::kError);
    CHECK(m.error() == ErrorKind::kCamera);
    CHECK(m.error_message().find("vanished") != std::string::npos);
    CHECK(fx.led == LedPattern::kErrorCamera);
    press(m);  // no take without a camera
    CHECK(m.state() == State::kError);
    fx.camera_back = true;
    now += 2500 * kNsPerMs;
    m.tick(now);
    CHECK(m.state() == State::kIdle);
    CHECK_TRUE(m.camera_available());
}

// A press in the camera error recovers at once when the camera is back, and the camera then
// counts as available: the next press records (it used to stay "not available").
TEST(TakeMachine, PressInCameraErrorRecoversTheCamera) {
    TakeMachine m(cfg, fx);
    m.start(now);
    m.on_camera_ended(true, "/dev/video0 vanished", now);
    CHECK(m.state() == State::kError);
    fx.camera_back = true;
    press(m);
    CHECK(m.state() == State::kIdle);
    CHECK_TRUE(m.camera_available());
    press(m);
    CHECK(m.state() == State::kRecording);
}

TEST(TakeMachine, EndOfARecordingIsNoError) {
    TakeMachine m(cfg, fx);
    m.start(now);
    press(m);
    frames(m, 20);
    m.on_camera_ended(false, "end of recording", now);
    CHECK_EQUAL(std::string("end camera_end"), fx.log.back());
    m.on_analysis_done({}, true, now);
    CHECK(m.state() == State::kIdle);
    press(m);
    CHECK(m.state() == State::kIdle);  // nothing left to record
}

TEST(TakeMachine, HostCanStartAndStop) {
    TakeMachine m(cfg, fx);
    m.start(now);
    CHECK_FALSE(m.request_stop(now).ok());
    CHECK(m.request_start(now).ok());
    CHECK(m.state() == State::kRecording);
    CHECK_FALSE(m.request_start(now).ok());
    frames(m, 12);
    CHECK(m.request_stop(now).ok());
    CHECK_EQUAL(std::string("end host"), fx.log.back());
    CHECK_FALSE(m.request_start(now).ok());  // busy analysing
}

TEST(TakeMachine, AnalysisFailureIsAStorageError) {
    TakeMachine m(cfg, fx);
    m.start(now);
    press(m);
    frames(m, 12);
    press(m);
    m.on_analysis_done(make_error("cannot commit: No space left on device"), false, now);
    CHECK(m.state() == State::kError);
    CHECK(m.error() == ErrorKind::kStorage);
}

TEST_GROUP(LedPatterns){};

TEST(LedPatterns, BlinkAndOneShotPatterns) {
    int64_t until = 0;
    CHECK_TRUE(LedDriver::level_at(LedPattern::kBlink, 0, until));
    CHECK_EQUAL(125 * kNsPerMs, until);
    CHECK_FALSE(LedDriver::level_at(LedPattern::kBlink, 130 * kNsPerMs, until));
    CHECK_TRUE(LedDriver::level_at(LedPattern::kBlink, 260 * kNsPerMs, until));
    CHECK_FALSE(LedDriver::level_at(LedPattern::kStored, 5000 * kNsPerMs, until));
    CHECK_EQUAL(hal::kNever, until);
    CHECK_TRUE(LedDriver::level_at(LedPattern::kOn, 5000 * kNsPerMs, until));
    CHECK_EQUAL(hal::kNever, until);
    // Two flashes every two seconds for the camera error.
    int flashes = 0;
    bool was = false;
    for (int64_t t = 0; t < 2000 * kNsPerMs; t += 10 * kNsPerMs) {
        const bool on = LedDriver::level_at(LedPattern::kErrorCamera, t, until);
        flashes += on && !was;
        was = on;
    }
    CHECK_EQUAL(2, flashes);
    // No gesture: two slow flashes, then off for ever (unlike three quick ones for a stored take).
    flashes = 0;
    was = false;
    int64_t lit_ns = 0;
    for (int64_t t = 0; t < 5000 * kNsPerMs; t += 10 * kNsPerMs) {
        const bool on = LedDriver::level_at(LedPattern::kNoGesture, t, until);
        flashes += on && !was;
        lit_ns += on ? 10 * kNsPerMs : 0;
        was = on;
    }
    CHECK_EQUAL(2, flashes);
    CHECK_EQUAL(800 * kNsPerMs, lit_ns);
    CHECK_EQUAL(hal::kNever, until);
}

TEST(LedPatterns, DriverSetsTheLedOnlyOnChanges) {
    hal::SimLed led;
    LedDriver d(&led);
    d.set(LedPattern::kBlink, 0);
    CHECK_TRUE(led.on());
    CHECK_EQUAL(125 * kNsPerMs, d.next_change_ns());
    d.update(50 * kNsPerMs);
    CHECK_EQUAL(1, led.changes());
    d.update(125 * kNsPerMs);
    CHECK_FALSE(led.on());
    d.set(LedPattern::kOn, 200 * kNsPerMs);
    CHECK_TRUE(led.on());
    CHECK_EQUAL(hal::kNever, d.next_change_ns());
}
