// Named eases: standard easing functions the operator's tools know (Penner's families, which
// Blender's easing interpolation modes implement; After Effects' Easy Ease; CSS's named
// cubic-beziers), a one-segment cubic-bezier(x1, y1, x2, y2) fit, and matching a timing curve
// against all of them. Every ease maps normalised time u in [0, 1] to the fraction done P(u).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace easecam::host {

struct CubicBezier {
    double x1 = 0, y1 = 0, x2 = 1, y2 = 1;  // CSS control points; x1, x2 in [0, 1]
};
double evaluate(const CubicBezier& b, double u);
std::string css_text(const CubicBezier& b);  // "cubic-bezier(0.333, 0, 0.667, 1)"

struct NamedEase {
    std::string name;        // e.g. "penner:easeInOutCubic", "ae:easy-ease", "css:ease-in"
    std::string blender;     // Blender interpolation/easing that plays it, "" when none
    std::string note;        // where it comes from
    std::optional<CubicBezier> bezier;  // set when the ease *is* one cubic-bezier
};

// The catalogue, in a fixed order.
const std::vector<NamedEase>& named_eases();
// P(u) of a catalogue entry (by index into named_eases()).
double evaluate_named(std::size_t index, double u);

struct EaseMatch {
    std::string name;
    std::string blender;
    std::optional<CubicBezier> bezier;
    double max_error = 0;  // max |ease(k/F) - P_k| over frames, fraction of the move
    double rms_error = 0;
};

// Least-squares cubic-bezier through P_k (k = 0..F, at u = k/F), x1/x2 kept in [0, 1]:
// Levenberg-Marquardt with Eigen from a few starts.
EaseMatch fit_cubic_bezier(const std::vector<double>& cum);

// Every named ease scored against `cum`, best (smallest max error) first.
std::vector<EaseMatch> match_named_eases(const std::vector<double>& cum);

}  // namespace easecam::host
