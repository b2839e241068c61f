// easecam_eval: the evaluation. Regenerates docs/evaluation.md and its figures from
// the third-party data in ../shared/data (read-only; every video is converted into a cache folder
// outside the repository). scripts/evaluate.sh is the one command that builds and runs it.
//
// Sections: rendered gestures (speed error, r), flow against ground truth (Middlebury, Yosemite),
// the pendulum (r per half swing against the pendulum law, period), real gestures (KARD and hand
// clips: speed, segments, timing, marker track), the paper's table, where easecam loses.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "easecam/algo/analysis.h"
#include "easecam/common/y4m.h"
#include "eval/dense_flow.h"
#include "eval/figures.h"
#include "eval/flow_eval.h"
#include "eval/machine.h"
#include "eval/media_cache.h"
#include "eval/pendulum_eval.h"
#include "eval/peer_flow.h"
#include "eval/synthetic_eval.h"
#include "support/engine_with_dense.h"

namespace {

using namespace easecam;
using namespace easecam::eval;
namespace fs = std::filesystem;

struct Options {
    std::string data;
    std::string cache;
    std::string doc = "docs/evaluation.md";
    std::string figures = "docs/evaluation";
    std::string headline;
    std::vector<std::string> sections{"synthetic", "flow", "pendulum", "clips"};
    int reps = 3;
    bool no_peers = false;
};

// Charts as PNG: a few tens of kB each, where the SVGs (glyphs as paths) run to hundreds.
constexpr const char* kChartExt = ".png";

std::string pct(double v) { return std::isfinite(v) ? fmt::format("{:.1f} %", 100 * v) : "–"; }
std::string num(double v, int decimals) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : "–"; }

double min_of(const std::vector<double>& v) {
    double m = NAN;
    for (double x : v)
        if (std::isfinite(x) && !(m <= x)) m = x;
    return m;
}

// Text of one report, gathered section by section, plus the comparisons easecam loses.
struct Report {
    std::ostringstream body;
    std::vector<std::string> skipped;
    std::vector<std::string> losses;
    std::map<std::string, std::map<std::string, std::string>> headline;  // row -> method -> cell
    std::vector<std::string> headline_rows;
    void head(const std::string& row, const std::string& method, const std::string& cell) {
        if (std::find(headline_rows.begin(), headline_rows.end(), row) == headline_rows.end()) headline_rows.push_back(row);
        headline[row][method] = cell;
    }
    void skip(const std::string& what) {
        std::fprintf(stderr, "easecam_eval: SKIPPED: %s\n", what.c_str());
        skipped.push_back(what);
    }
};

const std::vector<std::string>& method_columns() {
    static const std::vector<std::string> cols{"easecam window (default)", "easecam full frame", "DIS ULTRAFAST",
                                               "DIS FAST", "DIS MEDIUM", "Farneback"};
    return cols;
}

// ---- 1. rendered gestures --------------------------------------------------------------------

