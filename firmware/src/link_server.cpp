#include "link_server.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>

#include "easecam/common/crc32.h"

namespace easecam::firmware {

namespace proto = easecam::protocol;
using proto::ErrorCode;
using proto::MsgType;

void ErrorText::set(const char* format, ...) {
    va_list args;
    va_start(args, format);
    const int n = std::vsnprintf(buf_.data(), buf_.size(), format, args);
    va_end(args);
    len_ = n < 0 ? 0 : std::min(static_cast<std::size_t>(n), buf_.size() - 1);
}

LinkServer::LinkServer(const DeviceIdentity& identity, LinkControl& control, TakeCatalog& catalog,
                       ByteSink& sink)
    : identity_(identity), control_(control), catalog_(catalog), sink_(sink) {}

void LinkServer::on_bytes(std::span<const uint8_t> bytes, uint64_t now_ms) {
    // A damaged frame gets no answer: the host's retry covers it (docs/protocol.md).
    rx_.feed(bytes, [&](const proto::Frame& f) { on_frame(f, now_ms); }, [](proto::FrameError) {});
}

void LinkServer::on_link_reset() {
    rx_.reset();
    hello_done_ = false;
    version_ = proto::kOldestProtocolVersion;
    reply_len_ = 0;
    last_request_id_ = 0;
    lease_until_ms_ = 0;
    picture_sent_ = false;
}

void LinkServer::on_frame(const proto::Frame& f, uint64_t now_ms) {
    if (f.type & proto::kReplyBit) return;  // replies and notifications never come to the device
    const uint8_t type_byte = f.type;
    uint32_t crc = easecam::crc32({&type_byte, 1});
    crc = easecam::crc32(f.payload, crc);
    const bool is_hello = f.type == proto::type_code(MsgType::kHello);
    if (!is_hello && f.request_id != 0 && f.request_id == last_request_id_ && crc == last_request_crc_ &&
        reply_len_ > 0) {
        ++repeats_;  // the answer was lost: send it again, do not do the work twice
        sink_.write({reply_wire_.data(), reply_len_});
        return;
    }
    std::span<uint8_t> room(payload_.data(), std::min(reply_limit_, payload_.size()));
    proto::WireWriter w(room);
    error_.clear();
    MsgType type = handle(f, w, now_ms);
    if (!w.ok()) {  // an answer that did not fit is a bug or a host limit too small
        w.rollback(0);
        error_.set("answer to %s does not fit in %zu bytes", proto::msg_type_name(f.type), room.size());
        type = fail(ErrorCode::kTooLarge, w);
    }
    reply_len_ = proto::encode_frame(proto::type_code(type), f.request_id, w.written(), reply_wire_);
    last_request_id_ = f.request_id;
    last_request_crc_ = crc;
    ++answered_;
    if (reply_len_ > 0) sink_.write({reply_wire_.data(), reply_len_});
}

MsgType LinkServer::fail(ErrorCode code, proto::WireWriter& w) {
    w.rollback(0);
    proto::ErrorReply e{code, error_.view()};
    if (e.message.empty()) e.message = proto::error_code_name(code);
    proto::encode(w, e);
    return MsgType::kError;
}

MsgType LinkServer::handle(const proto::Frame& f, proto::WireWriter& w, uint64_t now_ms) {
    const auto p = f.payload;
    const auto type = static_cast<MsgType>(f.type);
    if (type == MsgType::kHello) return on_hello(p, w);
    if (!hello_done_) {
        error_.set("send HELLO first");
        return fail(ErrorCode::kNeedHello, w);
    }
    switch (type) {
        case MsgType::kGetInfo: return on_info(p, w, now_ms);
        case MsgType::kListTakes: return on_list(p, w);
        case MsgType::kGetTake: return on_take(p, w);
        case MsgType::kGetSeries: return on_series(p, w);
        case MsgType::kReadFile: return on_read_file(p, w);
        case MsgType::kDeleteTake: return on_delete(p, w);
        case MsgType::kConfigGet: return on_config_get(p, w);
        case MsgType::kConfigSet: return on_config_set(p, w);
        case MsgType::kRecord: return on_record(p, w);
        case MsgType::kSubscribe: return on_subscribe(p, w, now_ms, f.request_id);
        default: break;
    }
    error_.set("unknown request type 0x%02x", f.type);
    return fail(ErrorCode::kUnknownType, w);
}

MsgType LinkServer::bad_request(MsgType request, proto::WireWriter& w) {
    error_.set("%s payload does not decode", proto::msg_type_name(proto::type_code(request)));
    return fail(ErrorCode::kBadRequest, w);
}

MsgType LinkServer::on_hello(std::span<const uint8_t> p, proto::WireWriter& w) {
    proto::Hello m;
    if (!proto::decode(p, m)) return bad_request(MsgType::kHello, w);
    // The highest version both speak (a version-1 host gets version-1 LIVE frames).
    const uint16_t common = std::min(m.version_max, proto::kProtocolVersion);
    if (common < m.version_min || common < proto::kOldestProtocolVersion) {
        error_.set("device speaks protocol %u..%u, host %u..%u", unsigned(proto::kOldestProtocolVersion),
                   unsigned(proto::kProtocolVersion), unsigned(m.version_min), unsigned(m.version_max));
        return fail(ErrorCode::kVersion, w);
    }
    if (m.max_body < 64) {
        error_.set("host accepts %u-byte frames, the device needs at least 64", unsigned(m.max_body));
        return fail(ErrorCode::kBadValue, w);
    }
    hello_done_ = true;
    picture_sent_ = false;
    version_ = common;
    reply_limit_ = std::min<std::size_t>(proto::kMaxPayloadBytes,
                                         std::size_t(m.max_body) - proto::kHeaderBytes - proto::kCrcBytes);
    proto::encode(w, proto::HelloReply{common, static_cast<uint16_t>(proto::kMaxBodyBytes),
                                       identity_.firmware_version, identity_.serial, identity_.model});
    return MsgType::kHelloReply;
}

MsgType LinkServer::on_info(std::span<const uint8_t> p, proto::WireWriter& w, uint64_t now_ms) {
    proto::GetInfo req;
    if (!proto::decode(p, req)) return bad_request(MsgType::kGetInfo, w);
    const StorageSpace space = catalog_.space();
    proto::Info m;
    m.firmware_version = identity_.firmware_version;
    m.serial = identity_.serial;
    m.model = identity_.model;
    m.state = control_.state();
    m.take_count = catalog_.take_count();
    m.storage_used_bytes = space.used_bytes;
    m.storage_free_bytes = space.free_bytes;
    m.uptime_ms = now_ms;
    m.active_take = control_.active_take();
    m.link_frames_ok = rx_.stats().frames;
    m.link_frames_bad = rx_.stats().errors();
    proto::encode(w, m);
    return MsgType::kInfo;
}

MsgType LinkServer::on_list(std::span<const uint8_t> p, proto::WireWriter& w) {
    proto::ListTakes req;
    if (!proto::decode(p, req)) return bad_request(MsgType::kListTakes, w);
    const uint32_t total = catalog_.take_count();
    proto::encode_head(w, proto::TakeList{total, req.first, {}});
    proto::ListWriter list(w);
    for (uint32_t i = req.first; i < total && list.count() < req.max_count; ++i) {
        const CatalogTake* t = catalog_.take_at(i);
        if (!t || !list.add(t->summary)) break;
    }
    return MsgType::kTakeList;
}

MsgType LinkServer::on_take(std::span<const uint8_t> p, proto::WireWriter& w) {
    proto::GetTake req;
    if (!proto::decode(p, req)) return bad_request(MsgType::kGetTake, w);
    const CatalogTake* t = catalog_.find(req.id);
    if (!t) {
        error_.set("no take %u on the device", unsigned(req.id));
        return fail(ErrorCode::kNotFound, w);
    }
    proto::TakeMeta m;
    m.summary = t->summary;
    m.timing_count = t->timing_count;
    m.gesture_count = t->gesture_count;
    m.analysis_flags = t->analysis_flags;
    m.marker_frame = t->marker_frame;
    proto::encode_head(w, m);
    proto::ListWriter files(w);
    for (const proto::FileEntry& f : t->files)
        if (!files.add(f)) {
            w.fail();  // a take's file list must fit whole
            break;
        }
    return MsgType::kTakeMeta;
}

MsgType LinkServer::on_series(std::span<const uint8_t> p, proto::WireWriter& w) {
    proto::GetSeries req;
    if (!proto::decode(p, req)) return bad_request(MsgType::kGetSeries, w);
    std::span<const int32_t> values;
    if (!catalog_.find(req.id) || !catalog_.series(req.id, req.kind, values)) {
        error_.set("no %s series for take %u", proto::series_kind_name(req.kind), unsigned(req.id));
        return fail(ErrorCode::kNotFound, w);
    }
    const std::size_t per = req.kind == proto::SeriesKind::kMarker ? 2 : 1;
    const uint32_t total = static_cast<uint32_t>(values.size() / per);
    const uint32_t first = std::min(req.first, total);
    proto::Series head;
    head.kind = req.kind;
    head.total = total;
    head.first = first;
    proto::encode_head(w, head);
    uint16_t count = 0;
    for (uint32_t i = first; i < total && count < req.max_count; ++i) {
        const bool added = per == 2 ? proto::add_value(w, proto::kSeriesCountOffset, count, values[2 * i],
                                                       values[2 * i + 1])
                                    : proto::add_value(w, proto::kSeriesCountOffset, count, values[i]);
        if (!added) break;
    }
    return MsgType::kSeries;
}

MsgType LinkServer::on_read_file(std::span<const uint8_t> p, proto::WireWriter& w) {
    proto::ReadFile req;
    if (!proto::decode(p, req)) return bad_request(MsgType::kReadFile, w);
    // FILE_DATA = u64 total, u64 offset, u16 len, then the bytes: read straight into place.
    constexpr std::size_t kHead = 8 + 8 + 2;
    if (w.size() != 0 || w.room() <= kHead) return fail(ErrorCode::kTooLarge, w);
    const std::size_t want = std::min<std::size_t>(req.max_len, w.room() - kHead);
    std::span<uint8_t> data(payload_.data() + kHead, want);
    uint64_t total = 0;
    std::size_t got = 0;
    const ErrorCode code = catalog_.read_file(req.id, req.name, req.offset, data, total, got, error_);
    if (code != ErrorCode::kOk) return fail(code, w);
    if (req.offset > total) {
        error_.set("offset %llu is past the end of %.*s (%llu bytes)", static_cast<unsigned long long>(req.offset),
                   int(req.name.size()), req.name.data(), static_cast<unsigned long long>(total));
        return fail(ErrorCode::kBadValue, w);
    }
    w.u64(total);
    w.u64(req.offset);
    w.u16(static_cast<uint16_t>(got));
    w.bytes(std::span<const uint8_t>(data.data(), got));  // same place: memmove is a no-op copy
    return MsgType::kFileData;
}

MsgType LinkServer::on_delete(std::span<const uint8_t> p, proto::WireWriter& w) {
    proto::DeleteTake req;
    if (!proto::decode(p, req)) return bad_request(MsgType::kDeleteTake, w);
    if (req.id == control_.active_take()) {
        error_.set("take %u is being recorded or analysed", unsigned(req.id));
        return fail(ErrorCode::kInvalidState, w);
    }
    const ErrorCode code = catalog_.remove(req.id, error_);
    if (code != ErrorCode::kOk) return fail(code, w);
    proto::encode(w, proto::Deleted{req.id});
    return MsgType::kDeleted;
}

MsgType LinkServer::on_config_get(std::span<const uint8_t> p, proto::WireWriter& w) {
    proto::ConfigGet req;
    if (!proto::decode(p, req)) return bad_request(MsgType::kConfigGet, w);
    const uint16_t total = control_.config_count();
    proto::encode_head(w, proto::Config{total, req.first, {}});
    proto::ListWriter list(w);
    for (uint16_t i = req.first; i < total; ++i)
        if (!list.add(control_.config_entry(i))) break;
    return MsgType::kConfig;
}

MsgType LinkServer::on_config_set(std::span<const uint8_t> p, proto::WireWriter& w) {
    proto::ConfigSet req;
    if (!proto::decode(p, req)) return bad_request(MsgType::kConfigSet, w);
    proto::ConfigApplies applies = proto::ConfigApplies::kNow;
    const ErrorCode code = control_.config_set(req.key, req.value, applies, error_);
    if (code != ErrorCode::kOk) return fail(code, w);
    std::string_view stored = req.value;
    for (uint16_t i = 0; i < control_.config_count(); ++i) {
        const proto::ConfigEntry e = control_.config_entry(i);
        if (e.key == req.key) {
            stored = e.value;
            break;
        }
    }
    proto::encode(w, proto::ConfigSetReply{version_, req.key, stored, applies});
    return MsgType::kConfigSetReply;
}

MsgType LinkServer::on_record(std::span<const uint8_t> p, proto::WireWriter& w) {
    proto::Record req;
    if (!proto::decode(p, req)) return bad_request(MsgType::kRecord, w);
    uint32_t take_id = 0;
    const ErrorCode code = control_.record(req.action, take_id, error_);
    if (code != ErrorCode::kOk) return fail(code, w);
    proto::encode(w, proto::RecordReply{control_.state(), take_id});
    return MsgType::kRecordReply;
}

MsgType LinkServer::on_subscribe(std::span<const uint8_t> p, proto::WireWriter& w, uint64_t now_ms,
                                 uint16_t request_id) {
    proto::Subscribe req;
    if (!proto::decode(p, req)) return bad_request(MsgType::kSubscribe, w);
    const uint16_t lease = std::min(req.lease_ms, kMaxLeaseMs);
    if (!subscribed(now_ms)) picture_sent_ = false;  // a new subscription gets a picture at once
    lease_until_ms_ = lease ? now_ms + lease : 0;
    live_request_id_ = request_id;
    proto::encode(w, proto::Subscribed{lease});
    return MsgType::kSubscribed;
}

void LinkServer::send_live(const LiveSample& sample, proto::DeviceState state, uint64_t now_ms) {
    proto::Live m;
    m.version = version_;
    m.seq = live_seq_++;
    m.state = state;
    m.take_id = sample.take_id;
    m.frame = sample.frame;
    m.speed_q8 = sample.speed_q8;
    m.marker_x_q8 = sample.marker_x_q8;
    m.marker_y_q8 = sample.marker_y_q8;
    m.flags = sample.marker_placed ? proto::kLiveMarkerPlaced : 0;
    m.reliable_permille = static_cast<uint16_t>(std::clamp<int32_t>(sample.reliable_permille, 0, 1000));
    const std::size_t n = proto::encode_message(m, live_request_id_, live_wire_);
    if (n > 0) sink_.write({live_wire_.data(), n});
    last_live_ms_ = now_ms;
    last_live_state_ = state;
}

void LinkServer::publish_live(const LiveSample& sample, uint64_t now_ms) {
    last_sample_ = sample;
    if (subscribed(now_ms)) send_live(sample, control_.state(), now_ms);
}

void LinkServer::publish_picture(const LiveFrame& frame, uint64_t now_ms) {
    if (version_ < proto::kLivePictureVersion || !subscribed(now_ms)) return;
    // Paced by capture time; a clock that went back (a replayed recording) starts again.
    if (picture_sent_ && frame.capture_ms >= last_picture_capture_ms_ &&
        frame.capture_ms < last_picture_capture_ms_ + proto::kLivePictureIntervalMs)
        return;
    if (sink_.queued_bytes() > 0) return;  // the line is behind: answers first, a picture later
    const std::size_t room = reply_limit_ > proto::kLivePictureHeadBytes ? reply_limit_ - proto::kLivePictureHeadBytes : 0;
    const proto::LivePictureSize size = proto::live_picture_size(frame.width, frame.height, room);
    const std::size_t bytes = std::size_t(size.width) * size.height;
    if (size.factor == 0 || bytes > picture_luma_.size()) return;
    const std::span<uint8_t> luma(picture_luma_.data(), bytes);
    if (!proto::downscale_luma(frame.luma, frame.width, frame.height, frame.stride, size, luma)) return;
    proto::LivePicture m{picture_seq_++, frame.take_id, frame.frame, size.width, size.height, luma};
    const std::size_t n = proto::encode_message(m, live_request_id_, live_wire_);
    if (n > 0) sink_.write({live_wire_.data(), n});
    picture_sent_ = true;
    last_picture_capture_ms_ = frame.capture_ms;
}

void LinkServer::poll(uint64_t now_ms) {
    if (!subscribed(now_ms)) return;
    const proto::DeviceState state = control_.state();
    if (state != last_live_state_ || now_ms >= last_live_ms_ + kHeartbeatMs) {
        // While recording, the last analysed frame again; otherwise no speed to show.
        LiveSample s = state == protocol::DeviceState::kRecording ? last_sample_ : LiveSample{};
        if (control_.active_take()) s.take_id = control_.active_take();
        send_live(s, state, now_ms);
    }
}

}  // namespace easecam::firmware
