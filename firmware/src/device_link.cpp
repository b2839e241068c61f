#include "device_link.h"

#include "easecam/common/log.h"

namespace easecam::firmware {

namespace {

class DroppingHandler final : public LinkHandler {
public:
    void on_bytes(std::span<const uint8_t> bytes) override {
        EC_DEBUG("link: %zu bytes dropped (no protocol in this build)", bytes.size());
    }
};

}  // namespace

// The protocol's device side plugs in here.
std::unique_ptr<LinkHandler> make_link_handler(DeviceControl&, hal::Link&) {
    return std::make_unique<DroppingHandler>();
}

}  // namespace easecam::firmware
