#include "eval/flow_eval.h"

#include <chrono>
#include <cmath>

#include "easecam/common/y4m.h"
#include "eval/peer_flow.h"

namespace easecam::eval {

namespace {

using Clock = std::chrono::steady_clock;

struct EngineFlow {
    DenseFlow flow;
    algo::FrameOutput out;
    double last_push_ms = 0;
};

// Pushes the five frames; keeps the flow of the last push (frame 2 of 5) and its time.
Expected<EngineFlow> run_engine(algo::SpeedEngine& engine, const algo::EngineConfig& config,
                                const std::vector<std::vector<uint8_t>>& frames, int w, int h) {
    if (algo::Status st = engine.configure(config); !st) return make_error(std::string("configure: ") + st.message());
    EngineFlow r;
    for (const auto& f : frames) {
        const auto t0 = Clock::now();
        if (algo::Status st = engine.push({f.data(), w, h, w}, r.out); !st)
            return make_error(std::string("push: ") + st.message());
        r.last_push_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    }
    r.flow = from_engine(engine.flow(), engine.last_region());
    return r;
}

}  // namespace

Expected<FlowCaseResult> evaluate_flow_case(const FlowCase& c, algo::SpeedEngine& engine, bool with_peers, int reps) {
    auto truth = read_flo(c.truth_flo);
    if (!truth) return truth.error();
    auto source = media::Y4mFileSource::open(c.frames_y4m);
    if (!source) return source.error();
    const int w = source->info().width, h = source->info().height;
    if (truth->width != w || truth->height != h)
        return make_error(c.truth_flo + ": ground truth is " + std::to_string(truth->width) + "x" +
                          std::to_string(truth->height) + ", frames are " + std::to_string(w) + "x" + std::to_string(h));
    if (source->frame_count() != algo::kStackFrames) return make_error(c.frames_y4m + ": expected 5 frames");
    std::vector<std::vector<uint8_t>> frames;
    for (int i = 0; i < source->frame_count(); ++i) {
        algo::GrayFrame f;
        if (!source->frame(i, f)) return make_error(c.frames_y4m + ": " + source->last_error());
        frames.emplace_back(f.data, f.data + static_cast<std::size_t>(w) * h);
    }

    FlowCaseResult res;
    res.name = c.name;
    res.width = w;
    res.height = h;
    if (!c.centre_image.empty()) {
        int iw = 0, ih = 0;
        const std::vector<uint8_t> original = opencv_read_gray(c.centre_image, iw, ih);
        if (original.empty()) res.decoder_check = "not checked (no OpenCV imgcodecs)";
        else if (iw != w || ih != h || original != frames[2]) res.decoder_check = "DIFFERS from OpenCV imread";
        else res.decoder_check = "identical to OpenCV imread";
    }
    std::vector<uint8_t> mask(static_cast<std::size_t>(w) * h, 1);
    double speed_sum = 0;
    long known = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (!truth->known(x, y)) continue;
            if (c.mask_sky && truth->u_at(x, y) == 1.0f && truth->v_at(x, y) == 0.0f) {
                mask[static_cast<std::size_t>(y) * w + x] = 0;
                ++res.masked_pixels;
                continue;
            }
            const double s = std::hypot(truth->u_at(x, y), truth->v_at(x, y));
            speed_sum += s;
            res.truth_max_speed = std::max(res.truth_max_speed, s);
            ++known;
        }
    res.truth_mean_speed = known ? speed_sum / known : 0;
    const algo::Rect whole{0, 0, w, h};

    // easecam at its defaults: the marker places itself on the strongest coherent motion.
    algo::EngineConfig defaults;
    defaults.width = w;
    defaults.height = h;
    auto first = run_engine(engine, defaults, frames, w, h);
    if (!first) return first.error();
    res.window_placed = first->out.has_speed;
    res.window = first->out.window;
    // Timing in the steady state: the marker given where it was placed (no search pass), and the
    // same marker for full-frame mode so both report the same window.
    algo::EngineConfig window_cfg = defaults;
    window_cfg.tracker.marker_given = true;
    window_cfg.tracker.marker = first->out.marker;
    algo::EngineConfig full_cfg = window_cfg;
    full_cfg.tracker.mode = algo::RegionMode::kFullFrame;

    MethodFlow ours_window{"easecam window (default)", false, {}, {}, 0};
    MethodFlow ours_full{"easecam full frame", true, {}, {}, 0};
    std::vector<double> ms_window, ms_full;
    DenseFlow full_flow;
    for (int rep = 0; rep < reps; ++rep) {
        auto a = run_engine(engine, window_cfg, frames, w, h);
        if (!a) return a.error();
        ms_window.push_back(a->last_push_ms);
        auto b = run_engine(engine, full_cfg, frames, w, h);
        if (!b) return b.error();
        ms_full.push_back(b->last_push_ms);
        if (rep == 0) full_flow = std::move(b->flow);
    }
    if (res.window_placed) ours_window.window = flow_errors(first->flow, *truth, res.window, &mask);
    ours_window.ms_per_frame = median(ms_window);
    ours_full.whole = flow_errors(full_flow, *truth, whole, &mask);
    ours_full.window = flow_errors(full_flow, *truth, res.window, &mask);
    ours_full.ms_per_frame = median(ms_full);
    res.methods.push_back(ours_window);
    res.methods.push_back(ours_full);

    if (with_peers)
        for (Peer p : all_peers()) {
            PeerFlow peer(p);
            MethodFlow m{peer_name(p), true, {}, {}, 0};
            std::vector<double> ms;
            DenseFlow flow;
            for (int rep = 0; rep < reps; ++rep) {
                const auto t0 = Clock::now();
                peer.compute(frames[2], frames[3], w, h, flow);
                ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
            }
            m.whole = flow_errors(flow, *truth, whole, &mask);
            m.window = flow_errors(flow, *truth, res.window, &mask);
            m.ms_per_frame = median(ms);
            res.methods.push_back(m);
        }
    return res;
}

}  // namespace easecam::eval
