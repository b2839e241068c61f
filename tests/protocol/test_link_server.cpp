// The device side (firmware/src/link_server.h) against tests/protocol/vectors.txt: each request
// vector fed to a LinkServer over the sample device produces exactly the reply vector; plus
// hello, repeats, damage, limits, leases and the no-allocation rule.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "easecam/common/protocol/messages.h"
#include "link_server.h"
#include "protocol/fake_device.h"
#include "protocol/samples.h"

#include <CppUTest/TestHarness.h>
#include <CppUTest/TestMemoryAllocator.h>

namespace proto = easecam::protocol;
using namespace easecam::test;

namespace {

std::map<std::string, std::vector<uint8_t>> vectors_by_name() {
    std::map<std::string, std::vector<uint8_t>> out;
    for (const auto& v : read_vectors())
        if (v.kind == "msg") out[v.fields.at(0)] = from_hex(v.fields.at(2));
    return out;
}

template <class M>
std::vector<uint8_t> frame(const M& m, uint16_t id) {
    std::vector<uint8_t> wire(proto::kMaxWireBytes);
    wire.resize(proto::encode_message(m, id, wire));
    return wire;
}

struct Replies {
    std::vector<proto::Frame> frames;
    std::vector<std::vector<uint8_t>> payloads;
};

Replies parse(const std::vector<uint8_t>& bytes) {
    proto::FrameReceiver rx;
    Replies r;
    rx.feed(bytes, [&](const proto::Frame& f) {
        r.frames.push_back(f);
        r.payloads.emplace_back(f.payload.begin(), f.payload.end());
    }, [](proto::FrameError) { FAIL("the device sent a damaged frame"); });
    return r;
}

// Counts operator new calls (CppUTest routes them through the current new allocator).
class CountingAllocator final : public TestMemoryAllocator {
public:
    explicit CountingAllocator(TestMemoryAllocator* real) : real_(real) {}
    char* alloc_memory(size_t size, const char* file, size_t line) override {
        ++count;
        return real_->alloc_memory(size, file, line);
    }
    void free_memory(char* memory, size_t size, const char* file, size_t line) override {
        real_->free_memory(memory, size, file, line);
    }
    int count = 0;

private:
    TestMemoryAllocator* real_;
};

}  // namespace

TEST_GROUP(LinkServer) {
    FakeControl control;
    FakeCatalog catalog;
    VectorSink sink;
    easecam::firmware::DeviceIdentity identity = sample_identity();
    easecam::firmware::LinkServer* server = nullptr;
    void setup() override { server = new easecam::firmware::LinkServer(identity, control, catalog, sink); }
    void teardown() override { delete server; }
    std::vector<uint8_t> exchange(const std::vector<uint8_t>& request, uint64_t now_ms = 1000) {
        sink.bytes.clear();
        server->on_bytes(request, now_ms);
        return sink.bytes;
    }
    void hello() {
        const auto r = parse(exchange(frame(proto::Hello{}, 1)));
        CHECK_EQUAL(1u, r.frames.size());
        CHECK_EQUAL(proto::reply_type(proto::MsgType::kHello), r.frames[0].type);
    }
};

TEST(LinkServer, AnswersEveryRequestVectorWithItsReplyVector) {
    auto v = vectors_by_name();
    auto expect = [&](const std::string& request, const std::string& reply, uint64_t now_ms = 1000) {
        const auto got = exchange(v.at(request), now_ms);
        if (got != v.at(reply)) FAIL(("request " + request + " did not get the bytes of " + reply).c_str());
    };
    expect("hello", "hello_reply");
    // INFO counts the frames: hello + 15 + info = 17 intact, and one damaged
    for (int i = 0; i < 15; ++i) exchange(frame(proto::GetTake{42}, uint16_t(100 + i)));
    auto damaged = frame(proto::GetTake{42}, 200);
    damaged[5] ^= 0x10;
    CHECK_EQUAL(0u, exchange(damaged).size());  // no answer to a damaged frame
    expect("get_info", "info", 61000);
    expect("list_takes", "take_list");
    expect("get_take", "take_meta");
    expect("get_series_speed", "series_speed");
    expect("get_series_marker", "series_marker");
    CHECK(exchange(frame(proto::GetSeries{41, proto::SeriesKind::kTiming, 0, 1000}, 7)) == v.at("series_timing"));
    expect("read_file", "file_data");
    expect("delete_take", "deleted");
    expect("config_get", "config");
    expect("config_set", "config_set_reply_v2");
    expect("record_start", "record_reply");
    expect("subscribe", "subscribed", 5000);
    for (int i = 0; i < 7; ++i) server->publish_live({43, uint32_t(i), 0, 0, 0}, 5001);  // seq 0..6
    sink.bytes.clear();
    server->publish_live({43, 41, 512, 80 * 256, 60 * 256, true, 930}, 5002);
    CHECK(sink.bytes == v.at("live_v2"));  // the host offered versions 1..3: LIVE as in version 2
    CHECK(exchange(frame(proto::GetTake{49}, 14)) == v.at("error"));
}

