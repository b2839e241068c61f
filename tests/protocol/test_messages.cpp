// Every message against tests/protocol/vectors.txt: the samples encode to the vectors' bytes,
// the vectors decode and re-encode to the same bytes, and damaged payloads are refused.
#include <array>
#include <cstdint>
#include <fstream>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "easecam/common/protocol/messages.h"
#include "protocol/samples.h"

#include <CppUTest/TestHarness.h>

namespace proto = easecam::protocol;
using easecam::test::from_hex;
using easecam::test::read_vectors;
using easecam::test::sample_frames;
using easecam::test::to_hex;

namespace {

template <class M>
std::optional<std::vector<uint8_t>> reencode_plain(std::span<const uint8_t> p) {
    M m;
    if (!proto::decode(p, m)) return std::nullopt;
    std::array<uint8_t, proto::kMaxPayloadBytes> buf;
    proto::WireWriter w(buf);
    proto::encode(w, m);
    if (!w.ok()) return std::nullopt;
    return std::vector<uint8_t>(w.written().begin(), w.written().end());
}

template <class M, class Item, class Items>
std::optional<std::vector<uint8_t>> reencode_list(std::span<const uint8_t> p, Items M::*items) {
    M m;
    if (!proto::decode(p, m)) return std::nullopt;
    std::array<uint8_t, proto::kMaxPayloadBytes> buf;
    proto::WireWriter w(buf);
    proto::encode_head(w, m);
    proto::ListWriter list(w);
    bool all = (m.*items).for_each([&](const Item& it) { list.add(it); });
    if (!all || list.count() != (m.*items).count || !w.ok()) return std::nullopt;
    return std::vector<uint8_t>(w.written().begin(), w.written().end());
}

std::optional<std::vector<uint8_t>> reencode_series(std::span<const uint8_t> p) {
    proto::Series m;
    if (!proto::decode(p, m)) return std::nullopt;
    std::array<uint8_t, proto::kMaxPayloadBytes> buf;
    proto::WireWriter w(buf);
    proto::encode_head(w, m);
    uint16_t count = 0;
    for (std::size_t i = 0; i < m.count; ++i) {
        if (m.kind == proto::SeriesKind::kMarker)
            proto::add_value(w, proto::kSeriesCountOffset, count, m.value(i, 0), m.value(i, 1));
        else
            proto::add_value(w, proto::kSeriesCountOffset, count, m.value(i));
    }
    return std::vector<uint8_t>(w.written().begin(), w.written().end());
}

// Decodes a payload as the message its type says and encodes it again.
std::optional<std::vector<uint8_t>> reencode(uint8_t type, std::span<const uint8_t> p) {
    using T = proto::MsgType;
    switch (static_cast<T>(type)) {
        case T::kHello: return reencode_plain<proto::Hello>(p);
        case T::kHelloReply: return reencode_plain<proto::HelloReply>(p);
        case T::kGetInfo: return reencode_plain<proto::GetInfo>(p);
        case T::kInfo: return reencode_plain<proto::Info>(p);
        case T::kListTakes: return reencode_plain<proto::ListTakes>(p);
        case T::kTakeList: return reencode_list<proto::TakeList, proto::TakeSummary>(p, &proto::TakeList::takes);
        case T::kGetTake: return reencode_plain<proto::GetTake>(p);
        case T::kTakeMeta: return reencode_list<proto::TakeMeta, proto::FileEntry>(p, &proto::TakeMeta::files);
        case T::kGetSeries: return reencode_plain<proto::GetSeries>(p);
        case T::kSeries: return reencode_series(p);
        case T::kReadFile: return reencode_plain<proto::ReadFile>(p);
        case T::kFileData: return reencode_plain<proto::FileData>(p);
        case T::kDeleteTake: return reencode_plain<proto::DeleteTake>(p);
        case T::kDeleted: return reencode_plain<proto::Deleted>(p);
        case T::kConfigGet: return reencode_plain<proto::ConfigGet>(p);
        case T::kConfig: return reencode_list<proto::Config, proto::ConfigEntry>(p, &proto::Config::entries);
        case T::kConfigSet: return reencode_plain<proto::ConfigSet>(p);
        case T::kConfigSetReply: return reencode_plain<proto::ConfigSetReply>(p);
        case T::kRecord: return reencode_plain<proto::Record>(p);
        case T::kRecordReply: return reencode_plain<proto::RecordReply>(p);
        case T::kSubscribe: return reencode_plain<proto::Subscribe>(p);
        case T::kSubscribed: return reencode_plain<proto::Subscribed>(p);
        case T::kLive: return reencode_plain<proto::Live>(p);
        case T::kLivePicture: return reencode_plain<proto::LivePicture>(p);
        case T::kError: return reencode_plain<proto::ErrorReply>(p);
    }
    return std::nullopt;
}

struct Decoded {
    uint8_t type;
    uint16_t id;
    std::vector<uint8_t> payload;
};

Decoded unframe(const std::vector<uint8_t>& wire) {
    proto::FrameReceiver rx;
    std::optional<Decoded> out;
    rx.feed(wire, [&](const proto::Frame& f) {
        out = Decoded{f.type, f.request_id, {f.payload.begin(), f.payload.end()}};
    }, [](proto::FrameError) {});
    if (!out) FAIL("vector does not unframe");
    return *out;
}

std::map<std::string, easecam::test::VectorLine> msg_vectors() {
    std::map<std::string, easecam::test::VectorLine> out;
    for (auto& v : read_vectors())
        if (v.kind == "msg") out[v.fields.at(0)] = v;
    return out;
}

constexpr std::size_t kLiveV1Bytes = 4 + 1 + 4 + 4 + 4 + 4 + 4;

}  // namespace

