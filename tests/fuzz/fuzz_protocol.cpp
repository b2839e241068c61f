// Fuzz targets: the serial protocol on both sides (docs/protocol.md).
//  - link_frames: an arbitrary byte stream through the COBS + CRC-32 frame receiver, split at
//    places the input chooses; and the same bytes through cobs_decode() as one frame.
//  - device_requests: frames built from the input (right CRC, so the message decoders are
//    reached) and raw bytes, into easecamd's real link handler (make_link_handler: LinkServer,
//    the store's catalogue, CONFIG_SET's validation) over a real take store. Every byte it
//    answers must be a well-formed reply that the host's decoders accept.
//  - host_responses: the host tool's Client and `pull` against a device whose every answer
//    comes from the input (the right request id and reply type most of the time, so the
//    reply decoders and the library's checks are reached). Nothing may be written outside
//    the library, whatever the device says.
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "config.h"
#include "device_link.h"
#include "easecam/algo/analysis.h"
#include "easecam/algo/fixed_point.h"
#include "easecam/common/analysis_json.h"
#include "easecam/common/log.h"
#include "easecam/common/protocol/frame.h"
#include "easecam/common/protocol/messages.h"
#include "easecam/common/take_store.h"
#include "fuzz_device.h"
#include "fuzz_support.h"
#include "fuzz_targets.h"
#include "link_client.h"
#include "take_library.h"

namespace easecam::fuzz {

namespace proto = easecam::protocol;
namespace fs = std::filesystem;

namespace {

// Reads the input as a sequence of pieces.
class Pieces {
public:
    Pieces(const uint8_t* data, std::size_t size) : data_(data), size_(size) {}
    bool empty() const { return pos_ >= size_; }
    uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }
    uint16_t u16() { return static_cast<uint16_t>(byte() | (byte() << 8)); }
    std::span<const uint8_t> take(std::size_t n) {
        n = std::min(n, size_ - std::min(pos_, size_));
        std::span<const uint8_t> s(data_ + pos_, n);
        pos_ += n;
        return s;
    }

private:
    const uint8_t* data_;
    std::size_t size_;
    std::size_t pos_ = 0;
};

std::vector<uint8_t> frame_bytes(uint8_t type, uint16_t id, std::span<const uint8_t> payload, uint8_t flags = 0) {
    std::vector<uint8_t> wire(proto::kMaxWireBytes);
    wire.resize(proto::encode_frame(type, id, payload, wire, flags));
    return wire;
}

template <class M>
bool decodes_as(std::span<const uint8_t> p) {
    M m;
    return proto::decode(p, m);
}

// Whether a reply payload decodes as what its type says (the host's decoders, list items included).
bool reply_decodes(uint8_t type, std::span<const uint8_t> p) {
    using T = proto::MsgType;
    switch (static_cast<T>(type)) {
        case T::kHelloReply: return decodes_as<proto::HelloReply>(p);
        case T::kInfo: return decodes_as<proto::Info>(p);
        case T::kTakeList: {
            proto::TakeList m;
            return proto::decode(p, m) && m.takes.for_each([](const proto::TakeSummary&) {});
        }
        case T::kTakeMeta: {
            proto::TakeMeta m;
            return proto::decode(p, m) && m.files.for_each([](const proto::FileEntry&) {});
        }
        case T::kSeries: return decodes_as<proto::Series>(p);
        case T::kFileData: return decodes_as<proto::FileData>(p);
        case T::kDeleted: return decodes_as<proto::Deleted>(p);
        case T::kConfig: {
            proto::Config m;
            return proto::decode(p, m) && m.entries.for_each([](const proto::ConfigEntry&) {});
        }
        case T::kConfigSetReply: return decodes_as<proto::ConfigSetReply>(p);
        case T::kRecordReply: return decodes_as<proto::RecordReply>(p);
        case T::kSubscribed: return decodes_as<proto::Subscribed>(p);
        case T::kLive: return decodes_as<proto::Live>(p);
        case T::kLivePicture: return decodes_as<proto::LivePicture>(p);
        case T::kError: return decodes_as<proto::ErrorReply>(p);
        default: return false;
    }
}

// ---- the device -----------------------------------------------------------------------------

// The host's view of everything the device sent: frames only, each a reply that decodes.
void check_device_output(const std::vector<uint8_t>& sent) {
    proto::FrameReceiver rx;
    rx.feed(
        sent,
        [](const proto::Frame& f) {
            if (!reply_decodes(f.type, f.payload)) __builtin_trap();
        },
        [](proto::FrameError) { __builtin_trap(); });
}

// ---- the host -------------------------------------------------------------------------------

// A device that answers each request the client writes with the input's next piece:
//   selector u8 | length u16 | payload
// selector bits 0-1: reply type (the expected one, ERROR, the byte that follows, or LIVE first
// and then the expected one); bit 2: a wrong request id; bit 3: raw bytes, no framing; bit 4:
// the reply twice (a repeat). When the input ends, the line is lost.
class ScriptedDeviceLink final : public host::ByteLink {
public:
    explicit ScriptedDeviceLink(Pieces& in) : in_(in) {}

