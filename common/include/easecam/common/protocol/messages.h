// The messages of the easecam link (docs/protocol.md, "Messages"): one struct per request and
// per reply, an encode() that writes it with a WireWriter and a decode() that reads it from a
// frame's payload. Strings and byte runs are views into the payload (valid while the frame
// is), so neither side allocates per message. Every decode() returns false on a short,
// over-long or out-of-range payload and never reads past it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>

#include "easecam/common/protocol/frame.h"
#include "easecam/common/protocol/wire.h"

namespace easecam::protocol {

// The newest protocol version this code speaks, and the oldest it still speaks. Version 2 adds
// the marker's state and reliability to LIVE and when a change applies to CONFIG_SET_REPLY;
// version 3 adds LIVE_PICTURE; everything else is as in version 1.
inline constexpr uint16_t kProtocolVersion = 3;
inline constexpr uint16_t kLivePictureVersion = 3;  // the first version with LIVE_PICTURE
inline constexpr uint16_t kOldestProtocolVersion = 1;
inline constexpr std::size_t kSparkPoints = 24;     // speed sparkline points per take summary
inline constexpr int32_t kUndefinedSpeed = std::numeric_limits<int32_t>::min();

enum class MsgType : uint8_t {
    kHello = 0x01,
    kGetInfo = 0x02,
    kListTakes = 0x03,
    kGetTake = 0x04,
    kGetSeries = 0x05,
    kReadFile = 0x06,
    kDeleteTake = 0x07,
    kConfigGet = 0x08,
    kConfigSet = 0x09,
    kRecord = 0x0A,
    kSubscribe = 0x0B,
    kHelloReply = 0x81,
    kInfo = 0x82,
    kTakeList = 0x83,
    kTakeMeta = 0x84,
    kSeries = 0x85,
    kFileData = 0x86,
    kDeleted = 0x87,
    kConfig = 0x88,
    kConfigSetReply = 0x89,
    kRecordReply = 0x8A,
    kSubscribed = 0x8B,
    kLive = 0xC0,   // notification: request id = the SUBSCRIBE that asked for it
    kLivePicture = 0xC1,  // notification (version 3 on), as LIVE
    kError = 0xFF,  // reply to any request that failed
};
inline constexpr uint8_t kReplyBit = 0x80;
constexpr uint8_t reply_type(MsgType request) { return static_cast<uint8_t>(request) | kReplyBit; }
constexpr uint8_t type_code(MsgType t) { return static_cast<uint8_t>(t); }
const char* msg_type_name(uint8_t type);

enum class ErrorCode : uint16_t {
    kOk = 0,            // not an error (never sent): what device-side calls return on success
    kBadRequest = 1,    // the payload did not decode
    kUnknownType = 2,   // no such request
    kNeedHello = 3,     // HELLO must come first (also after the device restarted)
    kVersion = 4,       // no protocol version in common
    kNotFound = 5,      // no such take, file or configuration key
    kInvalidState = 6,  // e.g. start while recording, delete the take being recorded
    kStorageFull = 7,
    kBadValue = 8,      // a configuration value out of range
    kIoError = 9,       // the device's storage failed
    kBusy = 10,         // try again later
    kTooLarge = 11,     // the answer cannot fit in a frame
    kInternal = 12,
};
const char* error_code_name(ErrorCode code);

enum class DeviceState : uint8_t { kIdle = 0, kRecording = 1, kAnalysing = 2, kFault = 3 };
const char* device_state_name(DeviceState s);

enum class SeriesKind : uint8_t { kSpeed = 1, kMarker = 2, kTiming = 3 };
constexpr std::size_t series_value_bytes(SeriesKind k) { return k == SeriesKind::kMarker ? 8 : 4; }
const char* series_kind_name(SeriesKind k);

enum class RecordAction : uint8_t { kStart = 1, kStop = 2 };

// TakeSummary::flags
inline constexpr uint8_t kTakeRejected = 0x01;       // the designer or the analysis rejected it
inline constexpr uint8_t kTakeSegmentFound = 0x02;   // it has a timing curve
inline constexpr uint8_t kTakeFramesStored = 0x04;   // its frames file is on the device
// TakeMeta::analysis_flags
inline constexpr uint8_t kOffsetAutomatic = 0x01;
inline constexpr uint8_t kMarkerAutomatic = 0x02;

// A list of `count` items of type T inside a payload. decode() checks every item once, so
// for_each() on a decoded message only fails if the bytes were changed since.
template <class T>
struct ItemList {
    uint16_t count = 0;
    std::span<const uint8_t> bytes;

