#include "eval/synthetic_eval.h"

#include <cmath>
#include <limits>
#include <memory>

#include <fmt/format.h>

#include "easecam/algo/analysis.h"
#include "easecam/common/y4m.h"
#include "eval/dense_flow.h"
#include "eval/peer_flow.h"
#include "eval/speed_runs.h"

namespace easecam::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

synth::GestureSpec base(int w, int h, synth::Ease e, double dx, double dy, int move_frames) {
    synth::GestureSpec s;
    s.width = w;
    s.height = h;
    s.ease = e;
    s.dx = dx;
    s.dy = dy;
    s.move_frames = move_frames;
    s.rest_before = 20;
    s.rest_after = 20;
    s.noise_sigma = 1.0;
    s.rest_jitter = 0.15;
    return s;
}

}  // namespace

std::vector<SyntheticCase> synthetic_suite() {
    using synth::Ease;
    std::vector<SyntheticCase> v;
    v.push_back({"inout-160", base(160, 120, Ease::kEaseInOut, 60, 0, 45)});
    v.push_back({"in-160-diagonal", base(160, 120, Ease::kEaseIn, 50, 30, 40)});
    v.push_back({"out-160-fast", base(160, 120, Ease::kEaseOut, 100, 0, 20)});
    // (No linear case: its true p(i) is constant, so Pearson's r says nothing about it.)
    v.push_back({"inout-160-slow", base(160, 120, Ease::kEaseInOut, 20, 0, 45)});
    v.push_back({"overshoot-160-vertical", base(160, 120, Ease::kOvershoot, 0, 50, 40)});
    v.push_back({"twostage-320", base(320, 240, Ease::kTwoStage, 150, 40, 60)});
    {
        SyntheticCase c{"inout-160-light", base(160, 120, Ease::kEaseInOut, 60, 0, 45)};
        c.spec.light.gain_change_per_frame = 0.10;
        c.spec.light.flicker = 0.03;
        v.push_back(c);
    }
    {
        SyntheticCase c{"out-160-shadow-spot", base(160, 120, Ease::kEaseOut, 70, 10, 40)};
        c.spec.light.moving_shadow = true;
        c.spec.light.moving_spotlight = true;
        c.spec.noise_sigma = 2.0;
        v.push_back(c);
    }
    {
        // Towards the camera: no palm travel, the hand's image grows 1.6 times (its progress is
        // the ease; no method has a speed truth to be scored against here, only r).
        SyntheticCase c{"approach-160", base(160, 120, Ease::kEaseInOut, 0, 0, 40)};
        c.spec.hand_scale_end = 1.6;
        v.push_back(c);
    }
    {
        SyntheticCase c{"inout-320-blur", base(320, 240, Ease::kEaseInOut, 160, -50, 30)};
        c.spec.exposure = 0.5;
        v.push_back(c);
    }
    return v;
}

SyntheticResult evaluate_synthetic(const SyntheticCase& c, algo::SpeedEngine& engine, bool with_peers) {
    const synth::Gesture g = synth::render_gesture(c.spec);
    SyntheticResult res;
    res.name = c.name;
    const synth::GestureSpec& s = c.spec;
    std::string light;
    if (s.light.gain_change_per_frame > 0) light += fmt::format(", light change {:.0f} %/frame", 100 * s.light.gain_change_per_frame);
    if (s.light.flicker > 0) light += fmt::format(", flicker {:.0f} %", 100 * s.light.flicker);
    if (s.light.moving_shadow) light += ", moving shadow";
    if (s.light.moving_spotlight) light += ", spotlight";
    if (s.exposure > 0) light += fmt::format(", motion blur {:.1f} frame", s.exposure);
    if (s.hand_scale_end > 0)
        light += fmt::format(", {} the camera: hand scale {:g} -> {:g}", s.hand_scale_end > s.hand_scale ? "towards" : "away from",
                             s.hand_scale, s.hand_scale_end);
    for (double v : g.speed) res.peak_speed = std::max(res.peak_speed, v);
    res.description = fmt::format("{}x{}, {} ({:g}, {:g}) px in {} frames, noise {:g}{}", s.width, s.height,
                                  synth::ease_name(s.ease), s.dx, s.dy, s.move_frames, s.noise_sigma, light);

    media::MemoryFrameSource source(g.width, g.height);
    for (const synth::Frame& f : g.frames) source.add(f);
    const synth::Align align = synth::paper_alignment(s.ease);

    algo::AnalysisConfig config;
    config.engine.width = g.width;
    config.engine.height = g.height;
    auto a = std::make_unique<algo::TakeAnalysis>();
    SyntheticMethod ours{"easecam (default)", kNaN, 0, kNaN, kNaN};
    if (algo::analyse_take(engine, source, config, *a)) {
        std::vector<double> speed(static_cast<std::size_t>(a->frames), kNaN);
        for (int t = 0; t < a->frames; ++t)
            if (a->speed_valid[static_cast<std::size_t>(t)]) speed[static_cast<std::size_t>(t)] = a->speed_q8[static_cast<std::size_t>(t)] / 256.0;
        ours.speed_error = median_relative_error(speed, g.speed, 0.5, &ours.error_frames);
        ours.r_true_segment = synth::timing_r(engine_timing(speed, a->offset_q8 / 256.0, g.ts, g.te), g.timing_abs, align);
        if (a->segment_found) {
            std::vector<double> p(static_cast<std::size_t>(a->timing_count));
            for (std::size_t i = 0; i < p.size(); ++i) p[i] = a->timing_q30[i] / double(1 << 30);
            ours.r_auto_segment = synth::timing_r(p, g.timing_abs, align);
        }
    }
    res.methods.push_back(ours);
    if (!with_peers) return res;

    int ww = 0, wh = 0;
    algo::resolve_window_size(config.engine, ww, wh);
    const int cell = algo::resolve_speed_cell(config.engine);
    std::vector<double> step_truth(g.frames.size(), 0.0);
    for (std::size_t t = 0; t + 1 < g.frames.size(); ++t) step_truth[t] = std::hypot(g.x[t + 1] - g.x[t], g.y[t + 1] - g.y[t]);
    const auto true_window = [&](int t) {
        return window_around(g.x[static_cast<std::size_t>(t)], g.y[static_cast<std::size_t>(t)], ww, wh, g.width, g.height);
    };
    for (Peer p : all_peers()) {
        PeerFlow peer(p);
        const SpeedRun run = peer_speeds(peer, source, g.width, g.height, true_window, cell);
        SyntheticMethod m{peer_name(p), kNaN, 0, kNaN, kNaN};
        m.speed_error = median_relative_error(run.speed, step_truth, 0.5, &m.error_frames);
        m.r_true_segment =
            synth::timing_r(two_frame_timing(run.speed, automatic_offset(run.speed), g.ts, g.te), g.timing_abs, align);
        res.methods.push_back(m);
    }
    return res;
}

}  // namespace easecam::eval