    Expected<std::size_t> read(std::span<uint8_t> buf, int) override {
        if (inbound_.empty()) return make_error("lost the link on fuzz: the input ended");
        const std::size_t n = std::min(buf.size(), inbound_.size());
        std::copy_n(inbound_.begin(), n, buf.begin());
        inbound_.erase(inbound_.begin(), inbound_.begin() + static_cast<std::ptrdiff_t>(n));
        return n;
    }
    Status write(std::span<const uint8_t> bytes) override {
        if (in_.empty()) return make_error("cannot write to fuzz: the input ended");
        rx_.feed(
            bytes, [&](const proto::Frame& f) { answer(f.type, f.request_id); },
            [](proto::FrameError) { __builtin_trap(); });  // the client's own frames are always good
        return {};
    }
    void discard_input() override { inbound_.clear(); }
    const std::string& name() const override { return name_; }
    const char* backend() const override { return "fuzz"; }

private:
    void answer(uint8_t request, uint16_t id) {
        const uint8_t sel = in_.byte();
        const uint16_t len = static_cast<uint16_t>(in_.u16() % (proto::kMaxPayloadBytes + 64));
        uint8_t type = static_cast<uint8_t>(request | proto::kReplyBit);
        switch (sel & 3) {
            case 1: type = proto::type_code(proto::MsgType::kError); break;
            case 2: type = in_.byte(); break;
            default: break;
        }
        if (sel & 4) id = static_cast<uint16_t>(id + 1 + in_.byte());
        const std::span<const uint8_t> payload = in_.take(len);
        if (sel & 8) {
            push(payload);
            return;
        }
        if ((sel & 3) == 3) {
            std::array<uint8_t, 64> live{};
            push(frame_bytes(proto::type_code(proto::MsgType::kLive), id, std::span(live).first(in_.byte() % 32)));
        }
        const auto frame = frame_bytes(type, id, payload);
        push(frame);
        if (sel & 16) push(frame);
    }
    void push(std::span<const uint8_t> b) { inbound_.insert(inbound_.end(), b.begin(), b.end()); }

    Pieces& in_;
    proto::FrameReceiver rx_;
    std::vector<uint8_t> inbound_;
    std::string name_ = "fuzz-device";
};

// Everything under `root` except the library: must be nothing.
bool only_library_in(const std::string& root) {
    std::error_code ec;
    for (fs::directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec))
        if (it->path().filename() != "library") return false;
    return !ec;
}

}  // namespace

int link_frames(const uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    // Chunks of 1..64 bytes (the first byte seeds the split), as reads split a serial stream.
    const uint8_t* bytes = data + 1;
    const std::size_t n = size - 1;
    proto::FrameReceiver rx;
    uint32_t seed = data[0] | 1u;
    std::size_t frames = 0, errors = 0;
    for (std::size_t at = 0; at < n;) {
        seed = seed * 1103515245u + 12345u;
        const std::size_t chunk = std::min<std::size_t>(n - at, 1 + (seed >> 16) % 64);
        rx.feed(
            std::span<const uint8_t>(bytes + at, chunk),
            [&](const proto::Frame& f) {
                ++frames;
                if (f.payload.size() > proto::kMaxPayloadBytes) __builtin_trap();
                // A frame that arrived encodes back to bytes that arrive as the same frame.
                const auto wire = frame_bytes(f.type, f.request_id, f.payload, f.flags);
                if (wire.empty()) __builtin_trap();
                proto::FrameReceiver again;
                int same = 0;
                again.feed(
                    wire,
                    [&](const proto::Frame& g) {
                        same += g.type == f.type && g.request_id == f.request_id && g.flags == f.flags &&
                                g.payload.size() == f.payload.size() &&
                                std::equal(g.payload.begin(), g.payload.end(), f.payload.begin());
                    },
                    [](proto::FrameError) { __builtin_trap(); });
                if (same != 1) __builtin_trap();
            },
            [&](proto::FrameError) { ++errors; });
        at += chunk;
    }
    const proto::FrameStats& st = rx.stats();
    if (st.frames != frames || st.errors() != errors) __builtin_trap();

    // The bytes as one COBS frame: what decodes encodes back to the same bytes' meaning.
    static std::array<uint8_t, 2 * 8192 + 16> out, re, back;
    const std::size_t m = std::min<std::size_t>(n, 8192);
    std::size_t out_len = 0;
    if (proto::cobs_decode(std::span(bytes, m), out, out_len)) {
        if (out_len > m) __builtin_trap();
        const std::size_t re_len = proto::cobs_encode(std::span(out.data(), out_len), re);
        std::size_t back_len = 0;
        if (re_len == 0 || !proto::cobs_decode(std::span(re.data(), re_len), back, back_len) || back_len != out_len ||
            std::memcmp(back.data(), out.data(), out_len) != 0)
            __builtin_trap();
    }
    return 0;
}

