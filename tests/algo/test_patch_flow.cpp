// The patch evaluation's vector path (algo/src/simd_i16.h) against its scalar reference: the warp
// and the sums of the normal equations, the same values bit for bit, at every fraction, at the
// extremes of pixel_q7 (where the cubic overshoots most and the derivatives are largest), at the
// image's edges, for every region and patch size the patches use.
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "easecam/algo/patch_flow.h"

#include <CppUTest/TestHarness.h>

using namespace easecam::algo;

TEST_GROUP(PatchWarp){};

namespace {

// An image whose rows carry `pad` copies of their edge pixels beyond each end, as Pyramid's do.
struct PaddedImage {
    std::vector<int16_t> data;
    ImageView<const int16_t> view;
    PaddedImage(const int16_t* pixels, int w, int h, int pad) : data(static_cast<std::size_t>((w + 2 * pad) * h)) {
        const int stride = w + 2 * pad;
        for (int y = 0; y < h; ++y)
            for (int x = -pad; x < w + pad; ++x)
                data[static_cast<std::size_t>(y * stride + pad + x)] = pixels[y * w + (x < 0 ? 0 : x >= w ? w - 1 : x)];
        view = {data.data() + pad, w, h, stride};
    }
};
constexpr int kPad = Pyramid::kPad;

}  // namespace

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
    const PaddedImage padded(pixels.data(), kW, kH, kPad);
    int compared = 0, at_edges = 0;
    for (int n : {8, 10, 12})
        for (int trial = 0; trial < 3000; ++trial) {
            const int rx = static_cast<int>(rng() % (kW + 8)) - 4, ry = static_cast<int>(rng() % (kH + 8)) - 4;
            const int32_t dx = static_cast<int32_t>(rng() % 4001) - 2000, dy = static_cast<int32_t>(rng() % 4001) - 2000;
            int32_t a[12 * 16] = {}, b[12 * 16] = {}, c[12 * 16] = {};
            detail::warp_patch_region(img, 0, rx, ry, n, dx, dy, a, false);
            detail::warp_patch_region(img, 0, rx, ry, n, dx, dy, b, true);
            detail::warp_patch_region(padded.view, kPad, rx, ry, n, dx, dy, c, true);
            ++compared;
            const int c0 = rx + (dx >> 8) - 1;
            if (c0 < 0 || c0 + 19 > kW || ry + (dy >> 8) - 1 < 0 || ry + (dy >> 8) + n + 2 > kH) ++at_edges;
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x)
                    if (a[y * 16 + x] != b[y * 16 + x] || a[y * 16 + x] != c[y * 16 + x])
                        FAIL(("n " + std::to_string(n) + " at (" + std::to_string(x) + ", " + std::to_string(y) +
                              "): vector " + std::to_string(b[y * 16 + x]) + ", padded " + std::to_string(c[y * 16 + x]) +
                              ", scalar " + std::to_string(a[y * 16 + x]))
                                 .c_str());
        }
    std::printf("\n  patch warp (%s): %d regions equal bit for bit, %d of them at the edges\n",
                detail::patch_simd_backend(), compared, at_edges);
    CHECK(at_edges > 1000);  // the edge replication was really exercised
}

TEST(PatchWarp, VectorSumsEqualTheScalarReferenceBitForBit) {
    constexpr int kW = 48, kH = 40;
    std::vector<int16_t> pixels(5 * kW * kH);
    std::mt19937 rng(17);
    for (auto& px : pixels) {
        const int kind = static_cast<int>(rng() % 3);
        px = static_cast<int16_t>(kind == 0 ? 0 : kind == 1 ? 32640 : static_cast<int>(rng() % 32641));
    }
    ImageView<const int16_t> frames[5], padded_frames[5];
    std::vector<PaddedImage> padded;
    for (int k = 0; k < 5; ++k) {
        frames[k] = {pixels.data() + k * kW * kH, kW, kH, kW};
        padded.emplace_back(pixels.data() + k * kW * kH, kW, kH, kPad);
    }
    for (int k = 0; k < 5; ++k) padded_frames[k] = padded[static_cast<std::size_t>(k)].view;
    int compared = 0;
    for (int p = kMinPatch; p <= kMaxPatch; ++p)
        for (bool five : {true, false})
            for (int trial = 0; trial < 400; ++trial) {
                const int px = static_cast<int>(rng() % (kW + 8)) - 4, py = static_cast<int>(rng() % (kH + 8)) - 4;
                const int32_t u = static_cast<int32_t>(rng() % 2001) - 1000, v = static_cast<int32_t>(rng() % 2001) - 1000;
                int64_t ref[detail::kTermCount], vec[detail::kTermCount], pad[detail::kTermCount];
                detail::patch_normal_sums(frames, 0, px, py, p, five, u, v, ref, false);
                detail::patch_normal_sums(frames, 0, px, py, p, five, u, v, vec, true);
                detail::patch_normal_sums(padded_frames, kPad, px, py, p, five, u, v, pad, true);
                ++compared;
                for (int k = 0; k < detail::kTermCount; ++k)
                    if (ref[k] != vec[k] || ref[k] != pad[k])
                        FAIL(("p " + std::to_string(p) + (five ? " 5" : " 3") + " frames, term " + std::to_string(k) +
                              ": vector " + std::to_string(vec[k]) + ", scalar " + std::to_string(ref[k]))
                                 .c_str());
            }
    std::printf("\n  patch sums (%s): %d patches equal bit for bit\n", detail::patch_simd_backend(), compared);
    CHECK_EQUAL(5 * 2 * 400, compared);
}