void section_synthetic(Report& rep, algo::SpeedEngine& engine, bool with_peers) {
    std::fprintf(stderr, "easecam_eval: rendered gestures\n");
    auto& o = rep.body;
    o << "## 1. Rendered gestures with exact truth\n\n"
         "Gestures rendered by `tests/support/synth.h` (band-limited background, hand with forearm, area-sampled, "
         "hand tremor 0.15 px rms at rest). easecam runs the whole take analysis as `easecam extract` does (automatic "
         "marker, offset and segment); the peers get the window centred on the **true** hand position and algo's "
         "automatic rest offset on their own series. Speed error: median relative error over frames with true speed "
         ">= 0.5 px/frame. r: the paper's rule on the true segment; \"r auto\" is easecam's own segment and offset.\n\n";
    std::vector<SyntheticResult> results;
    for (const SyntheticCase& c : synthetic_suite()) results.push_back(evaluate_synthetic(c, engine, with_peers));
    std::vector<std::string> methods;
    for (const SyntheticMethod& m : results.front().methods) methods.push_back(m.method);
    o << "| case | peak px/frame |";
    for (const std::string& m : methods) o << " " << m << " error / r |";
    o << " easecam r auto |\n|---|---:|";
    for (std::size_t i = 0; i < methods.size(); ++i) o << "---:|";
    o << "---:|\n";
    std::map<std::string, std::vector<double>> errors, rs;
    for (const SyntheticResult& r : results) {
        o << "| " << r.name << " | " << num(r.peak_speed, 2) << " |";
        for (const SyntheticMethod& m : r.methods) {
            o << " " << pct(m.speed_error) << " / " << num(m.r_true_segment, 3) << " |";
            errors[m.method].push_back(m.speed_error);
            rs[m.method].push_back(m.r_true_segment);
        }
        o << " " << num(r.methods.front().r_auto_segment, 3) << " |\n";
        for (std::size_t k = 1; k < r.methods.size(); ++k) {
            if (r.methods[k].speed_error < r.methods[0].speed_error)
                rep.losses.push_back(fmt::format("rendered `{}`: {} speed error {} < easecam {}", r.name, r.methods[k].method,
                                                 pct(r.methods[k].speed_error), pct(r.methods[0].speed_error)));
            if (r.methods[k].r_true_segment > r.methods[0].r_true_segment + 1e-4)
                rep.losses.push_back(fmt::format("rendered `{}`: {} timing r {} > easecam {}", r.name, r.methods[k].method,
                                                 num(r.methods[k].r_true_segment, 4), num(r.methods[0].r_true_segment, 4)));
        }
    }
    o << "| **median** | |";
    for (const std::string& m : methods) o << " **" << pct(median(errors[m])) << " / " << num(median(rs[m]), 3) << "** |";
    o << " |\n| **worst** | |";
    for (const std::string& m : methods) {
        double worst = 0;
        for (double e : errors[m]) worst = std::max(worst, e);
        o << " " << pct(worst) << " / " << num(min_of(rs[m]), 3) << " |";
    }
    o << " |\n\nCases:\n\n";
    for (const SyntheticResult& r : results) o << "- `" << r.name << "`: " << r.description << "\n";
    o << "\n";
    for (const std::string& m : methods) {
        const std::string col = m == "easecam (default)" ? "easecam window (default)" : m;
        rep.head("rendered gestures: median speed error", col, pct(median(errors[m])));
        rep.head("rendered gestures: worst timing r", col, num(min_of(rs[m]), 3));
    }
}

// ---- 2. flow with ground truth ---------------------------------------------------------------

