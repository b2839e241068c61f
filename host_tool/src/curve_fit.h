// Fitted keys: the fewest cubic keys (value + tangent, C1) whose curve stays within a tolerance
// of the baked cumulative curve P_k, so the operator gets a curve that can still be edited by
// hand. Key values are samples of P (the end keys are exactly 0 and 1, i.e. xs and xe once
// applied); the tangents are fitted by linear least squares (Eigen) over every frame.
// Each span is a cubic Hermite, the same curve as a 2-D Bezier with handles at 1/3 of the span.
#pragma once

#include <vector>

namespace easecam::host {

struct FitKey {
    double frame = 0;   // frames from the start of the move (0..F)
    double value = 0;   // P at that frame (fraction of the move)
    double slope = 0;   // dP/dframe, shared by both sides of the key
};

struct CurveFit {
    std::vector<FitKey> keys;
    double tolerance = 0;     // asked: max |fit - P_k| over k, as a fraction of the move
    double max_error = 0;     // achieved, same unit
    double rms_error = 0;
    bool within_tolerance = false;
};

// Fits `cum` (P_0..P_F). Keys are added greedily where the error is largest, then each is
// dropped again if the rest still meets the tolerance; so the count is the fewest this search
// finds, not a proven minimum. A curve of F frames can always be met with F+1 keys.
CurveFit fit_keys(const std::vector<double>& cum, double tolerance);

// The fitted curve at `frame` (0..F; constant outside).
double evaluate_fit(const CurveFit& fit, double frame);

// Bezier handles of a span [a, b] (a, b = key indices a + 1 == b): the out handle of a and the
// in handle of b, as (frame, value) points at 1/3 and 2/3 of the span.
struct SpanHandles {
    double out_frame, out_value, in_frame, in_value;
};
SpanHandles span_handles(const FitKey& a, const FitKey& b);

// Eased keys (--keys eased): the fewest keys of a piecewise cubic Bezier in (frame, P) whose
// handles carry the ease, within a tolerance of P_k. Each key has a handle on each side, given
// as its length in frames and its slope, so every package's own tangent form follows from it
// (Blender handles, Maya tangent angle and weight, After Effects influence and speed, glTF
// CUBICSPLINE tangents).
struct EasedKey {
    double frame = 0;        // frames from the start of the move (0..F)
    double value = 0;        // P at that frame
    double in_frames = 0;    // left handle: this many frames before the key ...
    double in_slope = 0;     // ... along this slope (dP/dframe)
    double out_frames = 0;   // right handle, after the key
    double out_slope = 0;
};

// How long a package lets a handle be. `free`: any length up to the span, the two handles of a
// span together at most the span (Blender shortens longer ones, After Effects' influences are
// fractions of it). `third_of_span`: glTF CUBICSPLINE is a Hermite spline in time, i.e. handles
// fixed at 1/3 of the span.
enum class HandleLength { free, third_of_span };

struct EasedFit {
    std::vector<EasedKey> keys;
    HandleLength handles = HandleLength::free;
    double tolerance = 0;
    double max_error = 0;    // achieved, max |fit - P_k| over every frame k
    double rms_error = 0;
    bool within_tolerance = false;
    bool one_bezier = false; // the whole move is one cubic-bezier span (two keys)
};

// One cubic-bezier span when it meets the tolerance (free handles only: the fit of `easecam
// curve`), else the fewest Hermite keys of fit_keys() with handles at 1/3 of each span.
EasedFit fit_eased_keys(const std::vector<double>& cum, double tolerance, HandleLength handles);

// The eased curve at `frame` (0..F; constant outside), evaluated as Blender and Maya evaluate
// a Bezier F-curve: solve the span's x(t) = frame for t, return y(t).
double evaluate_eased(const EasedFit& fit, double frame);

}  // namespace easecam::host
