// Byte faults of a bad line, for the link tests (in-process and the pty relay): each byte may be
// inverted in one bit, lost, sent twice, or preceded by a random byte, at set rates.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <string_view>

namespace easecam::test {

struct ByteFaults {
    double flip = 0;       // per byte: one bit inverted
    double drop = 0;       // per byte: lost
    double duplicate = 0;  // per byte: sent twice
    double insert = 0;     // per byte: a random byte before it
    static ByteFaults mixed(double rate) { return {rate / 4, rate / 4, rate / 4, rate / 4}; }
};

struct FaultCounts {
    uint64_t bytes = 0, flipped = 0, dropped = 0, duplicated = 0, inserted = 0;
};

// Applies `faults` to `in`, appending to `out`.
void apply_faults(std::string_view in, const ByteFaults& faults, std::mt19937& rng, std::string& out, FaultCounts& counts);

}  // namespace easecam::test
