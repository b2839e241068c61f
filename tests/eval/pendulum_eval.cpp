#include "eval/pendulum_eval.h"

#include <chrono>
#include <cmath>
#include <limits>

#include "easecam/common/y4m.h"
#include "eval/dense_flow.h"
#include "eval/frame_sources.h"
#include "eval/peer_flow.h"
#include "eval/speed_runs.h"
#include "support/synth.h"

namespace easecam::eval {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The clip's SOURCE.md: string length, amplitude, and the curator's centroid zero crossings.
constexpr double kLengthM = 1.7, kGravity = 9.81, kAmplitudeDeg = 15.0;
constexpr double kCrossingsS[] = {1.629, 4.258, 6.884, 9.511};

// Arc speed shape per frame in units of the amplitude A (px): at t for a velocity (easecam), or
// the displacement between t and t+1 (a two-frame flow).
double shape(double t_frames, double fps, double tau, double omega, bool two_frame) {
    const double a = omega * (t_frames / fps - tau);
    if (!two_frame) return std::fabs(std::sin(a)) * omega / fps;
    const double b = omega * ((t_frames + 1) / fps - tau);
    return std::fabs(std::cos(b) - std::cos(a));
}

PendulumMethod summarise(const std::string& name, const std::vector<double>& speed, const PendulumTruth& truth,
                         double fps, bool two_frame, double ms) {
    PendulumMethod m;
    m.method = name;
    m.speed = speed;
    m.ms_per_frame = ms;
    m.auto_offset = automatic_offset(speed);
    m.period_s = period_from_speed(speed, fps);
    const double omega = 2 * kPi / truth.period_s;
    std::vector<double> errors, peaks;
    for (const HalfSwing& s : truth.swings) {
        const auto timing = [&](double offset) {
            return two_frame ? two_frame_timing(speed, offset, s.ts, s.te) : engine_timing(speed, offset, s.ts, s.te);
        };
        const std::vector<double> p0 = timing(0), pa = timing(m.auto_offset);
        m.r_zero_offset.push_back(synth::pearson_r(p0, s.truth));
        m.r_auto_offset.push_back(synth::pearson_r(pa, s.truth));
        m.timing.push_back(p0);
        const double tau = s.tau_s;
        const int last = two_frame ? s.te - 1 : s.te;
        double svg = 0, sgg = 0;
        for (int t = s.ts; t <= last; ++t) {
            const double v = speed[static_cast<std::size_t>(t)];
            if (!std::isfinite(v)) continue;
            const double g = shape(t, fps, tau, omega, two_frame);
            svg += v * g;
            sgg += g * g;
        }
        if (sgg <= 0) continue;
        const double amplitude = svg / sgg;
        peaks.push_back(amplitude * (two_frame ? 2 * std::sin(omega / fps / 2) : omega / fps));
        for (int t = s.ts; t <= last; ++t) {
            const double v = speed[static_cast<std::size_t>(t)];
            const double model = amplitude * shape(t, fps, tau, omega, two_frame);
            if (std::isfinite(v) && model >= 0.5) errors.push_back(std::fabs(v - model) / model);
        }
    }
    m.profile_error = median(errors);
    m.peak_speed = median(peaks);
    return m;
}

}  // namespace

PendulumTruth pendulum_truth(double fps, int frames) {
    PendulumTruth t;
    const double th = kAmplitudeDeg * kPi / 180;
    t.period_s = 2 * kPi * std::sqrt(kLengthM / kGravity) * (1 + th * th / 16 + 11 * std::pow(th, 4) / 3072);
    double sum = 0;
    int k = 0;
    for (double c : kCrossingsS) sum += c - k++ * t.period_s;
    t.phase_s = sum / k;
    const double omega = 2 * kPi / t.period_s, half = t.period_s / 2;
    const double first_turn = t.phase_s - t.period_s / 4;
    const int m0 = static_cast<int>(std::floor(-first_turn / half));
    for (int m = m0;; ++m) {
        const double tau = first_turn + m * half;
        const int ts = static_cast<int>(std::lround(tau * fps)), te = static_cast<int>(std::lround((tau + half) * fps));
        if (te > frames - 3) break;
        if (ts < 2) continue;
        HalfSwing s;
        s.tau_s = tau;
        s.ts = ts;
        s.te = te;
        double total = 0;
        for (int i = 1; i <= te - ts; ++i) {
            const double a = std::cos(omega * ((ts + i - 1) / fps - tau)), b = std::cos(omega * ((ts + i) / fps - tau));
            s.truth.push_back(std::fabs(b - a));
            total += s.truth.back();
        }
        for (double& p : s.truth) p /= total;
        t.swings.push_back(std::move(s));
    }
    return t;
}