TEST(LinkServer, RequiresHelloFirst) {
    const auto r = parse(exchange(frame(proto::GetInfo{}, 5)));
    CHECK_EQUAL(1u, r.frames.size());
    CHECK_EQUAL(proto::type_code(proto::MsgType::kError), r.frames[0].type);
    CHECK_EQUAL(5, r.frames[0].request_id);
    proto::ErrorReply e;
    CHECK(proto::decode(r.payloads[0], e));
    CHECK(e.code == proto::ErrorCode::kNeedHello);
    server->on_link_reset();
    hello();
    CHECK_EQUAL(proto::type_code(proto::MsgType::kInfo), parse(exchange(frame(proto::GetInfo{}, 6))).frames.at(0).type);
    server->on_link_reset();  // the host went away: the next one starts with HELLO again
    CHECK_EQUAL(proto::type_code(proto::MsgType::kError), parse(exchange(frame(proto::GetInfo{}, 7))).frames.at(0).type);
}

TEST(LinkServer, RefusesVersionsItDoesNotSpeak) {
    const auto r = parse(exchange(frame(proto::Hello{4, 5, 4096}, 1)));
    proto::ErrorReply e;
    CHECK(proto::decode(r.payloads.at(0), e));
    CHECK(e.code == proto::ErrorCode::kVersion);
    STRCMP_CONTAINS("protocol 1..3", std::string(e.message).c_str());
    // a newer host that still speaks 3 gets 3; a version-2 host gets 2
    proto::HelloReply hr;
    CHECK(proto::decode(parse(exchange(frame(proto::Hello{2, 5, 4096}, 2))).payloads.at(0), hr));
    CHECK_EQUAL(3, hr.version);
    CHECK(proto::decode(parse(exchange(frame(proto::Hello{1, 2, 4096}, 3))).payloads.at(0), hr));
    CHECK_EQUAL(2, hr.version);
}

// A host that speaks only version 1 gets version-1 LIVE frames: the vector "live", byte for byte.
TEST(LinkServer, AVersionOneHostGetsTheVersionOneLiveLayout) {
    const auto v = vectors_by_name();
    proto::HelloReply hr;
    CHECK(proto::decode(parse(exchange(frame(proto::Hello{1, 1, 4096}, 1))).payloads.at(0), hr));
    CHECK_EQUAL(1, hr.version);
    CHECK_EQUAL(1, server->protocol_version());
    exchange(v.at("subscribe"), 5000);
    for (int i = 0; i < 7; ++i) server->publish_live({43, uint32_t(i), 0, 0, 0, false, 0}, 5001);  // seq 0..6
    sink.bytes.clear();
    server->publish_live({43, 41, 512, 80 * 256, 60 * 256, true, 930}, 5002);
    CHECK(sink.bytes == v.at("live"));
    proto::Live m;
    CHECK(proto::decode(parse(sink.bytes).payloads.at(0), m));
    CHECK_EQUAL(1, m.version);
    CHECK_EQUAL(80 * 256, m.marker_x_q8);
    // after the link is reset, a version-3 host gets version 3 again
    server->on_link_reset();
    hello();
    CHECK_EQUAL(3, server->protocol_version());
}

