// The device side of the USB serial link (docs/protocol.md): turns the bytes the firmware reads
// from the link into answers it writes back. Allocation-free per message: one receive buffer,
// one reply buffer (which doubles as the cache that answers a repeated request), one LIVE
// buffer, all members; errors are formatted into a fixed buffer.
//
// How the firmware's event loop uses it (one thread; nothing here blocks except the sink):
//
//   LinkServer link(identity, control, catalog, sink);
//   on readable link fd:      n = read(fd, buf); link.on_bytes({buf, n}, now_ms);
//   every loop turn / 100 ms: link.poll(now_ms);            // LIVE heartbeat, lease expiry
//   after each analysed frame while recording:
//                             link.publish_live(sample, now_ms);
//   after each camera frame (recording or idle):
//                             link.publish_picture(frame, now_ms);  // cheap unless one is due
//   after a take was committed, removed or changed by the firmware itself:
//                             catalog.refresh();            // StoreCatalog (take_catalog.h)
//   when the host closed/reopened the port (HUP, EIO):
//                             link.on_link_reset();
//
// `now_ms` is a monotonic clock in milliseconds since the device started (INFO reports it
// as the uptime). Replies go out through ByteSink::write() before on_bytes() returns.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "easecam/common/protocol/frame.h"
#include "easecam/common/protocol/messages.h"

namespace easecam::firmware {

// A short error text in a fixed buffer (no allocation), sent as the ERROR message.
class ErrorText {
public:
    void set(const char* format, ...) __attribute__((format(printf, 2, 3)));
    void clear() { len_ = 0; }
    std::string_view view() const { return {buf_.data(), len_}; }

private:
    std::array<char, 200> buf_{};
    std::size_t len_ = 0;
};

// Where the link's bytes go (the serial port). write() sends all of `bytes` or returns false
// (the frame is then lost; the host repeats its request).
class ByteSink {
public:
    virtual bool write(std::span<const uint8_t> bytes) = 0;
    // Bytes written but not yet on the line; LIVE_PICTURE waits until it is 0, so pictures
    // never crowd out answers on a slow link.
    virtual std::size_t queued_bytes() const { return 0; }

protected:
    ~ByteSink() = default;
};

// The firmware's state and controls, implemented by the event loop.
class LinkControl {
public:
    virtual protocol::DeviceState state() const = 0;
    virtual uint32_t active_take() const = 0;  // the take being recorded or analysed, 0 = none
    virtual uint16_t config_count() const = 0;
    // Entry `index` < config_count(); its views stay valid until the next call on this object.
    virtual protocol::ConfigEntry config_entry(uint16_t index) const = 0;
    // Sets one key (checked: unknown key -> kNotFound, bad value -> kBadValue with the range in
    // `why`, not now -> kBusy, not over the link -> kInvalidState). On success `applies` says
    // when it takes effect, and the stored value is read back through config_entry().
    virtual protocol::ErrorCode config_set(std::string_view key, std::string_view value,
                                           protocol::ConfigApplies& applies, ErrorText& why) = 0;
    // Starts or stops a take (the host's second way to press the button). On success
    // `take_id` is the take started or stopped.
    virtual protocol::ErrorCode record(protocol::RecordAction action, uint32_t& take_id,
                                       ErrorText& why) = 0;

protected:
    ~LinkControl() = default;
};

// One take as the link shows it; the views stay valid until the catalog is refreshed.
struct CatalogTake {
    protocol::TakeSummary summary;
    uint32_t timing_count = 0;
    uint32_t gesture_count = 0;
    uint8_t analysis_flags = 0;
    int32_t marker_frame = -1;
    std::span<const protocol::FileEntry> files;
};

struct StorageSpace {
    uint64_t used_bytes = 0;
    uint64_t free_bytes = 0;  // what new takes may still use
};

// The committed takes, held in memory so that answering reads no storage but the file bytes.
class TakeCatalog {
public:
    virtual uint32_t take_count() const = 0;
    virtual const CatalogTake* take_at(uint32_t index) const = 0;  // oldest first
    virtual const CatalogTake* find(uint32_t id) const = 0;
    // All values of a series: speed (kUndefinedSpeed where undefined), marker as x, y pairs
    // (2 values per frame), timing. False when the take has no such series.
    virtual bool series(uint32_t id, protocol::SeriesKind kind, std::span<const int32_t>& values) const = 0;
    // Up to out.size() bytes of a take's file from `offset`; `total` is the file's size.
    virtual protocol::ErrorCode read_file(uint32_t id, std::string_view name, uint64_t offset,
                                          std::span<uint8_t> out, uint64_t& total, std::size_t& got,
                                          ErrorText& why) = 0;
    virtual protocol::ErrorCode remove(uint32_t id, ErrorText& why) = 0;
    virtual StorageSpace space() const = 0;

protected:
    ~TakeCatalog() = default;
};

struct DeviceIdentity {
    std::string_view firmware_version;
    std::string_view serial;
    std::string_view model;
};

// What publish_live() reports for one analysed frame.
struct LiveSample {
    uint32_t take_id = 0;
    uint32_t frame = 0;
    int32_t speed_q8 = protocol::kUndefinedSpeed;
    int32_t marker_x_q8 = 0;
    int32_t marker_y_q8 = 0;
    bool marker_placed = false;     // false while the engine still searches for the hand
    int32_t reliable_permille = 0;  // share of reliable vectors in the speed window, 0..1000
};

// One camera frame for publish_picture(): 8-bit luma, valid during the call.
struct LiveFrame {
    const uint8_t* luma = nullptr;
    int width = 0;
    int height = 0;
    int stride = 0;             // bytes from one row to the next
    uint64_t capture_ms = 0;    // the frame's capture time (paces the pictures)
    uint32_t take_id = 0;       // the take it belongs to, 0 = none (idle)
    uint32_t frame = 0;         // the take's frame index, or the camera's sequence number when idle
};

class LinkServer {
public:
    static constexpr uint16_t kMaxLeaseMs = 10000;
    static constexpr uint64_t kHeartbeatMs = 1000;