namespace {

// Half the period (frames) from the autocorrelation of the speed: its first peak after the first
// dip, refined by a parabola. NaN if none.
double half_period_autocorrelation(const std::vector<double>& speed) {
    double mean = 0;
    int n_def = 0;
    for (double v : speed)
        if (std::isfinite(v)) {
            mean += v;
            ++n_def;
        }
    if (n_def < 8) return kNaN;
    mean /= n_def;
    const int n = static_cast<int>(speed.size());
    std::vector<double> x(speed.size(), 0.0);
    for (int t = 0; t < n; ++t)
        if (std::isfinite(speed[static_cast<std::size_t>(t)])) x[static_cast<std::size_t>(t)] = speed[static_cast<std::size_t>(t)] - mean;
    double r0 = 0;
    for (double v : x) r0 += v * v;
    if (r0 <= 0) return kNaN;
    std::vector<double> r(static_cast<std::size_t>(n / 2 + 2), 0.0);
    for (int lag = 0; lag < static_cast<int>(r.size()); ++lag) {
        double s = 0;
        for (int t = 0; t + lag < n; ++t) s += x[static_cast<std::size_t>(t)] * x[static_cast<std::size_t>(t + lag)];
        r[static_cast<std::size_t>(lag)] = s / r0;
    }
    int lag = 1;
    while (lag + 1 < static_cast<int>(r.size()) && r[static_cast<std::size_t>(lag)] >= 0) ++lag;
    for (; lag + 1 < static_cast<int>(r.size()); ++lag) {
        const double a = r[static_cast<std::size_t>(lag - 1)], b = r[static_cast<std::size_t>(lag)], c = r[static_cast<std::size_t>(lag + 1)];
        if (b > 0 && b >= a && b >= c) {
            const double denom = a - 2 * b + c;
            return lag + (denom != 0 ? (a - c) / (2 * denom) : 0.0);
        }
    }
    return kNaN;
}

}  // namespace

double period_from_speed(const std::vector<double>& speed, double fps) {
    // The autocorrelation gives a rough half period; the turning points (the speed's minima, one
    // per half period, each refined by a parabola) then give it exactly: the slope of their times
    // against their count. Minima are not biased by the damping that shrinks the peaks.
    const double half = half_period_autocorrelation(speed);
    if (!std::isfinite(half) || half < 4) return kNaN;
    const int n = static_cast<int>(speed.size());
    auto at = [&](int t) { return t >= 0 && t < n ? speed[static_cast<std::size_t>(t)] : kNaN; };
    auto minimum_in = [&](int lo, int hi) {
        int best = -1;
        for (int t = std::max(lo, 1); t <= std::min(hi, n - 2); ++t)
            if (std::isfinite(at(t)) && std::isfinite(at(t - 1)) && std::isfinite(at(t + 1)) && (best < 0 || at(t) < at(best))) best = t;
        return best;
    };
    std::vector<double> times;
    for (int t = minimum_in(0, static_cast<int>(half)); t >= 0;) {
        const double a = at(t - 1), b = at(t), c = at(t + 1), denom = a - 2 * b + c;
        times.push_back(t + (denom > 0 ? (a - c) / (2 * denom) : 0.0));
        const int hi = t + static_cast<int>(1.4 * half);
        if (hi > n - 2) break;  // the next search must lie wholly inside the series
        t = minimum_in(t + static_cast<int>(0.6 * half), hi);
    }
    if (times.size() < 3) return 2 * half / fps;
    double sk = 0, st = 0, skk = 0, skt = 0;
    const double m = static_cast<double>(times.size());
    for (std::size_t k = 0; k < times.size(); ++k) {
        sk += static_cast<double>(k);
        st += times[k];
        skk += static_cast<double>(k * k);
        skt += static_cast<double>(k) * times[k];
    }
    const double slope = (m * skt - sk * st) / (m * skk - sk * sk);
    return 2 * slope / fps;
}

Expected<PendulumResult> evaluate_pendulum(const std::string& y4m, algo::SpeedEngine& engine, bool with_peers,
                                           int max_frames) {
    auto file = media::Y4mFileSource::open(y4m);
    if (!file) return file.error();
    PrefixSource source(*file, max_frames > 0 ? max_frames : file->frame_count());
    PendulumResult res;
    res.frames = source.frame_count();
    res.width = file->info().width;
    res.height = file->info().height;
    res.fps = file->info().fps();
    res.truth = pendulum_truth(res.fps, res.frames);
    if (res.truth.swings.empty()) return make_error(y4m + ": too short for one half swing");

    algo::AnalysisConfig config;
    config.engine.width = res.width;
    config.engine.height = res.height;
    res.analysis = std::make_unique<algo::TakeAnalysis>();
    const auto t0 = std::chrono::steady_clock::now();
    if (algo::Status st = algo::analyse_take(engine, source, config, *res.analysis); !st)
        return make_error(y4m + ": analysis failed: " + st.message() + " " + file->last_error());
    const double total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const algo::TakeAnalysis& a = *res.analysis;
    std::vector<double> ours(static_cast<std::size_t>(a.frames), kNaN);
    for (int t = 0; t < a.frames; ++t)
        if (a.speed_valid[static_cast<std::size_t>(t)]) ours[static_cast<std::size_t>(t)] = a.speed_q8[static_cast<std::size_t>(t)] / 256.0;
    res.methods.push_back(summarise("easecam (default)", ours, res.truth, res.fps, false, total_ms / a.frames));

    int ww = 0, wh = 0;
    algo::resolve_window_size(config.engine, ww, wh);
    const int cell = algo::resolve_speed_cell(config.engine);
    const auto window_at = [&](int t) {
        return window_around(a.marker[static_cast<std::size_t>(t)].x_q8 / 256.0, a.marker[static_cast<std::size_t>(t)].y_q8 / 256.0, ww,
                             wh, res.width, res.height);
    };
    res.first_window = window_at(0);
    if (with_peers)
        for (Peer p : all_peers()) {
            PeerFlow peer(p);
            const SpeedRun run = peer_speeds(peer, source, res.width, res.height, window_at, cell);
            res.methods.push_back(summarise(peer_name(p), run.speed, res.truth, res.fps, true, run.ms_per_frame));
        }
    return res;
}

}  // namespace easecam::eval
