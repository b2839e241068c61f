#include <CppUTest/TestHarness.h>

#include <cmath>

#include "easecam/algo/fixed_point.h"

using namespace easecam::algo;

TEST_GROUP(FixedPoint){};

TEST(FixedPoint, IsqrtIsExactFloor) {
    for (uint64_t v = 0; v < 20000; ++v) {
        const uint64_t r = isqrt_u64(v);
        CHECK(r * r <= v);
        CHECK((r + 1) * (r + 1) > v);
    }
    const uint64_t big = (uint64_t{1} << 62) + 12345;
    const uint64_t r = isqrt_u64(big);
    CHECK(r * r <= big && (r + 1) * (r + 1) > big);
}

TEST(FixedPoint, Isqrt128MatchesIsqrt64AndBeyond) {
    for (uint64_t v : {0ull, 1ull, 2ull, 99ull, 1ull << 40, (1ull << 63) + 7}) {
        CHECK_EQUAL(isqrt_u64(v), static_cast<uint64_t>(isqrt_u128(v)));
    }
    const u128 v = u128{1} << 100;
    CHECK(isqrt_u128(v) == (u128{1} << 50));
}

TEST(FixedPoint, RoundShiftIsSymmetric) {
    CHECK_EQUAL(2, round_shift(3, 1));    // 1.5 -> 2
    CHECK_EQUAL(-2, round_shift(-3, 1));  // -1.5 -> -2
    CHECK_EQUAL(1, round_shift(5, 2));    // 1.25 -> 1
    CHECK_EQUAL(-1, round_shift(-5, 2));
}

TEST(FixedPoint, RoundDivRoundsHalfAway) {
    CHECK(round_div(7, 2) == 4);
    CHECK(round_div(-7, 2) == -4);
    CHECK(round_div(7, -2) == -4);
    CHECK(round_div(6, 4) == 2);
}

TEST(FixedPoint, HypotWithinOneUnit) {
    for (int x = -300; x <= 300; x += 37)
        for (int y = -300; y <= 300; y += 41) {
            const double exact = std::sqrt(double(x) * x + double(y) * y);
            CHECK(std::fabs(hypot_q(x, y) - exact) < 1.0);
        }
}