int device_requests(const uint8_t* data, std::size_t size) {
    static const bool quiet = (log::set_level(log::Level::kError), true);
    (void)quiet;
    static FakeDevice device;
    device.fresh_store();
    device.sent.clear();
    Pieces in(data, size);
    const uint8_t mode = in.byte();
    device.status_now = {};
    device.status_now.state = static_cast<firmware::State>(mode % 4);
    device.refuse_record = mode & 4;
    auto handler = firmware::make_link_handler(device, device);
    // HELLO first unless the input says otherwise (then NEED_HELLO is what it meets).
    if (!(mode & 8)) {
        std::array<uint8_t, 16> p;
        proto::WireWriter w(p);
        proto::encode(w, proto::Hello{});
        handler->on_bytes(frame_bytes(proto::type_code(proto::MsgType::kHello), 1, w.written()));
    }
    //   kind u8 | id u16 | length u16 | bytes: kind 0-5 a request frame (type: the first byte,
    //   mapped onto the requests mostly), 6 raw bytes, 7 a firmware event (status, take stored,
    //   live speed) between requests.
    while (!in.empty()) {
        const uint8_t kind = in.byte();
        const uint16_t id = in.u16();
        const std::span<const uint8_t> bytes = in.take(in.u16() % (proto::kMaxWireBytes + 64));
        switch (kind % 8) {
            case 6: handler->on_bytes(bytes); break;
            case 7:
                if (kind & 8) handler->on_status(device.status_now);
                else if (kind & 16) handler->on_take_stored(2);
                else {
                    algo::FrameOutput out;
                    out.has_speed = true;
                    out.frame = id % 100;
                    out.speed_q8 = static_cast<int32_t>(id) * 3;
                    out.marker_placed = (kind & 32) != 0;
                    out.marker = {static_cast<int32_t>(id) << 4, static_cast<int32_t>(id) << 3};
                    out.reliable_permille = id % 1001;
                    handler->on_live_frame(out);
                }
                break;
            default: {
                if (bytes.empty()) break;
                const uint8_t type = kind & 0x80 ? bytes[0] : static_cast<uint8_t>(1 + bytes[0] % 11);
                handler->on_bytes(frame_bytes(type, id, bytes.subspan(1), kind & 0x40 ? bytes[0] : 0));
            }
        }
    }
    handler.reset();
    check_device_output(device.sent);
    return 0;
}

int host_responses(const uint8_t* data, std::size_t size) {
    static const std::string root = [] {
        const std::string r = scratch_dir() + "/host-link";
        ::mkdir(r.c_str(), 0755);
        return r;
    }();
    const std::string library = root + "/library";
    std::error_code ec;
    fs::remove_all(library, ec);
    Pieces in(data, size);
    const uint8_t first_op = in.byte();
    ScriptedDeviceLink link(in);
    host::ClientOptions options;
    options.timeout_ms = 0;  // the scripted device answers at once or never
    options.min_timeout_ms = 0;
    options.slow_timeout_ms = 0;
    options.retries = 1;
    options.first_request_id = 100;
    host::Client client(link, options);
    (void)client.hello();
    const uint32_t id = 1 + first_op % 3;
    // Every call the host tool makes, in turn from a place the input picks, until the line is lost.
    for (int op = first_op % 13, done = 0; done < 26 && !in.empty(); op = (op + 1) % 13, ++done) {
        switch (op) {
            case 0: (void)client.info(); break;
            case 1: (void)client.list_takes(); break;
            case 2: (void)client.take(id); break;
            case 3: (void)client.series(id, proto::SeriesKind::kSpeed); break;
            case 4: (void)client.series(id, proto::SeriesKind::kMarker); break;
            case 5: (void)client.series(id, proto::SeriesKind::kTiming); break;
            case 6: (void)client.read_file(id, "analysis.json", 0, client.max_read_len()); break;
            case 7: (void)client.delete_take(id); break;
            case 8: (void)client.config(); break;
            case 9: (void)client.set_config("take.max_seconds", "12"); break;
            case 10: (void)client.record(proto::RecordAction::kStart); break;
            case 11: (void)client.subscribe(1000), (void)client.next_live(0); break;
            case 12: {
                auto lib = host::TakeLibrary::open(library);
                if (!lib) __builtin_trap();
                host::PullOptions o;
                o.frames = first_op & 0x10;
                o.include_rejected = first_op & 0x20;
                (void)lib->pull(client, o);
                break;
            }
        }
    }
    if (!only_library_in(root)) __builtin_trap();  // the device named a path outside the library
    return 0;
}

}  // namespace easecam::fuzz
