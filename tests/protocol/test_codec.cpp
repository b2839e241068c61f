// CRC-32, COBS and framing against tests/protocol/vectors.txt and under damage.
#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "easecam/common/protocol/cobs.h"
#include "easecam/common/protocol/crc32.h"
#include "easecam/common/protocol/frame.h"
#include "protocol/samples.h"

#include <CppUTest/TestHarness.h>

namespace proto = easecam::protocol;
using easecam::test::from_hex;
using easecam::test::read_vectors;

namespace {

std::vector<uint8_t> field_bytes(const std::string& f) { return f == "-" ? std::vector<uint8_t>{} : from_hex(f); }

struct Collected {
    std::vector<proto::Frame> frames;
    std::vector<std::vector<uint8_t>> payloads;
    std::vector<proto::FrameError> errors;
};

void feed(proto::FrameReceiver& rx, const std::vector<uint8_t>& bytes, Collected& c) {
    rx.feed(
        bytes,
        [&](const proto::Frame& f) {
            c.frames.push_back(f);
            c.payloads.emplace_back(f.payload.begin(), f.payload.end());
        },
        [&](proto::FrameError e) { c.errors.push_back(e); });
}

std::vector<uint8_t> frame_of(uint8_t type, uint16_t id, const std::vector<uint8_t>& payload) {
    std::vector<uint8_t> wire(proto::kMaxWireBytes);
    const std::size_t n = proto::encode_frame(type, id, payload, wire);
    wire.resize(n);
    return wire;
}

}  // namespace

TEST_GROUP(Crc32){};

TEST(Crc32, MatchesTheVectorsFile) {
    int checked = 0;
    for (const auto& v : read_vectors()) {
        if (v.kind != "crc32") continue;
        CHECK_EQUAL(2u, v.fields.size());
        const auto input = field_bytes(v.fields[0]);
        const uint32_t expected = static_cast<uint32_t>(std::stoul(v.fields[1], nullptr, 16));
        UNSIGNED_LONGS_EQUAL(expected, proto::crc32(input));
        ++checked;
    }
    CHECK(checked >= 4);
}

TEST(Crc32, IsIncremental) {
    const std::string s = "123456789";
    const auto* p = reinterpret_cast<const uint8_t*>(s.data());
    const uint32_t first = proto::crc32({p, 4});
    UNSIGNED_LONGS_EQUAL(0xCBF43926u, proto::crc32({p + 4, 5}, first));
}

TEST_GROUP(Cobs){};

TEST(Cobs, MatchesTheVectorsFileBothWays) {
    int checked = 0;
    for (const auto& v : read_vectors()) {
        if (v.kind != "cobs") continue;
        const auto input = field_bytes(v.fields.at(0));
        const auto encoded = from_hex(v.fields.at(1));
        std::vector<uint8_t> out(proto::cobs_max_encoded(input.size()));
        const std::size_t n = proto::cobs_encode(input, out);
        out.resize(n);
        CHECK(out == encoded);
        std::vector<uint8_t> back(input.size() + 1);
        std::size_t len = 0;
        CHECK(proto::cobs_decode(encoded, back, len));
        back.resize(len);
        CHECK(back == input);
        ++checked;
    }
    CHECK(checked >= 10);
}

TEST(Cobs, RoundTripsRandomInputInPlace) {
    std::mt19937 rng(7);
    for (int round = 0; round < 300; ++round) {
        std::vector<uint8_t> in(rng() % 1200);
        const int zero_bias = round % 3;  // none, some, many zeros
        for (auto& b : in) b = (zero_bias && rng() % (zero_bias * 4) == 0) ? 0 : uint8_t(rng());
        std::vector<uint8_t> enc(proto::cobs_max_encoded(in.size()));
        const std::size_t n = proto::cobs_encode(in, enc);
        CHECK(n > 0 && n <= enc.size());
        enc.resize(n);
        for (uint8_t b : enc) CHECK(b != 0);
        std::size_t len = 0;
        CHECK(proto::cobs_decode(enc, enc, len));  // in place
        CHECK(len == in.size());
        CHECK(std::equal(in.begin(), in.end(), enc.begin()));
    }
}

TEST(Cobs, EncoderRefusesAShortOutput) {
    std::vector<uint8_t> in(300, 0x55);
    std::vector<uint8_t> out(proto::cobs_max_encoded(in.size()) - 1);
    CHECK_EQUAL(0u, proto::cobs_encode(in, out));
}

TEST(Cobs, DecoderRejectsBadInput) {
    std::array<uint8_t, 16> out{};
    std::size_t len = 0;
    const std::vector<uint8_t> zero_inside = {0x03, 0x11, 0x00};
    CHECK_FALSE(proto::cobs_decode(zero_inside, out, len));
    const std::vector<uint8_t> past_end = {0x05, 0x11, 0x22};
    CHECK_FALSE(proto::cobs_decode(past_end, out, len));
    const std::vector<uint8_t> too_long(20, 0x01);  // 19 zeros: more than out holds
    CHECK_FALSE(proto::cobs_decode(too_long, out, len));
}

TEST_GROUP(Frames){};

