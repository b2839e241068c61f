#include "curve_ease.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <functional>
#include <numbers>

namespace easecam::host {

namespace {

constexpr double kPi = std::numbers::pi;

// Penner's easing equations in normalised form (t, b, c, d) = (u, 0, 1, 1).
double bounce_out(double u) {
    constexpr double n1 = 7.5625, d1 = 2.75;
    if (u < 1 / d1) return n1 * u * u;
    if (u < 2 / d1) { u -= 1.5 / d1; return n1 * u * u + 0.75; }
    if (u < 2.5 / d1) { u -= 2.25 / d1; return n1 * u * u + 0.9375; }
    u -= 2.625 / d1;
    return n1 * u * u + 0.984375;
}

using EaseFn = std::function<double(double)>;

// in(u) -> (in, out, in-out) by Penner's symmetry rules.
EaseFn out_of(EaseFn in) { return [in](double u) { return 1 - in(1 - u); }; }
EaseFn in_out_of(EaseFn in) {
    return [in](double u) { return u < 0.5 ? in(2 * u) / 2 : 1 - in(2 - 2 * u) / 2; };
}

struct Entry {
    NamedEase ease;
    EaseFn fn;
};

std::vector<Entry> build_catalogue() {
    std::vector<Entry> list;
    list.push_back({{"linear", "LINEAR", "constant speed", CubicBezier{0, 0, 1, 1}}, [](double u) { return u; }});
    struct Family {
        const char* penner;
        const char* blender;
        EaseFn in;
    };
    const double back = 1.70158;
    const std::array<Family, 9> families{{
        {"Sine", "SINE", [](double u) { return 1 - std::cos(u * kPi / 2); }},
        {"Quad", "QUAD", [](double u) { return u * u; }},
        {"Cubic", "CUBIC", [](double u) { return u * u * u; }},
        {"Quart", "QUART", [](double u) { return std::pow(u, 4); }},
        {"Quint", "QUINT", [](double u) { return std::pow(u, 5); }},
        {"Expo", "EXPO", [](double u) { return u <= 0 ? 0.0 : std::pow(2.0, 10 * u - 10); }},
        {"Circ", "CIRC", [](double u) { return 1 - std::sqrt(std::max(0.0, 1 - u * u)); }},
        {"Back", "BACK", [back](double u) { return (back + 1) * u * u * u - back * u * u; }},
        {"Bounce", "BOUNCE", [](double u) { return 1 - bounce_out(1 - u); }},
    }};
    for (const Family& f : families) {
        const std::string fam = f.penner;
        const std::string bl = f.blender;
        // Blender's BACK mode plays Penner's curve with the key's `back` = 1.70158 (its UI default).
        list.push_back({{"penner:easeIn" + fam, bl + "/EASE_IN", "Penner ease-in " + fam, {}}, f.in});
        list.push_back({{"penner:easeOut" + fam, bl + "/EASE_OUT", "Penner ease-out " + fam, {}}, out_of(f.in)});
        // Penner's in-out Back uses a larger overshoot, s x 1.525 (Blender does the same).
        const double back_in_out = back * 1.525;
        EaseFn in_out = fam == "Back" ? in_out_of([back_in_out](double u) {
            return (back_in_out + 1) * u * u * u - back_in_out * u * u;
        })
                                      : in_out_of(f.in);
        list.push_back({{"penner:easeInOut" + fam, bl + "/EASE_IN_OUT", "Penner ease-in-out " + fam, {}}, in_out});
    }
    auto bez = [](const CubicBezier& b) { return [b](double u) { return evaluate(b, u); }; };
    // After Effects' Easy Ease: 33.33 % influence and zero speed on the eased side(s). The
    // one-sided forms assume the other side is a linear handle at 1/3 (not sourced; see docs).
    const CubicBezier easy{1.0 / 3, 0, 2.0 / 3, 1};
    const CubicBezier easy_in{1.0 / 3, 1.0 / 3, 2.0 / 3, 1};
    const CubicBezier easy_out{1.0 / 3, 0, 2.0 / 3, 2.0 / 3};
    // Blender plays the same curve between two Bezier keys with its default (auto-clamped) handles.
    list.push_back({{"ae:easy-ease", "BEZIER", "After Effects Easy Ease (F9) on both keys", easy}, bez(easy)});
    list.push_back({{"ae:easy-ease-in", "", "After Effects Easy Ease In on the end key", easy_in}, bez(easy_in)});
    list.push_back({{"ae:easy-ease-out", "", "After Effects Easy Ease Out on the start key", easy_out},
                    bez(easy_out)});
    // CSS Easing Functions Level 1 keywords.
    const std::array<std::pair<const char*, CubicBezier>, 4> css{{
        {"css:ease", {0.25, 0.1, 0.25, 1}},
        {"css:ease-in", {0.42, 0, 1, 1}},
        {"css:ease-out", {0, 0, 0.58, 1}},
        {"css:ease-in-out", {0.42, 0, 0.58, 1}},
    }};
    for (const auto& [name, b] : css) list.push_back({{name, "", "CSS timing-function keyword", b}, bez(b)});
    return list;
}

const std::vector<Entry>& catalogue() {
    static const std::vector<Entry> list = build_catalogue();
    return list;
}

void score(EaseMatch& m, const std::vector<double>& cum, const std::function<double(double)>& f) {
    const double n = static_cast<double>(cum.size() - 1);
    double sq = 0;
    m.max_error = 0;
    for (std::size_t k = 0; k < cum.size(); ++k) {
        const double e = std::abs(f(static_cast<double>(k) / n) - cum[k]);
        m.max_error = std::max(m.max_error, e);
        sq += e * e;
    }
    m.rms_error = std::sqrt(sq / static_cast<double>(cum.size()));
}

double bezier_coord(double p1, double p2, double t) {
    const double s = 1 - t;
    return 3 * s * s * t * p1 + 3 * s * t * t * p2 + t * t * t;
}

}  // namespace

double evaluate(const CubicBezier& b, double u) {
    if (u <= 0) return 0;
    if (u >= 1) return 1;
    // x(t) is monotone for x1, x2 in [0, 1]: bisection is exact enough and never fails.
    double lo = 0, hi = 1, t = u;
    for (int i = 0; i < 60; ++i) {
        t = 0.5 * (lo + hi);
        if (bezier_coord(b.x1, b.x2, t) < u) lo = t;
        else hi = t;
    }
    return bezier_coord(b.y1, b.y2, 0.5 * (lo + hi));
}

std::string css_text(const CubicBezier& b) {
    auto num = [](double v) {
        std::string s = fmt::format("{:.3f}", v);
        while (!s.empty() && s.back() == '0') s.pop_back();
        if (!s.empty() && s.back() == '.') s.pop_back();
        return s == "-0" ? std::string("0") : s;
    };
    return "cubic-bezier(" + num(b.x1) + ", " + num(b.y1) + ", " + num(b.x2) + ", " + num(b.y2) + ")";
}

const std::vector<NamedEase>& named_eases() {
    static const std::vector<NamedEase> list = [] {
        std::vector<NamedEase> out;
        for (const Entry& e : catalogue()) out.push_back(e.ease);
        return out;
    }();
    return list;
}

double evaluate_named(std::size_t index, double u) { return catalogue().at(index).fn(std::clamp(u, 0.0, 1.0)); }

EaseMatch fit_cubic_bezier(const std::vector<double>& cum) {
    const double span = static_cast<double>(cum.size() - 1);
    // The fit sees at most kFitSamples frames, evenly spaced (every frame of a curve up to that
    // length): it evaluates the bezier up to 2400 times a sample, ~0.5 us each, so fitting every
    // frame of a million-frame curve (docs/cli.md, "Limits") took twenty minutes.
    constexpr std::size_t kFitSamples = 2001;
    std::vector<std::size_t> at;
    const std::size_t samples = std::min(cum.size(), kFitSamples);
    for (std::size_t j = 0; j < samples; ++j)
        at.push_back(samples == cum.size()
                         ? j
                         : static_cast<std::size_t>(std::llround(static_cast<double>(j) * span / static_cast<double>(samples - 1))));
    const int n = static_cast<int>(at.size());
    auto residuals = [&](const Eigen::Vector4d& q) {
        const CubicBezier b{std::clamp(q(0), 0.0, 1.0), q(1), std::clamp(q(2), 0.0, 1.0), q(3)};
        Eigen::VectorXd r(n);
        for (int k = 0; k < n; ++k) {
            const std::size_t i = at[static_cast<std::size_t>(k)];
            r(k) = evaluate(b, static_cast<double>(i) / span) - cum[i];
        }
        return r;
    };
    auto clamp_params = [](Eigen::Vector4d q) {
        q(0) = std::clamp(q(0), 0.0, 1.0);
        q(2) = std::clamp(q(2), 0.0, 1.0);
        q(1) = std::clamp(q(1), -2.0, 3.0);
        q(3) = std::clamp(q(3), -2.0, 3.0);
        return q;
    };
    const std::array<Eigen::Vector4d, 4> starts{Eigen::Vector4d(1.0 / 3, 1.0 / 3, 2.0 / 3, 2.0 / 3),
                                                Eigen::Vector4d(0.42, 0, 0.58, 1),
                                                Eigen::Vector4d(0.42, 0, 1, 1),
                                                Eigen::Vector4d(0, 0, 0.58, 1)};
    Eigen::Vector4d best = starts[0];
    double best_cost = residuals(best).squaredNorm();
    for (const Eigen::Vector4d& start : starts) {
        Eigen::Vector4d q = start;
        Eigen::VectorXd r = residuals(q);
        double cost = r.squaredNorm();
        double lambda = 1e-3;
        for (int iter = 0; iter < 100; ++iter) {
            Eigen::MatrixXd jac(n, 4);
            for (int c = 0; c < 4; ++c) {
                Eigen::Vector4d dq = q;
                const double h = 1e-6;
                dq(c) += h;
                jac.col(c) = (residuals(dq) - r) / h;
            }
            const Eigen::Matrix4d jtj = jac.transpose() * jac;
            const Eigen::Vector4d g = jac.transpose() * r;
            Eigen::Matrix4d damped = jtj;
            damped.diagonal() += lambda * (jtj.diagonal().array() + 1e-9).matrix();
            const Eigen::Vector4d trial = clamp_params(q - damped.ldlt().solve(g));
            const Eigen::VectorXd rt = residuals(trial);
            const double ct = rt.squaredNorm();
            if (ct < cost) {
                const bool converged = cost - ct < 1e-14;
                q = trial;
                r = rt;
                cost = ct;
                lambda *= 0.3;
                if (converged) break;
            } else {
                lambda *= 10;
                if (lambda > 1e8) break;
            }
        }
        if (cost < best_cost) {
            best_cost = cost;
            best = q;
        }
    }
    EaseMatch m;
    m.name = "cubic-bezier (fitted)";
    m.bezier = CubicBezier{best(0), best(1), best(2), best(3)};
    const CubicBezier b = *m.bezier;
    score(m, cum, [b](double u) { return evaluate(b, u); });
    return m;
}

std::vector<EaseMatch> match_named_eases(const std::vector<double>& cum) {
    std::vector<EaseMatch> out;
    if (cum.size() < 2) return out;
    for (const Entry& e : catalogue()) {
        EaseMatch m;
        m.name = e.ease.name;
        m.blender = e.ease.blender;
        m.bezier = e.ease.bezier;
        score(m, cum, e.fn);
        out.push_back(std::move(m));
    }
    std::stable_sort(out.begin(), out.end(),
                     [](const EaseMatch& a, const EaseMatch& b) { return a.max_error < b.max_error; });
    return out;
}

}  // namespace easecam::host
