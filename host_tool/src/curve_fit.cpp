#include "curve_fit.h"

#include <Eigen/Dense>
#include "curve_ease.h"
#include <algorithm>
#include <cmath>

namespace easecam::host {

namespace {

struct Basis {
    double h00, h10, h01, h11;
};
Basis hermite_basis(double t) {
    const double t2 = t * t, t3 = t2 * t;
    return {2 * t3 - 3 * t2 + 1, t3 - 2 * t2 + t, -2 * t3 + 3 * t2, t3 - t2};
}

// Span index of `frame` among sorted key frames.
std::size_t span_of(const std::vector<FitKey>& keys, double frame) {
    const auto it = std::upper_bound(keys.begin(), keys.end(), frame,
                                     [](double f, const FitKey& k) { return f < k.frame; });
    const auto idx = static_cast<std::size_t>(it - keys.begin());
    return std::clamp<std::size_t>(idx == 0 ? 0 : idx - 1, 0, keys.size() - 2);
}

// Least-squares slopes for keys at `at` (frame indices into cum), values fixed to cum.
CurveFit solve(const std::vector<double>& cum, const std::vector<int>& at, double tolerance) {
    CurveFit fit;
    fit.tolerance = tolerance;
    const int n_keys = static_cast<int>(at.size());
    const int n_samples = static_cast<int>(cum.size());
    for (const int k : at) fit.keys.push_back({static_cast<double>(k), cum[static_cast<std::size_t>(k)], 0});
    // One row per sample plus a weak pull of every slope towards the local data slope, which
    // decides slopes of spans without an inner sample and costs nothing measurable otherwise.
    constexpr double kPrior = 1e-3;
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n_samples + n_keys, n_keys);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(n_samples + n_keys);
    for (int k = 0; k < n_samples; ++k) {
        const std::size_t s = span_of(fit.keys, k);
        const FitKey& k0 = fit.keys[s];
        const FitKey& k1 = fit.keys[s + 1];
        const double h = k1.frame - k0.frame;
        const Basis w = hermite_basis((k - k0.frame) / h);
        a(k, static_cast<int>(s)) = w.h10 * h;
        a(k, static_cast<int>(s) + 1) = w.h11 * h;
        b(k) = cum[static_cast<std::size_t>(k)] - (w.h00 * k0.value + w.h01 * k1.value);
    }
    for (int j = 0; j < n_keys; ++j) {
        const int k = at[static_cast<std::size_t>(j)];
        const int lo = std::max(0, k - 1), hi = std::min(n_samples - 1, k + 1);
        const double local = (cum[static_cast<std::size_t>(hi)] - cum[static_cast<std::size_t>(lo)]) / (hi - lo);
        a(n_samples + j, j) = kPrior;
        b(n_samples + j) = kPrior * local;
    }
    // A take's P never decreases, so a key's slope never should either: slopes the free solution
    // makes negative are pinned to 0 and the rest solved again (a small active-set loop). A curve
    // that overshoots (falls somewhere) keeps its negative slopes.
    const bool rising = std::is_sorted(cum.begin(), cum.end());
    std::vector<bool> pinned(static_cast<std::size_t>(n_keys), false);
    Eigen::VectorXd s = Eigen::VectorXd::Zero(n_keys);
    for (int round = 0; round < n_keys; ++round) {
        Eigen::MatrixXd free_cols(a.rows(), n_keys);
        std::vector<int> cols;
        for (int j = 0; j < n_keys; ++j)
            if (!pinned[static_cast<std::size_t>(j)]) {
                free_cols.col(static_cast<int>(cols.size())) = a.col(j);
                cols.push_back(j);
            }
        s.setZero();
        if (!cols.empty()) {
            const Eigen::VectorXd x =
                free_cols.leftCols(static_cast<int>(cols.size())).colPivHouseholderQr().solve(b);
            for (std::size_t c = 0; c < cols.size(); ++c) s(cols[c]) = x(static_cast<int>(c));
        }
        bool changed = false;
        for (int j = 0; j < n_keys && rising; ++j)
            if (s(j) < 0) {
                pinned[static_cast<std::size_t>(j)] = true;
                s(j) = 0;
                changed = true;
            }
        if (!changed) break;
    }
    for (int j = 0; j < n_keys; ++j) fit.keys[static_cast<std::size_t>(j)].slope = s(j);
    double sq = 0;
    for (int k = 0; k < n_samples; ++k) {
        const double e = std::abs(evaluate_fit(fit, k) - cum[static_cast<std::size_t>(k)]);
        fit.max_error = std::max(fit.max_error, e);
        sq += e * e;
    }
    fit.rms_error = std::sqrt(sq / n_samples);
    fit.within_tolerance = fit.max_error <= tolerance;
    return fit;
}

int worst_sample(const CurveFit& fit, const std::vector<double>& cum) {
    int worst = 0;
    double worst_err = -1;
    for (std::size_t k = 0; k < cum.size(); ++k) {
        const double e = std::abs(evaluate_fit(fit, static_cast<double>(k)) - cum[k]);
        if (e > worst_err) {
            worst_err = e;
            worst = static_cast<int>(k);
        }
    }
    return worst;
}

}  // namespace

