// The engine's static footprint at the capacity this file is compiled for (EASECAM_MAX_WIDTH x
// EASECAM_MAX_HEIGHT, set per test executable in tests/CMakeLists.txt): what a board build of
// that capacity carries, checked against the budgets (docs/performance.md, "Footprint": 160x120
// <= 512 KiB, 320x240 <= 2 MiB) at compile time and printed, part by part, when run. Headers
// only: no algo/ object of another capacity is linked in.
#include <cstdio>

#include "easecam/algo/analysis.h"
#include "easecam/algo/engine.h"

#include <CppUTest/TestHarness.h>

using namespace easecam::algo;

namespace {
constexpr std::size_t budget_bytes() {
    if (kMaxWidth <= 160 && kMaxHeight <= 120) return 512u << 10;
    if (kMaxWidth <= 320 && kMaxHeight <= 240) return 2u << 20;
    return 8u << 20;  // 640x480: no budget in the issue; what it is now, with room
}
static_assert(SpeedEngine::footprint_bytes() <= budget_bytes(), "the engine outgrew its capacity's budget");
}  // namespace

TEST_GROUP(Footprint){};

TEST(Footprint, EngineFitsItsCapacitysBudget) {
    std::printf("\n  capacity %dx%d: engine %zu bytes (%.1f KiB; budget %zu KiB): pyramid ring %zu, patch grids %zu, "
                "locator flow %zu; not in it: the dense evaluation's storage %zu (the caller's, only for "
                "--flow dense), take analysis %zu\n",
                kMaxWidth, kMaxHeight, SpeedEngine::footprint_bytes(), SpeedEngine::footprint_bytes() / 1024.0,
                budget_bytes() >> 10, sizeof(PyramidRing), sizeof(PatchPyramid), sizeof(LevelFlow<1>),
                sizeof(DenseFlowStorage), sizeof(TakeAnalysis));
    CHECK(SpeedEngine::footprint_bytes() <= budget_bytes());
    CHECK(sizeof(PyramidRing) + sizeof(PatchPyramid) + sizeof(LevelFlow<1>) <= SpeedEngine::footprint_bytes());
}
