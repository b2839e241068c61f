// Synthetic test sequences with exactly known motion: a hand-like shape making a gesture with a
// known timing curve over a static band-limited background, and rigid whole-image translations
// of a band-limited texture. Floating point is fine here: this is test support, not algo/.
//
// Rendering model (what makes the engine's tests honest):
//  - The scene is a continuous function of (x, y). Coordinates are algo/'s (image.h PointQ8):
//    the centre of pixel (i, j) is (i, j), and the pixel covers [i-0.5, i+0.5) x [j-0.5, j+0.5).
//    A pixel's value is the area average of the scene over it:
//    analytic for the sinusoid textures (box filter = sinc factor), 4x4 sub-cell samples where
//    the hand is. Sub-pixel motion is therefore exact and there is no aliasing.
//  - Background: sum of random sinusoids, wavelengths 4 px .. 40 px (x frame scale), mean 100,
//    std about 22 grey levels; or plain 100. Static.
//  - Hand: palm (ellipse) + 4 fingers and a thumb (capsules) + wrist/forearm, a capsule that
//    runs down out of the bottom edge of the frame (option `forearm`); skin level 170 (brighter
//    than the background) with a low-contrast texture (+-6) and darker rims (soft shading),
//    antialiased edges 0.8 px wide. About 42 px tall (fingertip to wrist) at 160x120, scaled by
//    height/120 * hand_scale. The position (x, y) of the hand is the palm centre; it translates
//    rigidly, and with hand_scale_end it also grows or shrinks (a move towards or away from the
//    camera) about that centre.
//  - Illumination: multiplicative gain per pixel = flicker(t) * slow wave(x, y, t) *
//    shadow(x, y, t) * spotlight(x, y, t); then Gaussian sensor noise; then rounding and
//    clamping to 8 bits.
//  - Motion blur: the hand is averaged over sub-frame positions in [t - E/2, t + E/2].
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace easecam::synth {

using Frame = std::vector<uint8_t>;  // luma, stride = width

// Cumulative timing shapes P(s), s in [0, 1]: P(0) = 0, P(1) = 1.
//   kLinear    s
//   kEaseIn    s^2                         (slow start, stops at full speed)
//   kEaseOut   1 - (1 - s)^2               (starts at full speed, slow end)
//   kEaseInOut smoothstep 3s^2 - 2s^3      (bell-shaped speed)
//   kOvershoot smoothstep to 1 + 0.12 at s = 0.75, then smoothstep back to 1
//   kTwoStage  smoothstep to 0.6 at s = 0.45, hold to s = 0.55, smoothstep to 1
enum class Ease { kLinear, kEaseIn, kEaseOut, kEaseInOut, kOvershoot, kTwoStage };
double ease_position(Ease e, double s);
// dP/ds (one-sided from the right at kinks).
double ease_velocity(Ease e, double s);
const char* ease_name(Ease e);  // "linear", "in", "out", "inout", "overshoot", "twostage"
std::optional<Ease> parse_ease(const std::string& name);

struct Illumination {
    // Slow spatially NON-uniform multiplicative gain: a long-wavelength wave of log-gain whose
    // phase drifts; between consecutive frames the gain at any pixel changes by a factor within
    // [1/(1+a), 1+a] and reaches those bounds somewhere (a = 0.10: +-10 %/frame).
    double gain_change_per_frame = 0;
    double flicker = 0;            // global gain per frame 1 + flicker * U(-1, 1), independent
    bool moving_shadow = false;    // soft band, gain 0.55, sweeping across the frame once per take
    bool moving_spotlight = false; // soft disc, peak gain 1.6, circling once per take
};

struct GestureSpec {
    int width = 160, height = 120;
    double fps = 30;
    int rest_before = 20, move_frames = 45, rest_after = 20;  // rest_after >= 1
    Ease ease = Ease::kEaseInOut;
    double dx = 60, dy = 0;                  // total travel, px
    std::optional<double> start_x, start_y;  // palm centre at rest before; default: the move
                                             // is centred in the frame
    double hand_scale = 1.0;
    // Towards (> hand_scale) or away from (< hand_scale) the camera: the hand's image scale at
    // the end of the move, reached with the same ease as the travel (0 = no change). The hand
    // and forearm scale about the palm centre.
    double hand_scale_end = 0;
    bool forearm = true;
    bool textured_background = true;
    double noise_sigma = 0;   // grey levels
    Illumination light;
    double rest_jitter = 0;   // px rms per axis of hand tremor while at rest (fades out 6 frames
                              // before ts and in over 6 frames after te; zero during the move)
    double exposure = 0;      // 0 = instantaneous, 1 = shutter open the whole frame time
    uint32_t seed = 1;
    // A second try: after this many frames of rest from the end of the move, the hand moves back
    // to where it started, with the same ease and length (0 = one gesture). rest_after follows it.
    int retry_after = 0;
};

// One gesture's truth: the move from frame ts to te and its unsigned timing (see timing_abs).
struct GestureTruth {
    int ts = 0, te = 0;
    std::vector<double> timing_abs;
};

struct Gesture {
    int width = 0, height = 0;
    double fps = 0;
    std::vector<Frame> frames;
    std::vector<double> x, y;    // true palm centre at each frame (px)
    // True instantaneous speed |d pos / dt| at each frame, px/frame (central derivative: at a
    // kink, such as the start of a linear move, the mean of the two one-sided derivatives).
    std::vector<double> speed;
    int ts = 0, te = 0;          // the move starts at frame ts and ends at frame te
    // p(i), i = 1..te-ts (stored at index i-1): signed fraction of the travel (dx, dy) made
    // between frames ts+i-1 and ts+i; sums to 1. Negative while an overshoot comes back.
    std::vector<double> timing;
    // Same, but from path length |pos(ts+i) - pos(ts+i-1)| normalised to sum 1: what a
    // speed-based extractor can recover (equals `timing` unless the move reverses). With
    // hand_scale_end (towards or away from the camera) it is |timing| normalised instead.
    std::vector<double> timing_abs;
    // Every gesture of the take in order: the move above, then the retry (GestureSpec::retry_after).
    std::vector<GestureTruth> gestures;
};

Gesture render_gesture(const GestureSpec& spec);

// Whole-image rigid translation of a band-limited texture: frame t shows the texture moved by
// (u * t, v * t) px.
struct TranslationSpec {
    int width = 160, height = 120, frames = 9;
    double u = 1.0, v = 0.0;   // px/frame
    double noise_sigma = 0;
    Illumination light;
    uint32_t seed = 1;
};
std::vector<Frame> render_translation(const TranslationSpec& spec);

// The multiplicative gain applied to frame t of a sequence of `frames` frames (exposed so tests
// can check the stated amounts). Row-major, width * height.
std::vector<double> illumination_gain(const Illumination& light, int width, int height,
                                      int frames, int t, uint32_t seed);

// Pearson correlation; NaN if the sizes differ, there are fewer than 2 values, or one input is
// constant.
double pearson_r(const std::vector<double>& a, const std::vector<double>& b);

// The paper's rule for comparing timing curves of different lengths: the shorter is padded with
// zeros, both aligned at their first frame (kStart: ease-out) or their last (kEnd: ease-in).
enum class Align { kStart, kEnd };
double timing_r(const std::vector<double>& measured, const std::vector<double>& truth,
                Align align);
// The alignment the paper uses for a shape: kEnd for ease-in, kStart otherwise.
Align paper_alignment(Ease e);

}  // namespace easecam::synth
