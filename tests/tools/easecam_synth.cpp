// easecam_synth: renders a synthetic hand gesture (tests/support/synth.h) to a mono Y4M file and
// its exact truth (positions, speed, segment, timing curve) to a JSON file.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "easecam/common/y4m.h"
#include "support/gesture_y4m.h"
#include "support/synth.h"

namespace {

int fail(int code, const std::string& message) {
    std::fprintf(stderr, "easecam_synth: %s\n", message.c_str());
    return code;
}

bool parse_size(const std::string& s, int& w, int& h) {
    int consumed = 0;
    return std::sscanf(s.c_str(), "%dx%d%n", &w, &h, &consumed) == 2 &&
           consumed == int(s.size()) && w >= 16 && h >= 16 && w <= 4096 && h <= 4096;
}

bool parse_frames(const std::string& s, int& before, int& move, int& after) {
    int consumed = 0;
    return std::sscanf(s.c_str(), "%d,%d,%d%n", &before, &move, &after, &consumed) == 3 &&
           consumed == int(s.size()) && before >= 0 && move >= 1 && after >= 1;
}

}  // namespace

int main(int argc, char** argv) {
    using easecam::synth::GestureSpec;
    GestureSpec spec;
    std::string out_path, truth_path, size = "160x120", frames = "20,45,20", ease = "inout";
    double start_x = NAN, start_y = NAN;

    CLI::App app{"Renders a synthetic hand gesture with exactly known motion to a mono Y4M file, "
                 "and its truth (fps, width, height, frames, ts, te, speed, timing, x, y, gestures) to JSON."};
    app.add_option("-o,--output", out_path, "Y4M file to write")->required();
    app.add_option("--truth", truth_path, "JSON file for the truth");
    app.add_option("--size", size, "frame size WxH")->capture_default_str();
    app.add_option("--fps", spec.fps, "frame rate")->capture_default_str()->check(CLI::Range(1.0, 1000.0));
    app.add_option("--ease", ease, "timing shape: in|out|inout|linear|overshoot|twostage")
        ->capture_default_str();
    app.add_option("--dx", spec.dx, "horizontal travel, px")->capture_default_str();
    app.add_option("--dy", spec.dy, "vertical travel, px")->capture_default_str();
    app.add_option("--start-x", start_x, "palm centre x at rest before (default: move centred)");
    app.add_option("--start-y", start_y, "palm centre y at rest before (default: move centred)");
    app.add_option("--frames", frames, "REST_BEFORE,MOVE,REST_AFTER frame counts")
        ->capture_default_str();
    app.add_option("--retry-after", spec.retry_after,
                   "a second gesture: after this many frames of rest the hand moves back to its start "
                   "with the same ease and length (0: one gesture)")
        ->capture_default_str()->check(CLI::NonNegativeNumber);
    app.add_option("--hand-scale", spec.hand_scale, "hand size factor")->capture_default_str()
        ->check(CLI::Range(0.2, 5.0));
    app.add_option("--hand-scale-end", spec.hand_scale_end,
                   "hand size factor at the end of the move: a move towards (larger) or away from "
                   "(smaller) the camera, with the same ease as the travel")
        ->check(CLI::Range(0.2, 5.0));
    app.add_flag("!--no-forearm", spec.forearm, "no forearm (the hand ends at the wrist)");
    app.add_flag("!--plain", spec.textured_background, "plain background instead of a texture");
    app.add_option("--noise", spec.noise_sigma, "sensor noise sigma, grey levels")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--flicker", spec.light.flicker, "random global gain per frame, relative")
        ->check(CLI::Range(0.0, 0.9));
    app.add_option("--light-change", spec.light.gain_change_per_frame,
                   "non-uniform gain change per frame, relative (0.1 = +-10 %/frame)")
        ->check(CLI::Range(0.0, 0.9));
    app.add_flag("--shadow", spec.light.moving_shadow, "a soft shadow band sweeps across");
    app.add_flag("--spotlight", spec.light.moving_spotlight, "a bright soft disc moves around");
    app.add_option("--jitter", spec.rest_jitter, "hand tremor at rest, px rms per axis")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--blur", spec.exposure, "exposure as a fraction of the frame time (motion blur)")
        ->check(CLI::Range(0.0, 1.0));
    app.add_option("--seed", spec.seed, "random seed")->capture_default_str();
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e) == 0 ? 0 : 2;
    }

    if (!parse_size(size, spec.width, spec.height))
        return fail(2, "--size: expected WxH (16..4096), got '" + size + "'");
    if (!parse_frames(frames, spec.rest_before, spec.move_frames, spec.rest_after))
        return fail(2, "--frames: expected REST,MOVE,REST (>=0, >=1, >=1), got '" + frames + "'");
    const auto shape = easecam::synth::parse_ease(ease);
    if (!shape) return fail(2, "--ease: unknown shape '" + ease + "'");
    spec.ease = *shape;
    if (!std::isnan(start_x)) spec.start_x = start_x;
    if (!std::isnan(start_y)) spec.start_y = start_y;

    const easecam::synth::Gesture g = easecam::synth::render_gesture(spec);

    if (auto s = easecam::synth::write_gesture_y4m(out_path, g); !s) return fail(1, s.error().message);

    if (!truth_path.empty()) {
        nlohmann::json j;
        j["fps"] = g.fps;
        j["width"] = g.width;
        j["height"] = g.height;
        j["frames"] = g.frames.size();
        j["ts"] = g.ts;
        j["te"] = g.te;
        j["ease"] = ease;
        j["dx"] = spec.dx;
        j["dy"] = spec.dy;
        j["speed"] = g.speed;
        j["timing"] = g.timing;
        j["timing_abs"] = g.timing_abs;
        j["x"] = g.x;
        j["y"] = g.y;
        j["gestures"] = nlohmann::json::array();
        for (const auto& each : g.gestures)
            j["gestures"].push_back({{"ts", each.ts}, {"te", each.te}, {"timing_abs", each.timing_abs}});
        std::ofstream out(truth_path);
        out << j.dump(1) << '\n';
        out.close();
        if (!out) return fail(1, "cannot write '" + truth_path + "'");
    }
    return 0;
}
