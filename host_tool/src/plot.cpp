#include "plot.h"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <functional>
#include <memory>

namespace easecam::host {

namespace {

constexpr double kColumnWidth = 520, kRowHeight = 300, kMarginLeft = 70, kMarginRight = 20,
                 kMarginTop = 44, kMarginBottom = 48, kHeader = 36;

struct Rgb {
    double r, g, b;
};
constexpr Rgb kInk{0.1, 0.1, 0.12}, kGrid{0.88, 0.88, 0.9}, kSpeed{0.12, 0.35, 0.7}, kOffset{0.85, 0.35, 0.1},
    kSegment{0.95, 0.85, 0.4}, kTiming{0.15, 0.5, 0.25}, kReference{0.75, 0.15, 0.45}, kParam{0.35, 0.2, 0.6};

using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
using ContextPtr = std::unique_ptr<cairo_t, decltype(&cairo_destroy)>;

void colour(cairo_t* cr, Rgb c, double alpha = 1) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

// Round tick step giving about `n` ticks over `span`.
double tick_step(double span, int n) {
    if (!(span > 0)) return 1;
    const double raw = span / n;
    const double mag = std::pow(10, std::floor(std::log10(raw)));
    for (const double m : {1.0, 2.0, 5.0, 10.0})
        if (raw <= m * mag) return m * mag;
    return 10 * mag;
}

std::string tick_label(double v, double step) {
    if (std::abs(v) < step * 1e-6) v = 0;  // no "-0.0" from accumulated steps
    const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
    std::string s = fmt::format("{:.{}f}", v, decimals);
    return s == "-0" ? "0" : s;
}

void text(cairo_t* cr, double x, double y, const std::string& s, double size, double align_x = 0,
          bool bold = false, double angle = 0) {
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, size);
    cairo_text_extents_t ext;
    cairo_text_extents(cr, s.c_str(), &ext);
    cairo_save(cr);
    cairo_translate(cr, x, y);
    cairo_rotate(cr, angle);
    cairo_move_to(cr, -ext.width * align_x - ext.x_bearing, 0);
    cairo_show_text(cr, s.c_str());
    cairo_restore(cr);
}

// One chart: data range to a pixel box, with grid, ticks and axis titles.
struct Chart {
    double x0, y0, w, h;          // pixel box of the plotting area
    double xmin, xmax, ymin, ymax;
    double px(double x) const { return x0 + (x - xmin) / (xmax - xmin) * w; }
    double py(double y) const { return y0 + h - (y - ymin) / (ymax - ymin) * h; }
};

Chart frame_chart(cairo_t* cr, double left, double top, double xmin, double xmax, double ymin, double ymax,
                  const std::string& title, const std::string& xlabel, const std::string& ylabel) {
    if (!(xmax > xmin)) xmax = xmin + 1;
    if (!(ymax > ymin)) ymax = ymin + 1;
    Chart c{left + kMarginLeft, top + kMarginTop, kColumnWidth - kMarginLeft - kMarginRight,
            kRowHeight - kMarginTop - kMarginBottom, xmin, xmax, ymin, ymax};
    cairo_set_line_width(cr, 1);
    const double xs = tick_step(xmax - xmin, 6), ys = tick_step(ymax - ymin, 6);
    for (double x = std::ceil(xmin / xs) * xs; x <= xmax + xs * 1e-6; x += xs) {
        colour(cr, kGrid);
        cairo_move_to(cr, c.px(x), c.y0);
        cairo_line_to(cr, c.px(x), c.y0 + c.h);
        cairo_stroke(cr);
        colour(cr, kInk);
        text(cr, c.px(x), c.y0 + c.h + 15, tick_label(x, xs), 10, 0.5);
    }
    for (double y = std::ceil(ymin / ys) * ys; y <= ymax + ys * 1e-6; y += ys) {
        colour(cr, kGrid);
        cairo_move_to(cr, c.x0, c.py(y));
        cairo_line_to(cr, c.x0 + c.w, c.py(y));
        cairo_stroke(cr);
        colour(cr, kInk);
        text(cr, c.x0 - 6, c.py(y) + 3.5, tick_label(y, ys), 10, 1);
    }
    colour(cr, kInk);
    cairo_rectangle(cr, c.x0, c.y0, c.w, c.h);
    cairo_stroke(cr);
    text(cr, left + kMarginLeft, top + kMarginTop - 12, title, 13, 0, true);
    text(cr, c.x0 + c.w / 2, c.y0 + c.h + 34, xlabel, 11, 0.5);
    text(cr, left + 16, c.y0 + c.h / 2, ylabel, 11, 0.5, false, -M_PI / 2);
    return c;
}

void polyline(cairo_t* cr, const Chart& c, const std::vector<std::pair<double, double>>& pts, Rgb col,
              double width, bool dashed = false) {
    if (pts.empty()) return;
    colour(cr, col);
    cairo_set_line_width(cr, width);
    if (dashed) {
        const double dash[] = {6, 4};
        cairo_set_dash(cr, dash, 2, 0);
    }
    bool pen_down = false;
    for (const auto& [x, y] : pts) {
        if (!std::isfinite(y)) {
            pen_down = false;
            continue;
        }
        if (pen_down) cairo_line_to(cr, c.px(x), c.py(y));
        else cairo_move_to(cr, c.px(x), c.py(y));
        pen_down = true;
    }
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
}

void legend(cairo_t* cr, const Chart& c, int row, const std::string& label, Rgb col, bool dashed = false) {
    const double x = c.x0 + c.w - 170, y = c.y0 + 14 + row * 15;
    polyline(cr, Chart{x, y - 4, 20, 1, 0, 1, 0, 1}, {{0, 0}, {1, 0}}, col, 2, dashed);
    colour(cr, kInk);
    text(cr, x + 26, y, label, 10);
}

void speed_chart(cairo_t* cr, double left, double top, const PlotColumn& col) {
    const TakeInput& t = col.take;
    if (!t.has_speed()) {
        const Chart c = frame_chart(cr, left, top, 0, 1, 0, 1, "Speed", "video frame", "speed (px/frame)");
        colour(cr, kInk);
        text(cr, c.x0 + c.w / 2, c.y0 + c.h / 2, "no speed series: " + t.name + " is a curve file", 11, 0.5);
        return;
    }
    double vmax = 0;
    for (const auto& v : t.speed_px_per_frame)
        if (v) vmax = std::max(vmax, *v);
    const Chart c = frame_chart(cr, left, top, 0, std::max(1, t.frames - 1), 0, vmax * 1.08 + 1e-9,
                                "Speed v(t) at " + fmt::format("{:g}", t.fps) + " fps", "video frame t",
                                "speed (px/frame)");
    // Every gesture the analysis found, faintly; the segment used is drawn over it below.
    for (const FrameSpan& g : t.gestures) {
        colour(cr, kGrid, 0.7);
        cairo_rectangle(cr, c.px(g.ts), c.y0, c.px(g.te) - c.px(g.ts), c.h);
        cairo_fill(cr);
    }
    if (col.curve.segment) {
        colour(cr, kSegment, 0.45);
        cairo_rectangle(cr, c.px(col.curve.segment->ts), c.y0, c.px(col.curve.segment->te) - c.px(col.curve.segment->ts),
                        c.h);
        cairo_fill(cr);
        colour(cr, kInk);
        text(cr, c.px(col.curve.segment->ts) + 3, c.y0 + 12,
             fmt::format("segment {}..{}", col.curve.segment->ts, col.curve.segment->te), 10);
    }
    std::vector<std::pair<double, double>> pts;
    for (int i = 0; i < t.frames; ++i) {
        const auto& v = t.speed_px_per_frame[static_cast<std::size_t>(i)];
        pts.emplace_back(i, v ? *v : NAN);
    }
    polyline(cr, c, pts, kSpeed, 1.6);
    polyline(cr, c, {{0, col.curve.offset_px_per_frame}, {t.frames - 1, col.curve.offset_px_per_frame}}, kOffset, 1.4,
             true);
    legend(cr, c, 0, "speed v(t)", kSpeed);
    legend(cr, c, 1, fmt::format("rest offset {:.2f}", col.curve.offset_px_per_frame), kOffset, true);
    if (t.gestures.size() > 1) {
        colour(cr, kInk);
        text(cr, c.x0 + c.w - 144, c.y0 + 14 + 2 * 15, fmt::format("{} gestures found (grey)", t.gestures.size()), 10);
    }
}

void timing_chart(cairo_t* cr, double left, double top, const PlotColumn& col) {
    const TimingCurve& p = col.curve.p;
    double pmax = *std::max_element(p.begin(), p.end());
    std::size_t n = p.size();
    int ref_offset = 0;  // where the reference's first frame sits on our axis (alignment)
    if (col.reference) {
        pmax = std::max(pmax, *std::max_element(col.reference->begin(), col.reference->end()));
        n = std::max(n, col.reference->size());
        if (col.comparison && col.comparison->alignment == Alignment::end)
            ref_offset = static_cast<int>(p.size()) - static_cast<int>(col.reference->size());
    }
    std::string title = fmt::format("Timing curve p(i), {} frames", p.size());
    if (col.comparison) title += fmt::format("   r = {:.3f}", col.comparison->r);
    const Chart c = frame_chart(cr, left, top, std::min(0, ref_offset), static_cast<double>(n), 0, pmax * 1.1 + 1e-12,
                                title, "frame i of the move", "fraction of the move per frame");
    // p(i) is the move made between frames i-1 and i: drawn as steps.
    std::vector<std::pair<double, double>> steps;
    for (std::size_t i = 0; i < p.size(); ++i) {
        steps.emplace_back(static_cast<double>(i), p[i]);
        steps.emplace_back(static_cast<double>(i + 1), p[i]);
    }
    polyline(cr, c, steps, kTiming, 1.8);
    const std::string smoothing = col.curve.derivation.value("smoothing", std::string("none"));
    legend(cr, c, 0, smoothing == "none" ? "p(i)" : "p(i), " + smoothing, kTiming);
    if (col.reference) {
        std::vector<std::pair<double, double>> ref;
        for (std::size_t i = 0; i < col.reference->size(); ++i) {
            ref.emplace_back(static_cast<double>(ref_offset) + static_cast<double>(i), (*col.reference)[i]);
            ref.emplace_back(static_cast<double>(ref_offset) + static_cast<double>(i + 1), (*col.reference)[i]);
        }
        polyline(cr, c, ref, kReference, 1.4, true);
        legend(cr, c, 1, "reference " + col.reference_name, kReference, true);
    }
}

void parameter_chart(cairo_t* cr, double left, double top, const PlotColumn& col) {
    const ParameterCurve& pc = col.parameter;
    double lo = 0, hi = 0;
    bool first = true;
    for (const auto& row : pc.values)
        for (double v : row) {
            lo = first ? v : std::min(lo, v);
            hi = first ? v : std::max(hi, v);
            first = false;
        }
    const double pad = (hi - lo) * 0.06 + 1e-9;
    const Chart c = frame_chart(cr, left, top, pc.frame(0), pc.frame(pc.frames()), lo - pad, hi + pad,
                                fmt::format("Parameter curve (eq. 4) at {:g} fps", pc.fps), "scene frame",
                                "keyed value");
    static const Rgb kChannel[3] = {kParam, kSpeed, kOffset};
    for (int ch = 0; ch < pc.channels(); ++ch) {
        std::vector<std::pair<double, double>> pts;
        for (int k = 0; k < pc.samples(); ++k)
            pts.emplace_back(pc.frame(k), pc.values[static_cast<std::size_t>(k)][static_cast<std::size_t>(ch)]);
        polyline(cr, c, pts, kChannel[ch % 3], 1.8);
        legend(cr, c, ch,
               fmt::format("{:g} -> {:g}", pc.keys.from[static_cast<std::size_t>(ch)], pc.keys.to[static_cast<std::size_t>(ch)]),
               kChannel[ch % 3]);
    }
}

}  // namespace