double evaluate_fit(const CurveFit& fit, double frame) {
    if (fit.keys.empty()) return 0;
    if (fit.keys.size() == 1 || frame <= fit.keys.front().frame) return fit.keys.front().value;
    if (frame >= fit.keys.back().frame) return fit.keys.back().value;
    const std::size_t s = span_of(fit.keys, frame);
    const FitKey& k0 = fit.keys[s];
    const FitKey& k1 = fit.keys[s + 1];
    const double h = k1.frame - k0.frame;
    const Basis w = hermite_basis((frame - k0.frame) / h);
    return w.h00 * k0.value + w.h10 * h * k0.slope + w.h01 * k1.value + w.h11 * h * k1.slope;
}

SpanHandles span_handles(const FitKey& a, const FitKey& b) {
    const double third = (b.frame - a.frame) / 3.0;
    return {a.frame + third, a.value + a.slope * third, b.frame - third, b.value - b.slope * third};
}

CurveFit fit_keys(const std::vector<double>& cum, double tolerance) {
    const int last = static_cast<int>(cum.size()) - 1;
    if (last < 1) {
        CurveFit single;
        single.tolerance = tolerance;
        single.keys.push_back({0, cum.empty() ? 0.0 : cum[0], 0});
        single.within_tolerance = true;
        return single;
    }
    std::vector<int> at{0, last};
    CurveFit fit = solve(cum, at, tolerance);
    while (!fit.within_tolerance && static_cast<int>(at.size()) < last + 1) {
        const int k = worst_sample(fit, cum);
        if (std::find(at.begin(), at.end(), k) != at.end()) break;  // error sits on a key: no gain
        at.insert(std::upper_bound(at.begin(), at.end(), k), k);
        fit = solve(cum, at, tolerance);
    }
    if (!fit.within_tolerance) return fit;
    // Drop keys the others can do without (greedy insertion often leaves a few).
    for (std::size_t j = 1; j + 1 < at.size();) {
        std::vector<int> fewer = at;
        fewer.erase(fewer.begin() + static_cast<std::ptrdiff_t>(j));
        CurveFit trial = solve(cum, fewer, tolerance);
        if (trial.within_tolerance) {
            at = std::move(fewer);
            fit = std::move(trial);
        } else {
            ++j;
        }
    }
    return fit;
}