    template <class F>
    bool for_each(F&& f) const;
};

// ---- requests and replies -------------------------------------------------------------

struct Hello {              // host -> device, first on every connection
    uint16_t version_min = kOldestProtocolVersion;
    uint16_t version_max = kProtocolVersion;
    uint16_t max_body = static_cast<uint16_t>(kMaxBodyBytes);  // largest body the host accepts
};
struct HelloReply {
    uint16_t version = kProtocolVersion;  // the version both now speak
    uint16_t max_body = static_cast<uint16_t>(kMaxBodyBytes);
    std::string_view firmware_version;
    std::string_view serial;
    std::string_view model;
};

struct GetInfo {};
struct Info {
    uint16_t protocol_version = kProtocolVersion;
    std::string_view firmware_version;
    std::string_view serial;
    std::string_view model;
    DeviceState state = DeviceState::kIdle;
    uint32_t take_count = 0;
    uint64_t storage_used_bytes = 0;
    uint64_t storage_free_bytes = 0;
    uint64_t uptime_ms = 0;
    uint32_t active_take = 0;      // the take being recorded or analysed, else 0
    uint32_t link_frames_ok = 0;   // frames the device received intact ...
    uint32_t link_frames_bad = 0;  // ... and damaged (CRC, COBS, size)
};

struct ListTakes {
    uint32_t first = 0;       // index into the device's take list (oldest first)
    uint16_t max_count = 0xFFFF;
};
struct TakeSummary {
    uint32_t id = 0;            // take id (docs/take-store.md: folder take-%06u), never 0
    std::string_view time_utc;  // start, "2025-01-01T10:00:00.000Z"; empty when unknown
    uint32_t duration_ms = 0;
    uint32_t frames = 0;
    uint32_t dropped_frames = 0;
    uint8_t flags = 0;          // kTake*
    uint16_t width = 0;
    uint16_t height = 0;
    uint16_t fps_num = 0;
    uint16_t fps_den = 1;
    int32_t offset_q8 = 0;      // rest offset v0, px/frame x 256
    int32_t segment_ts = 0;     // valid with kTakeSegmentFound
    int32_t segment_te = 0;
    int32_t peak_speed_q8 = 0;  // largest v(t)
    uint8_t spark_count = 0;    // sparkline: speed in spark_count bins, 0..255 of peak
    std::array<uint8_t, kSparkPoints> spark{};
};
struct TakeList {
    uint32_t total = 0;   // takes on the device
    uint32_t first = 0;   // index of takes' first item
    ItemList<TakeSummary> takes;
};

struct GetTake {
    uint32_t id = 0;
};
struct FileEntry {
    std::string_view name;  // e.g. "analysis.json", "frames.y4m"
    uint64_t size = 0;
    uint32_t crc32 = 0;     // of the whole file (common/crc32.h)
};
struct TakeMeta {
    TakeSummary summary;
    uint32_t timing_count = 0;   // values of the timing curve (te - ts)
    uint32_t gesture_count = 0;
    uint8_t analysis_flags = 0;  // kOffsetAutomatic | kMarkerAutomatic
    int32_t marker_frame = -1;
    ItemList<FileEntry> files;
};

struct GetSeries {
    uint32_t id = 0;
    SeriesKind kind = SeriesKind::kSpeed;
    uint32_t first = 0;
    uint16_t max_count = 0xFFFF;
};
// Speed: i32 px/frame x 256 (kUndefinedSpeed where undefined); marker: i32 x, i32 y in pixels
// x 256; timing: i32 p(i) x 2^30 for i = first+1 ...
struct Series {
    SeriesKind kind = SeriesKind::kSpeed;
    uint32_t total = 0;
    uint32_t first = 0;
    uint16_t count = 0;
    std::span<const uint8_t> values;  // count x series_value_bytes(kind)
    int32_t value(std::size_t i, std::size_t component = 0) const;
};

struct ReadFile {
    uint32_t id = 0;
    std::string_view name;
    uint64_t offset = 0;
    uint16_t max_len = 0;
};
struct FileData {
    uint64_t total_size = 0;
    uint64_t offset = 0;
    std::span<const uint8_t> data;  // empty at or past the end
};

struct DeleteTake {
    uint32_t id = 0;
};
struct Deleted {
    uint32_t id = 0;
};

struct ConfigGet {
    uint16_t first = 0;
};
struct ConfigEntry {
    std::string_view key;
    std::string_view value;
    std::string_view help;  // one line: what it does, unit, range
};
struct Config {
    uint16_t total = 0;
    uint16_t first = 0;
    ItemList<ConfigEntry> entries;
};
struct ConfigSet {
    std::string_view key;
    std::string_view value;
};
// When a configuration change takes effect (CONFIG_SET_REPLY, version 2 on).
enum class ConfigApplies : uint8_t {
    kNow = 0,       // at once
    kNextTake = 1,  // from the next take on
    kRestart = 2,   // saved; when the device program next starts
};
const char* config_applies_name(ConfigApplies a);

struct ConfigSetReply {
    uint16_t version = kProtocolVersion;  // layout: 1 (key, value) or 2 (+ applies); as for Live
    std::string_view key;
    std::string_view value;  // as the device stored it
    ConfigApplies applies = ConfigApplies::kNow;  // version 2 on
};

struct Record {
    RecordAction action = RecordAction::kStart;
};
struct RecordReply {
    DeviceState state = DeviceState::kIdle;
    uint32_t take_id = 0;  // the take started or stopped (0: none)
};

struct Subscribe {
    uint16_t lease_ms = 0;  // send LIVE for this long (renew before it ends); 0 = stop
};
struct Subscribed {
    uint16_t lease_ms = 0;
};

// Live::flags (version 2 on)
inline constexpr uint8_t kLiveMarkerPlaced = 0x01;  // the marker is on the hand (else x, y mean nothing)

struct Live {
    // The layout: 1 (the first seven fields) or 2 (all). The device writes the version agreed in
    // HELLO, so a version-1 host still decodes it; decode() sets it from the payload's length.
    uint16_t version = kProtocolVersion;
    uint32_t seq = 0;  // counts every LIVE sent, so the host sees losses
    DeviceState state = DeviceState::kIdle;
    uint32_t take_id = 0;
    uint32_t frame = 0;           // frame index in the take
    int32_t speed_q8 = kUndefinedSpeed;
    int32_t marker_x_q8 = 0;      // marker at `frame`, pixels x 256
    int32_t marker_y_q8 = 0;
    // version 2 on:
    uint8_t flags = 0;               // kLiveMarkerPlaced
    uint16_t reliable_permille = 0;  // share of reliable flow vectors in the speed window, 0..1000
};

// LIVE_PICTURE (version 3 on): a small 8-bit luma thumbnail of a camera frame, so the host can
// show what the camera sees. At most kLivePictureMaxWidth x kLivePictureMaxHeight and one frame.
inline constexpr uint16_t kLivePictureMaxWidth = 80;
inline constexpr uint16_t kLivePictureMaxHeight = 60;
inline constexpr std::size_t kLivePictureHeadBytes = 4 + 4 + 4 + 2 + 2;
// The device sends at most one picture per this much capture time (about 4 a second).
inline constexpr uint64_t kLivePictureIntervalMs = 250;

struct LivePicture {
    uint32_t seq = 0;      // counts every LIVE_PICTURE sent (its own count, not LIVE's)
    uint32_t take_id = 0;  // the take being recorded, 0 when none
    uint32_t frame = 0;    // the take's frame; with no take, the camera's frame sequence number
    uint16_t width = 0;    // 1 .. kLivePictureMaxWidth
    uint16_t height = 0;   // 1 .. kLivePictureMaxHeight
    std::span<const uint8_t> luma;  // width x height bytes, row by row
};

// How a camera frame becomes a LIVE_PICTURE: the means of `factor` x `factor` blocks (rounded
// to nearest), so the aspect is kept; `factor` is the smallest that makes the picture at most
// 80 x 60 and at most `max_luma_bytes`. A frame's last columns and rows that do not fill a
// block are left out. factor 0: no picture is possible (an empty frame).
struct LivePictureSize {
    int factor = 0;
    uint16_t width = 0;
    uint16_t height = 0;
};
LivePictureSize live_picture_size(int frame_width, int frame_height,
                                  std::size_t max_luma_bytes = kMaxPayloadBytes - kLivePictureHeadBytes);
// Writes the picture of a frame (rows `stride` bytes apart) into out (width x height bytes).
// False when out is too small or the size does not belong to a frame that big.
bool downscale_luma(const uint8_t* frame, int frame_width, int frame_height, int stride, LivePictureSize size,
                    std::span<uint8_t> out);

struct ErrorReply {
    ErrorCode code = ErrorCode::kInternal;
    std::string_view message;
};

// ---- codec --------------------------------------------------------------------------------

void encode(WireWriter& w, const Hello& m);
void encode(WireWriter& w, const HelloReply& m);
void encode(WireWriter& w, const GetInfo& m);
void encode(WireWriter& w, const Info& m);
void encode(WireWriter& w, const ListTakes& m);
void encode(WireWriter& w, const TakeSummary& m);     // also one item of TAKE_LIST
void encode(WireWriter& w, const GetTake& m);
void encode(WireWriter& w, const FileEntry& m);
void encode(WireWriter& w, const GetSeries& m);
void encode(WireWriter& w, const ReadFile& m);
void encode(WireWriter& w, const FileData& m);
void encode(WireWriter& w, const DeleteTake& m);
void encode(WireWriter& w, const Deleted& m);
void encode(WireWriter& w, const ConfigGet& m);
void encode(WireWriter& w, const ConfigEntry& m);
void encode(WireWriter& w, const ConfigSet& m);
void encode(WireWriter& w, const ConfigSetReply& m);
void encode(WireWriter& w, const Record& m);
void encode(WireWriter& w, const RecordReply& m);
void encode(WireWriter& w, const Subscribe& m);
void encode(WireWriter& w, const Subscribed& m);
void encode(WireWriter& w, const Live& m);
void encode(WireWriter& w, const LivePicture& m);
void encode(WireWriter& w, const ErrorReply& m);
// The heads of the list messages; the items follow through a ListWriter.
void encode_head(WireWriter& w, const TakeList& m);
void encode_head(WireWriter& w, const TakeMeta& m);
void encode_head(WireWriter& w, const Config& m);
// The head of SERIES; the values follow through add_value().
void encode_head(WireWriter& w, const Series& m);

// Items of a list message, as many as fit: add() returns false (and writes nothing) when the
// item does not fit, so a device fills a reply up to the frame size and says how many it sent.
class ListWriter {
public:
    explicit ListWriter(WireWriter& w);
    template <class T>
    bool add(const T& item) {
        if (!usable_) return false;
        const std::size_t mark = w_.size();
        encode(w_, item);
        if (!w_.ok() || count_ == 0xFFFF) {
            w_.rollback(mark);
            return false;
        }
        w_.patch_u16(count_at_, ++count_);
        return true;
    }
    uint16_t count() const { return count_; }

private:
    WireWriter& w_;
    std::size_t count_at_;
    uint16_t count_ = 0;
    bool usable_;
};

// Appends one value (speed, timing) or pair (marker) to a SERIES and bumps its count; false
// when it does not fit.
bool add_value(WireWriter& w, std::size_t count_at, uint16_t& count, int32_t a);
bool add_value(WireWriter& w, std::size_t count_at, uint16_t& count, int32_t a, int32_t b);
// Where encode_head(Series) put the count (to pass to add_value).
inline constexpr std::size_t kSeriesCountOffset = 1 + 4 + 4;

bool decode(std::span<const uint8_t> p, Hello& m);
bool decode(std::span<const uint8_t> p, HelloReply& m);
bool decode(std::span<const uint8_t> p, GetInfo& m);
bool decode(std::span<const uint8_t> p, Info& m);
bool decode(std::span<const uint8_t> p, ListTakes& m);
bool decode(std::span<const uint8_t> p, TakeList& m);
bool decode(std::span<const uint8_t> p, GetTake& m);
bool decode(std::span<const uint8_t> p, TakeMeta& m);
bool decode(std::span<const uint8_t> p, GetSeries& m);
bool decode(std::span<const uint8_t> p, Series& m);
bool decode(std::span<const uint8_t> p, ReadFile& m);
bool decode(std::span<const uint8_t> p, FileData& m);
bool decode(std::span<const uint8_t> p, DeleteTake& m);
bool decode(std::span<const uint8_t> p, Deleted& m);
bool decode(std::span<const uint8_t> p, ConfigGet& m);
bool decode(std::span<const uint8_t> p, Config& m);
bool decode(std::span<const uint8_t> p, ConfigSet& m);
bool decode(std::span<const uint8_t> p, ConfigSetReply& m);
bool decode(std::span<const uint8_t> p, Record& m);
bool decode(std::span<const uint8_t> p, RecordReply& m);
bool decode(std::span<const uint8_t> p, Subscribe& m);
bool decode(std::span<const uint8_t> p, Subscribed& m);
bool decode(std::span<const uint8_t> p, Live& m);
bool decode(std::span<const uint8_t> p, LivePicture& m);
bool decode(std::span<const uint8_t> p, ErrorReply& m);

// One item of a list, read from a cursor (used by ItemList::for_each).
bool decode_item(WireReader& r, TakeSummary& m);
bool decode_item(WireReader& r, FileEntry& m);
bool decode_item(WireReader& r, ConfigEntry& m);

template <class T>
template <class F>
bool ItemList<T>::for_each(F&& f) const {
    WireReader r(bytes);
    for (uint16_t i = 0; i < count; ++i) {
        T item;
        if (!decode_item(r, item)) return false;
        f(static_cast<const T&>(item));
    }
    return r.done();
}

// The request/reply type each message struct travels as (for the generic helpers below).
template <class T> struct MessageType;
#define EASECAM_PROTOCOL_TYPE(T, code) \
    template <> struct MessageType<T> { static constexpr MsgType value = MsgType::code; }
EASECAM_PROTOCOL_TYPE(Hello, kHello);
EASECAM_PROTOCOL_TYPE(HelloReply, kHelloReply);
EASECAM_PROTOCOL_TYPE(GetInfo, kGetInfo);
EASECAM_PROTOCOL_TYPE(Info, kInfo);
EASECAM_PROTOCOL_TYPE(ListTakes, kListTakes);
EASECAM_PROTOCOL_TYPE(TakeList, kTakeList);
EASECAM_PROTOCOL_TYPE(GetTake, kGetTake);
EASECAM_PROTOCOL_TYPE(TakeMeta, kTakeMeta);
EASECAM_PROTOCOL_TYPE(GetSeries, kGetSeries);
EASECAM_PROTOCOL_TYPE(Series, kSeries);
EASECAM_PROTOCOL_TYPE(ReadFile, kReadFile);
EASECAM_PROTOCOL_TYPE(FileData, kFileData);
EASECAM_PROTOCOL_TYPE(DeleteTake, kDeleteTake);
EASECAM_PROTOCOL_TYPE(Deleted, kDeleted);
EASECAM_PROTOCOL_TYPE(ConfigGet, kConfigGet);
EASECAM_PROTOCOL_TYPE(Config, kConfig);
EASECAM_PROTOCOL_TYPE(ConfigSet, kConfigSet);
EASECAM_PROTOCOL_TYPE(ConfigSetReply, kConfigSetReply);
EASECAM_PROTOCOL_TYPE(Record, kRecord);
EASECAM_PROTOCOL_TYPE(RecordReply, kRecordReply);
EASECAM_PROTOCOL_TYPE(Subscribe, kSubscribe);
EASECAM_PROTOCOL_TYPE(Subscribed, kSubscribed);
EASECAM_PROTOCOL_TYPE(Live, kLive);
EASECAM_PROTOCOL_TYPE(LivePicture, kLivePicture);
EASECAM_PROTOCOL_TYPE(ErrorReply, kError);
#undef EASECAM_PROTOCOL_TYPE

// Encodes a whole message (no list items) into a wire frame; 0 when it does not fit.
template <class T>
std::size_t encode_message(const T& m, uint16_t request_id, std::span<uint8_t> wire) {
    std::array<uint8_t, kMaxPayloadBytes> payload;
    WireWriter w(payload);
    encode(w, m);
    if (!w.ok()) return 0;
    return encode_frame(type_code(MessageType<T>::value), request_id, w.written(), wire);
}

}  // namespace easecam::protocol
