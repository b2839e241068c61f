#include "protocol/samples.h"

#include <algorithm>
#include <array>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace easecam::test {
namespace proto = easecam::protocol;
namespace {

template <class Fill>
SampleFrame make(std::string name, proto::MsgType type, uint16_t id, Fill&& fill) {
    std::array<uint8_t, proto::kMaxPayloadBytes> payload;
    proto::WireWriter w(payload);
    fill(w);
    if (!w.ok()) throw std::runtime_error("sample " + name + " does not fit");
    std::vector<uint8_t> wire(proto::kMaxWireBytes);
    const std::size_t n = proto::encode_frame(proto::type_code(type), id, w.written(), wire);
    if (n == 0) throw std::runtime_error("sample " + name + " does not frame");
    wire.resize(n);
    return {std::move(name), id, std::move(wire)};
}

template <class M>
SampleFrame make_msg(std::string name, uint16_t id, const M& m) {
    return make(std::move(name), proto::MessageType<M>::value, id,
                [&](proto::WireWriter& w) { proto::encode(w, m); });
}

}  // namespace

proto::TakeSummary sample_take_summary(int which) {
    proto::TakeSummary s;
    if (which == 0) {
        s.id = 41;
        s.time_utc = "2025-01-01T10:00:00.250Z";
        s.duration_ms = 4000;
        s.frames = 120;
        s.dropped_frames = 0;
        s.flags = proto::kTakeSegmentFound | proto::kTakeFramesStored;
        s.width = 160;
        s.height = 120;
        s.fps_num = 30;
        s.fps_den = 1;
        s.offset_q8 = 90;     // 0.35 px/frame
        s.segment_ts = 30;
        s.segment_te = 95;
        s.peak_speed_q8 = 1024;  // 4 px/frame
        s.spark_count = 8;
        const uint8_t spark[8] = {0, 10, 80, 200, 255, 160, 40, 0};
        for (int i = 0; i < 8; ++i) s.spark[std::size_t(i)] = spark[i];
    } else {
        s.id = 42;
        s.time_utc = "";  // clock not set
        s.duration_ms = 1500;
        s.frames = 45;
        s.dropped_frames = 2;
        s.flags = proto::kTakeRejected;
        s.width = 160;
        s.height = 120;
        s.fps_num = 30000;
        s.fps_den = 1001;
        s.offset_q8 = 0;
        s.peak_speed_q8 = 60;
        s.spark_count = 0;
    }
    return s;
}

std::vector<int32_t> sample_speed_q8() {
    return {proto::kUndefinedSpeed, proto::kUndefinedSpeed, 88, 92, 400, 1024, 300, 91};
}

std::vector<int32_t> sample_marker_q8() {
    std::vector<int32_t> xy;
    for (int t = 0; t < 120; ++t) {
        xy.push_back((40 + t / 3) * 256);
        xy.push_back(60 * 256);
    }
    xy[200] = 80 * 256;
    xy[201] = 60 * 256;
    xy[202] = 81 * 256 + 128;
    xy[203] = 59 * 256 - 64;
    return xy;
}

std::vector<int32_t> sample_timing_q30() { return {1 << 28, 1 << 29, 1 << 28}; }

std::vector<uint8_t> sample_frames_file() {
    std::vector<uint8_t> f(65546);
    for (std::size_t i = 0; i < f.size(); ++i) f[i] = static_cast<uint8_t>(i * 7 + 3);
    const uint8_t tail[] = {'F', 'R', 'A', 'M', 'E', '\n', 0x00, 0x10, 0x80, 0xFF};
    std::copy(std::begin(tail), std::end(tail), f.end() - 10);
    return f;
}

std::vector<proto::ConfigEntry> sample_config() {
    return {{"fps", "30", "camera frame rate, Hz (10..120)"},
            {"keep_frames", "true", "store each take's frames"}};
}

