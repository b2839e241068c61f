// The per-frame pipeline (docs/algorithm.md, "Per frame"): pyramid ring, derivatives over the 5-frame stack,
// flow with the illumination term, reliability correction, speed and marker tracking.
//
// Set-up (configure) may be called any time; push() is the per-frame path: it allocates
// nothing, makes no OS call and uses no floating point. All storage is inside the object, sized
// by capacity.h, so create one engine per stream at start-up (static storage or one heap
// allocation by the caller) and reuse it. The dense evaluation's storage is the caller's too,
// lent only where a configuration needs it (set_dense_storage, uses_patch_flow).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "easecam/algo/band_runner.h"
#include "easecam/algo/config.h"
#include "easecam/algo/flow.h"
#include "easecam/algo/image.h"
#include "easecam/algo/locator.h"
#include "easecam/algo/patch_flow.h"
#include "easecam/algo/pyramid.h"
#include "easecam/algo/status.h"

namespace easecam::algo {

// What push() reports for one frame. Frame numbering: the n-th frame pushed since reset() is
// frame n (from 0). The flow needs frames t-2..t+2, so after pushing frame n the values belong
// to frame t = n - 2 (the centre of the stack); nothing is reported for n < 4 except that
// frames 0 and 1 never get a speed (and neither do the last two of a stream).
struct FrameOutput {
    bool has_speed = false;   // false until 5 frames are in the ring
    int32_t frame = -1;       // t, the frame these values describe
    int32_t speed_q8 = 0;     // v(t): median of the 9 largest speeds in the window, px/frame x 256
    PointQ8 marker;           // marker at frame t
    Rect window;              // speed window at frame t (inside the image)
    bool marker_placed = false;  // false while the engine still searches for the hand
    FlowQ8 marker_flow;       // flow used to move the marker from t to t+1
    int32_t reliable_permille = 0;  // share of reliable vectors in the window, 0..1000
};

// Whether a configuration's flow is evaluated per patch (FlowEvaluation::kPatch with a speed cell
// of 8..16 px, even, inside the window); otherwise the engine needs DenseFlowStorage.
bool uses_patch_flow(const EngineConfig& config);

class SpeedEngine {
public:
    SpeedEngine() = default;
    SpeedEngine(const SpeedEngine&) = delete;
    SpeedEngine& operator=(const SpeedEngine&) = delete;

    // Lends the dense evaluation its storage (not owned; nullptr: none). Needed before
    // configure() for a configuration that does not use_patch_flow(), and by flow(). Set-up.
    void set_dense_storage(DenseFlowStorage* storage) { dense_ = storage; }

    // Validates and applies a configuration, then resets. Not the per-frame path.
    Status configure(const EngineConfig& config);
    // Starts a new stream with the same configuration (marker search starts over).
    void reset();

    // Feeds the next frame (must match the configured size). Per-frame path.
    Status push(const GrayFrame& frame, FrameOutput& out);

    // Pass 1 of the take analysis: feeds a frame and reports the locator's best box (score in
    // px/frame x 256 and its centre) for the stack centred two frames back, without tracking.
    // Score 0 until the ring is full. Per-frame path.
    Status push_locate(const GrayFrame& frame, int32_t& score_q8, PointQ8& position);

    // Lends the engine threads (not owned; nullptr, the default, runs everything on the
    // caller's thread). The patch evaluation cuts each level's patches into bands for it; the
    // outputs are the same bit for bit with or without. Set-up, not the per-frame path.
    void set_band_runner(BandRunner* runner) { runner_ = runner; }

    // Places the marker now (a fixed marker given after configure, or from the locator).
    void place_marker(PointQ8 marker);

    const EngineConfig& config() const { return config_; }
    // Flow at full resolution of the last reported frame (valid inside last_region()), in the
    // dense storage's level-0 planes: empty (0 x 0) without dense storage. With the patch
    // evaluation it is spread from the patch grid on the first call after a frame (the
    // per-frame path does not need it). Not the per-frame path.
    FlowField flow();
    Rect last_region() const { return region_; }

    // Bytes of state held by one engine object (all of it static; docs/performance.md,
    // "Footprint"); the dense evaluation's storage is the caller's and not counted.
    static constexpr std::size_t footprint_bytes();

private:
    int32_t window_speed(const Rect& window, FlowQ8& marker_flow, int32_t& reliable_permille);
    Rect window_at(PointQ8 marker) const;
    // The flow from the coarsest level down to stop_level over `region`, per patch or per
    // pixel (FlowConfig::evaluation); level-0 patches are the cells of `window`.
    void flow_to(int stop_level, Rect region, Rect window);

    EngineConfig config_{};
    int window_w_ = 0;
    int window_h_ = 0;
    int levels_ = 1;
    int speed_cell_ = 1;
    bool patch_mode_ = false;  // FlowEvaluation::kPatch in force (see configure)
    bool spread_pending_ = false;
    BandRunner* runner_ = nullptr;  // level 0's patch grid not yet spread over flow_ (flow())
    int32_t pushed_ = 0;
    bool marker_placed_ = false;
    PointQ8 marker_{};
    FlowQ8 hand_flow_{};  // the hand's mean flow at the last frame (zero at rest), the prediction
    int32_t moving_frames_ = 0;  // consecutive frames up to the last with the hand above the gate speed
    Rect region_{};
    // The flow the locator reads (level kLocatorLevel); where it is taken from (dense or patches).
    FlowField located_flow() const;

    PyramidRing ring_;
    PatchPyramid patches_;
    LevelFlow<1> locator_flow_;  // the patch evaluation's flow at the locator's level
    DenseFlowStorage* dense_ = nullptr;
    Locator locator_;
};

constexpr std::size_t SpeedEngine::footprint_bytes() { return sizeof(SpeedEngine); }

}  // namespace easecam::algo
