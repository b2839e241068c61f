// A device built from the sample messages (samples.h): LinkControl and TakeCatalog that hold
// exactly the data behind tests/protocol/vectors.txt, and a sink that keeps what was sent.
// Used by the device-side vector tests and, through an in-process link, by host-side tests.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "link_server.h"
#include "protocol/samples.h"

namespace easecam::test {

class FakeControl final : public firmware::LinkControl {
public:
    protocol::DeviceState state_now = protocol::DeviceState::kRecording;
    uint32_t active = 43;
    std::vector<std::pair<std::string, std::string>> config;  // key, value
    std::vector<std::string> help;
    int records = 0;
    bool refuse_invalid = false;  // RECORD start while recording (or stop while not) fails

    FakeControl();
    protocol::DeviceState state() const override { return state_now; }
    uint32_t active_take() const override { return active; }
    uint16_t config_count() const override { return static_cast<uint16_t>(config.size()); }
    protocol::ConfigEntry config_entry(uint16_t index) const override;
    protocol::ErrorCode config_set(std::string_view key, std::string_view value, firmware::ErrorText& why) override;
    protocol::ErrorCode record(protocol::RecordAction action, uint32_t& take_id, firmware::ErrorText& why) override;
};

class FakeCatalog final : public firmware::TakeCatalog {
public:
    FakeCatalog();
    std::vector<firmware::CatalogTake> takes;
    std::vector<protocol::FileEntry> files41;
    std::vector<int32_t> speed, marker, timing;
    std::vector<uint8_t> frames_file;
    int removes = 0;

    uint32_t take_count() const override { return static_cast<uint32_t>(takes.size()); }
    const firmware::CatalogTake* take_at(uint32_t index) const override;
    const firmware::CatalogTake* find(uint32_t id) const override;
    bool series(uint32_t id, protocol::SeriesKind kind, std::span<const int32_t>& values) const override;
    protocol::ErrorCode read_file(uint32_t id, std::string_view name, uint64_t offset, std::span<uint8_t> out,
                                  uint64_t& total, std::size_t& got, firmware::ErrorText& why) override;
    protocol::ErrorCode remove(uint32_t id, firmware::ErrorText& why) override;
    firmware::StorageSpace space() const override { return {3456789, 1000000000}; }
};

class VectorSink final : public firmware::ByteSink {
public:
    std::vector<uint8_t> bytes;
    bool write(std::span<const uint8_t> b) override {
        bytes.insert(bytes.end(), b.begin(), b.end());
        return true;
    }
};

inline firmware::DeviceIdentity sample_identity() { return {kSampleFirmware, kSampleSerial, kSampleModel}; }

}  // namespace easecam::test