std::vector<SampleFrame> sample_frames() {
    std::vector<SampleFrame> out;
    out.push_back(make_msg("hello", 1, proto::Hello{}));
    out.push_back(make_msg("hello_reply", 1,
                           proto::HelloReply{proto::kProtocolVersion, 4096, kSampleFirmware, kSampleSerial, kSampleModel}));
    out.push_back(make_msg("get_info", 2, proto::GetInfo{}));
    {
        proto::Info m;
        m.firmware_version = kSampleFirmware;
        m.serial = kSampleSerial;
        m.model = kSampleModel;
        m.state = proto::DeviceState::kRecording;
        m.take_count = 2;
        m.storage_used_bytes = 3456789;
        m.storage_free_bytes = 1000000000;
        m.uptime_ms = 61000;
        m.active_take = 43;
        m.link_frames_ok = 17;
        m.link_frames_bad = 1;
        out.push_back(make_msg("info", 2, m));
    }
    out.push_back(make_msg("list_takes", 3, proto::ListTakes{0, 0xFFFF}));
    out.push_back(make("take_list", proto::MsgType::kTakeList, 3, [](proto::WireWriter& w) {
        proto::encode_head(w, proto::TakeList{2, 0, {}});
        proto::ListWriter items(w);
        items.add(sample_take_summary(0));
        items.add(sample_take_summary(1));
    }));
    out.push_back(make_msg("get_take", 4, proto::GetTake{41}));
    out.push_back(make("take_meta", proto::MsgType::kTakeMeta, 4, [](proto::WireWriter& w) {
        proto::TakeMeta m;
        m.summary = sample_take_summary(0);
        m.timing_count = 65;
        m.gesture_count = 1;
        m.analysis_flags = proto::kOffsetAutomatic | proto::kMarkerAutomatic;
        m.marker_frame = 28;
        proto::encode_head(w, m);
        proto::ListWriter files(w);
        files.add(proto::FileEntry{"analysis.json", 5123, 0x1234ABCDu});
        files.add(proto::FileEntry{"frames.y4m", 65546, 0xDEADBEEFu});
    }));
    out.push_back(make_msg("get_series_speed", 5,
                           proto::GetSeries{41, proto::SeriesKind::kSpeed, 0, 0xFFFF}));
    out.push_back(make("series_speed", proto::MsgType::kSeries, 5, [](proto::WireWriter& w) {
        proto::Series head;
        head.kind = proto::SeriesKind::kSpeed;
        head.total = 8;
        head.first = 0;
        proto::encode_head(w, head);
        uint16_t count = 0;
        for (int32_t v : sample_speed_q8()) proto::add_value(w, proto::kSeriesCountOffset, count, v);
    }));
    out.push_back(make_msg("get_series_marker", 6,
                           proto::GetSeries{41, proto::SeriesKind::kMarker, 100, 2}));
    out.push_back(make("series_marker", proto::MsgType::kSeries, 6, [](proto::WireWriter& w) {
        proto::Series head;
        head.kind = proto::SeriesKind::kMarker;
        head.total = 120;
        head.first = 100;
        proto::encode_head(w, head);
        uint16_t count = 0;
        const auto xy = sample_marker_q8();
        for (std::size_t t = 100; t < 102; ++t)
            proto::add_value(w, proto::kSeriesCountOffset, count, xy[2 * t], xy[2 * t + 1]);
    }));
    out.push_back(make("series_timing", proto::MsgType::kSeries, 7, [](proto::WireWriter& w) {
        proto::Series head;
        head.kind = proto::SeriesKind::kTiming;
        head.total = 3;
        head.first = 0;
        proto::encode_head(w, head);
        uint16_t count = 0;
        for (int32_t v : sample_timing_q30()) proto::add_value(w, proto::kSeriesCountOffset, count, v);
    }));
    out.push_back(make_msg("read_file", 8, proto::ReadFile{41, "frames.y4m", 65536, 1024}));
    {
        const auto file = sample_frames_file();
        const std::span<const uint8_t> tail(file.data() + 65536, 10);  // the last 10 bytes
        out.push_back(make_msg("file_data", 8, proto::FileData{65546, 65536, tail}));
    }
    out.push_back(make_msg("delete_take", 9, proto::DeleteTake{42}));
    out.push_back(make_msg("deleted", 9, proto::Deleted{42}));
    out.push_back(make_msg("config_get", 10, proto::ConfigGet{0}));
    out.push_back(make("config", proto::MsgType::kConfig, 10, [](proto::WireWriter& w) {
        proto::encode_head(w, proto::Config{2, 0, {}});
        proto::ListWriter entries(w);
        for (const auto& e : sample_config()) entries.add(e);
    }));
    out.push_back(make_msg("config_set", 11, proto::ConfigSet{"fps", "60"}));
    out.push_back(make_msg("config_set_reply", 11, proto::ConfigSetReply{1, "fps", "60", proto::ConfigApplies::kNow}));
    out.push_back(make_msg("config_set_reply_v2", 11,
                           proto::ConfigSetReply{2, "fps", "60", proto::ConfigApplies::kRestart}));
    out.push_back(make_msg("record_start", 12, proto::Record{proto::RecordAction::kStart}));
    out.push_back(make_msg("record_reply", 12,
                           proto::RecordReply{proto::DeviceState::kRecording, 43}));
    out.push_back(make_msg("subscribe", 13, proto::Subscribe{2000}));
    out.push_back(make_msg("subscribed", 13, proto::Subscribed{2000}));
    {
        // The same notification in both layouts: "live" for a version-1 host, "live_v2" adds
        // the marker's state and reliability.
        proto::Live m;
        m.seq = 7;
        m.state = proto::DeviceState::kRecording;
        m.take_id = 43;
        m.frame = 41;
        m.speed_q8 = 512;
        m.marker_x_q8 = 80 * 256;
        m.marker_y_q8 = 60 * 256;
        m.flags = proto::kLiveMarkerPlaced;
        m.reliable_permille = 930;
        m.version = 1;
        out.push_back(make_msg("live", 13, m));
        m.version = 2;
        out.push_back(make_msg("live_v2", 13, m));
    }
    {
        // A 4 x 3 picture (a real one is up to 80 x 60): a ramp, so byte order shows.
        static const uint8_t luma[12] = {0, 16, 32, 48, 64, 80, 96, 112, 128, 144, 160, 255};
        out.push_back(make_msg("live_picture", 13, proto::LivePicture{3, 43, 41, 4, 3, luma}));
    }
    out.push_back(make_msg("error", 14,
                           proto::ErrorReply{proto::ErrorCode::kNotFound, "no take 49 on the device"}));
    return out;
}

