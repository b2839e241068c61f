// The take state machine (docs/architecture.md): idle -> (short press) -> recording -> (press, the
// maximum length, or the camera ending) -> analysing -> stored -> idle; a long press while idle
// marks the last take rejected; camera and storage failures put it in a visible error state it
// leaves by itself when the cause goes away.
//
// Pure logic: time comes in with the events (edge and frame timestamps, tick(now)), effects go
// out through TakeEffects. So the same code runs on the real clock, on the fast simulation's
// virtual clock and under the tests' fake clock.
#pragma once

#include <cstdint>
#include <string>

#include "easecam/common/expected.h"
#include "easecam/hal/button.h"
#include "easecam/hal/camera.h"
#include "led_pattern.h"

namespace easecam::firmware {

enum class State { kIdle, kRecording, kAnalysing, kError };
enum class ErrorKind { kNone, kCamera, kStorage, kConfig };
enum class StopReason { kButton, kMaxLength, kCameraEnd, kCameraLost, kHost, kShutdown };

const char* state_name(State s);
const char* error_kind_name(ErrorKind k);
const char* stop_reason_name(StopReason r);

class TakeEffects {
public:
    // A take starts: reserve storage, open the writer, lock exposure, reset the live engine.
    virtual Status begin_take(int64_t now_ns) = 0;
    // One frame of the take (the per-frame path: no allocation).
    virtual Status record_frame(const hal::CameraFrame& frame) = 0;
    // The take is over: analyse and store it; on_analysis_done() follows.
    virtual void end_take(StopReason reason, int64_t now_ns) = 0;
    // The take is dropped (too short, or its frames could not be written).
    virtual void discard_take(const std::string& why) = 0;
    virtual Status reject_last_take() = 0;
    // Tries to clear an error (reopen the camera, look at the free space again).
    virtual Status recover(ErrorKind kind) = 0;
    virtual void show(LedPattern pattern, int64_t now_ns) = 0;
    virtual void state_changed(State state, ErrorKind error, const std::string& detail) = 0;

protected:
    ~TakeEffects() = default;
};

struct MachineConfig {
    int64_t long_press_ns = 1500 * hal::kNsPerMs;
    int32_t max_frames = 900;
    int32_t min_frames = 10;
    int64_t retry_ns = 2 * hal::kNsPerSecond;
};

class TakeMachine {
public:
    TakeMachine(MachineConfig config, TakeEffects& effects) : config_(config), effects_(effects) {}
    // A new configuration (between takes: `easecam config set`).
    void set_config(const MachineConfig& config) { config_ = config; }

    // Initial state: idle, or an error found while starting up.
    void start(int64_t now_ns);
    void fail(ErrorKind kind, const std::string& message, int64_t now_ns);

    void on_button(const hal::ButtonEdge& edge);  // debounced
    void on_frame(const hal::CameraFrame& frame);
    // The camera stopped delivering: `lost` (device gone: an error until it is back) or the end
    // of a recording (no error; no further takes).
    void on_camera_ended(bool lost, const std::string& reason, int64_t now_ns);
    void on_camera_ready(int64_t now_ns);
    // `gesture_found`: the analysis found a gesture in the take (the LED says when it did not).
    void on_analysis_done(const Status& result, bool gesture_found, int64_t now_ns);
    // Host requests (the link's second way to trigger).
    Status request_start(int64_t now_ns);
    Status request_stop(int64_t now_ns);
    void shutdown(int64_t now_ns);

    void tick(int64_t now_ns);
    int64_t next_deadline_ns() const;
    // Only the deadlines that depend on the button (the long press), not the error retries.
    int64_t next_input_deadline_ns() const;

    State state() const { return state_; }
    ErrorKind error() const { return error_; }
    const std::string& error_message() const { return error_message_; }
    int32_t frames() const { return frames_; }
    bool camera_available() const { return camera_ok_; }
    bool button_held() const { return pressed_; }

private:
    void enter(State s, const std::string& detail, int64_t now_ns);
    void begin(int64_t now_ns, const char* how);
    void stop(StopReason reason, int64_t now_ns);
    // recover() cleared the error: back to idle, the camera usable again if it was the cause.
    void recovered(int64_t now_ns);

    MachineConfig config_;
    TakeEffects& effects_;
    State state_ = State::kIdle;
    ErrorKind error_ = ErrorKind::kNone;
    std::string error_message_;
    bool camera_ok_ = true;
    bool camera_lost_in_take_ = false;
    std::string camera_lost_reason_;
    int32_t frames_ = 0;
    // The button as the machine saw it: held since press_ns_; `consumed_` once the press has
    // done its job (stopped a take, or became a long press), so its release does nothing.
    bool pressed_ = false;
    bool consumed_ = false;
    int64_t press_ns_ = 0;
    int64_t retry_at_ = hal::kNever;
};

}  // namespace easecam::firmware