void section_flow(Report& rep, const Options& opt, algo::SpeedEngine& engine, bool with_peers) {
    auto& o = rep.body;
    o << "## 2. Flow accuracy against ground truth\n\n"
         "Middlebury \"other\" sequences with 8 frames and Yosemite (sky masked: its ground truth is exactly (1, 0) "
         "there, the 20,721 pixels SOURCE.md names). easecam's flow is the velocity at frame10 from frames 08..12 "
         "(Yosemite: yos9 from yos7..11); the ground truth is the forward flow frame10 -> frame11; for motion smooth "
         "in time these are the same thing, and the data's SOURCE.md checks that the sequences are near "
         "constant-velocity there. The peers get frame10 and frame11. **Window** is the window the default "
         "engine placed by itself (automatic marker); all methods are scored in that same window. easecam's window "
         "mode computes no flow outside it. Frames are at most 640x480, so none is scaled. Times: median of "
         << opt.reps << " runs of one frame's work in this run (easecam: one push() with a full ring, marker given, "
            "so no search pass; peers: one two-frame calc()).\n\n";
    struct Seq {
        std::string name, pattern, flo, centre;
        int first;
        bool sky;
    };
    const std::string mb = opt.data + "/middlebury-other-gray-gt", yo = opt.data + "/yosemite-gt";
    std::vector<Seq> seqs;
    for (const char* n : {"Grove2", "Grove3", "Hydrangea", "RubberWhale", "Urban2", "Urban3"})
        seqs.push_back({n, mb + "/" + n + "/frame%02d.png", mb + "/" + n + "/flow10.flo", mb + "/" + n + "/frame10.png", 8, false});
    seqs.push_back({"Yosemite", yo + "/yos%d.tif", yo + "/correct_yos.flo", yo + "/yos9.tif", 7, true});
    std::vector<FlowCaseResult> results;
    for (const Seq& s : seqs) {
        if (!fs::exists(s.flo)) {
            rep.skip("flow " + s.name + ": " + s.flo + " absent");
            continue;
        }
        std::fprintf(stderr, "easecam_eval: flow %s\n", s.name.c_str());
        auto frames = cache_image_sequence(s.pattern, s.first, 5, opt.cache, "flow-" + s.name);
        if (!frames) {
            rep.skip("flow " + s.name + ": " + frames.error().message);
            continue;
        }
        auto r = evaluate_flow_case({s.name, frames->path, s.flo, s.sky, s.centre}, engine, with_peers, opt.reps);
        if (!r) {
            rep.skip("flow " + s.name + ": " + r.error().message);
            continue;
        }
        results.push_back(std::move(*r));
    }
    if (results.empty()) {
        o << "SKIPPED: no ground-truth sequence found under " << opt.data << ".\n\n";
        return;
    }
    std::map<std::string, std::vector<double>> whole_epe, win_epe, whole_ae, win_ae, ms;
    for (const FlowCaseResult& r : results) {
        o << "### " << r.name << " (" << r.width << "x" << r.height << ", true speed mean " << num(r.truth_mean_speed, 2)
          << " / max " << num(r.truth_max_speed, 2) << " px/frame; window " << r.window.w << "x" << r.window.h << " at ("
          << r.window.x << ", " << r.window.y << ")" << (r.window_placed ? "" : ", NOT placed: no coherent motion")
          << (r.masked_pixels ? fmt::format("; {} sky pixels masked", r.masked_pixels) : "")
          << (r.decoder_check.empty() ? "" : "; frames " + r.decoder_check) << ")\n\n";
        o << "| method | EPE whole | AE whole (deg) | EPE window | AE window (deg) | ms/frame |\n|---|---:|---:|---:|---:|---:|\n";
        for (const MethodFlow& m : r.methods) {
            o << "| " << m.method << " | " << (m.whole_valid ? num(m.whole.epe, 3) : "–") << " | "
              << (m.whole_valid ? num(m.whole.angular_deg, 2) : "–") << " | " << num(m.window.epe, 3) << " | "
              << num(m.window.angular_deg, 2) << " | " << num(m.ms_per_frame, 2) << " |\n";
            if (m.whole_valid) {
                whole_epe[m.method].push_back(m.whole.epe);
                whole_ae[m.method].push_back(m.whole.angular_deg);
            }
            win_epe[m.method].push_back(m.window.epe);
            win_ae[m.method].push_back(m.window.angular_deg);
            ms[m.method].push_back(m.ms_per_frame);
        }
        o << "\n";
        const MethodFlow& ours = r.methods.front();
        for (const MethodFlow& m : r.methods)
            if (m.method.rfind("easecam", 0) != 0 && m.window.epe < ours.window.epe)
                rep.losses.push_back(fmt::format("flow {}: {} window EPE {} < easecam window {}", r.name, m.method,
                                                 num(m.window.epe, 3), num(ours.window.epe, 3)));
        const MethodFlow& full = r.methods[1];
        for (const MethodFlow& m : r.methods)
            if (m.method.rfind("easecam", 0) != 0 && m.whole.epe < full.whole.epe)
                rep.losses.push_back(fmt::format("flow {}: {} whole-image EPE {} < easecam full frame {}", r.name,
                                                 m.method, num(m.whole.epe, 3), num(full.whole.epe, 3)));
    }
    auto mean = [](const std::vector<double>& v) {
        double s = 0;
        int n = 0;
        for (double x : v)
            if (std::isfinite(x)) {
                s += x;
                ++n;
            }
        return n ? s / n : NAN;
    };
    o << "### Mean over the " << results.size() << " sequences\n\n";
    o << "| method | EPE whole | AE whole (deg) | EPE window | AE window (deg) | ms/frame | time / DIS MEDIUM |\n"
         "|---|---:|---:|---:|---:|---:|---:|\n";
    const double dis_medium_ms = mean(ms["DIS MEDIUM"]);
    for (const MethodFlow& m : results.front().methods) {
        const std::string& k = m.method;
        o << "| " << k << " | " << num(mean(whole_epe[k]), 3) << " | " << num(mean(whole_ae[k]), 2) << " | "
          << num(mean(win_epe[k]), 3) << " | " << num(mean(win_ae[k]), 2) << " | " << num(mean(ms[k]), 2) << " | "
          << num(mean(ms[k]) / dis_medium_ms, 3) << " |\n";
        rep.head("flow (Middlebury + Yosemite): mean EPE in the window, px", k, num(mean(win_epe[k]), 3));
        rep.head("flow: mean EPE over the whole image, px", k, k.find("window") != std::string::npos ? "–" : num(mean(whole_epe[k]), 3));
        rep.head("flow: ms per frame (316x252 .. 640x480)", k, num(mean(ms[k]), 2));
    }
    o << "\n";
}

