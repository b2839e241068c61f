// The seam between easecamd and the serial protocol's device side (docs/protocol.md): the daemon reads the
// link and hands the bytes to a LinkHandler; the handler answers through hal::Link and asks the
// firmware for what it needs through DeviceControl. make_link_handler() gives the protocol's
// handler (protocol_link.cpp); docs/architecture.md draws the chain.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "config.h"
#include "easecam/algo/engine.h"
#include "easecam/common/expected.h"
#include "easecam/common/take_store.h"
#include "easecam/hal/link.h"
#include "take_machine.h"

namespace easecam::firmware {


struct DeviceStatus {
    State state = State::kIdle;
    ErrorKind error = ErrorKind::kNone;
    std::string error_message;
    int32_t frames = 0;               // frames of the take being recorded
    int32_t live_speed_q8 = -1;       // last live speed (px/frame x 256), -1 before any
    store::TakeId last_take = 0;      // 0: none yet
    int width = 0, height = 0, fps_num = 0, fps_den = 1;  // granted camera format
};

// What became of a configuration change asked over the link.
struct ConfigSetResult {
    enum class Outcome { kDone, kUnknownKey, kBadValue, kNotOverLink, kBusy, kIoError };
    Outcome outcome = Outcome::kDone;
    std::string message;  // why not
    std::string value;    // as stored
    ConfigApply apply = ConfigApply::kRestart;
};

class DeviceControl {
public:
    virtual const DeviceStatus& status() const = 0;
    // The configuration in force, and the one a restart would use (with every saved change).
    virtual const Config& config() const = 0;
    virtual const Config& saved_config() const = 0;
    // Saved settings that are not in force because they failed at start (easecamd then runs
    // the last working settings); empty normally.
    virtual std::vector<Setting> settings_not_in_force() const { return {}; }
    // `easecam config set`: checked as the configuration file is, saved (atomically) in the
    // settings file, applied now or from the next take when the key allows it.
    virtual ConfigSetResult set_config(std::string_view key, std::string_view value) = 0;
    // The store, or nullptr while it cannot be opened (the status says why).
    virtual store::TakeStore* store() = 0;
    virtual Status request_start() = 0;
    virtual Status request_stop() = 0;
    virtual int64_t now_ns() const = 0;

protected:
    ~DeviceControl() = default;
};

class LinkHandler {
public:
    virtual ~LinkHandler() = default;
    // Bytes that arrived on the link.
    virtual void on_bytes(std::span<const uint8_t> bytes) = 0;
    // The link can take more output (called while wants_write()).
    virtual void on_writable() {}
    virtual bool wants_write() const { return false; }
    // Live speed and marker of each analysed frame of the take (per-frame path: must not allocate).
    virtual void on_live_frame(const algo::FrameOutput& /*out*/) {}
    // Every camera frame, recording or idle: `take_id` 0 and `frame` the camera's sequence
    // number when idle, else the take and its frame index. Per-frame path: must not allocate,
    // and costs next to nothing unless a live picture is due.
    virtual void on_camera_frame(const hal::CameraFrame& /*frame*/, uint32_t /*take_id*/, uint32_t /*frame_index*/) {}
    virtual void on_status(const DeviceStatus& /*status*/) {}
    virtual void on_take_stored(store::TakeId /*id*/) {}
    // A stored take changed (its rejected flag): what the link serves of it must follow.
    virtual void on_take_changed(store::TakeId /*id*/) {}
};

// The protocol's device side: ProtocolLinkHandler over LinkServer (protocol_link.cpp).
std::unique_ptr<LinkHandler> make_link_handler(DeviceControl& device, hal::Link& link);

}  // namespace easecam::firmware
