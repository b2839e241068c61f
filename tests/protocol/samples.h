// The sample messages behind tests/protocol/vectors.txt and docs/protocol.md: one instance of
// every request and reply, with fixed request ids. Host-side and device-side tests encode and
// decode these and compare with the vectors file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "easecam/common/protocol/messages.h"

namespace easecam::test {

struct SampleFrame {
    std::string name;
    uint16_t request_id = 0;
    std::vector<uint8_t> wire;  // the complete frame, delimiters included
};

// Every sample message, in the order of docs/protocol.md.
std::vector<SampleFrame> sample_frames();

// The pieces of the samples, for tests that build their own fixtures from them.
protocol::TakeSummary sample_take_summary(int which);  // which = 0 or 1
std::vector<int32_t> sample_speed_q8();                // take 41's speed series (8 values)
std::vector<int32_t> sample_marker_q8();               // take 41's marker: x, y for 120 frames
std::vector<int32_t> sample_timing_q30();              // take 41's timing curve (3 values)
std::vector<uint8_t> sample_frames_file();             // take 41's frames.y4m (65546 bytes)
std::vector<protocol::ConfigEntry> sample_config();    // the device's configuration
inline constexpr const char* kSampleFirmware = "0.1.0";
inline constexpr const char* kSampleSerial = "EC-000042";
inline constexpr const char* kSampleModel = "easecam-sim";

// Hex helpers for the vectors file.
std::string to_hex(const std::vector<uint8_t>& bytes);
std::vector<uint8_t> from_hex(const std::string& hex);

struct VectorLine {
    std::string kind;  // "crc32", "cobs" or "msg"
    std::vector<std::string> fields;
};
// Reads tests/protocol/vectors.txt (source dir); fails the test if it cannot.
std::vector<VectorLine> read_vectors();
std::string vectors_path();

}  // namespace easecam::test
