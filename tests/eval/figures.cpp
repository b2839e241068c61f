#include "eval/figures.h"

#include <cairo.h>

#include <algorithm>
#include <fstream>
#include <memory>

#include <fmt/format.h>

#include "curve_apply.h"
#include "curve_compare.h"
#include "curve_options.h"
#include "easecam/common/analysis_json.h"
#include "eval/dense_flow.h"
#include "plot.h"
#include "take_input.h"

namespace easecam::eval {

Status write_analysis_json(const algo::TakeAnalysis& analysis, const algo::EngineConfig& engine, double fps,
                           const std::string& json_path) {
    std::ofstream f(json_path);
    f << analysis_to_json(analysis, engine, StreamFacts{fps, engine.width, engine.height}).dump() << "\n";
    if (!f) return make_error("cannot write " + json_path);
    return {};
}

Status plot_takes(const std::vector<PlotRequest>& requests, const std::string& path) {
    std::vector<host::PlotColumn> columns;
    for (const PlotRequest& r : requests) {
        host::PlotColumn col;
        auto take = host::load_take(r.analysis_json);
        if (!take) return take.error();
        col.take = std::move(*take);
        col.take.name = r.title;
        host::CurveChoices choices;
        if (r.segment) {
            choices.ts = r.segment->first;
            choices.te = r.segment->second;
        }
        if (r.segment || r.offset) choices.offset = fmt::format("{}", r.offset.value_or(col.take.offset_px_per_frame));
        auto curve = host::derive_curve(col.take, choices);
        if (!curve) return make_error(r.analysis_json + ": " + curve.error().message);
        col.curve = std::move(*curve);
        auto param = host::apply_timing(col.curve.p, host::KeyValues{{0}, {1}}, col.curve.fps, 0);
        if (!param) return param.error();
        col.parameter = std::move(*param);
        if (!r.reference.empty()) {
            col.reference = r.reference;
            col.reference_name = r.reference_name;
            auto c = host::compare_curves(col.curve.p, r.reference, host::Alignment::start);
            if (c) col.comparison = *c;
        }
        columns.push_back(std::move(col));
    }
    return host::render_plot(columns, path);
}

Status render_track_figure(algo::FrameSource& source, const algo::TakeAnalysis& a, const algo::EngineConfig& engine,
                           const std::vector<int>& show, int panel_width, const std::string& png_path) {
    if (show.empty()) return make_error("no frames to show");
    const double scale = static_cast<double>(panel_width) / engine.width;
    const int panel_h = static_cast<int>(engine.height * scale + 0.5), label_h = 18, gap = 6;
    const int width = static_cast<int>(show.size()) * (panel_width + gap) - gap;
    using Surface = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
    Surface out(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, panel_h + label_h), &cairo_surface_destroy);
    std::unique_ptr<cairo_t, decltype(&cairo_destroy)> cr(cairo_create(out.get()), &cairo_destroy);
    cairo_set_source_rgb(cr.get(), 1, 1, 1);
    cairo_paint(cr.get());
    int ww = 0, wh = 0;
    algo::resolve_window_size(engine, ww, wh);
    for (std::size_t k = 0; k < show.size(); ++k) {
        const int t = std::clamp(show[k], 0, a.frames - 1);
        algo::GrayFrame f;
        if (!source.frame(t, f)) return make_error("cannot read frame " + std::to_string(t));
        Surface img(cairo_image_surface_create(CAIRO_FORMAT_RGB24, f.width, f.height), &cairo_surface_destroy);
        cairo_surface_flush(img.get());
        unsigned char* data = cairo_image_surface_get_data(img.get());
        const int stride = cairo_image_surface_get_stride(img.get());
        for (int y = 0; y < f.height; ++y) {
            auto* row = reinterpret_cast<uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
            for (int x = 0; x < f.width; ++x) {
                const uint32_t g = f.at(x, y);
                row[x] = (g << 16) | (g << 8) | g;
            }
        }
        cairo_surface_mark_dirty(img.get());
        const double left = static_cast<double>(k) * (panel_width + gap);
        cairo_save(cr.get());
        cairo_translate(cr.get(), left, label_h);
        cairo_scale(cr.get(), scale, scale);
        cairo_set_source_surface(cr.get(), img.get(), 0, 0);
        cairo_pattern_set_filter(cairo_get_source(cr.get()), CAIRO_FILTER_GOOD);
        cairo_paint(cr.get());
        // The whole track (yellow), the window at t (cyan) and the marker (red cross).
        cairo_set_line_width(cr.get(), 1.5 / scale);
        cairo_set_source_rgba(cr.get(), 1, 0.85, 0.1, 0.8);
        for (int s = 0; s < a.frames; ++s) {
            const double x = a.marker[static_cast<std::size_t>(s)].x_q8 / 256.0, y = a.marker[static_cast<std::size_t>(s)].y_q8 / 256.0;
            if (s == 0) cairo_move_to(cr.get(), x, y);
            else cairo_line_to(cr.get(), x, y);
        }
        cairo_stroke(cr.get());
        const double mx = a.marker[static_cast<std::size_t>(t)].x_q8 / 256.0, my = a.marker[static_cast<std::size_t>(t)].y_q8 / 256.0;
        const algo::Rect w = window_around(mx, my, ww, wh, engine.width, engine.height);
        cairo_set_line_width(cr.get(), 2.0 / scale);
        cairo_set_source_rgb(cr.get(), 0.1, 0.9, 1.0);
        cairo_rectangle(cr.get(), w.x, w.y, w.w, w.h);
        cairo_stroke(cr.get());
        const double arm = 6 / scale;
        cairo_set_source_rgb(cr.get(), 1, 0.15, 0.1);
        cairo_move_to(cr.get(), mx - arm, my);
        cairo_line_to(cr.get(), mx + arm, my);
        cairo_move_to(cr.get(), mx, my - arm);
        cairo_line_to(cr.get(), mx, my + arm);
        cairo_stroke(cr.get());
        cairo_restore(cr.get());
        cairo_set_source_rgb(cr.get(), 0.1, 0.1, 0.12);
        cairo_select_font_face(cr.get(), "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
        cairo_set_font_size(cr.get(), 12);
        cairo_move_to(cr.get(), left + 2, 13);
        const double v = a.speed_valid[static_cast<std::size_t>(t)] ? a.speed_q8[static_cast<std::size_t>(t)] / 256.0 : 0;
        cairo_show_text(cr.get(), fmt::format("frame {}  v = {:.2f} px/frame", t, v).c_str());
    }
    if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS) return make_error("drawing the track figure failed");
    if (cairo_surface_write_to_png(out.get(), png_path.c_str()) != CAIRO_STATUS_SUCCESS)
        return make_error(png_path + ": cannot write the PNG");
    return {};
}

}  // namespace easecam::eval
