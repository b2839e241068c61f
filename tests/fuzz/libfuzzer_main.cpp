// libFuzzer's entry point for one target, chosen at build time (EASECAM_FUZZ_ENTRY).
#include <cstddef>
#include <cstdint>

#include "fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
    return easecam::fuzz::EASECAM_FUZZ_ENTRY(data, size);
}
