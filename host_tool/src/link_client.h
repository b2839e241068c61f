// The host side of the link (docs/protocol.md): one request at a time, each answered or retried.
// A request waits `timeout_ms` for the answer with its id; on a timeout or a damaged frame it
// is sent again (same id, same bytes; the device answers repeats from its cache) up to
// `retries` times. HELLO is sent first and again whenever the device says it needs one (it
// restarted). Replies are copied into owned types, so nothing here points into a frame.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "easecam/common/expected.h"
#include "easecam/common/protocol/frame.h"
#include "easecam/common/protocol/messages.h"
#include "serial_port.h"

namespace easecam::host {

struct ClientOptions {
    // Per attempt, for quick requests: at most this long. Once answers have come, an attempt
    // waits a few round trips (doubling on each retry, TCP-style), so a lost frame costs
    // milliseconds, not the whole timeout; the device answers early repeats from its cache.
    int timeout_ms = 500;
    int min_timeout_ms = 20;
    int slow_timeout_ms = 5000;   // per attempt, for requests that touch the device's storage
    int retries = 6;              // attempts after the first
    uint16_t first_request_id = 0;  // 0: start at a random id (a new session never reuses ids)
    // The protocol versions HELLO offers (tests pose as an older host with protocol_max = 1).
    uint16_t protocol_min = protocol::kOldestProtocolVersion;
    uint16_t protocol_max = protocol::kProtocolVersion;
    std::function<void(const std::string&)> trace;  // --verbose: one line per event
};

// Counters of one client (shown with --verbose, checked by the fault tests).
struct LinkCounters {
    uint32_t requests = 0;
    uint32_t resends = 0;      // attempts after the first
    uint32_t timeouts = 0;
    uint32_t bad_frames = 0;   // damaged frames received
    uint32_t stale = 0;        // answers to an earlier attempt or request, dropped
    uint32_t hellos = 0;
    double srtt_ms = 0;        // smoothed round trip of answered requests
};

struct DeviceHello {
    uint16_t version = 0;
    uint16_t max_body = 0;
    std::string firmware_version;
    std::string serial;
    std::string model;
};

struct DeviceInfo {
    uint16_t protocol_version = 0;
    std::string firmware_version;
    std::string serial;
    std::string model;
    protocol::DeviceState state = protocol::DeviceState::kIdle;
    uint32_t take_count = 0;
    uint64_t storage_used_bytes = 0;
    uint64_t storage_free_bytes = 0;
    uint64_t uptime_ms = 0;
    uint32_t active_take = 0;
    uint32_t link_frames_ok = 0;
    uint32_t link_frames_bad = 0;
};

// A take as listed: the protocol's summary (its time_utc view is empty; use time_utc here).
struct TakeRow {
    protocol::TakeSummary summary;
    std::string time_utc;
    uint32_t id() const { return summary.id; }
    bool rejected() const { return summary.flags & protocol::kTakeRejected; }
};

struct RemoteFile {
    std::string name;
    uint64_t size = 0;
    uint32_t crc32 = 0;
};

struct TakeDetails {
    TakeRow row;
    uint32_t timing_count = 0;
    uint32_t gesture_count = 0;
    uint8_t analysis_flags = 0;
    int32_t marker_frame = -1;
    std::vector<RemoteFile> files;
    const RemoteFile* file(const std::string& name) const;
};

struct ConfigItem {
    std::string key;
    std::string value;
    std::string help;
    // After set_config: when the change takes effect (a device of protocol version 1 does not say).
    protocol::ConfigApplies applies = protocol::ConfigApplies::kNow;
    bool applies_known = false;
};

struct LiveEvent {
    uint16_t version = protocol::kProtocolVersion;  // the LIVE layout it came in
    uint32_t seq = 0;
    protocol::DeviceState state = protocol::DeviceState::kIdle;
    uint32_t take_id = 0;
    uint32_t frame = 0;
    int32_t speed_q8 = protocol::kUndefinedSpeed;
    int32_t marker_x_q8 = 0;
    int32_t marker_y_q8 = 0;
    bool marker_placed = false;       // version 2 on; a version-1 device never says
    uint16_t reliable_permille = 0;   // version 2 on
    bool has_marker() const { return version >= 2 && marker_placed; }
};

// A LIVE_PICTURE (protocol version 3 on): the camera's frame, box-filtered to at most 80 x 60.
struct LivePictureEvent {
    uint32_t seq = 0;
    uint32_t take_id = 0;  // 0 when no take was recording
    uint32_t frame = 0;    // the take's frame, or the camera's sequence number when idle
    uint16_t width = 0;
    uint16_t height = 0;
    std::vector<uint8_t> luma;  // width x height, row by row
};

struct FileChunk {
    uint64_t total_size = 0;
    uint64_t offset = 0;
    std::vector<uint8_t> data;
};

class Client {
public:
    explicit Client(ByteLink& link, ClientOptions options = {});

