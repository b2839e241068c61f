#include "easecam/algo/pyramid.h"

#include "easecam/algo/fixed_point.h"

namespace easecam::algo {

namespace {

// Binomial [1 4 6 4 1]/16: the 5-tap Burt-Adelson kernel; its stop band covers what a 2x
// decimation folds back, and it is exact in integers.
constexpr int32_t kReduce[5] = {1, 4, 6, 4, 1};

inline int clampi(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }

void reduce_level(ImageView<const int16_t> src, ImageView<int16_t> dst, ReduceRow& scratch) {
    int32_t* row = scratch.data() + 2;  // row[-2 .. src.width + 1]
    const int last = src.width - 1;
    for (int y = 0; y < dst.height; ++y) {
        const int cy = 2 * y;
        const int16_t* r[5];
        for (int j = 0; j < 5; ++j) r[j] = src.row(clampi(cy + j - 2, 0, src.height - 1));
        for (int x = 0; x < src.width; ++x) row[x] = r[0][x] + 4 * r[1][x] + 6 * r[2][x] + 4 * r[3][x] + r[4][x];
        // the edge columns again beyond either end: the clamped reads, without a clamp a tap
        row[-2] = row[-1] = row[0];
        row[last + 1] = row[last + 2] = row[last];
        int16_t* out = dst.row(y);
        for (int x = 0; x < dst.width; ++x) {
            const int32_t* c = row + 2 * x;  // 2x + 2 <= src.width + 1 since dst.width = ceil(src.width / 2)
            const int32_t acc = kReduce[0] * c[-2] + kReduce[1] * c[-1] + kReduce[2] * c[0] + kReduce[3] * c[1] +
                                kReduce[4] * c[2];
            out[x] = static_cast<int16_t>((acc + 128) >> 8);
        }
    }
}

// Copies each row's edge pixels into its kPad values beyond either end.
void replicate_edges(ImageView<int16_t> level, int pad) {
    for (int y = 0; y < level.height; ++y) {
        int16_t* row = level.row(y);
        const int16_t left = row[0], right = row[level.width - 1];
        for (int i = 1; i <= pad; ++i) {
            row[-i] = left;
            row[level.width - 1 + i] = right;
        }
    }
}

}  // namespace

void Pyramid::build(const GrayFrame& frame, int levels, ReduceRow& scratch) {
    planes_.shape(frame.width, frame.height, levels);
    ImageView<int16_t> l0 = planes_.level(0);
    for (int y = 0; y < frame.height; ++y) {
        const uint8_t* in = frame.row(y);
        int16_t* out = l0.row(y);
        for (int x = 0; x < frame.width; ++x) out[x] = static_cast<int16_t>(in[x] << kPixelFracBits);
    }
    for (int l = 1; l < levels; ++l) reduce_level(as_const(planes_.level(l - 1)), planes_.level(l), scratch);
    for (int l = 0; l < levels; ++l) replicate_edges(planes_.level(l), kPad);
}

void PyramidRing::push(const GrayFrame& frame, int levels) {
    head_ = (head_ + 1) % kStackFrames;
    frames_[static_cast<std::size_t>(head_)].build(frame, levels, scratch_);
    if (count_ < kStackFrames) ++count_;
}

const Pyramid& PyramidRing::at(int k) const {
    // Centre = newest - 2; k in -2..2.
    const int idx = ((head_ - 2 + k) % kStackFrames + kStackFrames) % kStackFrames;
    return frames_[static_cast<std::size_t>(idx)];
}

}  // namespace easecam::algo
