#include <CppUTest/TestHarness.h>

#include <cstring>

#include "easecam/algo/capacity.h"
#include "easecam/algo/config.h"
#include "easecam/algo/fixed_point.h"

using namespace easecam::algo;

TEST_GROUP(Config){};

static EngineConfig paper_config() {
    EngineConfig c;
    c.width = 160;
    c.height = 120;
    return c;
}

TEST(Config, PaperDefaultsAreValid) {
    CHECK(validate(paper_config()).is_ok());
    CHECK_EQUAL(4, resolve_levels(paper_config()));
    int w = 0, h = 0;
    resolve_window_size(paper_config(), w, h);
    CHECK_EQUAL(48, w);
    CHECK_EQUAL(48, h);
}

TEST(Config, RejectsEvenNeighbourhoodWithMessage) {
    EngineConfig c = paper_config();
    c.flow.nbhd_l = 4;
    const Status s = validate(c);
    CHECK(!s.is_ok());
    CHECK(s.code() == StatusCode::kInvalidArgument);
    CHECK(std::strstr(s.message(), "odd") != nullptr);
}

TEST(Config, RejectsOversizedFrame) {
    EngineConfig c = paper_config();
    c.width = kMaxWidth + 2;
    CHECK(validate(c).code() == StatusCode::kCapacityExceeded);
}

TEST(Config, RejectsMarkerOutsideFrame) {
    EngineConfig c = paper_config();
    c.tracker.marker_given = true;
    c.tracker.marker = {200 * kOneQ8, 10 * kOneQ8};
    CHECK(!validate(c).is_ok());
}

TEST(Config, LevelsGrowWithFrameSize) {
    EngineConfig c = paper_config();
    c.width = 320;
    c.height = 240;
    CHECK_EQUAL(5, resolve_levels(c));
    c.width = 640;
    c.height = 480;
    CHECK_EQUAL(6, resolve_levels(c));
}
