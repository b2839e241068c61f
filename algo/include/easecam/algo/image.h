// Non-owning image views and small geometry types shared by the whole pipeline.
#pragma once

#include <cstdint>

namespace easecam::algo {

// A 2-D view of pixels; stride is in elements, not bytes.
template <class T>
struct ImageView {
    T* data = nullptr;
    int width = 0;
    int height = 0;
    int stride = 0;

    T* row(int y) const { return data + static_cast<long>(y) * stride; }
    T& at(int x, int y) const { return data[static_cast<long>(y) * stride + x]; }
    bool empty() const { return data == nullptr || width <= 0 || height <= 0; }
};

// The read-only view of the same pixels.
template <class T>
ImageView<const T> as_const(ImageView<T> v) {
    return {v.data, v.width, v.height, v.stride};
}

// An 8-bit grayscale (luma) frame as delivered by a camera or a file reader.
using GrayFrame = ImageView<const uint8_t>;

// A position in pixels x 256 (x to the right, y down, origin at the centre of the top-left
// pixel).
struct PointQ8 {
    int32_t x_q8 = 0;
    int32_t y_q8 = 0;
};

// A displacement per frame in pixels x 256.
struct FlowQ8 {
    int32_t u_q8 = 0;
    int32_t v_q8 = 0;
};

// A pixel rectangle [x, x+w) x [y, y+h).
struct Rect {
    int x = 0;
    int y = 0;
    int w = 0;
    int h = 0;
};

}  // namespace easecam::algo
