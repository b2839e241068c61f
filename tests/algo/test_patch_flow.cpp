// The patch evaluation's vector warp (algo/src/simd_i16.h) against its scalar reference: the
// same values bit for bit, at every fraction, at the extremes of pixel_q7 (where the cubic
// overshoots most), for every region size the patches use.
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "easecam/algo/patch_flow.h"

#include <CppUTest/TestHarness.h>

using namespace easecam::algo;

TEST_GROUP(PatchWarp){};

TEST(PatchWarp, VectorWarpEqualsTheScalarReferenceBitForBit) {
    constexpr int kW = 64, kH = 48;
    std::vector<int16_t> pixels(kW * kH);
    std::mt19937 rng(5);
    for (int i = 0; i < kW * kH; ++i) {
        // a third of the pixels black or white next to each other: the cubic's largest lobes
        const int kind = static_cast<int>(rng() % 3);
        pixels[static_cast<std::size_t>(i)] =
            static_cast<int16_t>(kind == 0 ? 0 : kind == 1 ? 32640 : static_cast<int>(rng() % 32641));
    }
    const ImageView<const int16_t> img{pixels.data(), kW, kH, kW};
    int compared = 0, fell_back = 0;
    for (int n : {8, 10, 12})
        for (int trial = 0; trial < 3000; ++trial) {
            const int rx = static_cast<int>(rng() % (kW + 8)) - 4, ry = static_cast<int>(rng() % (kH + 8)) - 4;
            const int32_t dx = static_cast<int32_t>(rng() % 4001) - 2000, dy = static_cast<int32_t>(rng() % 4001) - 2000;
            int32_t a[12 * 16] = {}, b[12 * 16] = {};
            CHECK(detail::warp_patch_region(img, rx, ry, n, dx, dy, a, false));
            if (!detail::warp_patch_region(img, rx, ry, n, dx, dy, b, true)) {
                ++fell_back;
                continue;
            }
            ++compared;
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x)
                    if (a[y * 16 + x] != b[y * 16 + x])
                        FAIL(("n " + std::to_string(n) + " at (" + std::to_string(x) + ", " + std::to_string(y) +
                              "): vector " + std::to_string(b[y * 16 + x]) + ", scalar " + std::to_string(a[y * 16 + x]))
                                 .c_str());
        }
    std::printf("\n  patch warp (%s): %d regions equal bit for bit, %d near the edges left to the scalar path\n",
                detail::patch_simd_backend(), compared, fell_back);
    CHECK(compared > 5000);  // the vector path was really taken
    CHECK(fell_back > 0);    // and so was the edge test
}
