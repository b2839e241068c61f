// Dense flow with an illumination term over the 5-frame stack, coarse-to-fine with warping.
#pragma once

#include <array>
#include <cstdint>

#include "easecam/algo/capacity.h"
#include "easecam/algo/config.h"
#include "easecam/algo/image.h"
#include "easecam/algo/pyramid.h"

namespace easecam::algo {

// Flow of one level: u, v in px/frame x 256 at that level's scale, and the reliability index
// (predicted standard error of the vector before correction, px x 256; kUnreliable if the
// normal matrix was singular). Only pixels inside the last computed region are meaningful.
struct FlowField {
    ImageView<const int32_t> u_q8;
    ImageView<const int32_t> v_q8;
    ImageView<const int32_t> uncertainty_q8;
    int width() const { return u_q8.width; }
    int height() const { return u_q8.height; }
};

inline constexpr int32_t kUnreliable = INT32_MAX;

class FlowPyramid {
public:
    void shape(int width, int height, int levels) {
        u_.shape(width, height, levels);
        v_.shape(width, height, levels);
        unc_.shape(width, height, levels);
    }
    FlowField level(int l) const { return {u_.level(l), v_.level(l), unc_.level(l)}; }
    // Forgets every estimate (a new stream must not start from the last one's motion).
    void clear() {
        u_.fill(0);
        v_.fill(0);
        unc_.fill(kUnreliable);
        has_previous_ = false;
    }
    // Whether the planes hold a previous frame's flow (a start for the next frame's levels).
    bool has_previous() const { return has_previous_; }
    void mark_computed() { has_previous_ = true; }
    ImageView<int32_t> u(int l) { return u_.level(l); }
    ImageView<int32_t> v(int l) { return v_.level(l); }
    ImageView<int32_t> uncertainty(int l) { return unc_.level(l); }

private:
    LevelPlanes<int32_t> u_;
    LevelPlanes<int32_t> v_;
    LevelPlanes<int32_t> unc_;
    bool has_previous_ = false;
};

// Scratch planes for one level's derivatives (sized for level 0) and the running sums of the
// normal equations. Owned by the engine so nothing is allocated per frame.
struct FlowWorkspace {
    static constexpr std::size_t kPlane = level_capacity_pixels(0);
    std::array<int32_t, kPlane> smooth_t;   // temporally smoothed warped stack
    std::array<int32_t, kPlane> deriv_t;    // temporal derivative of the warped stack
    std::array<int32_t, kPlane> hx_s;       // x-prefiltered smooth_t
    std::array<int32_t, kPlane> hdx_s;      // x-differentiated smooth_t
    std::array<int32_t, kPlane> hx_t;       // x-prefiltered deriv_t
    std::array<int32_t, kPlane> f, fx, fy, ft;
    std::array<int32_t, kPlane> du, dv, unc;  // increments and reliability before correction
    std::array<int32_t, kPlane> warp_u, warp_v;  // smoothed flow the stack is warped with
    // The coarsest level's starts and models, and the candidate field a finer level keeps the
    // more reliable pixels of (levels 1 and coarser are at most a quarter of the frame: level 0
    // has a single start).
    std::array<int32_t, level_capacity_pixels(1)> alt_u, alt_v, alt_unc;
    std::array<int32_t, level_capacity_pixels(1)> prev_u, prev_v;
    std::array<int32_t, level_capacity_pixels(1)> model_u, model_v;
    std::array<int32_t, level_capacity_pixels(1)> search_u, search_v;
    static constexpr int kTerms = 21;       // detail::kTermCount: products and moments
    std::array<std::array<int64_t, kTerms>, kMaxWidth> column_sums;  // [column][term]
};

// The dense evaluation's storage (FlowConfig::evaluation = kDense, or a speed cell the patches do
// not serve): its per-pixel flow on every level and its scratch planes, most of an engine's
// bytes at any capacity. The caller owns it and lends it (SpeedEngine::set_dense_storage), so an
// engine that only evaluates per patch carries none of it.
struct DenseFlowStorage {
    FlowPyramid flow;
    FlowWorkspace work;
};

// The flow planes of one pyramid level, sized for that level of the capacity.
template <int kLevel>
class LevelFlow {
public:
    // The level's size for frames of width x height.
    void shape(int width, int height) {
        w_ = level_extent(width, kLevel);
        h_ = level_extent(height, kLevel);
    }
    void clear() {
        u_.fill(0);
        v_.fill(0);
        unc_.fill(kUnreliable);
    }
    FlowField field() const { return {{u_.data(), w_, h_, w_}, {v_.data(), w_, h_, w_}, {unc_.data(), w_, h_, w_}}; }
    ImageView<int32_t> u() { return {u_.data(), w_, h_, w_}; }
    ImageView<int32_t> v() { return {v_.data(), w_, h_, w_}; }
    ImageView<int32_t> uncertainty() { return {unc_.data(), w_, h_, w_}; }

private:
    std::array<int32_t, level_capacity_pixels(kLevel)> u_{}, v_{}, unc_{};
    int w_ = 0, h_ = 0;
};

namespace detail {

// Box sums of derivative products over one pixel's neighbourhood (f, fx, fy, ft in pixel_q7),
// the input of the per-pixel solve. x, y are positions relative to the working rectangle.
enum Term {
    kXX, kXY, kYY, kXF, kYF, kFF, kXT, kYT, kFT, kTT,  // fx^2, fx fy, fy^2, fx f, fy f, f^2, fx ft, fy ft, f ft, ft^2
    kXFx, kXFy, kYFx, kYFy, kFFx, kFFy, kFTx, kFTy,    // fx f x, fx f y, fy f x, fy f y, f^2 x, f^2 y, f ft x, f ft y
    kFFxx, kFFxy, kFFyy,                               // f^2 x^2, f^2 x y, f^2 y^2
    kTermCount
};

struct NormalSolution {
    int32_t du_q8;   // increment, px/frame x 256
    int32_t dv_q8;
    int32_t unc_q8;  // reliability index (kUnreliable when singular or out of range)
};

// The exact fixed-point solve of one pixel (exposed so tests can hold it against a
// floating-point reference). n = pixels in the neighbourhood, (xc, yc) its centre.
NormalSolution solve_normal_equations(const int64_t* sums, int n, int xc, int yc, const FlowConfig& config,
                                      int32_t max_step_q8);

}  // namespace detail

// The reliability limit of a vector computed on `level`: a coarse vector's error grows 2^level
// times by the finest level, but coarse levels must still be trusted enough to capture large
// motion, so the limit tightens by sqrt(2) a level. (A looser limit at the coarsest level
// captures 12 px/frame from a cold start on more textures, but lets illumination garbage through
// on real sequences such as Yosemite.)
constexpr int32_t reliability_limit_q8(const FlowConfig& config, int level) {
    return config.max_uncertainty_q8 >> (level / 2);
}

// Computes the flow at the centre frame of `ring` on levels levels-1 down to stop_level, only
// inside `region` (full-resolution coordinates; grown by the margins the filters need and
// clipped to the image). Level stop_level's flow is left in `flow`.
void estimate_flow(const PyramidRing& ring, const FlowConfig& config, int levels, int stop_level,
                   Rect region, FlowPyramid& flow, FlowWorkspace& work);

}  // namespace easecam::algo

namespace easecam::algo {
static_assert(detail::kTermCount == FlowWorkspace::kTerms, "one column sum per term");
}  // namespace easecam::algo
