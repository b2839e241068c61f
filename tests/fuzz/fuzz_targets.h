// The fuzz targets: one entry point per parser of outside input. Each is built two ways: with
// clang and libFuzzer (tests/fuzz/CMakeLists.txt, preset `fuzz`, scripts/fuzz.sh), and in the
// normal build into fuzz_regression_tests, which replays every seed of tests/fuzz/corpus/ and every
// past finding of tests/fuzz/regressions/ through the same function (docs/reliability.md).
// A target returns 0; a finding is a crash, a sanitizer report or an allocation over the limit.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace easecam::fuzz {

// A Y4M file as `easecam extract`, the recorded camera and the take store read one.
int y4m_reader(const uint8_t* data, std::size_t size);
// A take folder's analysis.json (with a MANIFEST that matches it) through read_take_dir() and
// analysis_from_json(), as `easecam show` reads a pulled take.
int take_analysis(const uint8_t* data, std::size_t size);
// A take's MANIFEST text; the first byte chooses whether a correct end line is appended, so
// the lines after the checksum check are reached too.
int take_manifest(const uint8_t* data, std::size_t size);
// The host tool reading a take it did not make: a take folder through `easecam show` and
// `easecam curve`, or an analysis/curve JSON or CSV through `easecam curve`.
int host_take(const uint8_t* data, std::size_t size);
// easecamd's configuration file.
int config_file(const uint8_t* data, std::size_t size);
// The simulation's button script (placed on a timeline and played out) and FIFO commands.
int button_script(const uint8_t* data, std::size_t size);
// The serial protocol (fuzz_protocol.cpp): the frame receiver fed any byte stream, easecamd's
// link handler fed requests, and the host's client and `pull` fed any answers.
int link_frames(const uint8_t* data, std::size_t size);
int device_requests(const uint8_t* data, std::size_t size);
int host_responses(const uint8_t* data, std::size_t size);

struct Target {
    std::string_view name;  // the folder under tests/fuzz/corpus/ and tests/fuzz/regressions/
    int (*run)(const uint8_t*, std::size_t);
};
inline constexpr Target kTargets[] = {
    {"y4m_reader", y4m_reader},       {"take_analysis", take_analysis}, {"take_manifest", take_manifest},
    {"config_file", config_file},     {"button_script", button_script}, {"host_take", host_take},
    {"link_frames", link_frames},     {"device_requests", device_requests}, {"host_responses", host_responses},
};

}  // namespace easecam::fuzz
