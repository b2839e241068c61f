#include "export_file.h"

#include <algorithm>
#include <cstdio>

#include "command_line.h"

namespace easecam::host {

std::string unknown_format_message(const std::string& name) {
    std::vector<std::string> names;
    for (const ExportFormat& f : export_formats()) names.push_back(f.name);
    std::string text = "unknown --format '" + name + "'";
    const std::vector<std::string> close = closest_names(name, names);
    for (std::size_t i = 0; i < close.size(); ++i)
        text += (i == 0 ? "; did you mean '" : "' or '") + close[i] + (i + 1 == close.size() ? "'?" : "");
    return text + " (see --list-formats)";
}

Expected<RenderedExport> render_take_export(const TakeInput& take, const ExportOptions& o) {
    RenderedExport out;
    out.format = find_format(o.format);
    if (!out.format) return make_error(unknown_format_message(o.format));
    // What the command line's own checks refuse before a callback runs, for callers without them.
    if (o.apply.keys != "baked" && o.apply.keys != "fit" && o.apply.keys != "eased")
        return make_error("--keys '" + o.apply.keys + "' is not one of baked, fit, eased");
    if (!(o.apply.tolerance > 0))
        return make_error("--tolerance must be a number above 0");
    if (o.choices.retime != "resample" && o.choices.retime != "pad-start" && o.choices.retime != "pad-end")
        return make_error("--retime '" + o.choices.retime + "' is not one of resample, pad-start, pad-end");
    const std::vector<std::string>& units = maya_linear_units();
    if (o.maya_linear_unit != "scene" && std::find(units.begin(), units.end(), o.maya_linear_unit) == units.end())
        return make_error("--maya-linear-unit '" + o.maya_linear_unit + "' is not scene or a Maya linear unit");
    auto derived = derive_curve(take, o.choices);
    if (!derived) return derived.error();
    out.curve = std::move(*derived);
    auto req = build_request(out.curve, o.apply, out.format->name,
                             out.format->eased_handles.value_or(HandleLength::free));
    if (!req) return req.error();
    out.request = std::move(*req);
    int w = 0, h = 0;
    if (std::sscanf(o.ae_size.c_str(), "%dx%d", &w, &h) != 2 || w <= 0 || h <= 0)
        return make_error("--ae-size '" + o.ae_size + "' is not WxH");
    out.request.ae_width = w;
    out.request.ae_height = h;
    if (o.maya_linear_unit != "scene") out.request.maya_linear_unit = o.maya_linear_unit;
    auto bytes = render_export(out.format->name, out.request);
    if (!bytes) return bytes.error();
    out.bytes = std::move(*bytes);
    const double take_fps = out.curve.derivation.value("take_fps", 0.0);
    out.warnings = export_warnings(out.format->name, out.request, take_fps, o.choices.fps.has_value());
    return out;
}

}  // namespace easecam::host