TEST_GROUP(Messages){};

TEST(Messages, SamplesEncodeToTheVectors) {
    const auto vectors = msg_vectors();
    const auto samples = sample_frames();
    CHECK_EQUAL(vectors.size(), samples.size());
    for (const auto& s : samples) {
        auto it = vectors.find(s.name);
        if (it == vectors.end()) FAIL(("no vector for sample " + s.name).c_str());
        CHECK_EQUAL(std::to_string(s.request_id), it->second.fields.at(1));
        if (to_hex(s.wire) != it->second.fields.at(2))
            FAIL(("sample " + s.name + " encodes differently from its vector").c_str());
    }
}

TEST(Messages, EveryMessageTypeHasAVector) {
    std::vector<bool> seen(256, false);
    for (const auto& [name, v] : msg_vectors()) seen[unframe(from_hex(v.fields.at(2))).type] = true;
    for (int t = 0; t < 256; ++t)
        if (std::string(proto::msg_type_name(uint8_t(t))) != "UNKNOWN" && !seen[std::size_t(t)])
            FAIL((std::string("no vector of ") + proto::msg_type_name(uint8_t(t))).c_str());
}

TEST(Messages, VectorsDecodeAndReencodeToTheSameBytes) {
    for (const auto& [name, v] : msg_vectors()) {
        const auto d = unframe(from_hex(v.fields.at(2)));
        CHECK_EQUAL(std::stoi(v.fields.at(1)), d.id);
        const auto again = reencode(d.type, d.payload);
        if (!again) FAIL(("vector " + name + " does not decode").c_str());
        if (*again != d.payload) FAIL(("vector " + name + " re-encodes differently").c_str());
    }
}

