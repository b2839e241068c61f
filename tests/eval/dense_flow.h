// Dense flow fields in floating point for measuring flows against each other and against ground
// truth (the benchmark and the evaluation; test code, not algo/): the Middlebury .flo reader,
// the engine's Q8 field converted, endpoint and angular errors, and the window speed rule.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "easecam/algo/flow.h"
#include "easecam/algo/image.h"
#include "easecam/common/expected.h"

namespace easecam::eval {

// u, v in px/frame, row-major, stride = width. NaN marks "no value" (outside the region a
// method computed, or unknown ground truth).
struct DenseFlow {
    int width = 0;
    int height = 0;
    std::vector<float> u, v;
    DenseFlow() = default;
    DenseFlow(int w, int h);
    float& u_at(int x, int y) { return u[static_cast<std::size_t>(y) * width + x]; }
    float& v_at(int x, int y) { return v[static_cast<std::size_t>(y) * width + x]; }
    float u_at(int x, int y) const { return u[static_cast<std::size_t>(y) * width + x]; }
    float v_at(int x, int y) const { return v[static_cast<std::size_t>(y) * width + x]; }
    bool known(int x, int y) const;
};

// Middlebury .flo: float32 tag 202021.25 ("PIEH"), int32 width, int32 height, then width*height
// interleaved (u, v) float32, little-endian, row-major. |value| > 1e9 means unknown (NaN here).
Expected<DenseFlow> read_flo(const std::string& path);

// The engine's level-0 field (Q8) inside `region`; NaN elsewhere.
DenseFlow from_engine(const algo::FlowField& field, algo::Rect region);

// Average endpoint error (px/frame) and angular error (degrees, Barron et al.'s 3-D angle
// between (u, v, 1) vectors) over the pixels of `region` where both fields are known and
// `mask` (optional, row-major, nonzero = use) allows.
struct FlowErrors {
    double epe = 0;
    double angular_deg = 0;
    long pixels = 0;
    long skipped = 0;   // pixels of the region (and mask) the estimate had no value for
};
FlowErrors flow_errors(const DenseFlow& estimate, const DenseFlow& truth, algo::Rect region,
                       const std::vector<uint8_t>* mask = nullptr);

// v(t) of a dense field by the engine's rule (SpeedEngine::window_speed): the window is cut into
// C x C cells overlapping by half, each cell's speed is the length of its mean flow, and v is the
// median of the 9 largest cell speeds. The engine weights a cell's pixels by their reliability;
// peers give none, so here every pixel weighs the same. cell = 1 is the paper's literal rule
// (median of the 9 largest pixel speeds).
double window_speed(const DenseFlow& flow, algo::Rect window, int cell);

// The window of size w x h centred on (x, y) (rounded) and kept inside the image, as the engine
// places its own (SpeedEngine::window_at).
algo::Rect window_around(double x, double y, int w, int h, int image_w, int image_h);

double median(std::vector<double> values);

}  // namespace easecam::eval
