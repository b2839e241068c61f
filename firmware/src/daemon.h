// easecamd: one poll() loop over the camera, the button, the link, the analysis worker, signals
// and timers, driving the take state machine (docs/architecture.md). Hardware and simulation
// differ only in the backends chosen by the configuration (backends.h) and in the clock: the
// fast simulation runs on a virtual clock that jumps to the next frame or timer, so a recording
// plays as fast as it is analysed and every run is the same.
#pragma once

#include <array>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "backends.h"
#include "config.h"
#include "device_link.h"
#include "easecam/algo/analysis.h"
#include "easecam/common/band_workers.h"
#include "easecam/common/fd.h"
#include "easecam/common/take_store.h"
#include "easecam/hal/button.h"
#include "easecam/hal/camera.h"
#include "easecam/hal/clock.h"
#include "easecam/hal/gpio.h"
#include "easecam/hal/led.h"
#include "easecam/hal/link.h"
#include "easecam/hal/recorded_camera.h"
#include "easecam/hal/scripted_button.h"
#include "led_pattern.h"
#include "take_machine.h"

namespace easecam::firmware {

// Called around the handling of each camera frame (tests measure the per-frame path with it).
class FrameProbe {
public:
    virtual void before_frame() = 0;
    virtual void after_frame(State before, State after, int32_t take_frames) = 0;

protected:
    ~FrameProbe() = default;
};

struct RunOptions {
    bool sim = false;   // exit once the recording and the button script are done ...
    bool stay = false;  // ... unless told to stay and serve the link
    std::string version = "0";
    // Not empty: the saved settings failed at start (this says why) and `config` holds the
    // last working ones; shown on the LED, in the log and in what the link reports.
    std::string settings_fallback;
    FrameProbe* probe = nullptr;
    hal::GpioSys* gpio = nullptr;  // GPIO lines through this instead of libgpiod (tests)
    // Tests: builds the camera in place of camera.backend (fault injection: drops, stalls, wrong
    // frames, a device that vanishes). As for a recording, the end of its stream ends the
    // simulation; a failing next_frame() is the device lost. It gets the daemon's clock.
    CameraFactory camera_factory;
};

class Daemon final : private TakeEffects, public DeviceControl {
public:
    // With the configuration's sources, so that `easecam config set` can save changes ...
    static Expected<std::unique_ptr<Daemon>> create(ConfigStack config, const RunOptions& run);
    // ... or a configuration given whole, which cannot.
    static Expected<std::unique_ptr<Daemon>> create(const Config& config, const RunOptions& run);
    ~Daemon();
    Daemon(const Daemon&) = delete;
    Daemon& operator=(const Daemon&) = delete;

    // Runs until a signal (or, simulating, until done). Returns the exit code: 0, or 1 when it
    // ends in an error state.
    int run();

    // DeviceControl (the link's view).
    const DeviceStatus& status() const override { return status_; }
    const Config& config() const override { return config_; }
    const Config& saved_config() const override { return stack_.config(); }
    std::vector<Setting> settings_not_in_force() const override { return stack_.saved_but_not_in_force(); }
    ConfigSetResult set_config(std::string_view key, std::string_view value) override;
    store::TakeStore* store() override { return store_ ? &*store_ : nullptr; }
    Status request_start() override { return machine_.request_start(clock_->now_ns()); }
    Status request_stop() override { return machine_.request_stop(clock_->now_ns()); }
    int64_t now_ns() const override { return clock_->now_ns(); }

    const hal::PtyLink* pty() const { return pty_; }

private:
    Daemon(ConfigStack config, const RunOptions& run);
    Status init();

    // TakeEffects.
    Status begin_take(int64_t now_ns) override;
    Status record_frame(const hal::CameraFrame& frame) override;
    void end_take(StopReason reason, int64_t now_ns) override;
    void discard_take(const std::string& why) override;
    Status reject_last_take() override;
    Status recover(ErrorKind kind) override;
    void show(LedPattern pattern, int64_t now_ns) override;
    void state_changed(State state, ErrorKind error, const std::string& detail) override;

