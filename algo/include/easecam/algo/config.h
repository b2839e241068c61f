// Configuration of the per-frame pipeline. Plain integers only: algo/ has no floating point.
#pragma once

#include <cstdint>

#include "easecam/algo/image.h"
#include "easecam/algo/status.h"

namespace easecam::algo {

// How brightness may change besides motion (the paper's w term and our extension; docs/algorithm.md).
enum class Illumination : uint8_t {
    kNone,     // brightness constancy: fx*u + fy*v + ft = 0
    kUniform,  // the paper: fx*u + fy*v + ft - f*w = 0, w constant over the neighbourhood
    kAffine,   // w = w0 + wx*dx + wy*dy over the neighbourhood: shadow edges, spotlights
};

// Where the estimator is evaluated (docs/algorithm.md, step 4).
enum class FlowEvaluation : uint8_t {
    kPatch,  // once per patch on a grid: the patch's pixels are the L x M neighbourhood
    kDense,  // at every pixel of every level, with an L x M neighbourhood (the reference)
};

struct FlowConfig {
    FlowEvaluation evaluation = FlowEvaluation::kPatch;
    int levels = 0;        // pyramid levels incl. full resolution; 0 = automatic (coarsest >= 16x12)
    int nbhd_l = 5;        // neighbourhood width L (odd, 1..kMaxNeighbourhood)
    int nbhd_m = 5;        // neighbourhood height M (odd, 1..kMaxNeighbourhood)
    int nbhd_n = 5;        // frames N of the derivative stencil: 3 or 5
    Illumination illumination = Illumination::kAffine;
    int iterations_coarsest = 3;    // warping iterations at the coarsest level
    int iterations = 2;             // warping iterations at every other level
    // Reliability: a vector whose predicted standard error exceeds this is corrected from its
    // reliable neighbours (px at the level it is computed on, x 256).
    int32_t max_uncertainty_q8 = 64;
    // Assumed noise of one derivative constraint (grey levels x 128), the floor of the residual
    // so that a perfect fit on a flat patch is not called reliable.
    int32_t constraint_noise_q7 = 128;
};

enum class RegionMode : uint8_t {
    kWindow,     // flow only in the Wx x Wy window around the marker (the paper's way; default)
    kFullFrame,  // flow over the whole frame; speed still taken in the window
};

// Largest automatic speed cell, px (docs/algorithm.md step 5): at 320x240 a quarter of the
// window (24) read vertical moves 14-23 % low, 12 read horizontal ones up to 8 % high.
inline constexpr int kMaxAutoSpeedCell = 16;

struct TrackerConfig {
    RegionMode mode = RegionMode::kWindow;
    int window_w = 0;          // Wx in pixels; 0 = automatic (about 0.3 x the frame width)
    int window_h = 0;          // Wy in pixels; 0 = same as window_w
    bool marker_given = false; // true: start the marker at `marker` instead of placing it
    PointQ8 marker;            // the given marker (frame coordinates)
    bool window_fixed = false; // true: the window never moves (the marker still reports flow)
    // Speeds are sampled as the mean flow of C x C cells (half-overlapping) of the window; 0 =
    // automatic (window width / 4, from 4 to kMaxAutoSpeedCell), 1 = every pixel (the paper's
    // literal rule).
    int speed_cell = 0;
};

struct EngineConfig {
    int width = 0;
    int height = 0;
    FlowConfig flow;
    TrackerConfig tracker;
};

// Checks every field against the capacities; the message names the offending field.
Status validate(const EngineConfig& config);

// Window size actually used for a frame size and configuration (resolves the automatic size).
void resolve_window_size(const EngineConfig& config, int& window_w, int& window_h);

// Cell size actually used for speed samples (resolves speed_cell = 0).
int resolve_speed_cell(const EngineConfig& config);

// Pyramid levels actually used (resolves levels = 0).
int resolve_levels(const EngineConfig& config);

}  // namespace easecam::algo
