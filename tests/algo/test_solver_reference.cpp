// The fixed-point solve against an Eigen double reference on the same derivative sums
// sums: within 1/32 px/frame on at least 99 % of the pixels the solver calls reliable.
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "easecam/algo/fixed_point.h"
#include "easecam/algo/flow.h"

#include <CppUTest/TestHarness.h>

using namespace easecam::algo;
using namespace easecam::algo::detail;

namespace {

struct Sample {
    int64_t f, fx, fy, ft;
    int x, y;
};

// A 5x5 neighbourhood of derivative samples (pixel_q7) consistent with a motion (u, v) and an
// illumination change w(x, y), plus noise on ft: what the filters produce on real patches.
std::vector<Sample> make_patch(std::mt19937& rng, double u, double v, double w0, double wx, double wy,
                               double noise, int cx, int cy) {
    std::normal_distribution<double> grad(0.0, 12.0 * kPixelOne);
    std::uniform_real_distribution<double> level(40.0 * kPixelOne, 220.0 * kPixelOne);
    std::normal_distribution<double> n01(0.0, 1.0);
    std::vector<Sample> s;
    for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
            Sample p{};
            p.x = cx + dx;
            p.y = cy + dy;
            p.f = std::llround(level(rng));
            p.fx = std::llround(grad(rng));
            p.fy = std::llround(grad(rng));
            const double w = w0 + wx * dx + wy * dy;
            p.ft = std::llround(-(p.fx * u + p.fy * v) + p.f * w + noise * kPixelOne * n01(rng));
            s.push_back(p);
        }
    return s;
}

void sums_of(const std::vector<Sample>& ps, int64_t* s) {
    for (int i = 0; i < kTermCount; ++i) s[i] = 0;
    for (const Sample& p : ps) {
        const int64_t a = p.fx, b = p.fy, g = p.f, t = p.ft, X = p.x, Y = p.y;
        s[kXX] += a * a; s[kXY] += a * b; s[kYY] += b * b; s[kXF] += a * g; s[kYF] += b * g;
        s[kFF] += g * g; s[kXT] += a * t; s[kYT] += b * t; s[kFT] += g * t; s[kTT] += t * t;
        s[kXFx] += a * g * X; s[kXFy] += a * g * Y; s[kYFx] += b * g * X; s[kYFy] += b * g * Y;
        s[kFFx] += g * g * X; s[kFFy] += g * g * Y; s[kFTx] += g * t * X; s[kFTy] += g * t * Y;
        s[kFFxx] += g * g * X * X; s[kFFxy] += g * g * X * Y; s[kFFyy] += g * g * Y * Y;
    }
}

// Least squares in double: minimise sum (fx u + fy v + ft - f w(x, y))^2.
Eigen::Vector2d reference(const std::vector<Sample>& ps, Illumination model, int cx, int cy) {
    const int k = model == Illumination::kNone ? 0 : (model == Illumination::kUniform ? 1 : 3);
    Eigen::MatrixXd a(ps.size(), 2 + k);
    Eigen::VectorXd b(ps.size());
    for (std::size_t i = 0; i < ps.size(); ++i) {
        const Sample& p = ps[i];
        a(i, 0) = double(p.fx);
        a(i, 1) = double(p.fy);
        if (k >= 1) a(i, 2) = -double(p.f);
        if (k == 3) {
            a(i, 3) = -double(p.f) * (p.x - cx);
            a(i, 4) = -double(p.f) * (p.y - cy);
        }
        b(i) = -double(p.ft);
    }
    const Eigen::VectorXd x = a.colPivHouseholderQr().solve(b);
    return {x(0), x(1)};
}

void check_model(Illumination model, double light) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> vel(-0.9, 0.9);
    FlowConfig cfg;
    cfg.illumination = model;
    int reliable = 0, within = 0;
    double worst = 0;
    for (int trial = 0; trial < 4000; ++trial) {
        const int cx = 3 + trial % 60, cy = 3 + (trial / 60) % 40;
        const double u = vel(rng), v = vel(rng);
        const double w0 = light * vel(rng), wx = model == Illumination::kAffine ? 0.01 * light * vel(rng) : 0,
                     wy = model == Illumination::kAffine ? 0.01 * light * vel(rng) : 0;
        const auto patch = make_patch(rng, u, v, w0, wx, wy, 0.5, cx, cy);
        int64_t sums[kTermCount];
        sums_of(patch, sums);
        const NormalSolution s = solve_normal_equations(sums, 25, cx, cy, cfg, 4 * kOneQ8);
        if (s.unc_q8 > cfg.max_uncertainty_q8) continue;
        ++reliable;
        const Eigen::Vector2d ref = reference(patch, model, cx, cy);
        const double err = std::hypot(s.du_q8 / 256.0 - ref(0), s.dv_q8 / 256.0 - ref(1));
        worst = std::fmax(worst, err);
        if (err <= 1.0 / 32) ++within;
    }
    std::printf("\n  solver vs Eigen (%s): %d reliable of 4000, %.2f %% within 1/32 px, worst %.4f px\n",
                model == Illumination::kNone ? "none" : model == Illumination::kUniform ? "uniform" : "affine",
                reliable, 100.0 * within / reliable, worst);
    CHECK(reliable > 2000);
    CHECK(within >= 0.99 * reliable);
}

}  // namespace

TEST_GROUP(SolverReference){};

TEST(SolverReference, UniformIlluminationMatchesEigen) { check_model(Illumination::kUniform, 0.05); }
TEST(SolverReference, AffineIlluminationMatchesEigen) { check_model(Illumination::kAffine, 0.05); }
TEST(SolverReference, BrightnessConstancyMatchesEigen) { check_model(Illumination::kNone, 0.0); }

TEST(SolverReference, SingularPatchIsUnreliable) {
    // A patch with no texture at all gives no motion information.
    int64_t sums[kTermCount] = {};
    sums[kFF] = 25LL * 100 * 100 * kPixelOne * kPixelOne;
    FlowConfig cfg;
    const NormalSolution s = solve_normal_equations(sums, 25, 10, 10, cfg, 4 * kOneQ8);
    CHECK(s.unc_q8 > cfg.max_uncertainty_q8);
}