// ---- 3. pendulum -----------------------------------------------------------------------------

void section_pendulum(Report& rep, const Options& opt, algo::SpeedEngine& engine, bool with_peers) {
    auto& o = rep.body;
    o << "## 3. Timing with a physical ground truth: the pendulum\n\n";
    const std::string mp4 = opt.data + "/pendulum-real-known-period/pendulum.mp4";
    if (!fs::exists(mp4)) {
        rep.skip("pendulum: " + mp4 + " absent");
        o << "SKIPPED: " << mp4 << " absent.\n\n";
        return;
    }
    std::fprintf(stderr, "easecam_eval: pendulum\n");
    auto y4m = cache_video(mp4, opt.cache, "pendulum");
    if (!y4m) {
        rep.skip("pendulum: " + y4m.error().message);
        o << "SKIPPED: " << y4m.error().message << "\n\n";
        return;
    }
    auto res = evaluate_pendulum(y4m->path, engine, with_peers);
    if (!res) {
        rep.skip("pendulum: " + res.error().message);
        o << "SKIPPED: " << res.error().message << "\n\n";
        return;
    }
    const PendulumTruth& tr = res->truth;
    o << fmt::format(
        "The real clip ({}x{}, {:.2f} fps, {} frames; SOURCE.md: 1.7 m string, about 15 degrees). Truth: period from "
        "physics T = 2 pi sqrt(L/g) (1 + th^2/16 + 11 th^4/3072) = **{:.3f} s**; phase from the data curator's centroid "
        "track of the ball (zero crossings, an independent measurement); each half swing runs between the frames "
        "nearest two turning points, and its true p(i) is the share of the arc -cos(2 pi (t - tau)/T) between frames. "
        "easecam runs at its defaults (automatic marker, offset, segment); the peers get easecam's window at each "
        "frame. r with v0 = 0 is the physically right offset (the ball rests only for an instant); \"r auto\" uses "
        "each method's automatic rest offset, taken from frames that were never at rest. Profile error: median "
        "|v - A g(t)| / (A g(t)) with the pendulum's speed shape g and the scale A fitted per half swing (frames with "
        "model speed >= 0.5 px/frame). Period: from each speed series alone: the turning points (its minima, refined "
        "by a parabola, searched a half period apart after a rough autocorrelation estimate) regressed against their "
        "count; their spacing is half a period.\n\n",
        res->width, res->height, res->fps, res->frames, tr.period_s);
    o << "| method | r per half swing (v0 = 0) | min r | min r auto | period (s) | profile error | peak px/frame | ms/frame |\n"
         "|---|---|---:|---:|---:|---:|---:|---:|\n";
    const PendulumMethod& ours = res->methods.front();
    for (const PendulumMethod& m : res->methods) {
        std::string list;
        for (double r : m.r_zero_offset) list += (list.empty() ? "" : " ") + num(r, 3);
        o << "| " << m.method << " | " << list << " | " << num(min_of(m.r_zero_offset), 3) << " | "
          << num(min_of(m.r_auto_offset), 3) << " | " << num(m.period_s, 3) << " | " << pct(m.profile_error) << " | "
          << num(m.peak_speed, 1) << " | " << num(m.ms_per_frame, 2) << " |\n";
        const std::string col = m.method == "easecam (default)" ? "easecam window (default)" : m.method;
        rep.head("pendulum: worst r per half swing (v0 = 0)", col, num(min_of(m.r_zero_offset), 3));
        rep.head("pendulum: period from the speed series (truth " + num(tr.period_s, 3) + " s)", col, num(m.period_s, 3));
        rep.head("pendulum: speed profile error", col, pct(m.profile_error));
        if (&m != &ours) {
            if (min_of(m.r_zero_offset) > min_of(ours.r_zero_offset))
                rep.losses.push_back(fmt::format("pendulum: {} worst r {} > easecam {}", m.method, num(min_of(m.r_zero_offset), 4),
                                                 num(min_of(ours.r_zero_offset), 4)));
            if (m.profile_error < ours.profile_error)
                rep.losses.push_back(fmt::format("pendulum: {} profile error {} < easecam {}", m.method, pct(m.profile_error),
                                                 pct(ours.profile_error)));
            if (std::fabs(m.period_s - tr.period_s) < std::fabs(ours.period_s - tr.period_s))
                rep.losses.push_back(fmt::format("pendulum: {} period {} s closer to {} s than easecam's {} s", m.method,
                                                 num(m.period_s, 3), num(tr.period_s, 3), num(ours.period_s, 3)));
        }
    }
    const algo::TakeAnalysis& a = *res->analysis;
    o << fmt::format("\nHalf swings (frames): ");
    for (const HalfSwing& s : tr.swings) o << s.ts << ".." << s.te << " ";
    o << fmt::format("\n\neasecam's automatic analysis: offset {:.3f} px/frame, {} gesture(s) found{}; the marker was "
                     "placed at frame {}.\n\n",
                     a.offset_q8 / 256.0, a.gesture_count,
                     a.segment_found ? fmt::format(", main segment {}..{}", a.segment.ts, a.segment.te) : "", a.marker_frame);
    // Figures: three half swings against the law, and the marker track.
    algo::EngineConfig engine_cfg;
    engine_cfg.width = res->width;
    engine_cfg.height = res->height;
    const std::string json = opt.cache + "/pendulum.analysis.json";
    if (Status s = write_analysis_json(a, engine_cfg, res->fps, json); !s) {
        rep.skip("pendulum plot: " + s.error().message);
        return;
    }
    std::vector<PlotRequest> cols;
    for (std::size_t k = 0; k < tr.swings.size() && cols.size() < 3; k += std::max<std::size_t>(1, tr.swings.size() / 3)) {
        const HalfSwing& s = tr.swings[k];
        cols.push_back({json, fmt::format("pendulum half swing {}..{}", s.ts, s.te), std::make_pair(s.ts, s.te), 0.0, s.truth,
                        "pendulum law"});
    }
    if (Status s = plot_takes(cols, opt.figures + "/pendulum" + kChartExt); !s) rep.skip("pendulum plot: " + s.error().message);
    auto src = media::Y4mFileSource::open(y4m->path);
    if (src) {
        const int n = a.frames;
        if (Status s = render_track_figure(*src, a, engine_cfg, {tr.swings.front().ts, (tr.swings.front().ts + tr.swings.front().te) / 2, tr.swings.front().te, n - 3}, 300,
                                           opt.figures + "/pendulum-track.png");
            !s)
            rep.skip("pendulum track: " + s.error().message);
    }
    o << "![pendulum half swings](evaluation/pendulum" << kChartExt << ")\n\n![pendulum marker track](evaluation/pendulum-track.png)\n\n";
}

