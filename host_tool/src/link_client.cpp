#include "link_client.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <random>

namespace easecam::host {

namespace proto = easecam::protocol;
using proto::MsgType;

namespace {

int64_t now_ms() {
    using namespace std::chrono;
    return duration_cast<milliseconds>(steady_clock::now().time_since_epoch()).count();
}

bool is_slow(MsgType t) {
    return t == MsgType::kRecord || t == MsgType::kDeleteTake || t == MsgType::kConfigSet;
}

template <class M>
std::vector<uint8_t> payload_of(const M& m) {
    std::array<uint8_t, proto::kMaxPayloadBytes> buf;
    proto::WireWriter w(buf);
    proto::encode(w, m);
    return {w.written().begin(), w.written().end()};
}

Error bad_reply(MsgType t) {
    return make_error(std::string("the device's answer to ") + proto::msg_type_name(proto::type_code(t)) +
                      " does not decode (incompatible firmware?)");
}

LiveEvent live_event(const proto::Live& m) {
    LiveEvent e;
    e.version = m.version;
    e.seq = m.seq;
    e.state = m.state;
    e.take_id = m.take_id;
    e.frame = m.frame;
    e.speed_q8 = m.speed_q8;
    e.marker_x_q8 = m.marker_x_q8;
    e.marker_y_q8 = m.marker_y_q8;
    e.marker_placed = (m.flags & proto::kLiveMarkerPlaced) != 0;
    e.reliable_permille = m.reliable_permille;
    return e;
}

}  // namespace

const RemoteFile* TakeDetails::file(const std::string& name) const {
    for (const auto& f : files)
        if (f.name == name) return &f;
    return nullptr;
}

std::optional<uint32_t> parse_take_id(const std::string& text) {
    std::string digits = text;
    if (digits.rfind("take-", 0) == 0) digits = digits.substr(5);
    if (digits.empty() || digits.size() > 10 || !std::all_of(digits.begin(), digits.end(), ::isdigit))
        return std::nullopt;
    const unsigned long long v = std::stoull(digits);
    if (v == 0 || v > 0xFFFFFFFFull) return std::nullopt;
    return static_cast<uint32_t>(v);
}

Client::Client(ByteLink& link, ClientOptions options) : link_(link), options_(std::move(options)) {
    request_id_ = options_.first_request_id;
    if (request_id_ == 0) {
        std::random_device rd;
        request_id_ = static_cast<uint16_t>(rd() % 60000 + 1);
    }
}

void Client::trace(const std::string& line) const {
    if (options_.trace) options_.trace(line);
}

uint16_t Client::next_id() {
    const uint16_t id = request_id_;
    request_id_ = static_cast<uint16_t>(request_id_ + 1);
    if (request_id_ == 0) request_id_ = 1;
    return id;
}

Expected<Client::Reply> Client::attempt_all(MsgType type, const std::vector<uint8_t>& payload) {
    const uint16_t id = next_id();
    std::vector<uint8_t> wire(proto::kMaxWireBytes);
    wire.resize(proto::encode_frame(proto::type_code(type), id, payload, wire));
    if (wire.empty()) return make_error(std::string("request ") + proto::msg_type_name(proto::type_code(type)) + " too large");
    const bool slow = is_slow(type);
    // Retransmission timeout from the measured round trip (RFC 6298's estimator).
    const double rto = srtt_ms_ < 0 ? options_.timeout_ms : srtt_ms_ + std::max(4 * rttvar_ms_, 10.0);
    const uint8_t want = proto::reply_type(type);
    ++counters_.requests;
    std::array<uint8_t, 8192> buf;
    uint32_t timeouts = 0;
    uint32_t damaged = 0;
    for (int attempt = 0; attempt <= options_.retries; ++attempt) {
        last_attempts_ = attempt + 1;
        if (attempt > 0) {
            ++counters_.resends;
            trace("resend " + std::string(proto::msg_type_name(proto::type_code(type))) + " id " + std::to_string(id) +
                  " (attempt " + std::to_string(attempt + 1) + ")");
        }
        if (Status s = link_.write(wire); !s) {
            last_failure_ = Failure::kLinkLost;
            return s.error();
        }
        const int timeout = slow ? options_.slow_timeout_ms
                                 : static_cast<int>(std::clamp(rto * double(1 << std::min(attempt, 10)),
                                                               double(options_.min_timeout_ms), double(options_.timeout_ms)));
        const int64_t sent_at = now_ms();
        const int64_t deadline = sent_at + timeout;
        std::optional<Reply> answer;
        bool bad_frame = false;
        while (!answer && !bad_frame) {
            const int64_t left = deadline - now_ms();
            if (left <= 0) {
                ++counters_.timeouts;
                ++timeouts;
                break;
            }
            auto n = link_.read(buf, static_cast<int>(left));
            if (!n) {
                last_failure_ = Failure::kLinkLost;
                return n.error();
            }
            rx_.feed(
                std::span<const uint8_t>(buf.data(), *n),
                [&](const proto::Frame& f) {
                    if (on_notification(f)) return;
                    if (answer || f.request_id != id || (f.type != want && f.type != proto::type_code(MsgType::kError))) {
                        ++counters_.stale;
                        return;
                    }
                    answer = Reply{f.type, {f.payload.begin(), f.payload.end()}};
                },
                [&](proto::FrameError e) {
                    ++counters_.bad_frames;
                    ++damaged;
                    bad_frame = true;
                    trace(std::string("damaged frame: ") + proto::frame_error_text(e));
                });
        }
        if (answer) {
            if (attempt == 0 && !slow) {  // Karn: only unambiguous samples
                const double sample = double(now_ms() - sent_at);
                if (srtt_ms_ < 0) {
                    srtt_ms_ = sample;
                    rttvar_ms_ = sample / 2;
                } else {
                    rttvar_ms_ = 0.75 * rttvar_ms_ + 0.25 * std::abs(srtt_ms_ - sample);
                    srtt_ms_ = 0.875 * srtt_ms_ + 0.125 * sample;
                }
                counters_.srtt_ms = srtt_ms_;
            }
            return std::move(*answer);
        }
    }
    last_failure_ = Failure::kNoAnswer;
    return make_error("no answer from " + link_.name() + " to " + proto::msg_type_name(proto::type_code(type)) + " after " +
                      std::to_string(options_.retries + 1) + " attempts (" + std::to_string(timeouts) + " timeouts, " +
                      std::to_string(damaged) + " damaged frames)");
}

Expected<Client::Reply> Client::call(MsgType type, const std::vector<uint8_t>& payload) {
    if (type != MsgType::kHello && !hello_done_)
        if (auto h = hello(); !h) return h.error();
    for (int round = 0; round < 2; ++round) {
        auto r = attempt_all(type, payload);
        if (!r) return r;
        if (r->type != proto::type_code(MsgType::kError)) {
            last_code_ = proto::ErrorCode::kOk;
            last_failure_ = Failure::kNone;
            return r;
        }
        last_failure_ = Failure::kRefused;
        proto::ErrorReply e;
        if (!proto::decode(r->payload, e)) return bad_reply(type);
        last_code_ = e.code;
        if (e.code == proto::ErrorCode::kNeedHello && type != MsgType::kHello && round == 0) {
            trace("the device asks for HELLO (it restarted?)");
            hello_done_ = false;
            if (auto h = hello(); !h) return h.error();
            continue;
        }
        return make_error(e.message.empty() ? std::string(proto::error_code_name(e.code)) : std::string(e.message));
    }
    return make_error("the device keeps asking for HELLO");
}

template <class M>
Expected<Client::Reply> Client::call_message(const M& m) {
    return call(proto::MessageType<M>::value, payload_of(m));
}

Expected<DeviceHello> Client::hello() {
    ++counters_.hellos;
    link_.discard_input();
    rx_.reset();
    auto r = call_message(proto::Hello{options_.protocol_min, options_.protocol_max,
                                       static_cast<uint16_t>(proto::kMaxBodyBytes)});
    if (!r) return r.error();
    proto::HelloReply m;
    if (!proto::decode(r->payload, m)) return bad_reply(MsgType::kHello);
    device_ = {m.version, m.max_body, std::string(m.firmware_version), std::string(m.serial), std::string(m.model)};
    hello_done_ = true;
    trace("hello: " + device_.model + " " + device_.serial + " firmware " + device_.firmware_version + " protocol " +
          std::to_string(device_.version) + " via " + link_.backend());
    return device_;
}

Expected<DeviceInfo> Client::info() {
    auto r = call_message(proto::GetInfo{});
    if (!r) return r.error();
    proto::Info m;
    if (!proto::decode(r->payload, m)) return bad_reply(MsgType::kGetInfo);
    DeviceInfo i;
    i.protocol_version = m.protocol_version;
    i.firmware_version = m.firmware_version;
    i.serial = m.serial;
    i.model = m.model;
    i.state = m.state;
    i.take_count = m.take_count;
    i.storage_used_bytes = m.storage_used_bytes;
    i.storage_free_bytes = m.storage_free_bytes;
    i.uptime_ms = m.uptime_ms;
    i.active_take = m.active_take;
    i.link_frames_ok = m.link_frames_ok;
    i.link_frames_bad = m.link_frames_bad;
    return i;
}

namespace {

TakeRow row_of(const proto::TakeSummary& s) {
    TakeRow row{s, std::string(s.time_utc)};
    row.summary.time_utc = {};
    return row;
}

}  // namespace

Expected<std::vector<TakeRow>> Client::list_takes() {
    std::vector<TakeRow> rows;
    uint32_t first = 0;
    for (;;) {
        auto r = call_message(proto::ListTakes{first, 0xFFFF});
        if (!r) return r.error();
        proto::TakeList m;
        if (!proto::decode(r->payload, m) || m.first != first) return bad_reply(MsgType::kListTakes);
        m.takes.for_each([&](const proto::TakeSummary& s) { rows.push_back(row_of(s)); });
        first += m.takes.count;
        if (first >= m.total) break;
        if (m.takes.count == 0) return make_error("the device lists no takes past " + std::to_string(first));
    }
    return rows;
}

Expected<TakeDetails> Client::take(uint32_t id) {
    auto r = call_message(proto::GetTake{id});
    if (!r) return r.error();
    proto::TakeMeta m;
    if (!proto::decode(r->payload, m)) return bad_reply(MsgType::kGetTake);
    TakeDetails d;
    d.row = row_of(m.summary);
    d.timing_count = m.timing_count;
    d.gesture_count = m.gesture_count;
    d.analysis_flags = m.analysis_flags;
    d.marker_frame = m.marker_frame;
    m.files.for_each([&](const proto::FileEntry& f) { d.files.push_back({std::string(f.name), f.size, f.crc32}); });
    return d;
}

Expected<std::vector<int32_t>> Client::series(uint32_t id, proto::SeriesKind kind) {
    std::vector<int32_t> values;
    uint32_t first = 0;
    for (;;) {
        auto r = call_message(proto::GetSeries{id, kind, first, 0xFFFF});
        if (!r) return r.error();
        proto::Series m;
        if (!proto::decode(r->payload, m) || m.kind != kind || m.first != first) return bad_reply(MsgType::kGetSeries);
        for (std::size_t i = 0; i < m.count; ++i) {
            values.push_back(m.value(i, 0));
            if (kind == proto::SeriesKind::kMarker) values.push_back(m.value(i, 1));
        }
        first += m.count;
        if (first >= m.total) break;
        if (m.count == 0) return make_error("the device sends no values past " + std::to_string(first));
    }
    return values;
}

uint16_t Client::max_read_len() const {
    const std::size_t body = std::min<std::size_t>(device_.max_body ? device_.max_body : 256, proto::kMaxBodyBytes);
    return static_cast<uint16_t>(body - proto::kHeaderBytes - proto::kCrcBytes - (8 + 8 + 2));
}

Expected<FileChunk> Client::read_file(uint32_t id, const std::string& name, uint64_t offset, uint16_t max_len) {
    auto r = call_message(proto::ReadFile{id, name, offset, max_len});
    if (!r) return r.error();
    proto::FileData m;
    if (!proto::decode(r->payload, m) || m.offset != offset) return bad_reply(MsgType::kReadFile);
    return FileChunk{m.total_size, m.offset, {m.data.begin(), m.data.end()}};
}

Status Client::delete_take(uint32_t id) {
    auto r = call_message(proto::DeleteTake{id});
    if (!r) return r.error();
    proto::Deleted m;
    if (!proto::decode(r->payload, m) || m.id != id) return bad_reply(MsgType::kDeleteTake);
    return {};
}

Expected<std::vector<ConfigItem>> Client::config() {
    std::vector<ConfigItem> items;
    uint16_t first = 0;
    for (;;) {
        auto r = call_message(proto::ConfigGet{first});
        if (!r) return r.error();
        proto::Config m;
        if (!proto::decode(r->payload, m) || m.first != first) return bad_reply(MsgType::kConfigGet);
        m.entries.for_each([&](const proto::ConfigEntry& e) {
            items.push_back({std::string(e.key), std::string(e.value), std::string(e.help)});
        });
        first = static_cast<uint16_t>(first + m.entries.count);
        if (first >= m.total) break;
        if (m.entries.count == 0) return make_error("the device sends no configuration past " + std::to_string(first));
    }
    return items;
}

Expected<ConfigItem> Client::set_config(const std::string& key, const std::string& value) {
    auto r = call_message(proto::ConfigSet{key, value});
    if (!r) return r.error();
    proto::ConfigSetReply m;
    if (!proto::decode(r->payload, m)) return bad_reply(MsgType::kConfigSet);
    ConfigItem item{std::string(m.key), std::string(m.value), {}};
    item.applies = m.applies;
    item.applies_known = m.version >= 2;
    return item;
}

Expected<std::pair<uint32_t, proto::DeviceState>> Client::record(proto::RecordAction action) {
    auto r = call_message(proto::Record{action});
    if (!r) return r.error();
    proto::RecordReply m;
    if (!proto::decode(r->payload, m)) return bad_reply(MsgType::kRecord);
    return std::pair{m.take_id, m.state};
}

Expected<uint16_t> Client::subscribe(uint16_t lease_ms) {
    auto r = call_message(proto::Subscribe{lease_ms});
    if (!r) return r.error();
    proto::Subscribed m;
    if (!proto::decode(r->payload, m)) return bad_reply(MsgType::kSubscribe);
    return m.lease_ms;
}

bool Client::on_notification(const proto::Frame& f) {
    if (f.type == proto::type_code(MsgType::kLive)) {
        proto::Live m;
        if (proto::decode(f.payload, m)) live_.push_back(live_event(m));
        else ++counters_.stale;
        return true;
    }
    if (f.type == proto::type_code(MsgType::kLivePicture)) {
        proto::LivePicture m;
        if (proto::decode(f.payload, m))
            picture_ = LivePictureEvent{m.seq, m.take_id, m.frame, m.width, m.height, {m.luma.begin(), m.luma.end()}};
        else
            ++counters_.stale;
        return true;
    }
    return false;
}

std::optional<LivePictureEvent> Client::take_picture() {
    std::optional<LivePictureEvent> out = std::move(picture_);
    picture_.reset();
    return out;
}

Expected<std::optional<LiveEvent>> Client::next_live(int timeout_ms) {
    const int64_t deadline = now_ms() + timeout_ms;
    std::array<uint8_t, 8192> buf;
    while (live_.empty()) {
        const int64_t left = deadline - now_ms();
        if (left <= 0) return std::optional<LiveEvent>{};
        auto n = link_.read(buf, static_cast<int>(left));
        if (!n) return n.error();
        rx_.feed(
            std::span<const uint8_t>(buf.data(), *n),
            [&](const proto::Frame& f) {
                if (!on_notification(f)) ++counters_.stale;
            },
            [&](proto::FrameError) { ++counters_.bad_frames; });
    }
    LiveEvent e = live_.front();
    live_.pop_front();
    return std::optional<LiveEvent>{e};
}

}  // namespace easecam::host
