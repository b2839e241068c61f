// The host's ByteLink wired straight to a LinkServer in the same process, with byte faults
// on the way in both directions (flip, drop, duplicate, insert at set rates) and a line cut
// after a set number of bytes. Deterministic (seeded), no threads, no sleeping past a timeout.
#pragma once

#include <cstdint>
#include <deque>
#include <random>
#include <string>

#include "link_server.h"
#include "protocol/byte_faults.h"
#include "serial_port.h"

namespace easecam::test {

class MemoryLink final : public host::ByteLink {
public:
    MemoryLink(ByteFaults faults = {}, uint32_t seed = 1);
    // The device side: call once the server exists (it writes into sink()).
    void attach(firmware::LinkServer& server) { server_ = &server; }
    firmware::ByteSink& sink() { return sink_; }

    Expected<std::size_t> read(std::span<uint8_t> buf, int timeout_ms) override;
    Status write(std::span<const uint8_t> bytes) override;
    void discard_input() override { inbound_.clear(); }
    const std::string& name() const override { return name_; }
    const char* backend() const override { return "memory"; }

    // After this many more device-to-host bytes the line is cut (reads and writes fail).
    void cut_after(uint64_t bytes) { cut_budget_ = bytes; }
    void mend() { cut_budget_ = UINT64_MAX; cut_ = false; }
    bool cut() const { return cut_; }
    const FaultCounts& counts() const { return counts_; }
    uint64_t now_ms = 1000;  // the device's clock, advanced per exchange

private:
    class Sink final : public firmware::ByteSink {
    public:
        explicit Sink(MemoryLink& link) : link_(link) {}
        bool write(std::span<const uint8_t> bytes) override;

    private:
        MemoryLink& link_;
    };
    firmware::LinkServer* server_ = nullptr;
    Sink sink_{*this};
    ByteFaults faults_;
    std::mt19937 rng_;
    std::string inbound_;
    std::string name_ = "memory-link";
    uint64_t cut_budget_ = UINT64_MAX;
    bool cut_ = false;
    FaultCounts counts_;
};

}  // namespace easecam::test
