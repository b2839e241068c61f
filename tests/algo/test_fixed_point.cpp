#include <CppUTest/TestHarness.h>

#include <cmath>

#include "easecam/algo/fixed_point.h"

using namespace easecam::algo;

TEST_GROUP(FixedPoint){};

namespace {
bool is_floor_sqrt(uint64_t v, uint64_t r) {
    const u128 r2 = static_cast<u128>(r) * r, r1 = static_cast<u128>(r + 1) * (r + 1);
    return r2 <= v && r1 > v;
}
}  // namespace

TEST(FixedPoint, IsqrtIsExactFloor) {
    for (uint64_t v = 0; v < 300000; ++v) CHECK(is_floor_sqrt(v, isqrt_u64(v)));
    // Perfect squares and their neighbours at every size (where a start or a Newton step that
    // is off by one would show), and a pseudo-random spread of magnitudes up to 2^64 - 1.
    for (uint64_t r = 2; r < (uint64_t{1} << 32); r += r / 7 + 1) {
        const uint64_t sq = r * r;
        CHECK(is_floor_sqrt(sq, isqrt_u64(sq)));
        CHECK(is_floor_sqrt(sq - 1, isqrt_u64(sq - 1)));
        CHECK(is_floor_sqrt(sq + 1, isqrt_u64(sq + 1)));
    }
    uint64_t x = 0x9e3779b97f4a7c15ull;
    for (int i = 0; i < 200000; ++i) {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        const uint64_t v = x >> (i % 64);
        if (!is_floor_sqrt(v, isqrt_u64(v))) FAIL("isqrt_u64 is not floor(sqrt(v))");
    }
    for (uint64_t v : {~uint64_t{0}, ~uint64_t{0} - 1, uint64_t{1} << 63, (uint64_t{1} << 62) + 12345,
                       uint64_t{0xfffffffe00000001ull}, uint64_t{0xfffffffe00000000ull}})
        CHECK(is_floor_sqrt(v, isqrt_u64(v)));
    // The fast form agrees with the bitwise reference it replaced.
    for (uint64_t v = 1; v < (uint64_t{1} << 62); v = v * 3 + 1) CHECK_EQUAL(detail::isqrt_u64_bitwise(v), isqrt_u64(v));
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
