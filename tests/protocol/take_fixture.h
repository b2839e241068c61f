// Real takes for link tests: a take store entry with frames.y4m and an analysis.json of the
// store's format (made-up but plausible speed, marker and timing values).
#pragma once

#include <cstdint>

#include "easecam/common/take_store.h"

namespace easecam::test {

struct FixtureTake {
    int width = 64;
    int height = 48;
    int frames = 40;
    uint8_t seed = 0;
    bool rejected = false;
    bool with_frames = true;
};

// Records and commits one take; returns its id (fails the test on error).
store::TakeId make_fixture_take(store::TakeStore& store, const FixtureTake& spec);

}  // namespace easecam::test