TEST(LinkServer, ARepeatedRequestGetsTheSameAnswerWithoutDoingItTwice) {
    hello();
    control.refuse_invalid = true;
    control.state_now = proto::DeviceState::kIdle;
    const auto start = frame(proto::Record{proto::RecordAction::kStart}, 9);
    const auto first = exchange(start);
    const auto again = exchange(start);  // the host lost the answer and asks again
    CHECK(first == again);
    CHECK_EQUAL(1, control.records);
    CHECK_EQUAL(1u, server->repeats_answered());
    // the same bytes under a new id are a new request: now refused (already recording)
    const auto r = parse(exchange(frame(proto::Record{proto::RecordAction::kStart}, 10)));
    CHECK_EQUAL(proto::type_code(proto::MsgType::kError), r.frames.at(0).type);
    CHECK_EQUAL(2, control.records);
    // delete twice: done once
    const auto del = frame(proto::DeleteTake{42}, 11);
    CHECK(parse(exchange(del)).frames.at(0).type == proto::type_code(proto::MsgType::kDeleted));
    CHECK(parse(exchange(del)).frames.at(0).type == proto::type_code(proto::MsgType::kDeleted));
    CHECK_EQUAL(1, catalog.removes);
}

TEST(LinkServer, ReadsAreCappedByTheHostsFrameSizeAndResumeByOffset) {
    const auto r0 = parse(exchange(frame(proto::Hello{1, 1, 600}, 1)));
    proto::HelloReply hr;
    CHECK(proto::decode(r0.payloads.at(0), hr));
    std::vector<uint8_t> got;
    for (int guard = 0; guard < 1000 && got.size() < catalog.frames_file.size(); ++guard) {
        const auto r = parse(exchange(frame(proto::ReadFile{41, "frames.y4m", got.size(), 4000}, uint16_t(2 + guard))));
        CHECK_EQUAL(proto::type_code(proto::MsgType::kFileData), r.frames.at(0).type);
        CHECK(r.payloads[0].size() + proto::kHeaderBytes + proto::kCrcBytes <= 600);
        proto::FileData d;
        CHECK(proto::decode(r.payloads[0], d));
        CHECK_EQUAL(got.size(), d.offset);
        CHECK(d.data.size() > 0);
        got.insert(got.end(), d.data.begin(), d.data.end());
    }
    CHECK(got == catalog.frames_file);
    // at the end: no bytes; past it: an error
    proto::FileData end;
    CHECK(proto::decode(parse(exchange(frame(proto::ReadFile{41, "frames.y4m", got.size(), 100}, 3000))).payloads.at(0), end));
    CHECK_EQUAL(0u, end.data.size());
    const auto past = parse(exchange(frame(proto::ReadFile{41, "frames.y4m", got.size() + 1, 100}, 3001)));
    CHECK_EQUAL(proto::type_code(proto::MsgType::kError), past.frames.at(0).type);
}

TEST(LinkServer, ListsPageWhenTheyDoNotFit) {
    for (uint32_t id = 50; id < 150; ++id) {
        auto t = catalog.takes[0];
        t.summary.id = id;
        catalog.takes.push_back(t);
    }
    hello();
    std::vector<uint32_t> ids;
    uint32_t first = 0;
    for (int guard = 0; guard < 100 && first < catalog.take_count(); ++guard) {
        proto::TakeList m;
        const auto r = parse(exchange(frame(proto::ListTakes{first, 0xFFFF}, uint16_t(2 + guard))));
        CHECK(proto::decode(r.payloads.at(0), m));
        CHECK_EQUAL(102u, m.total);
        CHECK(m.takes.count > 0);
        m.takes.for_each([&](const proto::TakeSummary& s) { ids.push_back(s.id); });
        first += m.takes.count;
    }
    CHECK_EQUAL(102u, ids.size());
    CHECK_EQUAL(149u, ids.back());
}

TEST(LinkServer, LiveStopsWhenTheLeaseEnds) {
    hello();
    parse(exchange(frame(proto::Subscribe{2000}, 2), 10000));
    CHECK(server->subscribed(11999));
    sink.bytes.clear();
    server->publish_live({43, 1, 300, 0, 0}, 10100);
    CHECK_EQUAL(1u, parse(sink.bytes).frames.size());
    sink.bytes.clear();
    server->poll(11200);  // heartbeat after a second without LIVE
    const auto hb = parse(sink.bytes);
    CHECK_EQUAL(1u, hb.frames.size());
    CHECK_EQUAL(2, hb.frames[0].request_id);
    sink.bytes.clear();
    server->publish_live({43, 2, 300, 0, 0}, 12001);  // lease over
    server->poll(13500);
    CHECK_EQUAL(0u, sink.bytes.size());
    CHECK_FALSE(server->subscribed(12001));
}

