// easecamd's side of the link without the daemon: a DeviceControl and a hal::Link for
// make_link_handler() (the real ProtocolLinkHandler: LinkServer, the store's catalogue,
// CONFIG_SET's validation) over a real take store holding two small takes. Used by the
// device_requests fuzz target and by the link security tests (tests/security/).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "config.h"
#include "device_link.h"
#include "easecam/common/take_store.h"
#include "easecam/hal/link.h"

namespace easecam::fuzz {

class FakeDevice final : public firmware::DeviceControl, public hal::Link {
public:
    std::vector<uint8_t> sent;  // everything the handler wrote to the link
    firmware::DeviceStatus status_now;
    bool refuse_record = false;

    // The store at scratch_dir()/device-store with takes 1 (frames and analysis) and 2
    // (analysis only), made again (ids from 1) whenever a take was deleted.
    store::TakeStore& fresh_store();

    const firmware::DeviceStatus& status() const override { return status_now; }
    const firmware::Config& config() const override { return config_; }
    const firmware::Config& saved_config() const override { return config_; }
    // Judged by the daemon's own function (ConfigStack::change, the file's rules); a change
    // that passes is refused as unsaveable, so the link never changes this device.
    firmware::ConfigSetResult set_config(std::string_view key, std::string_view value) override;
    store::TakeStore* store() override { return store_.get(); }
    Status request_start() override { return record(firmware::State::kRecording); }
    Status request_stop() override { return record(firmware::State::kIdle); }
    int64_t now_ns() const override { return now_ns_ += 1000000; }

    std::string describe() const override { return "fake-device"; }
    int fd() const override { return -1; }
    Expected<std::size_t> read(std::span<uint8_t>) override { return std::size_t{0}; }
    Expected<std::size_t> write(std::span<const uint8_t> bytes) override {
        sent.insert(sent.end(), bytes.begin(), bytes.end());
        return bytes.size();
    }

private:
    Status record(firmware::State to);
    void add_take(bool frames);

    firmware::Config config_;
    std::unique_ptr<store::TakeStore> store_;
    mutable int64_t now_ns_ = 1000000000;
};

}  // namespace easecam::fuzz