TEST(Messages, TruncatedOrPaddedPayloadsAreRefused) {
    for (const auto& [name, v] : msg_vectors()) {
        const auto d = unframe(from_hex(v.fields.at(2)));
        for (std::size_t n = 0; n < d.payload.size(); ++n) {
            std::vector<uint8_t> cut(d.payload.begin(), d.payload.begin() + long(n));
            if (name == "live_v2" && n == kLiveV1Bytes) {  // by design: that is a version-1 LIVE
                proto::Live m;
                CHECK(proto::decode(cut, m));
                CHECK_EQUAL(1, m.version);
                continue;
            }
            if (name == "config_set_reply_v2" && n + 1 == d.payload.size()) {  // and a version-1 reply
                proto::ConfigSetReply m;
                CHECK(proto::decode(cut, m));
                CHECK_EQUAL(1, m.version);
                continue;
            }
            if (reencode(d.type, cut)) FAIL(("vector " + name + " accepted when cut to " + std::to_string(n)).c_str());
        }
        auto padded = d.payload;
        padded.push_back(0);
        if (name == "config_set_reply") {  // version 1 plus a byte is version 2 (applies: now)
            proto::ConfigSetReply m;
            CHECK(proto::decode(padded, m));
            CHECK_EQUAL(2, m.version);
            padded.push_back(0);
        }
        if (reencode(d.type, padded)) FAIL(("vector " + name + " accepted with a byte too many").c_str());
    }
}

TEST(Messages, RandomPayloadsNeverCrashTheDecoders) {
    // Under ASan this is the "never reads past a buffer" check.
    std::mt19937 rng(3);
    int accepted = 0;
    for (int round = 0; round < 20000; ++round) {
        std::vector<uint8_t> p(rng() % 64);
        for (auto& b : p) b = uint8_t(rng() % 4 == 0 ? rng() % 4 : rng());
        const uint8_t type = static_cast<uint8_t>(rng());
        if (reencode(type, p)) ++accepted;
    }
    CHECK(accepted > 0);  // some tiny messages (e.g. SUBSCRIBE) are valid at random
}

TEST(Messages, LiveComesInBothLayouts) {
    const auto vectors = msg_vectors();
    proto::Live v1, v2;
    const auto d1 = unframe(from_hex(vectors.at("live").fields.at(2)));
    const auto d2 = unframe(from_hex(vectors.at("live_v2").fields.at(2)));
    CHECK(proto::decode(d1.payload, v1));
    CHECK(proto::decode(d2.payload, v2));
    CHECK_EQUAL(kLiveV1Bytes, d1.payload.size());
    CHECK_EQUAL(kLiveV1Bytes + 3, d2.payload.size());
    CHECK_EQUAL(1, v1.version);
    CHECK_EQUAL(2, v2.version);
    CHECK_EQUAL(v1.marker_x_q8, v2.marker_x_q8);
    CHECK_EQUAL(60 * 256, v2.marker_y_q8);
    CHECK_EQUAL(0, v1.flags);  // a version-1 device never says whether the marker is placed
    CHECK_EQUAL(proto::kLiveMarkerPlaced, v2.flags);
    CHECK_EQUAL(930, v2.reliable_permille);
    // out of range: reliability above 1000, unknown flag bits
    auto bad = d2.payload;
    bad[kLiveV1Bytes + 1] = 0xE9;  // 1001 = 0x03E9
    bad[kLiveV1Bytes + 2] = 0x03;
    CHECK_FALSE(proto::decode(bad, v2));
    bad = d2.payload;
    bad[kLiveV1Bytes] = 0x80;
    CHECK_FALSE(proto::decode(bad, v2));
}

TEST(Messages, ConfigSetReplySaysWhenTheChangeApplies) {
    const auto vectors = msg_vectors();
    proto::ConfigSetReply v1, v2;
    CHECK(proto::decode(unframe(from_hex(vectors.at("config_set_reply").fields.at(2))).payload, v1));
    const auto d2 = unframe(from_hex(vectors.at("config_set_reply_v2").fields.at(2)));
    CHECK(proto::decode(d2.payload, v2));
    CHECK_EQUAL(1, v1.version);
    CHECK_EQUAL(2, v2.version);
    CHECK(v2.key == "fps" && v2.value == "60");
    CHECK(v2.applies == proto::ConfigApplies::kRestart);
    auto bad = d2.payload;
    bad.back() = 3;  // no such moment
    CHECK_FALSE(proto::decode(bad, v2));
}