namespace {

// A 160 x 120 frame with a pattern that a wrong box or a wrong row order would show, plus
// padding (stride > width) that must never reach a picture.
struct TestFrame {
    static constexpr int kW = 160, kH = 120, kStride = 176;
    std::vector<uint8_t> bytes = std::vector<uint8_t>(std::size_t(kStride) * kH, 0xEE);
    TestFrame() {
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x) bytes[std::size_t(y) * kStride + std::size_t(x)] = uint8_t((x * 7 + y * 3) % 251);
    }
    easecam::firmware::LiveFrame at(uint64_t capture_ms, uint32_t frame_index) const {
        return {bytes.data(), kW, kH, kStride, capture_ms, 43, frame_index};
    }
};

std::vector<proto::LivePicture> pictures_in(const Replies& r) {
    std::vector<proto::LivePicture> out;
    for (std::size_t i = 0; i < r.frames.size(); ++i)
        if (r.frames[i].type == proto::type_code(proto::MsgType::kLivePicture)) {
            proto::LivePicture m;
            CHECK_TRUE_TEXT(proto::decode(r.payloads[i], m), "a LIVE_PICTURE that does not decode");
            out.push_back(m);
        }
    return out;
}

}  // namespace

// Version 3, subscribed: a picture at once, then at most one per 250 ms of capture time; each is
// the 3 x 3 box means of the frame (160 x 120 -> 53 x 40: 80 x 60 would not fit a frame).
TEST(LinkServer, ASubscribedVersionThreeHostGetsPicturesAtALowRate) {
    hello();
    const TestFrame f;
    sink.bytes.clear();
    server->publish_picture(f.at(1000, 0), 1000);
    CHECK_EQUAL(0u, sink.bytes.size());  // not subscribed: nothing
    parse(exchange(frame(proto::Subscribe{5000}, 2), 1000));
    sink.bytes.clear();
    for (uint32_t i = 0; i < 30; ++i) server->publish_picture(f.at(1000 + i * 33, i), 1000 + i * 33);  // 30 fps, 1 s
    const auto r = parse(sink.bytes);
    const auto pics = pictures_in(r);
    CHECK_EQUAL(r.frames.size(), pics.size());
    CHECK_EQUAL(4u, pics.size());  // captures 0, 264, 528, 792 ms
    const uint32_t want_frames[4] = {0, 8, 16, 24};
    for (std::size_t n = 0; n < pics.size(); ++n) {
        const auto& p = pics[n];
        CHECK_EQUAL(uint32_t(n), p.seq);
        CHECK_EQUAL(43u, p.take_id);
        CHECK_EQUAL(want_frames[n], p.frame);
        CHECK_EQUAL(53, p.width);
        CHECK_EQUAL(40, p.height);
        CHECK_EQUAL(2, r.frames[n].request_id);  // the SUBSCRIBE's id, as LIVE
        for (int py = 0; py < p.height; ++py)
            for (int px = 0; px < p.width; ++px) {
                int sum = 0;
                for (int y = 3 * py; y < 3 * py + 3; ++y)
                    for (int x = 3 * px; x < 3 * px + 3; ++x) sum += f.bytes[std::size_t(y) * TestFrame::kStride + std::size_t(x)];
                const int want = (sum + 4) / 9;
                if (p.luma[std::size_t(py) * p.width + std::size_t(px)] != want)
                    FAIL(("picture pixel " + std::to_string(px) + "," + std::to_string(py) + " is not its block's mean").c_str());
            }
    }
    // a recording replayed from its start (capture time back) gets a picture at once
    sink.bytes.clear();
    server->publish_picture(f.at(500, 0), 2000);
    CHECK_EQUAL(1u, pictures_in(parse(sink.bytes)).size());
    // the lease over: none
    sink.bytes.clear();
    server->publish_picture(f.at(9000, 100), 9000);
    CHECK_EQUAL(0u, sink.bytes.size());
}