    Expected<DeviceHello> hello();
    const DeviceHello& device() const { return device_; }
    Expected<DeviceInfo> info();
    Expected<std::vector<TakeRow>> list_takes();
    Expected<TakeDetails> take(uint32_t id);
    // The whole series (speed: kUndefinedSpeed where undefined; marker: x, y per frame).
    Expected<std::vector<int32_t>> series(uint32_t id, protocol::SeriesKind kind);
    Expected<FileChunk> read_file(uint32_t id, const std::string& name, uint64_t offset, uint16_t max_len);
    Status delete_take(uint32_t id);
    Expected<std::vector<ConfigItem>> config();
    Expected<ConfigItem> set_config(const std::string& key, const std::string& value);
    // Returns the take started or stopped and the device's state after it.
    Expected<std::pair<uint32_t, protocol::DeviceState>> record(protocol::RecordAction action);
    Expected<uint16_t> subscribe(uint16_t lease_ms);
    // The next LIVE notification, waiting at most timeout_ms (nullopt: none came).
    Expected<std::optional<LiveEvent>> next_live(int timeout_ms);
    // The newest LIVE_PICTURE that came (while waiting for anything) since the last call;
    // pictures are not queued, only the newest is kept.
    std::optional<LivePictureEvent> take_picture();

    // The most a FILE_DATA can carry with both sides' frame limits.
    uint16_t max_read_len() const;
    // The error code of the last request that the device refused (kOk after a success).
    protocol::ErrorCode last_error_code() const { return last_code_; }
    // Attempts the last request took (1 = answered the first time).
    int last_attempts() const { return last_attempts_; }
    // How the last request failed.
    enum class Failure { kNone, kRefused, kNoAnswer, kLinkLost };
    Failure last_failure() const { return last_failure_; }
    const LinkCounters& counters() const { return counters_; }
    ByteLink& link() { return link_; }

private:
    struct Reply {
        uint8_t type = 0;
        std::vector<uint8_t> payload;
    };
    // Sends a request until its answer (reply type or ERROR) arrives; ERROR becomes an error.
    Expected<Reply> call(protocol::MsgType type, const std::vector<uint8_t>& payload);
    Expected<Reply> attempt_all(protocol::MsgType type, const std::vector<uint8_t>& payload);
    template <class M>
    Expected<Reply> call_message(const M& m);
    void trace(const std::string& line) const;
    uint16_t next_id();
    // Keeps a LIVE or LIVE_PICTURE; false for any other frame.
    bool on_notification(const protocol::Frame& f);

    ByteLink& link_;
    ClientOptions options_;
    protocol::FrameReceiver rx_;
    DeviceHello device_;
    bool hello_done_ = false;
    uint16_t request_id_;
    protocol::ErrorCode last_code_ = protocol::ErrorCode::kOk;
    int last_attempts_ = 0;
    Failure last_failure_ = Failure::kNone;
    double srtt_ms_ = -1;   // smoothed round trip (first-attempt answers only), -1 = none yet
    double rttvar_ms_ = 0;
    LinkCounters counters_;
    std::deque<LiveEvent> live_;
    std::optional<LivePictureEvent> picture_;
};

// "42", "take-000042" -> 42; nullopt for anything else.
std::optional<uint32_t> parse_take_id(const std::string& text);

}  // namespace easecam::host