TEST(Messages, DecodedFieldsAreTheSamplesFields) {
    const auto vectors = msg_vectors();
    {
        const auto d = unframe(from_hex(vectors.at("take_list").fields.at(2)));
        proto::TakeList m;
        CHECK(proto::decode(d.payload, m));
        CHECK_EQUAL(2u, m.total);
        CHECK_EQUAL(2, m.takes.count);
        std::vector<uint32_t> ids;
        std::vector<uint8_t> flags;
        m.takes.for_each([&](const proto::TakeSummary& s) {
            ids.push_back(s.id);
            flags.push_back(s.flags);
        });
        CHECK(ids == (std::vector<uint32_t>{41, 42}));
        CHECK_EQUAL(proto::kTakeRejected, flags[1]);
    }
    {
        const auto d = unframe(from_hex(vectors.at("series_speed").fields.at(2)));
        proto::Series m;
        CHECK(proto::decode(d.payload, m));
        const auto expected = easecam::test::sample_speed_q8();
        CHECK_EQUAL(expected.size(), m.count);
        for (std::size_t i = 0; i < m.count; ++i) LONGS_EQUAL(expected[i], m.value(i));
    }
    {
        const auto d = unframe(from_hex(vectors.at("file_data").fields.at(2)));
        proto::FileData m;
        CHECK(proto::decode(d.payload, m));
        CHECK_EQUAL(65536u, m.offset);
        CHECK_EQUAL(10u, m.data.size());
        CHECK_EQUAL(0x00, m.data[6]);
    }
}

TEST(Messages, OutOfRangeFieldsAreRefused) {
    std::array<uint8_t, 64> buf;
    {
        proto::WireWriter w(buf);
        w.u8(3);  // RECORD action 3 does not exist
        proto::Record m;
        CHECK_FALSE(proto::decode(w.written(), m));
    }
    {
        proto::WireWriter w(buf);
        w.u32(41);
        w.u8(9);  // no series kind 9
        w.u32(0);
        w.u16(1);
        proto::GetSeries m;
        CHECK_FALSE(proto::decode(w.written(), m));
    }
    {
        proto::WireWriter w(buf);
        w.u64(10);
        w.u64(8);  // 4 bytes at offset 8 of a 10-byte file cannot be
        w.u16(4);
        w.bytes(std::vector<uint8_t>{1, 2, 3, 4});
        proto::FileData m;
        CHECK_FALSE(proto::decode(w.written(), m));
    }
    {
        proto::WireWriter w(buf);
        w.u32(0);  // take ids start at 1
        proto::GetTake m;
        CHECK_FALSE(proto::decode(w.written(), m));
    }
}

TEST(Messages, ListWriterStopsAtTheFrameSizeAndSaysHowMany) {
    std::array<uint8_t, 180> small;  // room for two summaries (128 bytes), not three (203)
    proto::WireWriter w(small);
    proto::encode_head(w, proto::TakeList{3, 0, {}});
    proto::ListWriter list(w);
    CHECK(list.add(easecam::test::sample_take_summary(0)));
    CHECK(list.add(easecam::test::sample_take_summary(1)));
    CHECK_FALSE(list.add(easecam::test::sample_take_summary(0)));
    CHECK(w.ok());
    proto::TakeList m;
    CHECK(proto::decode(w.written(), m));
    CHECK_EQUAL(2, m.takes.count);
}

TEST(Messages, DocsQuoteEveryVector) {
    std::ifstream in(std::string(EASECAM_SOURCE_DIR) + "/docs/protocol.md");
    CHECK(in.good());
    std::stringstream doc;
    doc << in.rdbuf();
    for (const auto& [name, v] : msg_vectors())
        if (doc.str().find(v.fields.at(2)) == std::string::npos)
            FAIL(("docs/protocol.md lacks the vector of " + name).c_str());
}