Status render_plot(const std::vector<PlotColumn>& columns, const std::string& path) {
    if (columns.empty()) return make_error("nothing to plot");
    const std::string ext = std::filesystem::path(path).extension().string();
    if (ext != ".svg" && ext != ".png") return make_error(path + ": the plot file must end in .svg or .png");
    const double width = kColumnWidth * static_cast<double>(columns.size());
    const double height = kHeader + 3 * kRowHeight;
    SurfacePtr surface(ext == ".svg" ? cairo_svg_surface_create(path.c_str(), width, height)
                                     : cairo_image_surface_create(CAIRO_FORMAT_ARGB32, static_cast<int>(width),
                                                                  static_cast<int>(height)),
                       &cairo_surface_destroy);
    if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
        return make_error(path + ": cannot create (" + cairo_status_to_string(cairo_surface_status(surface.get())) + ")");
    {
        ContextPtr cr(cairo_create(surface.get()), &cairo_destroy);
        cairo_set_source_rgb(cr.get(), 1, 1, 1);
        cairo_paint(cr.get());
        for (std::size_t i = 0; i < columns.size(); ++i) {
            const double left = kColumnWidth * static_cast<double>(i);
            const PlotColumn& col = columns[i];
            colour(cr.get(), kInk);
            text(cr.get(), left + kColumnWidth / 2, 24,
                 col.take.name + "  (" + col.curve.derivation.value("source_kind", std::string("take")) + ")", 15, 0.5,
                 true);
            speed_chart(cr.get(), left, kHeader, col);
            timing_chart(cr.get(), left, kHeader + kRowHeight, col);
            parameter_chart(cr.get(), left, kHeader + 2 * kRowHeight, col);
        }
        if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS)
            return make_error(std::string("drawing failed: ") + cairo_status_to_string(cairo_status(cr.get())));
    }
    if (ext == ".png") {
        if (cairo_surface_write_to_png(surface.get(), path.c_str()) != CAIRO_STATUS_SUCCESS)
            return make_error(path + ": cannot write the PNG");
    } else {
        cairo_surface_finish(surface.get());
        if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
            return make_error(path + ": cannot write the SVG");
    }
    return {};
}

}  // namespace easecam::host
