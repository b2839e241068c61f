#include "curve_timing.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <string>

namespace easecam::host {

Status check_timing_curve(const TimingCurve& p, double tolerance) {
    if (p.empty()) return make_error("timing curve is empty (a move needs at least one frame)");
    double sum = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (!std::isfinite(p[i]))
            return make_error("timing curve value p(" + std::to_string(i + 1) + ") is not a number");
        if (p[i] < 0)
            return make_error("timing curve value p(" + std::to_string(i + 1) + ") = " +
                              std::to_string(p[i]) + " is negative");
        sum += p[i];
    }
    if (std::abs(sum - 1.0) > tolerance)
        return make_error("timing curve sums to " + std::to_string(sum) + ", not 1");
    return {};
}

TimingCurve normalised(TimingCurve p) {
    const double sum = std::accumulate(p.begin(), p.end(), 0.0);
    if (sum > 0)
        for (double& v : p) v /= sum;
    return p;
}

std::vector<double> cumulative(const TimingCurve& p) {
    std::vector<double> cum(p.size() + 1, 0.0);
    for (std::size_t k = 0; k < p.size(); ++k) cum[k + 1] = cum[k] + p[k];
    if (!p.empty()) cum.back() = 1.0;
    return cum;
}

TimingCurve from_cumulative(const std::vector<double>& cum) {
    TimingCurve p;
    for (std::size_t k = 1; k < cum.size(); ++k) p.push_back(std::max(0.0, cum[k] - cum[k - 1]));
    return p;
}

Expected<Smoothing> parse_smoothing(const std::string& text) {
    if (text.empty() || text == "none") return Smoothing{};
    const std::string name = text.substr(0, text.find(':'));
    if (name != "binomial")
        return make_error("unknown smoothing filter '" + name + "' (known: none, binomial[:N])");
    Smoothing s{SmoothingFilter::binomial, 1};
    if (const auto colon = text.find(':'); colon != std::string::npos) {
        const std::string n = text.substr(colon + 1);
        char* end = nullptr;
        const long passes = std::strtol(n.c_str(), &end, 10);
        if (n.empty() || *end != '\0' || passes < 0 || passes > 1000)
            return make_error("smoothing strength '" + n + "' is not a pass count 0..1000");
        s.passes = static_cast<int>(passes);
    }
    return s;
}

std::string describe(const Smoothing& s) {
    if (s.filter == SmoothingFilter::none || s.passes == 0) return "none";
    return "binomial:" + std::to_string(s.passes);
}

TimingCurve smooth(const TimingCurve& p, const Smoothing& s) {
    if (s.filter == SmoothingFilter::none || p.size() < 2) return p;
    TimingCurve cur = p;
    TimingCurve next(p.size());
    const std::size_t n = p.size();
    for (int pass = 0; pass < s.passes; ++pass) {
        // Each value keeps half its mass and gives a quarter to each neighbour; a quarter that
        // would leave the curve stays at the end it came from (reflecting boundary).
        for (std::size_t i = 0; i < n; ++i) {
            const double left = i > 0 ? cur[i - 1] : cur[i];
            const double right = i + 1 < n ? cur[i + 1] : cur[i];
            next[i] = 0.25 * left + 0.5 * cur[i] + 0.25 * right;
        }
        cur.swap(next);
    }
    return normalised(std::move(cur));
}

