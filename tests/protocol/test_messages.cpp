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
            if (reencode(d.type, cut)) FAIL(("vector " + name + " accepted when cut to " + std::to_string(n)).c_str());
        }
        auto padded = d.payload;
        padded.push_back(0);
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
