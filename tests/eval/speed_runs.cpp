#include <memory>

#include "easecam/algo/analysis.h"

#include "eval/speed_runs.h"

#include <chrono>
#include <cmath>
#include <limits>

namespace easecam::eval {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double ms_between(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
}

// A double series in algo's Q8 form, with its storage.
struct Q8Series {
    std::vector<int32_t> speed_q8;
    std::vector<uint8_t> valid;
    explicit Q8Series(const std::vector<double>& s) : speed_q8(s.size(), 0), valid(s.size(), 0) {
        for (std::size_t t = 0; t < s.size(); ++t)
            if (std::isfinite(s[t])) {
                speed_q8[t] = static_cast<int32_t>(std::lround(s[t] * 256));
                valid[t] = 1;
            }
    }
    algo::SpeedSeries view() const { return {speed_q8, valid}; }
};

}  // namespace

SpeedRun engine_speeds(algo::SpeedEngine& engine, const algo::EngineConfig& config, algo::FrameSource& source) {
    SpeedRun run;
    const int n = source.frame_count();
    run.speed.assign(static_cast<std::size_t>(n), kNaN);
    run.window.assign(static_cast<std::size_t>(n), algo::Rect{});
    if (!engine.configure(config)) return run;
    double total = 0;
    int timed = 0;
    algo::FrameOutput out;
    for (int i = 0; i < n; ++i) {
        algo::GrayFrame frame;
        if (!source.frame(i, frame)) break;
        const auto t0 = Clock::now();
        const algo::Status st = engine.push(frame, out);
        const auto t1 = Clock::now();
        if (!st) break;
        if (i + 1 >= algo::kStackFrames) {
            total += ms_between(t0, t1);
            ++timed;
        }
        if (out.frame >= 0) run.window[static_cast<std::size_t>(out.frame)] = out.window;
        if (out.has_speed) run.speed[static_cast<std::size_t>(out.frame)] = out.speed_q8 / 256.0;
    }
    run.ms_per_frame = timed > 0 ? total / timed : kNaN;
    return run;
}

SpeedRun take_speeds(algo::SpeedEngine& engine, const algo::EngineConfig& config, algo::FrameSource& source) {
    SpeedRun run;
    const int n = source.frame_count();
    run.speed.assign(static_cast<std::size_t>(n), kNaN);
    run.window.assign(static_cast<std::size_t>(n), algo::Rect{});
    algo::AnalysisConfig analysis;
    analysis.engine = config;
    analysis.engine.tracker.marker_given = false;
    auto out = std::make_unique<algo::TakeAnalysis>();
    const auto t0 = Clock::now();
    const algo::Status st = algo::analyse_take(engine, source, analysis, *out);
    const auto t1 = Clock::now();
    if (!st || n <= 0) return run;
    for (int t = 0; t < out->frames; ++t)
        if (out->speed_valid[static_cast<std::size_t>(t)])
            run.speed[static_cast<std::size_t>(t)] = out->speed_q8[static_cast<std::size_t>(t)] / 256.0;
    run.ms_per_frame = ms_between(t0, t1) / n;
    return run;
}

SpeedRun peer_speeds(PeerFlow& peer, algo::FrameSource& source, int width, int height,
                     const std::function<algo::Rect(int t)>& window_at, int cell) {
    SpeedRun run;
    const int n = source.frame_count();
    run.speed.assign(static_cast<std::size_t>(n), kNaN);
    run.window.assign(static_cast<std::size_t>(n), algo::Rect{});
    std::vector<uint8_t> prev(static_cast<std::size_t>(width) * height), next(prev.size());
    auto copy = [&](int index, std::vector<uint8_t>& to) {
        algo::GrayFrame f;
        if (!source.frame(index, f)) return false;
        for (int y = 0; y < height; ++y)
            std::copy(f.row(y), f.row(y) + width, to.begin() + static_cast<std::ptrdiff_t>(y) * width);
        return true;
    };
    if (n < 2 || !copy(0, prev)) return run;
    DenseFlow flow;
    double total = 0;
    int timed = 0;
    for (int t = 0; t + 1 < n; ++t) {
        if (!copy(t + 1, next)) break;
        const auto t0 = Clock::now();
        peer.compute(prev, next, width, height, flow);
        total += ms_between(t0, Clock::now());
        ++timed;
        const algo::Rect win = window_at(t);
        run.window[static_cast<std::size_t>(t)] = win;
        if (win.w > 0 && win.h > 0) run.speed[static_cast<std::size_t>(t)] = window_speed(flow, win, cell);
        prev.swap(next);
    }
    run.ms_per_frame = timed > 0 ? total / timed : kNaN;
    return run;
}

double median_relative_error(const std::vector<double>& measured, const std::vector<double>& truth,
                             double min_truth, int* frames_used) {
    std::vector<double> errors;
    for (std::size_t t = 0; t < measured.size() && t < truth.size(); ++t)
        if (truth[t] >= min_truth && std::isfinite(measured[t]))
            errors.push_back(std::fabs(measured[t] - truth[t]) / truth[t]);
    if (frames_used) *frames_used = static_cast<int>(errors.size());
    return median(errors);
}

double automatic_offset(const std::vector<double>& speed) {
    const Q8Series s(speed);
    int32_t offset_q8 = 0;
    if (!algo::estimate_rest_offset(s.view(), offset_q8)) return 0;
    return offset_q8 / 256.0;
}

std::vector<double> engine_timing(const std::vector<double>& speed, double offset, int ts, int te) {
    const Q8Series s(speed);
    std::vector<int32_t> p_q30(static_cast<std::size_t>(te - ts), 0);
    std::vector<double> p(p_q30.size(), 0.0);
    if (!algo::timing_curve(s.view(), static_cast<int32_t>(std::lround(offset * 256)), {ts, te}, p_q30)) return p;
    for (std::size_t i = 0; i < p.size(); ++i) p[i] = p_q30[i] / double(1 << 30);
    return p;
}

std::vector<double> two_frame_timing(const std::vector<double>& speed, double offset, int ts, int te) {
    std::vector<double> p(static_cast<std::size_t>(te - ts), 0.0);
    double sum = 0;
    for (int i = 1; i <= te - ts; ++i) {
        const int t = ts + i - 1;
        const double v = t >= 0 && t < static_cast<int>(speed.size()) && std::isfinite(speed[static_cast<std::size_t>(t)])
                             ? speed[static_cast<std::size_t>(t)]
                             : 0.0;
        p[static_cast<std::size_t>(i - 1)] = std::max(v - offset, 0.0);
        sum += p[static_cast<std::size_t>(i - 1)];
    }
    if (sum > 0)
        for (double& x : p) x /= sum;
    return p;
}

}  // namespace easecam::eval
