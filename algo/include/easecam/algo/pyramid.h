// Gaussian pyramid of one frame (pixel_q7 levels) and the ring of the last five frames.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "easecam/algo/capacity.h"
#include "easecam/algo/image.h"

namespace easecam::algo {

// A frame side of `full` px at pyramid level l: halved l times, rounding up.
constexpr int level_extent(int full, int l) {
    for (int i = 0; i < l; ++i) full = (full + 1) / 2;
    return full;
}

// Capacity of level l: ceil(kMax / 2^l), the size a kMax-sized frame has at that level.
constexpr int level_capacity_w(int l) { return (kMaxWidth + (1 << l) - 1) >> l; }
constexpr int level_capacity_h(int l) { return (kMaxHeight + (1 << l) - 1) >> l; }
constexpr std::size_t level_capacity_pixels(int l) {
    return static_cast<std::size_t>(level_capacity_w(l)) * level_capacity_h(l);
}
// Values per pixel row kept beyond each edge of a level's rows (LevelPlanes' kPad).
constexpr std::size_t pyramid_capacity_pixels(int pad = 0) {
    std::size_t n = 0;
    for (int l = 0; l < kMaxLevels; ++l)
        n += static_cast<std::size_t>(level_capacity_w(l) + 2 * pad) * level_capacity_h(l);
    return n;
}

// Storage for one value per pixel on every pyramid level. Each level's rows are `kPad` values
// longer at each end than the level is wide (stride = width + 2 kPad); what fills them is the
// owner's choice (Pyramid replicates the edge pixels there).
template <class T, int kPad = 0>
class LevelPlanes {
public:
    void shape(int width, int height, int levels) {
        levels_ = levels;
        std::size_t off = 0;
        for (int l = 0; l < levels; ++l) {
            w_[l] = level_extent(width, l);
            h_[l] = level_extent(height, l);
            off_[l] = off + kPad;
            off += static_cast<std::size_t>(level_capacity_w(l) + 2 * kPad) * level_capacity_h(l);
        }
    }
    ImageView<T> level(int l) { return {data_.data() + off_[l], w_[l], h_[l], w_[l] + 2 * kPad}; }
    ImageView<const T> level(int l) const { return {data_.data() + off_[l], w_[l], h_[l], w_[l] + 2 * kPad}; }
    int levels() const { return levels_; }
    void fill(T value) { data_.fill(value); }

private:
    std::array<T, pyramid_capacity_pixels(kPad)> data_{};
    std::array<int, kMaxLevels> w_{};
    std::array<int, kMaxLevels> h_{};
    std::array<std::size_t, kMaxLevels> off_{};
    int levels_ = 0;
};

// Scratch row used while reducing a level (vertical pass of the separable low-pass).
// Two columns beyond each end hold the edge columns again, so the horizontal pass needs no clamps.
using ReduceRow = std::array<int32_t, kMaxWidth + 4>;

// One frame's pyramid. Level 0 is the frame in pixel_q7; level l+1 is level l low-passed with
// the binomial [1 4 6 4 1]/16 in x and y (a close Gaussian, sigma ~1, that removes what the 2x
// decimation would alias) and decimated by 2. Borders replicate the edge pixel, and every
// level's rows carry kPad copies of their edge pixels on each side (readable at x = -kPad ..
// width + kPad - 1), so that the patch warp's short reads past an edge need no clamping.
class Pyramid {
public:
    static constexpr int kPad = 24;
    void build(const GrayFrame& frame, int levels, ReduceRow& scratch);
    ImageView<const int16_t> level(int l) const { return planes_.level(l); }
    int levels() const { return planes_.levels(); }

private:
    LevelPlanes<int16_t, kPad> planes_;
};

// The last kStackFrames pyramids; at(k) is frame t+k for k = -2..2 around the centre t.
class PyramidRing {
public:
    void reset() { count_ = 0; head_ = 0; }
    // Builds the newest frame's pyramid in place of the oldest one.
    void push(const GrayFrame& frame, int levels);
    bool full() const { return count_ >= kStackFrames; }
    const Pyramid& at(int k) const;

private:
    std::array<Pyramid, kStackFrames> frames_;
    ReduceRow scratch_{};
    int head_ = 0;   // index of the newest
    int count_ = 0;
};

}  // namespace easecam::algo