// ---- 4. real gestures ------------------------------------------------------------------------

struct ClipStats {
    double in_window = 0;    // share of moving pixels (|frame difference| > 12) inside the window
    double window_area = 0;  // the window's share of the image
};

// How much of the frame-to-frame change falls inside easecam's window, over frames ts..te: a
// check that needs no ground truth (the cameras are static, so the change is the person).
ClipStats motion_in_window(algo::FrameSource& src, const algo::TakeAnalysis& a, const algo::EngineConfig& cfg, int ts, int te) {
    int ww = 0, wh = 0;
    algo::resolve_window_size(cfg, ww, wh);
    ClipStats s;
    s.window_area = static_cast<double>(ww) * wh / (static_cast<double>(cfg.width) * cfg.height);
    std::vector<uint8_t> prev(static_cast<std::size_t>(cfg.width) * cfg.height);
    double inside = 0, total = 0;
    for (int t = std::max(ts, 0); t <= te && t + 1 < a.frames; ++t) {
        algo::GrayFrame f;
        if (!src.frame(t, f)) break;
        for (int y = 0; y < cfg.height; ++y) std::copy(f.row(y), f.row(y) + cfg.width, prev.begin() + static_cast<std::ptrdiff_t>(y) * cfg.width);
        if (!src.frame(t + 1, f)) break;
        const algo::Rect w = window_around(a.marker[static_cast<std::size_t>(t)].x_q8 / 256.0, a.marker[static_cast<std::size_t>(t)].y_q8 / 256.0,
                                           ww, wh, cfg.width, cfg.height);
        for (int y = 0; y < cfg.height; ++y)
            for (int x = 0; x < cfg.width; ++x)
                if (std::abs(int(f.at(x, y)) - int(prev[static_cast<std::size_t>(y) * cfg.width + x])) > 12) {
                    total += 1;
                    if (x >= w.x && x < w.x + w.w && y >= w.y && y < w.y + w.h) inside += 1;
                }
    }
    s.in_window = total > 0 ? inside / total : NAN;
    return s;
}