std::string to_hex(const std::vector<uint8_t>& bytes) {
    static const char* digits = "0123456789abcdef";
    std::string s;
    for (uint8_t b : bytes) {
        s += digits[b >> 4];
        s += digits[b & 15];
    }
    return s;
}

std::vector<uint8_t> from_hex(const std::string& hex) {
    auto nibble = [](char c) -> int {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        if (c >= 'A' && c <= 'F') return c - 'A' + 10;
        throw std::runtime_error(std::string("bad hex digit '") + c + "'");
    };
    if (hex.size() % 2) throw std::runtime_error("odd hex length");
    std::vector<uint8_t> out;
    for (std::size_t i = 0; i < hex.size(); i += 2)
        out.push_back(static_cast<uint8_t>(nibble(hex[i]) * 16 + nibble(hex[i + 1])));
    return out;
}

std::string vectors_path() { return std::string(EASECAM_SOURCE_DIR) + "/tests/protocol/vectors.txt"; }

std::vector<VectorLine> read_vectors() {
    std::ifstream in(vectors_path());
    if (!in) throw std::runtime_error("cannot read " + vectors_path());
    std::vector<VectorLine> out;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream fields(line);
        VectorLine v;
        fields >> v.kind;
        std::string f;
        while (fields >> f) v.fields.push_back(f);
        out.push_back(std::move(v));
    }
    return out;
}

}  // namespace easecam::test