namespace {

// Max and rms of |fit - P_k| over every frame, as the readers evaluate the fit.
void measure(EasedFit& fit, const std::vector<double>& cum) {
    double sq = 0;
    fit.max_error = 0;
    for (std::size_t k = 0; k < cum.size(); ++k) {
        const double e = std::abs(evaluate_eased(fit, static_cast<double>(k)) - cum[k]);
        fit.max_error = std::max(fit.max_error, e);
        sq += e * e;
    }
    fit.rms_error = cum.empty() ? 0 : std::sqrt(sq / static_cast<double>(cum.size()));
    fit.within_tolerance = fit.max_error <= fit.tolerance;
}

// The two keys of one cubic-bezier(x1, y1, x2, y2) over F frames; the outer handles mirror the
// inner ones (they shape nothing: the curve is held outside the move).
std::vector<EasedKey> bezier_keys(const CubicBezier& b, double frames, double from, double to) {
    const double rise = to - from;
    EasedKey first{0, from, 0, 0, b.x1 * frames, 0};
    EasedKey last{frames, to, (1 - b.x2) * frames, 0, 0, 0};
    if (first.out_frames > 0) first.out_slope = b.y1 * rise / first.out_frames;
    if (last.in_frames > 0) last.in_slope = (1 - b.y2) * rise / last.in_frames;
    first.in_frames = first.out_frames;
    first.in_slope = first.out_slope;
    last.out_frames = last.in_frames;
    last.out_slope = last.in_slope;
    return {first, last};
}

}  // namespace

EasedFit fit_eased_keys(const std::vector<double>& cum, double tolerance, HandleLength handles) {
    EasedFit fit;
    fit.tolerance = tolerance;
    fit.handles = handles;
    const double frames = static_cast<double>(cum.size()) - 1;
    if (handles == HandleLength::free && frames >= 1) {
        // Blender shortens the handles of a span whose lengths add up to more than the span
        // (BKE_fcurve_correct_bezpart), which x1 > x2 would need: then the curve is not ours.
        const EaseMatch one = fit_cubic_bezier(cum);
        if (one.bezier && one.bezier->x1 <= one.bezier->x2) {
            fit.keys = bezier_keys(*one.bezier, frames, cum.front(), cum.back());
            fit.one_bezier = true;
            measure(fit, cum);
            if (fit.within_tolerance) return fit;
        }
    }
    // Hermite keys: handles at 1/3 of each span, one slope on both sides of a key.
    const CurveFit hermite = fit_keys(cum, tolerance);
    fit.keys.clear();
    fit.one_bezier = false;
    for (std::size_t i = 0; i < hermite.keys.size(); ++i) {
        const FitKey& k = hermite.keys[i];
        const double before = i > 0 ? (k.frame - hermite.keys[i - 1].frame) / 3 : 0;
        const double after = i + 1 < hermite.keys.size() ? (hermite.keys[i + 1].frame - k.frame) / 3 : 0;
        fit.keys.push_back({k.frame, k.value, i > 0 ? before : after, k.slope, i + 1 < hermite.keys.size() ? after : before,
                            k.slope});
    }
    measure(fit, cum);
    return fit;
}

double evaluate_eased(const EasedFit& fit, double frame) {
    const auto& keys = fit.keys;
    if (keys.empty()) return 0;
    if (keys.size() == 1 || frame <= keys.front().frame) return keys.front().value;
    if (frame >= keys.back().frame) return keys.back().value;
    const auto next = std::upper_bound(keys.begin(), keys.end(), frame,
                                       [](double f, const EasedKey& k) { return f < k.frame; });
    const EasedKey& a = *(next - 1);
    const EasedKey& b = *next;
    const double x0 = a.frame, x1 = a.frame + a.out_frames, x2 = b.frame - b.in_frames, x3 = b.frame;
    const double y0 = a.value, y1 = a.value + a.out_slope * a.out_frames, y2 = b.value - b.in_slope * b.in_frames,
                 y3 = b.value;
    auto bez = [](double p0, double p1, double p2, double p3, double t) {
        const double u = 1 - t;
        return u * u * u * p0 + 3 * u * u * t * p1 + 3 * u * t * t * p2 + t * t * t * p3;
    };
    // x(t) rises with t while both handles stay inside the span: bisection finds t.
    double lo = 0, hi = 1;
    for (int i = 0; i < 60; ++i) {
        const double mid = (lo + hi) / 2;
        (bez(x0, x1, x2, x3, mid) < frame ? lo : hi) = mid;
    }
    return bez(y0, y1, y2, y3, (lo + hi) / 2);
}

}  // namespace easecam::host