TEST(Frames, ReceiverSplitsFramesAndSkipsIdleDelimiters) {
    auto a = frame_of(0x02, 7, {});
    auto b = frame_of(0x86, 8, {1, 0, 2, 0, 0, 3});
    std::vector<uint8_t> stream = {0, 0, 0};
    stream.insert(stream.end(), a.begin(), a.end());
    stream.insert(stream.end(), b.begin(), b.end());
    proto::FrameReceiver rx;
    Collected c;
    // byte by byte: framing must not depend on how reads split the stream
    for (uint8_t byte : stream) feed(rx, {byte}, c);
    CHECK_EQUAL(2u, c.frames.size());
    CHECK_EQUAL(0u, c.errors.size());
    CHECK_EQUAL(0x02, c.frames[0].type);
    CHECK_EQUAL(7, c.frames[0].request_id);
    CHECK_EQUAL(0u, c.payloads[0].size());
    CHECK_EQUAL(0x86, c.frames[1].type);
    CHECK((c.payloads[1] == std::vector<uint8_t>{1, 0, 2, 0, 0, 3}));
}

TEST(Frames, EveryByteErrorCostsOnlyItsFrame) {
    const std::vector<uint8_t> payload = {'s', 'p', 'e', 'e', 'd', 0, 1, 2, 3, 0xFF};
    const auto good = frame_of(0x85, 99, payload);
    std::mt19937 rng(11);
    // Damage each position of the middle frame in turn (flip, drop, duplicate, insert);
    // the frames before and after always arrive, the damaged one never arrives wrong.
    for (std::size_t pos = 1; pos + 1 < good.size(); ++pos) {
        for (int kind = 0; kind < 4; ++kind) {
            auto bad = good;
            if (kind == 0) bad[pos] ^= uint8_t(1u << (rng() % 8));
            if (kind == 1) bad.erase(bad.begin() + long(pos));
            if (kind == 2) bad.insert(bad.begin() + long(pos), bad[pos]);
            if (kind == 3) bad.insert(bad.begin() + long(pos), uint8_t(rng() | 1));
            std::vector<uint8_t> stream = good;
            stream.insert(stream.end(), bad.begin(), bad.end());
            stream.insert(stream.end(), good.begin(), good.end());
            proto::FrameReceiver rx;
            Collected c;
            feed(rx, stream, c);
            std::size_t intact = 0;
            for (std::size_t i = 0; i < c.frames.size(); ++i) {
                if (c.frames[i].type == 0x85 && c.frames[i].request_id == 99 && c.payloads[i] == payload)
                    ++intact;
                else
                    FAIL("a damaged frame was delivered");
            }
            CHECK_EQUAL(2u, intact);
        }
    }
}

TEST(Frames, OversizeFramesAreRefusedAndTheNextOneArrives) {
    std::vector<uint8_t> stream(proto::kMaxWireBytes + 50, 0x41);
    stream.insert(stream.begin(), 0);
    stream.push_back(0);
    const auto good = frame_of(0x81, 1, {9});
    stream.insert(stream.end(), good.begin(), good.end());
    proto::FrameReceiver rx;
    Collected c;
    feed(rx, stream, c);
    CHECK_EQUAL(1u, c.errors.size());
    CHECK(c.errors[0] == proto::FrameError::kOversize);
    CHECK_EQUAL(1u, c.frames.size());
    CHECK_EQUAL(1u, rx.stats().oversize);
}

TEST(Frames, EncoderEnforcesTheMaximumPayload) {
    std::vector<uint8_t> wire(proto::kMaxWireBytes);
    std::vector<uint8_t> biggest(proto::kMaxPayloadBytes, 0);  // all zeros: worst COBS case is fine
    CHECK(proto::encode_frame(0x86, 1, biggest, wire) > 0);
    std::vector<uint8_t> over(proto::kMaxPayloadBytes + 1, 7);
    CHECK_EQUAL(0u, proto::encode_frame(0x86, 1, over, wire));
    std::vector<uint8_t> worst(proto::kMaxPayloadBytes, 0xAB);  // no zeros: longest encoding
    const std::size_t n = proto::encode_frame(0x86, 1, worst, wire);
    CHECK(n > 0 && n <= proto::kMaxWireBytes);
    proto::FrameReceiver rx;
    Collected c;
    feed(rx, std::vector<uint8_t>(wire.begin(), wire.begin() + long(n)), c);
    CHECK_EQUAL(1u, c.frames.size());
    CHECK_EQUAL(proto::kMaxPayloadBytes, c.payloads[0].size());
}

TEST(Frames, ShortAndBadCobsFramesAreCounted) {
    proto::FrameReceiver rx;
    Collected c;
    feed(rx, {0, 0x02, 0x11, 0}, c);            // decodes to 1 byte: too short
    feed(rx, {0, 0x09, 0x11, 0x22, 0}, c);      // code points past the end
    CHECK_EQUAL(0u, c.frames.size());
    CHECK_EQUAL(2u, c.errors.size());
    CHECK_EQUAL(1u, rx.stats().too_short);
    CHECK_EQUAL(1u, rx.stats().bad_cobs);
}
