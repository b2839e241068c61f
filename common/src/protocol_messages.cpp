#include "easecam/common/protocol/messages.h"

namespace easecam::protocol {
namespace {

bool valid_state(uint8_t s) { return s <= static_cast<uint8_t>(DeviceState::kFault); }
bool valid_kind(uint8_t k) { return k >= 1 && k <= 3; }

// Reads an ItemList of T: count, then the items (each checked once) up to the payload's end.
template <class T>
bool read_list(WireReader& r, ItemList<T>& list) {
    list.count = r.u16();
    if (!r.ok()) return false;
    const std::span<const uint8_t> rest = r.bytes(r.remaining());
    list.bytes = rest;
    return list.for_each([](const T&) {});
}

}  // namespace

const char* msg_type_name(uint8_t type) {
    switch (static_cast<MsgType>(type)) {
        case MsgType::kHello: return "HELLO";
        case MsgType::kGetInfo: return "GET_INFO";
        case MsgType::kListTakes: return "LIST_TAKES";
        case MsgType::kGetTake: return "GET_TAKE";
        case MsgType::kGetSeries: return "GET_SERIES";
        case MsgType::kReadFile: return "READ_FILE";
        case MsgType::kDeleteTake: return "DELETE_TAKE";
        case MsgType::kConfigGet: return "CONFIG_GET";
        case MsgType::kConfigSet: return "CONFIG_SET";
        case MsgType::kRecord: return "RECORD";
        case MsgType::kSubscribe: return "SUBSCRIBE";
        case MsgType::kHelloReply: return "HELLO_REPLY";
        case MsgType::kInfo: return "INFO";
        case MsgType::kTakeList: return "TAKE_LIST";
        case MsgType::kTakeMeta: return "TAKE_META";
        case MsgType::kSeries: return "SERIES";
        case MsgType::kFileData: return "FILE_DATA";
        case MsgType::kDeleted: return "DELETED";
        case MsgType::kConfig: return "CONFIG";
        case MsgType::kConfigSetReply: return "CONFIG_SET_REPLY";
        case MsgType::kRecordReply: return "RECORD_REPLY";
        case MsgType::kSubscribed: return "SUBSCRIBED";
        case MsgType::kLive: return "LIVE";
        case MsgType::kLivePicture: return "LIVE_PICTURE";
        case MsgType::kError: return "ERROR";
    }
    return "UNKNOWN";
}

const char* error_code_name(ErrorCode code) {
    switch (code) {
        case ErrorCode::kOk: return "ok";
        case ErrorCode::kBadRequest: return "bad request";
        case ErrorCode::kUnknownType: return "unknown request";
        case ErrorCode::kNeedHello: return "hello needed";
        case ErrorCode::kVersion: return "protocol version not supported";
        case ErrorCode::kNotFound: return "not found";
        case ErrorCode::kInvalidState: return "not possible in this state";
        case ErrorCode::kStorageFull: return "storage full";
        case ErrorCode::kBadValue: return "bad value";
        case ErrorCode::kIoError: return "storage error";
        case ErrorCode::kBusy: return "busy";
        case ErrorCode::kTooLarge: return "too large";
        case ErrorCode::kInternal: return "internal error";
    }
    return "unknown error";
}

const char* config_applies_name(ConfigApplies a) {
    switch (a) {
        case ConfigApplies::kNow: return "now";
        case ConfigApplies::kNextTake: return "next-take";
        case ConfigApplies::kRestart: return "restart";
    }
    return "?";
}

const char* device_state_name(DeviceState s) {
    switch (s) {
        case DeviceState::kIdle: return "idle";
        case DeviceState::kRecording: return "recording";
        case DeviceState::kAnalysing: return "analysing";
        case DeviceState::kFault: return "fault";
    }
    return "unknown";
}

const char* series_kind_name(SeriesKind k) {
    switch (k) {
        case SeriesKind::kSpeed: return "speed";
        case SeriesKind::kMarker: return "marker";
        case SeriesKind::kTiming: return "timing";
    }
    return "unknown";
}

int32_t Series::value(std::size_t i, std::size_t component) const {
    const std::size_t width = series_value_bytes(kind);
    const std::size_t at = i * width + component * 4;
    if (component * 4 >= width || at + 4 > values.size()) return 0;
    WireReader r(values.subspan(at, 4));
    return r.i32();
}

LivePictureSize live_picture_size(int frame_width, int frame_height, std::size_t max_luma_bytes) {
    if (frame_width < 1 || frame_height < 1) return {};
    for (int k = 1; k <= frame_width || k <= frame_height; ++k) {
        const int w = frame_width / k, h = frame_height / k;
        if (w < 1 || h < 1) break;
        if (w <= kLivePictureMaxWidth && h <= kLivePictureMaxHeight && std::size_t(w) * std::size_t(h) <= max_luma_bytes)
            return {k, static_cast<uint16_t>(w), static_cast<uint16_t>(h)};
    }
    return {};
}

bool downscale_luma(const uint8_t* frame, int frame_width, int frame_height, int stride, LivePictureSize size,
                    std::span<uint8_t> out) {
    const int k = size.factor;
    if (!frame || k < 1 || stride < frame_width || size.width < 1 || size.height < 1 ||
        int64_t(size.width) * k > frame_width || int64_t(size.height) * k > frame_height ||
        out.size() < std::size_t(size.width) * size.height)
        return false;
    const uint32_t area = uint32_t(k) * uint32_t(k);
    for (int py = 0; py < size.height; ++py) {
        for (int px = 0; px < size.width; ++px) {
            uint32_t sum = 0;
            for (int y = py * k; y < py * k + k; ++y) {
                const uint8_t* row = frame + std::size_t(y) * std::size_t(stride) + std::size_t(px) * k;
                for (int x = 0; x < k; ++x) sum += row[x];
            }
            out[std::size_t(py) * size.width + std::size_t(px)] = static_cast<uint8_t>((sum + area / 2) / area);
        }
    }
    return true;
}

// ---- encode ---------------------------------------------------------------------------

void encode(WireWriter& w, const Hello& m) {
    w.u16(m.version_min);
    w.u16(m.version_max);
    w.u16(m.max_body);
}
void encode(WireWriter& w, const HelloReply& m) {
    w.u16(m.version);
    w.u16(m.max_body);
    w.str(m.firmware_version);
    w.str(m.serial);
    w.str(m.model);
}
void encode(WireWriter&, const GetInfo&) {}
void encode(WireWriter& w, const Info& m) {
    w.u16(m.protocol_version);
    w.str(m.firmware_version);
    w.str(m.serial);
    w.str(m.model);
    w.u8(static_cast<uint8_t>(m.state));
    w.u32(m.take_count);
    w.u64(m.storage_used_bytes);
    w.u64(m.storage_free_bytes);
    w.u64(m.uptime_ms);
    w.u32(m.active_take);
    w.u32(m.link_frames_ok);
    w.u32(m.link_frames_bad);
}
void encode(WireWriter& w, const ListTakes& m) {
    w.u32(m.first);
    w.u16(m.max_count);
}
void encode(WireWriter& w, const TakeSummary& m) {
    w.u32(m.id);
    w.str(m.time_utc);
    w.u32(m.duration_ms);
    w.u32(m.frames);
    w.u32(m.dropped_frames);
    w.u8(m.flags);
    w.u16(m.width);
    w.u16(m.height);
    w.u16(m.fps_num);
    w.u16(m.fps_den);
    w.i32(m.offset_q8);
    w.i32(m.segment_ts);
    w.i32(m.segment_te);
    w.i32(m.peak_speed_q8);
    const uint8_t n = m.spark_count <= kSparkPoints ? m.spark_count : static_cast<uint8_t>(kSparkPoints);
    w.u8(n);
    w.bytes(std::span<const uint8_t>(m.spark.data(), n));
}
void encode_head(WireWriter& w, const TakeList& m) {
    w.u32(m.total);
    w.u32(m.first);
}
void encode(WireWriter& w, const GetTake& m) { w.u32(m.id); }
void encode(WireWriter& w, const FileEntry& m) {
    w.str(m.name);
    w.u64(m.size);
    w.u32(m.crc32);
}
void encode_head(WireWriter& w, const TakeMeta& m) {
    encode(w, m.summary);
    w.u32(m.timing_count);
    w.u32(m.gesture_count);
    w.u8(m.analysis_flags);
    w.i32(m.marker_frame);
}
void encode(WireWriter& w, const GetSeries& m) {
    w.u32(m.id);
    w.u8(static_cast<uint8_t>(m.kind));
    w.u32(m.first);
    w.u16(m.max_count);
}
void encode_head(WireWriter& w, const Series& m) {
    w.u8(static_cast<uint8_t>(m.kind));
    w.u32(m.total);
    w.u32(m.first);
    w.u16(0);  // count, bumped by add_value()
}
bool add_value(WireWriter& w, std::size_t count_at, uint16_t& count, int32_t a) {
    if (w.room() < 4 || count == 0xFFFF) return false;
    w.i32(a);
    w.patch_u16(count_at, ++count);
    return w.ok();
}
bool add_value(WireWriter& w, std::size_t count_at, uint16_t& count, int32_t a, int32_t b) {
    if (w.room() < 8 || count == 0xFFFF) return false;
    w.i32(a);
    w.i32(b);
    w.patch_u16(count_at, ++count);
    return w.ok();
}
void encode(WireWriter& w, const ReadFile& m) {
    w.u32(m.id);
    w.str(m.name);
    w.u64(m.offset);
    w.u16(m.max_len);
}
void encode(WireWriter& w, const FileData& m) {
    w.u64(m.total_size);
    w.u64(m.offset);
    if (m.data.size() > 0xFFFF) w.fail();
    w.u16(static_cast<uint16_t>(m.data.size()));
    w.bytes(m.data);
}
void encode(WireWriter& w, const DeleteTake& m) { w.u32(m.id); }
void encode(WireWriter& w, const Deleted& m) { w.u32(m.id); }
void encode(WireWriter& w, const ConfigGet& m) { w.u16(m.first); }
void encode(WireWriter& w, const ConfigEntry& m) {
    w.str(m.key);
    w.str(m.value);
    w.str(m.help);
}
void encode_head(WireWriter& w, const Config& m) {
    w.u16(m.total);
    w.u16(m.first);
}
void encode(WireWriter& w, const ConfigSet& m) {
    w.str(m.key);
    w.str(m.value);
}
void encode(WireWriter& w, const ConfigSetReply& m) {
    w.str(m.key);
    w.str(m.value);
    if (m.version >= 2) w.u8(static_cast<uint8_t>(m.applies));
}
void encode(WireWriter& w, const Record& m) { w.u8(static_cast<uint8_t>(m.action)); }
void encode(WireWriter& w, const RecordReply& m) {
    w.u8(static_cast<uint8_t>(m.state));
    w.u32(m.take_id);
}
void encode(WireWriter& w, const Subscribe& m) { w.u16(m.lease_ms); }
void encode(WireWriter& w, const Subscribed& m) { w.u16(m.lease_ms); }
void encode(WireWriter& w, const Live& m) {
    w.u32(m.seq);
    w.u8(static_cast<uint8_t>(m.state));
    w.u32(m.take_id);
    w.u32(m.frame);
    w.i32(m.speed_q8);
    w.i32(m.marker_x_q8);
    w.i32(m.marker_y_q8);
    if (m.version < 2) return;
    w.u8(m.flags);
    w.u16(m.reliable_permille);
}
void encode(WireWriter& w, const LivePicture& m) {
    w.u32(m.seq);
    w.u32(m.take_id);
    w.u32(m.frame);
    w.u16(m.width);
    w.u16(m.height);
    if (m.width < 1 || m.width > kLivePictureMaxWidth || m.height < 1 || m.height > kLivePictureMaxHeight ||
        m.luma.size() != std::size_t(m.width) * m.height)
        w.fail();
    w.bytes(m.luma);
}
void encode(WireWriter& w, const ErrorReply& m) {
    w.u16(static_cast<uint16_t>(m.code));
    // A message too long for a string is cut rather than lost.
    w.str(m.message.substr(0, 255));
}

ListWriter::ListWriter(WireWriter& w) : w_(w), count_at_(w.size()), usable_(w.ok()) {
    w_.u16(0);
    usable_ = usable_ && w_.ok();
}

// ---- decode ---------------------------------------------------------------------------

bool decode(std::span<const uint8_t> p, Hello& m) {
    WireReader r(p);
    m.version_min = r.u16();
    m.version_max = r.u16();
    m.max_body = r.u16();
    return r.done() && m.version_min <= m.version_max;
}
bool decode(std::span<const uint8_t> p, HelloReply& m) {
    WireReader r(p);
    m.version = r.u16();
    m.max_body = r.u16();
    m.firmware_version = r.str();
    m.serial = r.str();
    m.model = r.str();
    return r.done();
}
bool decode(std::span<const uint8_t> p, GetInfo&) { return p.empty(); }
bool decode(std::span<const uint8_t> p, Info& m) {
    WireReader r(p);
    m.protocol_version = r.u16();
    m.firmware_version = r.str();
    m.serial = r.str();
    m.model = r.str();
    const uint8_t state = r.u8();
    m.state = static_cast<DeviceState>(state);
    m.take_count = r.u32();
    m.storage_used_bytes = r.u64();
    m.storage_free_bytes = r.u64();
    m.uptime_ms = r.u64();
    m.active_take = r.u32();
    m.link_frames_ok = r.u32();
    m.link_frames_bad = r.u32();
    return r.done() && valid_state(state);
}
bool decode(std::span<const uint8_t> p, ListTakes& m) {
    WireReader r(p);
    m.first = r.u32();
    m.max_count = r.u16();
    return r.done();
}
bool decode_item(WireReader& r, TakeSummary& m) {
    m.id = r.u32();
    m.time_utc = r.str();
    m.duration_ms = r.u32();
    m.frames = r.u32();
    m.dropped_frames = r.u32();
    m.flags = r.u8();
    m.width = r.u16();
    m.height = r.u16();
    m.fps_num = r.u16();
    m.fps_den = r.u16();
    m.offset_q8 = r.i32();
    m.segment_ts = r.i32();
    m.segment_te = r.i32();
    m.peak_speed_q8 = r.i32();
    m.spark_count = r.u8();
    if (m.spark_count > kSparkPoints) r.fail();
    const auto spark = r.bytes(m.spark_count);
    for (std::size_t i = 0; i < spark.size(); ++i) m.spark[i] = spark[i];
    return r.ok() && m.id != 0;
}
bool decode(std::span<const uint8_t> p, TakeList& m) {
    WireReader r(p);
    m.total = r.u32();
    m.first = r.u32();
    return read_list(r, m.takes);
}
bool decode(std::span<const uint8_t> p, GetTake& m) {
    WireReader r(p);
    m.id = r.u32();
    return r.done() && m.id != 0;
}
bool decode_item(WireReader& r, FileEntry& m) {
    m.name = r.str();
    m.size = r.u64();
    m.crc32 = r.u32();
    return r.ok() && !m.name.empty();
}
bool decode(std::span<const uint8_t> p, TakeMeta& m) {
    WireReader r(p);
    if (!decode_item(r, m.summary)) return false;
    m.timing_count = r.u32();
    m.gesture_count = r.u32();
    m.analysis_flags = r.u8();
    m.marker_frame = r.i32();
    return read_list(r, m.files);
}
bool decode(std::span<const uint8_t> p, GetSeries& m) {
    WireReader r(p);
    m.id = r.u32();
    const uint8_t kind = r.u8();
    m.kind = static_cast<SeriesKind>(kind);
    m.first = r.u32();
    m.max_count = r.u16();
    return r.done() && valid_kind(kind) && m.id != 0;
}
bool decode(std::span<const uint8_t> p, Series& m) {
    WireReader r(p);
    const uint8_t kind = r.u8();
    m.kind = static_cast<SeriesKind>(kind);
    m.total = r.u32();
    m.first = r.u32();
    m.count = r.u16();
    if (!r.ok() || !valid_kind(kind)) return false;
    m.values = r.bytes(std::size_t(m.count) * series_value_bytes(m.kind));
    return r.done() && uint64_t(m.first) + m.count <= m.total;
}
bool decode(std::span<const uint8_t> p, ReadFile& m) {
    WireReader r(p);
    m.id = r.u32();
    m.name = r.str();
    m.offset = r.u64();
    m.max_len = r.u16();
    return r.done() && m.id != 0 && !m.name.empty();
}
bool decode(std::span<const uint8_t> p, FileData& m) {
    WireReader r(p);
    m.total_size = r.u64();
    m.offset = r.u64();
    const uint16_t n = r.u16();
    m.data = r.bytes(n);
    return r.done() && m.offset <= m.total_size && m.total_size - m.offset >= n;
}
bool decode(std::span<const uint8_t> p, DeleteTake& m) {
    WireReader r(p);
    m.id = r.u32();
    return r.done() && m.id != 0;
}
bool decode(std::span<const uint8_t> p, Deleted& m) {
    WireReader r(p);
    m.id = r.u32();
    return r.done();
}
bool decode(std::span<const uint8_t> p, ConfigGet& m) {
    WireReader r(p);
    m.first = r.u16();
    return r.done();
}
bool decode_item(WireReader& r, ConfigEntry& m) {
    m.key = r.str();
    m.value = r.str();
    m.help = r.str();
    return r.ok() && !m.key.empty();
}
bool decode(std::span<const uint8_t> p, Config& m) {
    WireReader r(p);
    m.total = r.u16();
    m.first = r.u16();
    return read_list(r, m.entries);
}
bool decode(std::span<const uint8_t> p, ConfigSet& m) {
    WireReader r(p);
    m.key = r.str();
    m.value = r.str();
    return r.done() && !m.key.empty();
}
bool decode(std::span<const uint8_t> p, ConfigSetReply& m) {
    WireReader r(p);
    m.key = r.str();
    m.value = r.str();
    m.version = 1;
    m.applies = ConfigApplies::kNow;
    if (r.done()) return true;
    m.version = 2;
    const uint8_t applies = r.u8();
    m.applies = static_cast<ConfigApplies>(applies);
    return r.done() && applies <= static_cast<uint8_t>(ConfigApplies::kRestart);
}
bool decode(std::span<const uint8_t> p, Record& m) {
    WireReader r(p);
    const uint8_t a = r.u8();
    m.action = static_cast<RecordAction>(a);
    return r.done() && (a == 1 || a == 2);
}
bool decode(std::span<const uint8_t> p, RecordReply& m) {
    WireReader r(p);
    const uint8_t state = r.u8();
    m.state = static_cast<DeviceState>(state);
    m.take_id = r.u32();
    return r.done() && valid_state(state);
}
bool decode(std::span<const uint8_t> p, Subscribe& m) {
    WireReader r(p);
    m.lease_ms = r.u16();
    return r.done();
}
bool decode(std::span<const uint8_t> p, Subscribed& m) {
    WireReader r(p);
    m.lease_ms = r.u16();
    return r.done();
}
bool decode(std::span<const uint8_t> p, Live& m) {
    WireReader r(p);
    m.seq = r.u32();
    const uint8_t state = r.u8();
    m.state = static_cast<DeviceState>(state);
    m.take_id = r.u32();
    m.frame = r.u32();
    m.speed_q8 = r.i32();
    m.marker_x_q8 = r.i32();
    m.marker_y_q8 = r.i32();
    m.version = 1;
    m.flags = 0;
    m.reliable_permille = 0;
    if (r.done()) return valid_state(state);
    m.version = 2;
    m.flags = r.u8();
    m.reliable_permille = r.u16();
    return r.done() && valid_state(state) && m.reliable_permille <= 1000 && (m.flags & ~kLiveMarkerPlaced) == 0;
}
bool decode(std::span<const uint8_t> p, LivePicture& m) {
    WireReader r(p);
    m.seq = r.u32();
    m.take_id = r.u32();
    m.frame = r.u32();
    m.width = r.u16();
    m.height = r.u16();
    if (!r.ok() || m.width < 1 || m.width > kLivePictureMaxWidth || m.height < 1 || m.height > kLivePictureMaxHeight)
        return false;
    m.luma = r.bytes(std::size_t(m.width) * m.height);
    return r.done();
}
bool decode(std::span<const uint8_t> p, ErrorReply& m) {
    WireReader r(p);
    m.code = static_cast<ErrorCode>(r.u16());
    m.message = r.str();
    return r.done();
}

}  // namespace easecam::protocol
