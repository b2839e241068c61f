#include "curve_options.h"

#include <charconv>
#include <cmath>
#include <fmt/format.h>

#include "host_io.h"
#include "take_timing.h"

namespace easecam::host {

namespace {

std::string limits_note() { return "(docs/cli.md, \"Limits\")"; }

Error fps_above_limit(const std::string& what, double fps) {
    return make_error(fmt::format("{} {:g} fps is above the limit of {:g} fps {}", what, fps, kMaxSceneFps,
                                  limits_note()));
}

}  // namespace

Expected<double> parse_frame_rate(const std::string& text, const std::string& what) {
    const auto number = [](std::string_view s, double& out) {
        const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
        return !s.empty() && ec == std::errc{} && ptr == s.data() + s.size();
    };
    const std::size_t slash = text.find('/');
    double fps = 0, num = 0, den = 0;
    if (slash == std::string::npos) {
        if (!number(text, fps))
            return make_error(what + " '" + text + "' is not a number (e.g. 24, 29.97 or 30000/1001)");
    } else {
        if (!number(std::string_view(text).substr(0, slash), num) || !number(std::string_view(text).substr(slash + 1), den))
            return make_error(what + " '" + text + "' is not a ratio of two numbers (e.g. 30000/1001)");
        fps = num / den;
    }
    if (std::isnan(fps)) return make_error(what + " '" + text + "' is not a number (e.g. 24, 29.97 or 30000/1001)");
    if (!(fps > 0) || std::isinf(fps)) return make_error(what + " '" + text + "' must be a positive, finite frame rate");
    if (fps > kMaxSceneFps) return fps_above_limit(what, fps);
    return fps;
}

void add_curve_options(CLI::App& cmd, CurveChoices& c) {
    cmd.add_option("--offset", c.offset,
                   "Rest offset v0 in px/frame, or 'auto' (algo's estimate); default: the take's own")
        ->group("Curve");
    cmd.add_option("--ts", c.ts, "Segment start frame (video frames; needs --te)")->group("Curve");
    cmd.add_option("--te", c.te, "Segment end frame (video frames; needs --ts)")->group("Curve");
    cmd.add_option("--gesture", c.gesture, "Use the N-th gesture of the take (1-based)")
        ->check(positive_number())
        ->group("Curve");
    cmd.add_option("--smooth", c.smooth, "Smoothing of p: none, binomial, binomial:N (N passes of [1 2 1]/4)")
        ->capture_default_str()
        ->group("Curve");
    cmd.add_option("--frames", c.frames, "Retime to F frames (default: the gesture's own length)")
        ->check(positive_number())
        ->group("Curve");
    cmd.add_option("--retime", c.retime,
                   "How --frames changes the length: resample (keep the shape), pad-start or pad-end "
                   "(the paper's zero frames before/after the move)")
        ->check(CLI::IsMember({"resample", "pad-start", "pad-end"}))
        ->capture_default_str()
        ->group("Curve");
    cmd.add_option_function<std::string>(
           "--fps",
           [&c](const std::string& text) {
               auto fps = parse_frame_rate(text, "--fps");
               if (!fps) throw CLI::ValidationError(fps.error().message);
               c.fps = *fps;
           },
           "Scene frame rate, e.g. 24, 29.97 or 30000/1001 (default: the take's)")
        ->type_name("FPS")
        ->group("Curve");
}

Expected<DerivedCurve> derive_curve(const TakeInput& take, const CurveChoices& c) {
    using nlohmann::json;
    DerivedCurve d;
    d.name = take.name;
    d.segment = take.segment;
    d.offset_px_per_frame = take.offset_px_per_frame;
    json deriv;
    deriv["source"] = take.path;
    deriv["source_kind"] = take.kind == TakeInput::Kind::curve ? "curve" : "take";
    if (take.kind == TakeInput::Kind::curve && !take.derivation.is_null()) deriv["source_derivation"] = take.derivation;

    if (c.ts.has_value() != c.te.has_value()) return make_error("--ts and --te go together");
    if (c.ts && c.gesture) return make_error("give either --ts/--te or --gesture, not both");
    const bool recompute = c.offset || c.ts || c.gesture;
    if (recompute) {
        std::optional<FrameSpan> seg;
        if (c.ts) seg = FrameSpan{*c.ts, *c.te};
        auto r = recompute_timing(take, c.offset, seg, c.gesture);
        if (!r) return r.error();
        d.p = std::move(r->p);
        d.segment = r->segment;
        d.offset_px_per_frame = r->offset_px_per_frame;
        deriv["recomputed"] = true;
        deriv["offset_auto"] = r->offset_automatic;
    } else {
        if (take.timing.empty())
            return make_error(take.path + ": the take has no timing curve (no gesture found); give --ts/--te");
        d.p = take.timing;
        deriv["recomputed"] = false;
    }
    if (take.kind == TakeInput::Kind::analysis) {
        deriv["offset_px_per_frame"] = d.offset_px_per_frame;
        deriv["segment"] = d.segment ? json{{"ts", d.segment->ts}, {"te", d.segment->te}} : json();
    }
    d.source_frames = static_cast<int>(d.p.size());

    auto smoothing = parse_smoothing(c.smooth);
    if (!smoothing) return smoothing.error();
    d.p = smooth(d.p, *smoothing);
    deriv["smoothing"] = describe(*smoothing);

    const double take_fps = take.fps > 0 ? take.fps : 0;
    d.fps = c.fps ? *c.fps : take_fps;
    if (!(d.fps > 0)) return make_error(take.path + ": the curve has no frame rate; give --fps");
    if (d.fps > kMaxSceneFps) return fps_above_limit(take.path + ": the take's frame rate", d.fps);
    // The length as a double first: a rate far from the take's must not wrap an int.
    double target = d.source_frames;
    if (c.frames) target = *c.frames;
    else if (c.fps && take_fps > 0 && std::abs(*c.fps - take_fps) > 1e-9)
        target = std::max(1.0, std::round(d.source_frames * *c.fps / take_fps));
    if (target > kMaxCurveFrames)
        return make_error(fmt::format("a curve of {:.0f} frames{} is above the limit of {} frames {}", target,
                                      c.frames ? " (--frames)" : c.fps ? " (the take's length at --fps)" : " (the take's own)",
                                      kMaxCurveFrames,
                                      limits_note()));
    const int frames = static_cast<int>(target);
    if (frames != d.source_frames) {
        if (c.retime == "resample") {
            d.p = retime(d.p, frames);
        } else {
            auto padded = pad_zeros(d.p, frames, c.retime == "pad-start" ? PadSide::start : PadSide::end);
            if (!padded) return padded.error();
            d.p = std::move(*padded);
        }
    }
    deriv["retime"] = frames == d.source_frames ? "none" : c.retime;
    deriv["source_frames"] = d.source_frames;
    deriv["frames"] = d.p.size();
    deriv["take_fps"] = take_fps;
    deriv["fps"] = d.fps;
    if (auto st = check_timing_curve(d.p, 1e-6); !st) return st.error();
    d.derivation = std::move(deriv);
    return d;
}

std::optional<DerivedCurve> load_and_derive(const std::string& command, const std::string& take_arg,
                                            const std::string& library, const CurveChoices& choices,
                                            TakeInput* take_out) {
    auto take = load_take(take_arg, library);
    if (!take) {
        report_error(command, take.error().message);
        return std::nullopt;
    }
    auto derived = derive_curve(*take, choices);
    if (!derived) {
        report_error(command, derived.error().message);
        return std::nullopt;
    }
    if (take_out) *take_out = std::move(*take);
    return std::move(*derived);
}

}  // namespace easecam::host