namespace {

// Fritsch-Butland tangents of the monotone cubic through (k/F, cum[k]), in dP/du.
std::vector<double> monotone_slopes(const std::vector<double>& cum) {
    const std::size_t n = cum.size();
    const double f = static_cast<double>(n - 1);
    std::vector<double> m(n, 0.0);
    if (n < 2) return m;
    auto secant = [&](std::size_t k) { return (cum[k + 1] - cum[k]) * f; };
    m[0] = secant(0);
    m[n - 1] = secant(n - 2);
    for (std::size_t k = 1; k + 1 < n; ++k) {
        const double d0 = secant(k - 1), d1 = secant(k);
        m[k] = (d0 <= 0 || d1 <= 0) ? 0.0 : 2.0 / (1.0 / d0 + 1.0 / d1);
    }
    return m;
}

double hermite(double y0, double y1, double m0, double m1, double h, double t) {
    const double t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * y0 + (t3 - 2 * t2 + t) * h * m0 + (-2 * t3 + 3 * t2) * y1 +
           (t3 - t2) * h * m1;
}

double eval_monotone(const std::vector<double>& cum, const std::vector<double>& m, double u) {
    const std::size_t n = cum.size();
    if (n == 1) return cum[0];
    if (u <= 0) return cum.front();
    if (u >= 1) return cum.back();
    const double f = static_cast<double>(n - 1);
    const double x = u * f;
    const std::size_t k = std::min(static_cast<std::size_t>(x), n - 2);
    const double t = x - static_cast<double>(k);
    const double v = hermite(cum[k], cum[k + 1], m[k], m[k + 1], 1.0 / f, t);
    // Monotone in exact arithmetic; clamp so rounding cannot step outside the knot values.
    return std::clamp(v, std::min(cum[k], cum[k + 1]), std::max(cum[k], cum[k + 1]));
}

}  // namespace

double cumulative_at(const std::vector<double>& cum, double u) {
    return eval_monotone(cum, monotone_slopes(cum), u);
}

TimingCurve retime(const TimingCurve& p, int frames) {
    if (frames <= 0 || p.empty()) return {};
    if (static_cast<std::size_t>(frames) == p.size()) return p;
    const std::vector<double> cum = cumulative(p);
    const std::vector<double> m = monotone_slopes(cum);
    std::vector<double> out(static_cast<std::size_t>(frames) + 1);
    for (int j = 0; j <= frames; ++j)
        out[static_cast<std::size_t>(j)] = eval_monotone(cum, m, static_cast<double>(j) / frames);
    out.front() = 0.0;
    out.back() = 1.0;
    return normalised(from_cumulative(out));
}

Expected<TimingCurve> pad_zeros(const TimingCurve& p, int frames, PadSide side) {
    if (frames < static_cast<int>(p.size()))
        return make_error("cannot pad a " + std::to_string(p.size()) + "-frame curve to " +
                          std::to_string(frames) + " frames (padding only lengthens)");
    TimingCurve out(static_cast<std::size_t>(frames), 0.0);
    const std::size_t at = side == PadSide::start ? out.size() - p.size() : 0;
    std::copy(p.begin(), p.end(), out.begin() + static_cast<std::ptrdiff_t>(at));
    return out;
}

CurveFigures describe_curve(const TimingCurve& p) {
    CurveFigures f;
    f.frames = static_cast<int>(p.size());
    if (p.empty()) return f;
    const auto peak = std::max_element(p.begin(), p.end());
    f.peak = *peak;
    f.peak_frame = static_cast<int>(peak - p.begin()) + 1;
    const double n = static_cast<double>(p.size());
    const std::vector<double> cum = cumulative(p);
    double mass = 0, moment = 0, deviation = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        mass += p[i];
        moment += p[i] * (static_cast<double>(i) + 0.5) / n;
        deviation = std::max(deviation, std::abs(cum[i + 1] - static_cast<double>(i + 1) / n));
    }
    f.centroid = mass > 0 ? moment / mass : 0.5;
    for (std::size_t k = 1; k < cum.size(); ++k) {
        if (cum[k] >= 0.5) {
            const double a = cum[k - 1], b = cum[k];
            const double t = b > a ? (0.5 - a) / (b - a) : 0.0;
            f.half_time = (static_cast<double>(k - 1) + t) / n;
            break;
        }
    }
    if (deviation < 0.03) f.shape = "linear";
    else if (f.centroid > 0.55) f.shape = "ease-in";
    else if (f.centroid < 0.45) f.shape = "ease-out";
    else f.shape = "ease-in-out";
    return f;
}

}  // namespace easecam::host