TEST(LinkServer, AVersionTwoHostNeverGetsPictures) {
    proto::HelloReply hr;
    CHECK(proto::decode(parse(exchange(frame(proto::Hello{1, 2, 4096}, 1))).payloads.at(0), hr));
    CHECK_EQUAL(2, hr.version);
    parse(exchange(frame(proto::Subscribe{5000}, 2), 1000));
    sink.bytes.clear();
    const TestFrame f;
    for (uint32_t i = 0; i < 60; ++i) server->publish_picture(f.at(1000 + i * 33, i), 1000 + i * 33);
    server->publish_live({43, 59, 300, 0, 0}, 3000);
    const auto r = parse(sink.bytes);
    CHECK_EQUAL(1u, r.frames.size());  // the LIVE only
    CHECK_EQUAL(proto::type_code(proto::MsgType::kLive), r.frames[0].type);
}

// A host that accepts small frames gets smaller pictures, never a frame over its limit.
TEST(LinkServer, PicturesFitTheHostsFrameSize) {
    parse(exchange(frame(proto::Hello{1, 3, 1024}, 1)));
    parse(exchange(frame(proto::Subscribe{5000}, 2), 1000));
    sink.bytes.clear();
    const TestFrame f;
    server->publish_picture(f.at(1000, 0), 1000);
    const auto r = parse(sink.bytes);
    const auto pics = pictures_in(r);
    CHECK_EQUAL(1u, pics.size());
    CHECK(pics[0].luma.size() + proto::kLivePictureHeadBytes + proto::kHeaderBytes + proto::kCrcBytes <= 1024);
    CHECK_EQUAL(TestFrame::kW / 5, pics[0].width);  // 5 x 5 boxes: 32 x 24 = 768 bytes
    CHECK_EQUAL(TestFrame::kH / 5, pics[0].height);
}

TEST(LinkServer, BadPayloadsGetBadRequestNeverACrash) {
    hello();
    for (uint8_t type = 0; type < 0x40; ++type) {
        const std::vector<uint8_t> junk = {0xFF, 0x01};
        std::vector<uint8_t> wire(proto::kMaxWireBytes);
        wire.resize(proto::encode_frame(type, uint16_t(1000 + type), junk, wire));
        const auto r = parse(exchange(wire));
        if (type == proto::type_code(proto::MsgType::kHello)) continue;  // 2 bytes: short hello
        CHECK_EQUAL(1u, r.frames.size());
        proto::ErrorReply e;
        if (type == proto::type_code(proto::MsgType::kSubscribe)) continue;  // 2 bytes is a valid SUBSCRIBE
        if (type == proto::type_code(proto::MsgType::kConfigGet)) continue;  // and a valid CONFIG_GET
        CHECK_EQUAL(proto::type_code(proto::MsgType::kError), r.frames[0].type);
        CHECK(proto::decode(r.payloads[0], e));
        CHECK(e.code == proto::ErrorCode::kBadRequest || e.code == proto::ErrorCode::kUnknownType);
    }
}

TEST(LinkServer, AnswersWithoutAllocating) {
    hello();
    const auto v = vectors_by_name();
    std::vector<std::vector<uint8_t>> requests;
    for (const char* name : {"get_info", "list_takes", "get_take", "get_series_speed", "get_series_marker",
                             "read_file", "config_get", "config_set", "subscribe"})
        requests.push_back(v.at(name));
    requests.push_back(frame(proto::GetTake{49}, 77));  // an error answer too
    sink.bytes.reserve(1 << 20);
    const TestFrame f;
    TestMemoryAllocator* saved_new = getCurrentNewAllocator();
    TestMemoryAllocator* saved_array = getCurrentNewArrayAllocator();
    CountingAllocator counter(saved_new);
    CountingAllocator array_counter(saved_array);
    setCurrentNewAllocator(&counter);
    setCurrentNewArrayAllocator(&array_counter);
    for (int round = 0; round < 3; ++round)
        for (const auto& r : requests) server->on_bytes(r, 2000 + uint64_t(round));
    server->publish_live({43, 1, 300, 0, 0}, 2100);
    for (uint32_t i = 0; i < 20; ++i) server->publish_picture(f.at(2100 + i * 33, i), 2100);
    server->poll(4000);
    setCurrentNewAllocator(saved_new);
    setCurrentNewArrayAllocator(saved_array);
    CHECK_EQUAL(0, counter.count);
    CHECK_EQUAL(0, array_counter.count);
    const auto r = parse(sink.bytes);
    CHECK(r.frames.size() >= 3 * requests.size());
    CHECK(pictures_in(r).size() >= 2);  // the pictures were made, without allocating
}
