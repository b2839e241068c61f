#include "curve_compare.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace easecam::host {

Expected<Alignment> parse_alignment(const std::string& text) {
    if (text == "auto") return Alignment::automatic;
    if (text == "start") return Alignment::start;
    if (text == "end") return Alignment::end;
    if (text == "resample") return Alignment::resample;
    return make_error("alignment '" + text + "' is not one of auto, start, end, resample");
}

std::string to_string(Alignment a) {
    switch (a) {
        case Alignment::automatic: return "auto";
        case Alignment::start: return "start";
        case Alignment::end: return "end";
        case Alignment::resample: return "resample";
    }
    return "?";
}

Expected<double> pearson(const std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() != b.size() || a.size() < 2)
        return make_error("correlation needs two series of the same length (>= 2)");
    const double n = static_cast<double>(a.size());
    const double ma = std::accumulate(a.begin(), a.end(), 0.0) / n;
    const double mb = std::accumulate(b.begin(), b.end(), 0.0) / n;
    double sab = 0, saa = 0, sbb = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        sab += (a[i] - ma) * (b[i] - mb);
        saa += (a[i] - ma) * (a[i] - ma);
        sbb += (b[i] - mb) * (b[i] - mb);
    }
    // Relative floor: a constant curve's variance is rounding noise, not signal.
    auto flat = [](double ss, const std::vector<double>& v) {
        double sq = 0;
        for (double x : v) sq += x * x;
        return ss <= 1e-20 * std::max(sq, 1e-300);
    };
    if (flat(saa, a) || flat(sbb, b))
        return make_error("correlation is undefined: a curve is constant (e.g. linear timing)");
    return sab / std::sqrt(saa * sbb);
}

Expected<Comparison> compare_curves(const TimingCurve& a, const TimingCurve& b, Alignment how) {
    if (a.empty() || b.empty()) return make_error("cannot compare an empty timing curve");
    Comparison c;
    c.frames_a = static_cast<int>(a.size());
    c.frames_b = static_cast<int>(b.size());
    c.alignment = how;
    c.why = "stated";
    if (how == Alignment::automatic) {
        const CurveFigures ref = describe_curve(b);
        c.alignment = ref.centroid < 0.5 ? Alignment::start : Alignment::end;
        c.why = std::string("reference is ") + (ref.centroid < 0.5 ? "ease-out-like" : "ease-in-like") +
                " (mass centre at " + std::to_string(ref.centroid).substr(0, 5) + " of its length)";
    }
    TimingCurve pa = a, pb = b;
    if (c.alignment == Alignment::resample) {
        pa = retime(a, c.frames_b);
    } else {
        const int n = std::max(c.frames_a, c.frames_b);
        const PadSide side = c.alignment == Alignment::start ? PadSide::end : PadSide::start;
        pa = pad_zeros(a, n, side).value();
        pb = pad_zeros(b, n, side).value();
    }
    c.frames_compared = static_cast<int>(pa.size());
    auto r = pearson(pa, pb);
    if (!r) return r.error();
    c.r = *r;
    return c;
}

}  // namespace easecam::host