    LinkServer(const DeviceIdentity& identity, LinkControl& control, TakeCatalog& catalog, ByteSink& sink);

    void on_bytes(std::span<const uint8_t> bytes, uint64_t now_ms);
    void poll(uint64_t now_ms);
    void publish_live(const LiveSample& sample, uint64_t now_ms);
    // Sends a LIVE_PICTURE of the frame to a subscribed host of protocol version 3 or later, at
    // most one per kLivePictureIntervalMs of capture time and only when the output is drained.
    // Costs a few comparisons on the frames it skips.
    void publish_picture(const LiveFrame& frame, uint64_t now_ms);
    void on_link_reset();

    const protocol::FrameStats& stats() const { return rx_.stats(); }
    bool subscribed(uint64_t now_ms) const { return lease_until_ms_ > now_ms; }
    uint32_t requests_answered() const { return answered_; }
    uint32_t repeats_answered() const { return repeats_; }
    uint16_t protocol_version() const { return version_; }  // agreed in the last HELLO

private:
    void on_frame(const protocol::Frame& frame, uint64_t now_ms);
    // Each handler writes the reply payload into `w` and returns its type, or fails with an
    // error (code + error_ text) by returning kError.
    protocol::MsgType handle(const protocol::Frame& f, protocol::WireWriter& w, uint64_t now_ms);
    protocol::MsgType fail(protocol::ErrorCode code, protocol::WireWriter& w);
    protocol::MsgType bad_request(protocol::MsgType request, protocol::WireWriter& w);
    protocol::MsgType on_hello(std::span<const uint8_t> p, protocol::WireWriter& w);
    protocol::MsgType on_info(std::span<const uint8_t> p, protocol::WireWriter& w, uint64_t now_ms);
    protocol::MsgType on_list(std::span<const uint8_t> p, protocol::WireWriter& w);
    protocol::MsgType on_take(std::span<const uint8_t> p, protocol::WireWriter& w);
    protocol::MsgType on_series(std::span<const uint8_t> p, protocol::WireWriter& w);
    protocol::MsgType on_read_file(std::span<const uint8_t> p, protocol::WireWriter& w);
    protocol::MsgType on_delete(std::span<const uint8_t> p, protocol::WireWriter& w);
    protocol::MsgType on_config_get(std::span<const uint8_t> p, protocol::WireWriter& w);
    protocol::MsgType on_config_set(std::span<const uint8_t> p, protocol::WireWriter& w);
    protocol::MsgType on_record(std::span<const uint8_t> p, protocol::WireWriter& w);
    protocol::MsgType on_subscribe(std::span<const uint8_t> p, protocol::WireWriter& w, uint64_t now_ms,
                                   uint16_t request_id);
    void send_live(const LiveSample& sample, protocol::DeviceState state, uint64_t now_ms);

    DeviceIdentity identity_;
    LinkControl& control_;
    TakeCatalog& catalog_;
    ByteSink& sink_;
    protocol::FrameReceiver rx_;

    bool hello_done_ = false;
    uint16_t version_ = protocol::kOldestProtocolVersion;  // agreed in HELLO
    std::size_t reply_limit_ = protocol::kMaxPayloadBytes;  // payload bytes the host accepts
    std::array<uint8_t, protocol::kMaxPayloadBytes> payload_{};
    std::array<uint8_t, protocol::kMaxWireBytes> reply_wire_{};  // last reply = repeat cache
    std::size_t reply_len_ = 0;
    uint16_t last_request_id_ = 0;
    uint32_t last_request_crc_ = 0;
    ErrorText error_;

    std::array<uint8_t, protocol::kMaxWireBytes> live_wire_{};
    uint64_t lease_until_ms_ = 0;
    uint16_t live_request_id_ = 0;
    uint32_t live_seq_ = 0;
    uint64_t last_live_ms_ = 0;
    protocol::DeviceState last_live_state_ = protocol::DeviceState::kIdle;
    LiveSample last_sample_;

    std::array<uint8_t, protocol::kMaxPayloadBytes> picture_luma_{};
    uint32_t picture_seq_ = 0;
    bool picture_sent_ = false;  // since the last HELLO or SUBSCRIBE
    uint64_t last_picture_capture_ms_ = 0;

    uint32_t answered_ = 0;
    uint32_t repeats_ = 0;
};

}  // namespace easecam::firmware