void section_clips(Report& rep, const Options& opt, algo::SpeedEngine& engine) {
    auto& o = rep.body;
    o << "## 4. Real gestures without ground truth\n\n"
         "KARD arm-gesture clips (static camera, the hand is 20-30 px) and the hand clips, at easecam's defaults "
         "(automatic marker, offset and segment). Clips larger than the engine capacity (640x480) are **downscaled by "
         "2** (2x2 area average) when converted; speeds are then in half-size pixels. Phone clips are variable-rate: "
         "speeds are per frame, not per second. For each clip: the plot (speed with rest offset and main segment, the "
         "timing curve, the parameter curve) and the marker track over four frames (yellow: the whole track; cyan: "
         "the window at that frame; red: the marker). \"Motion in window\": the share of the pixels that change by "
         "more than 12 grey levels between consecutive frames of the segment that lie inside the window (a window "
         "placed at random would catch about its area share).\n\n";
    struct Clip {
        std::string name, mp4, group;
    };
    std::vector<Clip> clips;
    const std::string kard = opt.data + "/kard-arm-gestures-subset";
    if (fs::is_directory(kard)) {
        std::vector<std::string> names;
        for (const auto& e : fs::directory_iterator(kard))
            if (e.path().extension() == ".mp4") names.push_back(e.path().stem().string());
        std::sort(names.begin(), names.end());
        for (const std::string& n : names) clips.push_back({"kard-" + n, kard + "/" + n + ".mp4", "KARD"});
    } else {
        rep.skip("KARD clips: " + kard + " absent");
    }
    for (const char* h : {"hand-video-sushensanthush-greybg", "hand-video-coderenko007-fingers", "hand-video-huytung228-wave",
                          "hand-video-lujunwang-desk", "hand-video-alimostafaradwan"}) {
        const std::string mp4 = opt.data + "/" + h + "/hand.mp4";
        if (fs::exists(mp4)) clips.push_back({std::string(h).substr(11), mp4, "hand"});
        else rep.skip(std::string("hand clip ") + h + " absent");
    }
    if (clips.empty()) {
        o << "SKIPPED: no clip found.\n\n";
        return;
    }
    o << "| clip | size | frames | offset px/frame | gestures | main segment | peak px/frame | motion in window (window area) | ms/frame |\n"
         "|---|---|---:|---:|---:|---|---:|---:|---:|\n";
    std::ostringstream figs;
    for (const Clip& c : clips) {
        std::fprintf(stderr, "easecam_eval: clip %s\n", c.name.c_str());
        auto y4m = cache_video(c.mp4, opt.cache, c.name);
        if (!y4m) {
            rep.skip(c.name + ": " + y4m.error().message);
            continue;
        }
        auto src = media::Y4mFileSource::open(y4m->path);
        if (!src) {
            rep.skip(c.name + ": " + src.error().message);
            continue;
        }
        algo::AnalysisConfig cfg;
        cfg.engine.width = y4m->width;
        cfg.engine.height = y4m->height;
        auto a = std::make_unique<algo::TakeAnalysis>();
        const auto t0 = std::chrono::steady_clock::now();
        if (algo::Status st = algo::analyse_take(engine, *src, cfg, *a); !st) {
            rep.skip(c.name + ": analysis failed: " + st.message());
            continue;
        }
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / a->frames;
        double peak = 0;
        for (int t = 0; t < a->frames; ++t)
            if (a->speed_valid[static_cast<std::size_t>(t)]) peak = std::max(peak, a->speed_q8[static_cast<std::size_t>(t)] / 256.0);
        const int ts = a->segment_found ? a->segment.ts : 2, te = a->segment_found ? a->segment.te : a->frames - 3;
        const ClipStats st = motion_in_window(*src, *a, cfg.engine, ts, te);
        o << "| " << c.name << " | " << y4m->width << "x" << y4m->height << (y4m->downscaled ? " (half)" : "") << " | "
          << a->frames << " | " << num(a->offset_q8 / 256.0, 3) << " | " << a->gesture_count << " | "
          << (a->segment_found ? fmt::format("{}..{}", a->segment.ts, a->segment.te) : "none") << " | " << num(peak, 2)
          << " | " << pct(st.in_window) << " (" << pct(st.window_area) << ") | " << num(ms, 2) << " |\n";
        const std::string json = opt.cache + "/" + c.name + ".analysis.json";
        if (Status s = write_analysis_json(*a, cfg.engine, y4m->fps, json); !s) {
            rep.skip(c.name + " plot: " + s.error().message);
            continue;
        }
        figs << "### " << c.name << "\n\n";
        if (a->segment_found) {
            const std::string chart = opt.figures + "/" + c.name + kChartExt;
            if (Status s = plot_takes({{json, c.name, std::nullopt, std::nullopt, {}, ""}}, chart); !s)
                rep.skip(c.name + " plot: " + s.error().message);
            else
                figs << "![" << c.name << "](evaluation/" << c.name << kChartExt << ")\n\n";
        } else {
            figs << "No gesture found: no timing curve to plot.\n\n";
        }
        const int placed = std::max(a->marker_frame, 2);
        const std::string png = opt.figures + "/" + c.name + "-track.png";
        std::vector<int> show{placed, ts, (ts + te) / 2, te};
        std::sort(show.begin(), show.end());
        show.erase(std::unique(show.begin(), show.end()), show.end());
        if (Status s = render_track_figure(*src, *a, cfg.engine, show, 240, png); !s)
            rep.skip(c.name + " track: " + s.error().message);
        else
            figs << "![" << c.name << " marker track](evaluation/" << c.name << "-track.png)\n\n";
    }
    o << "\n" << figs.str();
}