    // Opens, and closes again, the button and recording a start with `next` would open that
    // are not open now: a change over the link that names one that cannot work is refused.
    Status try_inputs_of(const Config& next) const;
    Status open_camera();
    Status open_store();
    uint64_t take_reserve_bytes() const;
    void pump_camera(int64_t now_ns);
    void advance_to(int64_t t_ns);
    void step(int64_t t_ns);
    int64_t next_deadline_ns() const;
    void read_button(int64_t now_ns);
    void serve_button_now();
    void serve_link(short revents);
    void deliver_analysis();
    bool simulation_done() const;
    Expected<store::TakeId> run_analysis();
    void worker_main();

    ConfigStack stack_;
    Config config_;  // in force: the stack's, but keys that need a restart keep their start-up values
    RunOptions run_;
    std::unique_ptr<hal::Clock> clock_;
    hal::ManualClock* virtual_clock_ = nullptr;  // the fast simulation's clock

    std::unique_ptr<hal::Camera> camera_;
    bool camera_ends_with_file_ = false;         // its end is the end of the file, not a lost device
    bool camera_plays_configured_file_ = false;  // camera.frames: failing to open it will not heal
    hal::StreamFormat format_;
    bool camera_running_ = false;
    bool camera_finished_ = false;  // a recording played to its end

    std::unique_ptr<hal::Button> button_;
    hal::Debouncer debouncer_;

    std::unique_ptr<hal::StatusLed> led_;
    LedDriver led_driver_{nullptr};

    std::unique_ptr<hal::Link> link_;
    hal::PtyLink* pty_ = nullptr;
    std::unique_ptr<LinkHandler> handler_;
    std::array<uint8_t, 4096> link_buffer_{};

    std::optional<store::TakeStore> store_;
    std::string store_error_;

    // The engine's threads (analysis.threads), started once; declared before the engine that
    // borrows them, so they outlive it.
    std::unique_ptr<BandWorkers> band_workers_;
    // The dense evaluation's storage, made when a take first needs it (outlives the engine).
    std::unique_ptr<algo::DenseFlowStorage> dense_storage_;
    // Allocated once at start-up: the engine is several MB.
    std::unique_ptr<algo::SpeedEngine> engine_;
    std::unique_ptr<algo::TakeAnalysis> analysis_;
    algo::AnalysisConfig take_config_;

    // The take being recorded.
    std::optional<store::TakeWriter> writer_;
    store::TakeMeta meta_;
    std::vector<uint8_t> packed_luma_;  // rows of a strided frame, made contiguous
    static constexpr std::size_t kMaxDropEvents = 256;
    std::array<store::DropEvent, kMaxDropEvents> drop_events_{};
    std::size_t drop_event_count_ = 0;
    int32_t drops_ = 0;
    bool have_sequence_ = false;
    uint32_t last_sequence_ = 0;
    int64_t first_frame_ns_ = 0;
    int64_t last_frame_ns_ = 0;
    int32_t take_frames_ = 0;

    // Analysis: on a worker thread, or inline in the fast simulation (deterministic).
    bool inline_analysis_ = false;
    std::thread worker_;
    std::mutex mutex_;
    std::condition_variable wake_;
    bool job_requested_ = false;
    bool job_done_ = false;
    bool worker_quit_ = false;
    std::optional<Expected<store::TakeId>> job_result_;
    UniqueFd job_fd_;

    UniqueFd signal_fd_;
    bool quit_ = false;
    bool shutting_down_ = false;
    int64_t watchdog_period_ns_ = 0;
    int64_t watchdog_due_ns_ = hal::kNever;
    hal::MonotonicClock wall_;

    DeviceStatus status_;
    TakeMachine machine_;
};

}  // namespace easecam::firmware
