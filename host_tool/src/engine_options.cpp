#include "engine_options.h"

#include <cmath>
#include <cstdlib>

#include "easecam/algo/fixed_point.h"
#include "host_io.h"

namespace easecam::host {

namespace {

int32_t to_q8(double v) { return static_cast<int32_t>(std::lround(v * algo::kOneQ8)); }

bool parse_double(const std::string& s, double& out) {
    if (s.empty()) return false;
    char* end = nullptr;
    out = std::strtod(s.c_str(), &end);
    return end && *end == '\0' && std::isfinite(out);
}

}  // namespace

bool parse_dims(const std::string& s, int* out, int count) {
    std::size_t pos = 0;
    for (int i = 0; i < count; ++i) {
        std::size_t end = s.find_first_of("x,", pos);
        if (i == count - 1) end = s.size();
        if (end == std::string::npos || end == pos) return false;
        const std::string part = s.substr(pos, end - pos);
        char* e = nullptr;
        const long v = std::strtol(part.c_str(), &e, 10);
        if (!e || *e != '\0' || v <= 0 || v > 100000) return false;
        out[i] = static_cast<int>(v);
        pos = end + 1;
    }
    return true;
}

void add_engine_options(CLI::App& cmd, EngineOptions& o) {
    cmd.add_option("--ts", o.ts, "First frame of the segment (0-based); needs --te")->check(non_negative_number());
    cmd.add_option("--te", o.te, "Last frame of the segment; needs --ts")->check(non_negative_number());
    cmd.add_option("--offset", o.offset, "Rest offset v0: 'auto' or a speed in px/frame")
        ->default_str("auto");
    cmd.add_option("--marker", o.marker, "Start the marker at X,Y (pixels) instead of placing it automatically");
    cmd.add_option("--window", o.window, "Speed window WxH in pixels (default: 0.3 x width, square)");
    cmd.add_option("--nbhd", o.nbhd, "Flow neighbourhood LxMxN (odd L, M up to 9; N = 3 or 5); default 5x5x5");
    cmd.add_option("--levels", o.levels, "Pyramid levels (0 = automatic)")->check(CLI::Range(0, 6));
    cmd.add_option("--speed-cell", o.speed_cell, "Speed sample cell in pixels (0 = automatic, 1 = per pixel)")
        ->check(CLI::Range(0, 64));
    cmd.add_flag("--full-frame", o.full_frame, "Compute the flow over the whole frame, not just the window");
    cmd.add_option("--illumination", o.illumination,
                   "Brightness model: none, uniform (the paper's w) or affine (w varying across the neighbourhood)");
    cmd.add_flag("--no-illumination", o.no_illumination, "Same as --illumination none (for comparison)");
    cmd.add_option("--flow", o.flow,
                   "Where the flow estimator is solved: patch (once per speed cell and coarse patch) or dense "
                   "(at every pixel, the reference)")
        ->capture_default_str();
    cmd.add_option("--threads", o.threads,
                   "Threads for the flow (0 = one per core, up to 4); the result is the same for any count")
        ->capture_default_str()
        ->check(CLI::Range(0, 16));
}

Expected<algo::AnalysisConfig> make_analysis_config(const EngineOptions& o, int width, int height) {
    algo::AnalysisConfig c;
    c.engine.width = width;
    c.engine.height = height;
    c.engine.flow.levels = o.levels;
    if (o.illumination == "none" || o.no_illumination) c.engine.flow.illumination = algo::Illumination::kNone;
    else if (o.illumination == "uniform") c.engine.flow.illumination = algo::Illumination::kUniform;
    else if (o.illumination == "affine") c.engine.flow.illumination = algo::Illumination::kAffine;
    else return make_error("--illumination must be none, uniform or affine, not '" + o.illumination + "'");
    if (o.flow == "patch") c.engine.flow.evaluation = algo::FlowEvaluation::kPatch;
    else if (o.flow == "dense") c.engine.flow.evaluation = algo::FlowEvaluation::kDense;
    else return make_error("--flow must be patch or dense, not '" + o.flow + "'");
    c.engine.tracker.mode = o.full_frame ? algo::RegionMode::kFullFrame : algo::RegionMode::kWindow;
    c.engine.tracker.speed_cell = o.speed_cell;
    if (o.ts.has_value() != o.te.has_value()) return make_error("--ts and --te go together");
    if (o.ts) {
        if (*o.te <= *o.ts) return make_error("--te must be greater than --ts");
        c.segment_given = true;
        c.segment = {*o.ts, *o.te};
    }
    if (o.offset != "auto") {
        double v = 0;
        if (!parse_double(o.offset, v) || v < 0 || v > 1000)
            return make_error("--offset must be 'auto' or a non-negative speed in px/frame, not '" + o.offset + "'");
        c.offset_given = true;
        c.offset_q8 = to_q8(v);
    }
    if (!o.marker.empty()) {
        const std::size_t comma = o.marker.find(',');
        double x = 0, y = 0;
        if (comma == std::string::npos || !parse_double(o.marker.substr(0, comma), x) ||
            !parse_double(o.marker.substr(comma + 1), y))
            return make_error("--marker must be X,Y in pixels, not '" + o.marker + "'");
        // Checked before the fixed-point conversion, which wraps past 2^23 pixels (16777296 -> 80).
        if (x < 0 || y < 0 || x > width - 1 || y > height - 1)
            return make_error("--marker " + o.marker + " is outside the " + std::to_string(width) + "x" +
                              std::to_string(height) + " frame (X 0.." + std::to_string(width - 1) + ", Y 0.." +
                              std::to_string(height - 1) + ")");
        c.engine.tracker.marker_given = true;
        c.engine.tracker.marker = {to_q8(x), to_q8(y)};
    }
    if (!o.window.empty()) {
        int wh[2];
        if (!parse_dims(o.window, wh, 2)) return make_error("--window must be WxH, not '" + o.window + "'");
        c.engine.tracker.window_w = wh[0];
        c.engine.tracker.window_h = wh[1];
    }
    if (!o.nbhd.empty()) {
        int lmn[3];
        if (!parse_dims(o.nbhd, lmn, 3)) return make_error("--nbhd must be LxMxN, not '" + o.nbhd + "'");
        c.engine.flow.nbhd_l = lmn[0];
        c.engine.flow.nbhd_m = lmn[1];
        c.engine.flow.nbhd_n = lmn[2];
    }
    if (algo::Status s = algo::validate(c.engine); !s) return make_error(s.message());
    return c;
}

}  // namespace easecam::host