// ---- report ----------------------------------------------------------------------------------

std::string headline_table(const Report& rep) {
    std::ostringstream o;
    o << "| measure |";
    for (const std::string& m : method_columns()) o << " " << m << " |";
    o << "\n|---|";
    for (std::size_t i = 0; i < method_columns().size(); ++i) o << "---:|";
    o << "\n";
    for (const std::string& row : rep.headline_rows) {
        o << "| " << row << " |";
        const auto& cells = rep.headline.at(row);
        for (const std::string& m : method_columns()) {
            auto it = cells.find(m);
            o << " " << (it == cells.end() ? "–" : it->second) << " |";
        }
        o << "\n";
    }
    return o.str();
}

std::string today() {
    const std::time_t now = std::time(nullptr);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%d", std::gmtime(&now));
    return buf;
}

std::string read_file_text(const std::string& path) {
    std::ifstream f(path);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

int run(const Options& opt) {
    std::error_code ec;
    fs::create_directories(opt.cache, ec);
    fs::create_directories(opt.figures, ec);
    if (!find_program("ffmpeg")) std::fprintf(stderr, "easecam_eval: ffmpeg not found: every data set will be skipped\n");
    const bool with_peers = !opt.no_peers && peers_available();
    Report rep;
    if (!with_peers) rep.skip(opt.no_peers ? "peers: --no-peers given" : "peers: " + peers_unavailable_reason());
    test::EngineWithDense engine;
    const std::set<std::string> want(opt.sections.begin(), opt.sections.end());
    if (want.count("synthetic")) section_synthetic(rep, *engine, with_peers);
    if (want.count("flow")) section_flow(rep, opt, *engine, with_peers);
    if (want.count("pendulum")) section_pendulum(rep, opt, *engine, with_peers);
    if (want.count("clips")) section_clips(rep, opt, *engine);

    const std::string headline = headline_table(rep);
    std::ostringstream doc;
    doc << "# Evaluation on real recordings and against OpenCV's flows\n\n"
           "<!-- Generated by scripts/evaluate.sh (tests/eval/easecam_eval.cpp); edit the generator, not this file. -->\n\n"
        << "Generated " << today() << " on: " << machine_summary() << ". Data: `" << opt.data
        << "` (third-party, read-only; see each folder's SOURCE.md). Regenerate with `scripts/evaluate.sh`.\n\n"
        << "## Headline\n\n" << headline << "\n"
        << "Window: the window easecam's default analysis placed by itself; easecam window mode computes flow only "
           "there (the paper's way), so it has no whole-image figures. Peers: OpenCV's DIS at three presets and "
           "Farneback (OpenCV defaults), one thread each, fed through the same pipeline (speed_runs.h). \"–\": not "
           "applicable or not measured.\n\n";
    const std::string notes_path = std::string(EASECAM_SOURCE_DIR) + "/tests/eval/evaluation-notes.md";
    if (fs::exists(notes_path)) {
        // The notes describe the full run; say so when this one left parts out.
        if (!rep.skipped.empty())
            doc << "**This run skipped parts (see \"Skipped in this run\"); the hand-written notes below describe "
                   "the full run and may not match the tables here.**\n\n";
        doc << read_file_text(notes_path) << "\n";
    }
    doc << "## Where easecam loses\n\n";
    if (!with_peers) doc << "Not measured in this run: no peer ran (see \"Skipped in this run\").\n\n";
    else if (rep.losses.empty()) doc << "Nowhere in this run: every comparison above favours easecam.\n\n";
    else {
        doc << "Every comparison in this run where a peer beat easecam (generated, so none is left out):\n\n";
        for (const std::string& l : rep.losses) doc << "- " << l << "\n";
        doc << "\n";
    }
    doc << rep.body.str();
    doc << "## 5. The paper's table beside ours\n\n"
           "| | curves | timing r | what was measured |\n|---|---:|---|---|\n"
           "| Osa, Kinoshita, Miike 2004 (SPEC §3) | 12, by 3 first-time users | 0.74 – 0.98, mean 0.90; best gesture 0.92 "
           "accepted, 0.80 rejected | people performing a timing they had in mind, against a curve keyed by hand |\n";
    if (rep.headline.count("pendulum: worst r per half swing (v0 = 0)"))
        doc << "| easecam, pendulum (section 3) | every half swing | worst "
            << rep.headline["pendulum: worst r per half swing (v0 = 0)"]["easecam window (default)"]
            << " | a known physical motion against its law |\n";
    if (rep.headline.count("rendered gestures: worst timing r"))
        doc << "| easecam, rendered gestures (section 1) | " << synthetic_suite().size() << " | worst "
            << rep.headline["rendered gestures: worst timing r"]["easecam window (default)"]
            << " | a known rendered motion against its exact curve |\n";
    doc << "\nThe paper's r measures people: how well a first-time user's gesture matched the curve they meant, "
           "through a flow with a manual marker, offset and segment. Ours measures the instrument: how well the "
           "measured curve matches a motion that is known exactly. A perfect instrument still leaves the human "
           "part of the paper's spread; the two are not the same experiment, and ours says nothing about how "
           "well designers gesture.\n\n";
    if (!rep.skipped.empty()) {
        doc << "## Skipped in this run\n\n";
        for (const std::string& s : rep.skipped) doc << "- " << s << "\n";
        doc << "\n";
    }
    doc << "## Reproduce\n\n```sh\nscripts/evaluate.sh            # builds, converts the data into build/eval-cache, "
           "rewrites this file and its figures\n```\n";
    std::ofstream out(opt.doc);
    out << doc.str();
    if (!out) {
        std::fprintf(stderr, "easecam_eval: cannot write %s\n", opt.doc.c_str());
        return 1;
    }
    if (!opt.headline.empty()) {
        std::ofstream h(opt.headline);
        h << headline;
    }
    std::printf("%s\n%s: written (%zu comparisons lost, %zu skipped)\n", headline.c_str(), opt.doc.c_str(), rep.losses.size(),
                rep.skipped.size());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    Options opt;
    opt.data = default_data_dir(EASECAM_SOURCE_DIR);
    opt.cache = std::string(EASECAM_BUILD_DIR) + "/eval-cache";
    CLI::App app{"easecam_eval: regenerate docs/evaluation.md and its figures from ../shared/data"};
    app.add_option("--data", opt.data, "Folder of the third-party data (read-only; default $EASECAM_DATA or ../shared/data)")->capture_default_str();
    app.add_option("--cache", opt.cache, "Folder for converted Y4M files (outside the repository)")->capture_default_str();
    app.add_option("--doc", opt.doc, "The report to write")->capture_default_str();
    app.add_option("--figures", opt.figures, "Folder for the report's figures")->capture_default_str();
    app.add_option("--headline", opt.headline, "Also write the headline table (Markdown) to this file");
    app.add_option("--sections", opt.sections, "Sections to run: synthetic flow pendulum clips")->capture_default_str();
    app.add_option("--reps", opt.reps, "Timing repetitions (medians reported)")->capture_default_str()->check(CLI::Range(1, 50));
    app.add_flag("--no-peers", opt.no_peers, "Leave out the OpenCV peers");
    CLI11_PARSE(app, argc, argv);
    return run(opt);
}