TEST(Messages, LivePictureKeepsItsBytesAndRefusesBadSizes) {
    const auto d = unframe(from_hex(msg_vectors().at("live_picture").fields.at(2)));
    proto::LivePicture m;
    CHECK(proto::decode(d.payload, m));
    CHECK_EQUAL(3u, m.seq);
    CHECK_EQUAL(43u, m.take_id);
    CHECK_EQUAL(41u, m.frame);
    CHECK_EQUAL(4, m.width);
    CHECK_EQUAL(3, m.height);
    CHECK_EQUAL(12u, m.luma.size());
    CHECK_EQUAL(16, m.luma[1]);
    CHECK_EQUAL(255, m.luma[11]);
    // sizes out of range: a zero side, wider than 80, taller than 60 (with the bytes to match)
    const auto with_size = [](uint16_t w, uint16_t h) {
        std::vector<uint8_t> p(proto::kLivePictureHeadBytes + std::size_t(w) * h, 7);
        p[12] = uint8_t(w), p[13] = uint8_t(w >> 8), p[14] = uint8_t(h), p[15] = uint8_t(h >> 8);
        return p;
    };
    proto::LivePicture bad;
    CHECK(proto::decode(with_size(80, 50), bad));
    CHECK_FALSE(proto::decode(with_size(0, 3), bad));
    CHECK_FALSE(proto::decode(with_size(81, 40), bad));
    CHECK_FALSE(proto::decode(with_size(40, 61), bad));
    // the encoder refuses a picture whose bytes do not match its size, or that does not fit a frame
    std::array<uint8_t, 2 * proto::kMaxPayloadBytes> buf;
    std::vector<uint8_t> luma(80 * 60, 1);
    proto::WireWriter w{std::span<uint8_t>(buf.data(), proto::kMaxPayloadBytes)};
    proto::encode(w, proto::LivePicture{0, 0, 0, 80, 59, luma});
    CHECK_FALSE(w.ok());
    std::vector<uint8_t> wire(proto::kMaxWireBytes);
    CHECK_EQUAL(0u, proto::encode_message(proto::LivePicture{0, 0, 0, 80, 60, luma}, 1, wire));
}

TEST(Messages, LivePictureSizeKeepsTheAspectAndFitsAFrame) {
    struct Case { int w, h, k, pw, ph; };
    const Case cases[] = {
        {640, 480, 9, 71, 53},   // 8 would give 80 x 60 = 4800 bytes, more than a frame holds
        {160, 120, 3, 53, 40},
        {64, 48, 1, 64, 48},     // small enough as it is
        {1920, 1080, 24, 80, 45},
        {100, 1000, 17, 5, 58},  // tall
        {1, 1, 1, 1, 1},
    };
    for (const Case& c : cases) {
        const proto::LivePictureSize s = proto::live_picture_size(c.w, c.h);
        const std::string what = std::to_string(c.w) + "x" + std::to_string(c.h);
        CHECK_EQUAL_TEXT(c.k, s.factor, what.c_str());
        CHECK_EQUAL_TEXT(c.pw, s.width, what.c_str());
        CHECK_EQUAL_TEXT(c.ph, s.height, what.c_str());
        CHECK_TEXT(std::size_t(s.width) * s.height + proto::kLivePictureHeadBytes <= proto::kMaxPayloadBytes, what.c_str());
    }
    CHECK_EQUAL(0, proto::live_picture_size(0, 480).factor);
    // the box means, rounded: a 2 x 2 block of 0, 0, 0, 1 is 0; of 0, 1, 1, 1 is 1; of 0, 0, 1, 1 rounds up
    const uint8_t frame[2 * 6] = {0, 0, 0, 1, 0, 0,  //
                                  0, 1, 1, 1, 1, 1};
    std::array<uint8_t, 3> out{};
    CHECK(proto::downscale_luma(frame, 6, 2, 6, {2, 3, 1}, out));
    CHECK_EQUAL(0, out[0]);
    CHECK_EQUAL(1, out[1]);
    CHECK_EQUAL(1, out[2]);
    // a size that does not belong to the frame, or too little room, is refused
    CHECK_FALSE(proto::downscale_luma(frame, 6, 2, 6, {2, 4, 1}, out));
    CHECK_FALSE(proto::downscale_luma(frame, 6, 2, 6, {1, 6, 2}, out));
    CHECK_FALSE(proto::downscale_luma(frame, 6, 2, 5, {2, 3, 1}, out));
}
