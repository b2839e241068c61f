#include "export_formats.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <set>

namespace easecam::host {

namespace {

// 9 significant digits, C locale, "-0" printed as "0".
std::string g9(double v) {
    if (v == 0) v = 0;  // folds -0
    return fmt::format("{:.9g}", v);
}
// Shortest text that reads back as the same double (USD, JSON-like values).
std::string exact(double v) {
    if (v == 0) v = 0;
    return fmt::format("{}", v);
}
// A Python string literal (double quotes, backslash escapes).
std::string py_string(const std::string& text) {
    std::string out = "\"";
    for (char ch : text) out += (ch == '"' || ch == '\\') ? std::string("\\") + ch : std::string(1, ch);
    return out + "\"";
}
std::string frame_text(double f) {
    return std::abs(f - std::round(f)) < 1e-9 ? fmt::format("{}", static_cast<long long>(std::llround(f))) : g9(f);
}

using Property = ChannelTarget::Property;

bool drives(const ExportRequest& r, Property p) { return r.target.property == p; }

// The value a component not keyed holds: 1 for scale, else 0.
double rest_value(const ExportRequest& r) { return drives(r, Property::scale) ? 1.0 : 0.0; }

constexpr double kRadiansPerDegree = 3.14159265358979323846 / 180;

// The (x, y, z) vector of the target at sample k; components that are not exported rest.
std::array<double, 3> translation_at(const ExportRequest& r, int k) {
    const double rest = rest_value(r);
    std::array<double, 3> t{rest, rest, rest};
    for (int c = 0; c < r.curve.channels(); ++c)
        t[static_cast<std::size_t>(r.axes[static_cast<std::size_t>(c)])] =
            r.curve.values[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)];
    return t;
}

int channel_of_axis(const ExportRequest& r, int axis) {
    for (std::size_t c = 0; c < r.axes.size(); ++c)
        if (r.axes[c] == axis) return static_cast<int>(c);
    return -1;
}

std::string summary_line(const ExportRequest& r) {
    std::string from, to;
    for (int c = 0; c < r.curve.channels(); ++c) {
        const auto i = static_cast<std::size_t>(c);
        from += (c ? "," : "") + g9(r.curve.keys.from[i]);
        to += (c ? "," : "") + g9(r.curve.keys.to[i]);
    }
    std::string axes;
    for (int a : r.axes) axes += axis_letter(a);
    const std::string what = drives(r, Property::location) ? "translate " + axes
                             : drives(r, Property::custom) ? r.target.custom_name
                             : (drives(r, Property::rotation) ? "rotate " : "scale ") + axes +
                                   (drives(r, Property::rotation) ? " (degrees)" : "");
    return fmt::format("easecam timing curve{}: {} from ({}) to ({}), frames {}..{} at {} fps",
                       r.take_name.empty() ? "" : " of take " + r.take_name, what, from, to,
                       frame_text(r.curve.frame(0)), frame_text(r.curve.frame(r.curve.frames())),
                       g9(r.curve.fps));
}

// ---- CSV ----------------------------------------------------------------------------------
std::string render_csv(const ExportRequest& r) {
    std::string out = "frame,seconds,P";
    for (int c = 0; c < r.curve.channels(); ++c)
        out += "," + (drives(r, Property::location) ? std::string(1, axis_letter(r.axes[static_cast<std::size_t>(c)]))
                                                     : channel_name(r, c));
    out += "\n";
    for (int k = 0; k < r.curve.samples(); ++k) {
        out += frame_text(r.curve.frame(k)) + "," + g9(r.curve.seconds(k)) + "," +
               g9(r.curve.cumulative[static_cast<std::size_t>(k)]);
        for (double v : r.curve.values[static_cast<std::size_t>(k)]) out += "," + g9(v);
        out += "\n";
    }
    return out;
}

// ---- JSON ---------------------------------------------------------------------------------
std::string render_json(const ExportRequest& r) {
    using nlohmann::json;
    json j;
    j["format"] = "easecam-keys";
    j["version"] = 1;
    j["comment"] = summary_line(r) + ". Times: frame = scene frame, seconds = frame / fps. "
                   "Values: the --from/--to units, unchanged.";
    j["take"] = r.take_name;
    j["fps"] = r.curve.fps;
    j["start_frame"] = r.curve.start_frame;
    j["frames"] = r.curve.frames();
    std::vector<std::string> names;
    for (int c = 0; c < r.curve.channels(); ++c)
        names.push_back(drives(r, Property::location)
                            ? std::string("translate.") + axis_letter(r.axes[static_cast<std::size_t>(c)])
                            : channel_name(r, c));
    j["channels"] = names;
    j["from"] = r.curve.keys.from;
    j["to"] = r.curve.keys.to;
    j["timing"] = from_cumulative(r.curve.cumulative);
    json samples = json::array();
    for (int k = 0; k < r.curve.samples(); ++k)
        samples.push_back({{"frame", r.curve.frame(k)},
                           {"seconds", r.curve.seconds(k)},
                           {"P", r.curve.cumulative[static_cast<std::size_t>(k)]},
                           {"values", r.curve.values[static_cast<std::size_t>(k)]}});
    j["samples"] = std::move(samples);
    if (r.fit) {
        json keys = json::array();
        std::vector<std::vector<ChannelKey>> per_channel;
        for (int c = 0; c < r.curve.channels(); ++c) per_channel.push_back(channel_keys(r, c));
        for (std::size_t i = 0; i < r.fit->keys.size(); ++i) {
            json values = json::array(), slopes = json::array();
            for (const auto& ch : per_channel) {
                values.push_back(ch[i].value);
                slopes.push_back(ch[i].slope);
            }
            keys.push_back({{"frame", per_channel[0][i].frame},
                            {"P", r.fit->keys[i].value},
                            {"values", values},
                            {"slopes_per_frame", slopes}});
        }
        j["fit"] = {{"interpolation", "cubic Hermite (Bezier handles at 1/3 of each span)"},
                    {"tolerance", r.fit->tolerance},
                    {"max_error", r.fit->max_error},
                    {"rms_error", r.fit->rms_error},
                    {"keys", std::move(keys)}};
    }
    if (r.eased) {
        std::vector<std::vector<EasedChannelKey>> per_channel;
        for (int c = 0; c < r.curve.channels(); ++c) per_channel.push_back(eased_channel_keys(r, c));
        json keys = json::array();
        for (std::size_t i = 0; i < r.eased->keys.size(); ++i) {
            json values = json::array(), left = json::array(), right = json::array();
            for (const auto& ch : per_channel) {
                const EasedChannelKey& k = ch[i];
                values.push_back(k.value);
                left.push_back(k.value - k.in_slope * k.in_frames);
                right.push_back(k.value + k.out_slope * k.out_frames);
            }
            const EasedChannelKey& k0 = per_channel[0][i];
            keys.push_back({{"frame", k0.frame},
                            {"P", r.eased->keys[i].value},
                            {"values", values},
                            {"handle_left", {{"frame", k0.frame - k0.in_frames}, {"values", left}}},
                            {"handle_right", {{"frame", k0.frame + k0.out_frames}, {"values", right}}}});
        }
        j["eased"] = {{"interpolation", "cubic Bezier in (frame, value), handles per key"},
                      {"handles", r.eased->handles == HandleLength::free ? "free" : "third of the span"},
                      {"one_bezier", r.eased->one_bezier},
                      {"tolerance", r.eased->tolerance},
                      {"max_error", r.eased->max_error},
                      {"rms_error", r.eased->rms_error},
                      {"keys", std::move(keys)}};
    }
    return j.dump(1) + "\n";
}

// ---- Nuke-style .chan: frame tx ty tz rx ry rz, one line per frame (formats.md §4.1) ------
std::string render_chan(const ExportRequest& r) {
    std::string out;
    // Rotations go into rx ry rz (degrees), translation stays 0; a location move leaves them 0.
    const bool rotation = drives(r, Property::rotation);
    for (int k = 0; k < r.curve.samples(); ++k) {
        const auto v = translation_at(r, k);
        const std::array<double, 3> t = rotation ? std::array<double, 3>{0, 0, 0} : v;
        const std::array<double, 3> rot = rotation ? v : std::array<double, 3>{0, 0, 0};
        out += frame_text(r.curve.frame(k)) + "\t" + g9(t[0]) + "\t" + g9(t[1]) + "\t" + g9(t[2]) + "\t" +
               g9(rot[0]) + "\t" + g9(rot[1]) + "\t" + g9(rot[2]) + "\n";
    }
    return out;
}

// ---- Houdini .chan: one row per frame, one column per channel, no frame column (§4.2) -----
std::string render_houdini_chan(const ExportRequest& r) {
    std::string out;
    for (int k = 0; k < r.curve.samples(); ++k) {
        const auto& row = r.curve.values[static_cast<std::size_t>(k)];
        for (std::size_t c = 0; c < row.size(); ++c) out += (c ? "\t" : "") + g9(row[c]);
        out += "\n";
    }
    return out;
}

// ---- LightWave envelope block (formats.md §1.1): one Key per frame, linear spans ----------
std::string envelope_block(const std::vector<std::pair<double, double>>& value_time, const std::string& indent) {
    std::string out = indent + "{ Envelope\n" + indent + "  " + std::to_string(value_time.size()) + "\n";
    for (const auto& [value, time] : value_time)
        out += indent + "  Key " + g9(value) + " " + g9(time) + " 3 0 0 0 0 0 0\n";
    out += indent + "  Behaviors 1 1\n" + indent + "}\n";
    return out;
}

// LightWave stores angles in radians (formats.md §1.2, the Blender exporter's math.radians).
std::vector<std::pair<double, double>> channel_samples(const ExportRequest& r, int channel) {
    const double unit = drives(r, Property::rotation) ? kRadiansPerDegree : 1.0;
    std::vector<std::pair<double, double>> vt;
    for (int k = 0; k < r.curve.samples(); ++k)
        vt.emplace_back(unit * r.curve.values[static_cast<std::size_t>(k)][static_cast<std::size_t>(channel)],
                        r.curve.seconds(k));
    return vt;
}

// The LWMO channel (0-2 move X/Y/Z, 3-5 heading/pitch/bank, 6-8 scale X/Y/Z) of a component:
// heading turns about Y, pitch about X, bank about Z.
int mot_channel(const ExportRequest& r, int axis) {
    if (drives(r, Property::rotation)) return std::array<int, 3>{4, 3, 5}[static_cast<std::size_t>(axis)];
    return drives(r, Property::scale) ? 6 + axis : axis;
}

// ---- LightWave motion file LWMO 3, nine channels (formats.md §1.2) ------------------------
std::string render_mot(const ExportRequest& r) {
    std::string out = "LWMO\n3\n\nNumChannels 9\n";
    for (int ch = 0; ch < 9; ++ch) {
        out += "Channel " + std::to_string(ch) + "\n";
        int c = -1;
        for (int axis = 0; axis < 3; ++axis)
            if (mot_channel(r, axis) == ch) c = channel_of_axis(r, axis);
        if (c >= 0) {
            out += envelope_block(channel_samples(r, c), "");
        } else {
            const double rest = ch >= 6 ? 1.0 : 0.0;  // scale channels rest at 1
            out += envelope_block({{rest, r.curve.seconds(0)}}, "");
        }
    }
    return out;
}

Expected<std::string> render_lw_envelope(const ExportRequest& r) {
    if (r.curve.channels() != 1)
        return make_error("a LightWave envelope holds one channel; give one --from/--to value (or use mot)");
    return envelope_block(channel_samples(r, 0), "");
}

// ---- Maya .anim (animImportExport, formats.md §3) -----------------------------------------
std::string maya_time_unit(double fps) {
    static const std::array<std::pair<double, const char*>, 7> units{
        {{15, "game"}, {24, "film"}, {25, "pal"}, {30, "ntsc"}, {48, "show"}, {50, "palf"}, {60, "ntscf"}}};
    for (const auto& [rate, name] : units)
        if (std::abs(fps - rate) < 1e-9) return name;
    return "sec";
}

std::string render_maya_anim(const ExportRequest& r) {
    const std::string unit = maya_time_unit(r.curve.fps);
    const bool seconds = unit == "sec";
    auto time_of = [&](int k) { return seconds ? g9(r.curve.seconds(k)) : frame_text(r.curve.frame(k)); };
    // animImport starts from the scene's UI units and converts every linear key value from the
    // file's linearUnit to centimetres (devkit animFileUtils.cpp, readClipboard/readAnimCurve):
    // with no linearUnit line the values land as typed in whatever unit the scene works in.
    const std::string& lu = r.maya_linear_unit;
    std::string out;
    out += "// " + summary_line(r) + "\n";
    out += "// Key times in timeUnit " + unit + (seconds ? " (seconds: no Maya time unit for this rate)" : " (scene frames)") +
           "; values as given, " +
           (drives(r, Property::rotation) ? std::string("in degrees (angularUnit deg)")
            : !drives(r, Property::location) ? std::string("unitless")
            : lu.empty() ? std::string("in the scene's working unit (no linearUnit line; cm in a default scene)")
                         : "in linearUnit " + lu + " (Maya converts them to the scene's unit)") +
           ". Select the target object, then File > Import (animImport).\n";
    out += "animVersion 1.1;\nmayaVersion 2024;\n";
    out += "timeUnit " + unit + ";\n" + (lu.empty() ? std::string() : "linearUnit " + lu + ";\n") + "angularUnit deg;\n";
    out += "startTime " + time_of(0) + ";\nendTime " + time_of(r.curve.frames()) + ";\n";
    // Time units per scene frame on the key lines: frames, or seconds for timeUnit sec.
    const double time_per_frame = seconds ? 1 / r.curve.fps : 1.0;
    const std::string output = drives(r, Property::location)   ? "linear"
                               : drives(r, Property::rotation) ? "angular"
                                                               : "unitless";
    for (int c = 0; c < r.curve.channels(); ++c) {
        const int axis = r.axes[static_cast<std::size_t>(c)];
        const char a = static_cast<char>(std::toupper(axis_letter(axis)));
        if (drives(r, Property::custom))
            out += fmt::format("anim {0} {0} {1} 0 1 0;\n", r.target.custom_name, r.node);
        else {
            const char* attr = drives(r, Property::location) ? "translate" : drives(r, Property::rotation) ? "rotate" : "scale";
            out += fmt::format("anim {0}.{0}{1} {0}{1} {2} 0 1 {3};\n", attr, a, r.node, axis);
        }
        out += "animData {\n  input time;\n  output " + output + ";\n  weighted " + (r.eased ? "1" : "0") +
               ";\n  preInfinity constant;\n  postInfinity constant;\n  keys {\n";
        if (r.eased) {
            // Weighted `fixed` tangents: angle and weight of the tangent vector (x, y) in the file's
            // time and value units, whose Bezier control point is the key -/+ (x, y) / 3 (Autodesk
            // AnimX, evaluateCurve; weights as animFileUtils.cpp's convertAnglesAndWeights2To3).
            auto tangent = [&](double frames, double slope) {
                const double x = 3 * frames * time_per_frame, y = 3 * frames * slope;
                return g9(std::atan2(y, x) / kRadiansPerDegree) + " " + g9(std::hypot(x, y));
            };
            for (const EasedChannelKey& k : eased_channel_keys(r, c)) {
                const bool aligned = k.in_slope == k.out_slope;
                out += "    " + (seconds ? g9(k.frame / r.curve.fps) : frame_text(k.frame)) + " " + g9(k.value) +
                       " fixed fixed " + (aligned ? "1" : "0") + " 0 0 " + tangent(k.in_frames, k.in_slope) + " " +
                       tangent(k.out_frames, k.out_slope) + ";\n";
            }
        } else {
            for (int k = 0; k < r.curve.samples(); ++k)
                out += "    " + time_of(k) + " " +
                       g9(r.curve.values[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)]) +
                       " linear linear 1 1 0;\n";
        }
        out += "  }\n}\n";
    }
    return out;
}

// ---- USD .usda time samples (formats.md §6) -----------------------------------------------
std::string render_usda(const ExportRequest& r) {
    std::string out = "#usda 1.0\n(\n";
    out += "    defaultPrim = \"" + r.node + "\"\n";
    out += "    doc = \"\"\"" + summary_line(r) +
           ". Time codes are scene frames (timeCodesPerSecond = fps); translate in metres "
           "(metersPerUnit = 1), Y up.\"\"\"\n";
    out += "    startTimeCode = " + frame_text(r.curve.frame(0)) + "\n";
    out += "    endTimeCode = " + frame_text(r.curve.frame(r.curve.frames())) + "\n";
    out += "    timeCodesPerSecond = " + exact(r.curve.fps) + "\n";
    out += "    framesPerSecond = " + exact(r.curve.fps) + "\n";
    out += "    metersPerUnit = 1\n    upAxis = \"Y\"\n)\n\n";
    // One op per target: translate, rotateXYZ (degrees) or scale; a custom name is a custom
    // double attribute of the prim.
    const bool custom = drives(r, Property::custom);
    const std::string op = drives(r, Property::location)   ? "xformOp:translate"
                           : drives(r, Property::rotation) ? "xformOp:rotateXYZ"
                                                           : "xformOp:scale";
    out += "def Xform \"" + r.node + "\"\n{\n    " +
           (custom ? "custom double " + r.target.custom_name : "double3 " + op) + ".timeSamples = {\n";
    for (int k = 0; k < r.curve.samples(); ++k) {
        const auto t = translation_at(r, k);
        out += "        " + frame_text(r.curve.frame(k)) + ": " +
               (custom ? exact(r.curve.values[static_cast<std::size_t>(k)][0])
                       : "(" + exact(t[0]) + ", " + exact(t[1]) + ", " + exact(t[2]) + ")") +
               ",\n";
    }
    out += "    }\n" + (custom ? std::string() : "    uniform token[] xformOpOrder = [\"" + op + "\"]\n") + "}\n";
    return out;
}

// ---- After Effects keyframe clipboard text (formats.md §7), CR LF, TAB separated ----------
// Position holds X and Y (and Z on a 3D layer) together, so writing it with a component that is
// not keyed would move the layer to 0 on that axis (the top or left edge). When X and Y are not
// both keyed, each keyed component goes into its own separated property (X Position, Y Position,
// Z Position: Position with Separate Dimensions on), one value column with no unit label, as
// After Effects itself copies them; the components not keyed are not written at all.
std::string render_ae(const ExportRequest& r) {
    const auto keyed = [&](int axis) { return channel_of_axis(r, axis) >= 0; };
    const bool three_d = keyed(2);
    const bool together = keyed(0) && keyed(1);
    const std::string nl = "\r\n";
    std::string out = "Adobe After Effects 8.0 Keyframe Data" + nl + nl;
    out += "\tUnits Per Second\t" + g9(r.curve.fps) + nl;
    out += "\tSource Width\t" + std::to_string(r.ae_width) + nl;
    out += "\tSource Height\t" + std::to_string(r.ae_height) + nl;
    out += "\tSource Pixel Aspect Ratio\t1" + nl + "\tComp Pixel Aspect Ratio\t1" + nl + nl;
    if (drives(r, Property::rotation)) {
        // One property per keyed angle: Rotation turns about Z, X/Y Rotation on a 3D layer.
        for (int axis = 0; axis < 3; ++axis) {
            const int c = channel_of_axis(r, axis);
            if (c < 0) continue;
            out += std::string("Transform\t") + (axis == 2 ? "Rotation" : axis == 0 ? "X Rotation" : "Y Rotation") + nl;
            out += "\tFrame\tdegrees\t" + nl;
            for (int k = 0; k < r.curve.samples(); ++k)
                out += "\t" + frame_text(r.curve.frame(k)) + "\t" +
                       g9(r.curve.values[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)]) + "\t" + nl;
            out += nl;
        }
    } else if (drives(r, Property::scale)) {
        // Scale is one property in percent: the components not keyed stay at 100 %.
        out += std::string("Transform\tScale") + nl + "\tFrame\tX percent\tY percent\t" + (three_d ? "Z percent\t" : "") + nl;
        for (int k = 0; k < r.curve.samples(); ++k) {
            std::array<double, 3> v{100, 100, 100};
            for (int c = 0; c < r.curve.channels(); ++c)
                v[static_cast<std::size_t>(r.axes[static_cast<std::size_t>(c)])] =
                    r.curve.values[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)];
            out += "\t" + frame_text(r.curve.frame(k)) + "\t" + g9(v[0]) + "\t" + g9(v[1]) + "\t" +
                   (three_d ? g9(v[2]) + "\t" : "") + nl;
        }
        out += nl;
    } else if (together) {
        out += "Transform\tPosition" + nl;
        out += std::string("\tFrame\tX pixels\tY pixels\t") + (three_d ? "Z pixels\t" : "") + nl;
        for (int k = 0; k < r.curve.samples(); ++k) {
            const auto t = translation_at(r, k);
            out += "\t" + frame_text(r.curve.frame(k)) + "\t" + g9(t[0]) + "\t" + g9(t[1]) + "\t" +
                   (three_d ? g9(t[2]) + "\t" : "") + nl;
        }
        out += nl;
    } else {
        for (int axis = 0; axis < 3; ++axis) {
            const int c = channel_of_axis(r, axis);
            if (c < 0) continue;
            out += std::string("Transform\t") + static_cast<char>(std::toupper(axis_letter(axis))) + " Position" + nl;
            out += "\tFrame\t\t" + nl;
            for (int k = 0; k < r.curve.samples(); ++k)
                out += "\t" + frame_text(r.curve.frame(k)) + "\t" +
                       g9(r.curve.values[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)]) + "\t" + nl;
            out += nl;
        }
    }
    out += nl + "End of Keyframe Data" + nl;
    return out;
}

}  // namespace

// ---- After Effects ExtendScript (.jsx) -----------------------------------------------------
// After Effects' temporal ease (Scripting Guide, KeyframeEase and the Keyframe Velocity dialog):
// on each side of a key the value graph's Bezier handle spans `influence` percent of that
// segment's duration and rises `speed` value units per second along it. So a handle of h frames
// along slope s (units per frame) in a segment of S frames is influence = 100 h / S, speed = s fps.
// AE takes influences in [0.1, 100]; a side without a segment (before the first key, after the
// last) gets AE's default 100/3.
AeEase ae_ease(double handle_frames, double slope_per_frame, double segment_frames, double fps) {
    const double influence = segment_frames > 0 ? 100 * handle_frames / segment_frames : 100.0 / 3;
    return {slope_per_frame * fps, std::clamp(influence, 0.1, 100.0)};
}

namespace {

std::string ae_ease_text(const AeEase& e) { return exact(e.speed) + ", " + exact(e.influence); }

// One key side's ease text "speed, influence" for key i of `keys` (frames, handles, slopes).
template <typename Key>
std::string ae_side(const std::vector<Key>& keys, std::size_t i, bool out, double slope_scale, double fps) {
    const Key& k = keys[i];
    const bool has_segment = out ? i + 1 < keys.size() : i > 0;
    const double segment = has_segment ? (out ? keys[i + 1].frame - k.frame : k.frame - keys[i - 1].frame) : 0;
    return ae_ease_text(ae_ease(out ? k.out_frames : k.in_frames, slope_scale * (out ? k.out_slope : k.in_slope),
                                segment, fps));
}

// The script acts on the selected layer of the active comp and changes nothing but the keys of
// the one property it is asked to key, inside the frames it writes (like the bpy script).
std::string render_ae_jsx(const ExportRequest& r) {
    const std::string target = drives(r, Property::location) ? "location" : drives(r, Property::rotation) ? "rotation" : "scale";
    std::string out = "// " + summary_line(r) + "\n";
    out += "// Run in After Effects (File > Scripts > Run Script File...) with the layer to key selected in its\n"
           "// composition. It keys " + target + " of that layer at the comp frames below; keys outside them,\n"
           "// other properties, and the comp (frame rate, duration, work area) stay as they are. A comp rate\n"
           "// other than the curve's is reported, not changed. One undo step (Edit > Undo) takes it back.\n";
    out += "var EASECAM = {\n";
    out += "    fps: " + exact(r.curve.fps) + ",\n";
    out += "    target: \"" + target + "\",  // location (Position), rotation (degrees) or scale (percent)\n";
    out += "    eased: " + std::string(r.eased ? "true" : "false") + ",  // Bezier keys with temporal ease, else one linear key a frame\n";
    out += "    // Per channel: [component (0 x, 1 y, 2 z), keys]. A key is [comp frame, value] and, eased,\n"
           "    // [in speed, in influence %, out speed, out influence %] (speeds in units per second at fps).\n";
    out += "    channels: [\n";
    for (int c = 0; c < r.curve.channels(); ++c) {
        out += "        [" + std::to_string(r.axes[static_cast<std::size_t>(c)]) + ", [";
        if (r.eased) {
            const auto keys = eased_channel_keys(r, c);
            for (std::size_t i = 0; i < keys.size(); ++i)
                out += "\n            [" + frame_text(keys[i].frame) + ", " + exact(keys[i].value) + ", " +
                       ae_side(keys, i, false, 1, r.curve.fps) + ", " + ae_side(keys, i, true, 1, r.curve.fps) + "],";
            out += "\n        ";
        } else {
            for (int k = 0; k < r.curve.samples(); ++k)
                out += "[" + frame_text(r.curve.frame(k)) + ", " +
                       exact(r.curve.values[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)]) + "], ";
        }
        out += "]],\n";
    }
    out += "    ],\n";
    // Position is a spatial property: one ease per key side, its speed along the straight path from
    // the first key to the last (all keyed components at once; the move's length times dP/dt).
    out += "    // Position (not separated): [in speed, in influence, out speed, out influence] along the path.\n";
    out += "    path: [";
    if (r.eased && drives(r, Property::location)) {
        double length = 0;
        for (int c = 0; c < r.curve.channels(); ++c) {
            const auto i = static_cast<std::size_t>(c);
            length = std::hypot(length, r.curve.keys.to[i] - r.curve.keys.from[i]);
        }
        for (std::size_t i = 0; i < r.eased->keys.size(); ++i)
            out += "\n        [" + ae_side(r.eased->keys, i, false, length, r.curve.fps) + ", " +
                   ae_side(r.eased->keys, i, true, length, r.curve.fps) + "],";
        out += "\n    ";
    }
    out += "]\n};\n\n";
    out += R"JS((function (E) {
    function fail(message) {
        alert("easecam: " + message + "\nNothing was changed.");
    }
    var comp = app.project.activeItem;
    if (!(comp instanceof CompItem)) return fail("open the composition and select the layer to key.");
    if (comp.selectedLayers.length !== 1)
        return fail("select exactly one layer (" + comp.selectedLayers.length + " are selected).");
    var layer = comp.selectedLayers[0];
    var transform = layer.property("ADBE Transform Group");
    // The properties to key (match names, the same in every language): each with the
    // [dimension, channel] pairs it takes; a 1-D property has dimension -1.
    var jobs = [], c;
    if (E.target === "location") {
        var position = transform.property("ADBE Position");
        if (position.dimensionsSeparated) {
            for (c = 0; c < E.channels.length; ++c)
                jobs.push({ prop: transform.property("ADBE Position_" + E.channels[c][0]), dims: [[-1, c]] });
        } else {
            var dims = [];
            for (c = 0; c < E.channels.length; ++c) dims.push([E.channels[c][0], c]);
            jobs.push({ prop: position, dims: dims });
        }
    } else if (E.target === "rotation") {
        var rotations = ["ADBE Rotate X", "ADBE Rotate Y", "ADBE Rotate Z"];
        for (c = 0; c < E.channels.length; ++c)
            jobs.push({ prop: transform.property(rotations[E.channels[c][0]]), dims: [[-1, c]] });
    } else {
        var scale = [];
        for (c = 0; c < E.channels.length; ++c) scale.push([E.channels[c][0], c]);
        jobs.push({ prop: transform.property("ADBE Scale"), dims: scale });
    }
    var j, d;
    for (j = 0; j < jobs.length; ++j) {
        var p = jobs[j].prop;
        if (!p || !p.canVaryOverTime) return fail("layer '" + layer.name + "' has no " + E.target + " to key here.");
        for (d = 0; d < jobs[j].dims.length; ++d)
            if (jobs[j].dims[d][0] >= 0 && jobs[j].dims[d][0] >= p.value.length)
                return fail("layer '" + layer.name + "' is 2D: make it 3D (or export without z) to key z.");
        if (E.eased && p.isSpatial)
            for (var k = 0; k < E.path.length; ++k)
                if (E.path[k][0] < 0 || E.path[k][2] < 0)
                    return fail("this curve overshoots, which Position's speed along its path cannot show: turn on " +
                                "Separate Dimensions for Position, or export with --keys baked.");
    }
    // Keys land on the comp frames written; speeds per second at E.fps scale to the comp's rate.
    var rate = comp.frameRate;
    function timeOf(frame) { return frame / rate - comp.displayStartTime; }
    var eps = 1e-3 / rate;

    function keyProperty(p, dims) {
        var keys = E.channels[dims[0][1]][1];
        var n = keys.length, i, k, t;
        var first = timeOf(keys[0][0]), last = timeOf(keys[n - 1][0]);
        // Components not keyed keep what the property has at each key's time (read before any change).
        var values = [];
        for (k = 0; k < n; ++k) {
            var v = p.valueAtTime(timeOf(keys[k][0]), true);
            if (v instanceof Array) v = v.slice(0);
            for (var d = 0; d < dims.length; ++d) {
                var value = E.channels[dims[d][1]][1][k][1];
                if (dims[d][0] < 0) v = value; else v[dims[d][0]] = value;
            }
            values.push(v);
        }
        // The keys inside [first, last] make way; a user's key at either end lends the new end key its
        // outer side (interpolation and ease), so the motion into and out of the move stays as it was.
        var atFirst = null, atLast = null;
        for (i = p.numKeys; i >= 1; --i) {
            t = p.keyTime(i);
            if (t < first - eps || t > last + eps) continue;
            if (Math.abs(t - first) <= eps) atFirst = [p.keyInInterpolationType(i), p.keyInTemporalEase(i)];
            if (Math.abs(t - last) <= eps) atLast = [p.keyOutInterpolationType(i), p.keyOutTemporalEase(i)];
            p.removeKey(i);
        }
        for (k = 0; k < n; ++k) p.setValueAtTime(timeOf(keys[k][0]), values[k]);
        var type = E.eased ? KeyframeInterpolationType.BEZIER : KeyframeInterpolationType.LINEAR;
        var width = p.isSpatial || !(p.value instanceof Array) ? 1 : p.value.length;
        for (k = 0; k < n; ++k) {
            i = p.nearestKeyIndex(timeOf(keys[k][0]));
            var easeIn = p.keyInTemporalEase(i), easeOut = p.keyOutTemporalEase(i);
            if (E.eased) {
                easeIn = [];
                easeOut = [];
                for (var w = 0; w < width; ++w) {
                    // Speed and influence of this dimension: the path's for Position, a keyed
                    // component's own, or none (speed 0) for a component not keyed.
                    var e = p.isSpatial ? E.path[k] : null;
                    for (var d2 = 0; d2 < dims.length && !e; ++d2)
                        if (dims[d2][0] < 0 || dims[d2][0] === w) e = E.channels[dims[d2][1]][1][k].slice(2);
                    if (!e) e = [0, 100 / 3, 0, 100 / 3];
                    var scale = rate / E.fps;
                    easeIn.push(new KeyframeEase(e[0] * scale, e[1]));
                    easeOut.push(new KeyframeEase(e[2] * scale, e[3]));
                }
            }
            var typeIn = type, typeOut = type;
            if (k === 0 && atFirst) { typeIn = atFirst[0]; easeIn = atFirst[1]; }
            if (k === n - 1 && atLast) { typeOut = atLast[0]; easeOut = atLast[1]; }
            p.setInterpolationTypeAtKey(i, typeIn, typeOut);
            p.setTemporalEaseAtKey(i, easeIn, easeOut);
            if (p.isSpatial) {
                // A straight path between the keys, so the speed along it is the move's.
                var zero = [];
                for (var z = 0; z < p.value.length; ++z) zero.push(0);
                p.setSpatialAutoBezierAtKey(i, false);
                p.setSpatialTangentsAtKey(i, zero, zero);
            }
        }
    }

    app.beginUndoGroup("easecam: key " + E.target);
    try {
        for (j = 0; j < jobs.length; ++j) keyProperty(jobs[j].prop, jobs[j].dims);
    } finally {
        app.endUndoGroup();
    }
    if (Math.abs(rate - E.fps) > 1e-6 * E.fps) {
        var keys0 = E.channels[0][1], frames = keys0[keys0.length - 1][0] - keys0[0][0];
        alert("easecam: warning: the comp plays " + rate + " fps but these keys were made for " + E.fps +
              " fps: frames " + keys0[0][0] + ".." + keys0[keys0.length - 1][0] + " last " + frames / rate +
              " s here, not " + frames / E.fps + " s (the comp rate is left as it is; export with --fps " + rate +
              " to match it).");
    }
})(EASECAM);
)JS";
    return out;
}

// ---- Blender bpy script (formats.md §8.1) -------------------------------------------------
// The script is run inside the operator's shot, so it changes nothing but the channels it keys:
// no scene rate, no frame range, no keys outside the frames it writes (docs/exports.md, "Into
// an existing shot").
std::string render_bpy(const ExportRequest& r) {
    // The F-curve each channel keys: data_path and index; Blender holds rotations in radians.
    const std::string data_path = drives(r, Property::location)   ? "location"
                                  : drives(r, Property::rotation) ? "rotation_euler"
                                  : drives(r, Property::scale)    ? "scale"
                                                                  : "[\"" + r.target.custom_name + "\"]";
    const double unit = drives(r, Property::rotation) ? kRadiansPerDegree : 1.0;
    const std::string what = drives(r, Property::custom) ? "the custom property '" + r.target.custom_name + "'"
                                                         : data_path;
    std::string out;
    out += "# " + summary_line(r) + "\n";
    out += "# Run in Blender (Scripting > Run Script, or blender --python FILE): keys " + what + " of the\n"
           "# active object (an Empty named '" + r.node + "' is made when none is active). Times are\n"
           "# scene frames. On each keyed " + what + " channel only the keys inside the written frames are\n"
           "# replaced; keys outside them, other channels and the scene (rate, frame range) stay as they\n"
           "# are. A scene rate other than the curve's is reported, not changed. Values go into\n"
           "# " + (drives(r, Property::location) ? std::string("location[x/y/z] as given (Blender is Z-up, metres)")
                   : drives(r, Property::rotation) ? std::string("rotation_euler[x/y/z] in radians (given in degrees)")
                   : data_path + " as given") + ".\n";
    out += "import bpy\n\n";
    out += "FPS = " + exact(r.curve.fps) + "\n";
    out += "FRAME_START, FRAME_END = " + frame_text(r.curve.frame(0)) + ", " +
           frame_text(r.curve.frame(r.curve.frames())) + "\n";
    out += "CHANNELS = [\n";
    std::string aligned;  // eased: the inner keys whose two handles share a slope
    for (int c = 0; c < r.curve.channels(); ++c) {
        const int index = drives(r, Property::custom) ? 0 : r.axes[static_cast<std::size_t>(c)];
        out += "    (" + std::to_string(index) + ", [";
        auto key = [&](double frame, double value, double left_frame, double left_value, double right_frame,
                       double right_value) {
            // (frame, value, left handle frame, value, right handle frame, value)
            out += "(" + exact(frame) + ", " + exact(value) + ", " + exact(left_frame) + ", " + exact(left_value) +
                   ", " + exact(right_frame) + ", " + exact(right_value) + "), ";
        };
        if (r.eased) {
            const auto keys = eased_channel_keys(r, c, unit);
            aligned += "    (" + std::to_string(index) + ", [";
            for (std::size_t i = 0; i < keys.size(); ++i) {
                const EasedChannelKey& k = keys[i];
                key(k.frame, k.value, k.frame - k.in_frames, k.value - k.in_slope * k.in_frames, k.frame + k.out_frames,
                    k.value + k.out_slope * k.out_frames);
                if (i > 0 && i + 1 < keys.size() && k.in_slope == k.out_slope) aligned += frame_text(k.frame) + ", ";
            }
            aligned += "]),\n";
        } else if (r.fit) {
            const auto keys = channel_keys(r, c);
            for (std::size_t i = 0; i < keys.size(); ++i) {
                const double left = i > 0 ? (keys[i].frame - keys[i - 1].frame) / 3 : 1.0 / 3;
                const double right = i + 1 < keys.size() ? (keys[i + 1].frame - keys[i].frame) / 3 : 1.0 / 3;
                key(keys[i].frame, keys[i].value, keys[i].frame - left, keys[i].value - keys[i].slope * left,
                    keys[i].frame + right, keys[i].value + keys[i].slope * right);
            }
        } else {
            for (int k = 0; k < r.curve.samples(); ++k)
                out += "(" + frame_text(r.curve.frame(k)) + ", " +
                       exact(unit * r.curve.values[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)]) + "), ";
        }
        out += "]),\n";
    }
    out += "]\nFITTED = " + std::string(r.fit || r.eased ? "True" : "False") + "\n";
    out += "NODE = \"" + r.node + "\"\n\n";
    std::string script = R"PY(scene = bpy.context.scene
scene_fps = scene.render.fps / scene.render.fps_base
if abs(scene_fps - FPS) > 1e-6 * FPS:
    print("easecam: warning: the scene plays %.6g fps but these keys were made for %.6g fps: frames "
          "%g..%g last %.4g s here, not %.4g s (the scene rate is left as it is; export with --fps %.6g "
          "to match it)" % (scene_fps, FPS, FRAME_START, FRAME_END, (FRAME_END - FRAME_START) / scene_fps,
                            (FRAME_END - FRAME_START) / FPS, scene_fps))
ob = bpy.context.view_layer.objects.active
if ob is None:
    ob = bpy.data.objects.new(NODE, None)
    scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
if ob.animation_data is None:
    ob.animation_data_create()
if ob.animation_data.action is None:
    ob.animation_data.action = bpy.data.actions.new(ob.name + "_easecam")
action = ob.animation_data.action
EPS = 1e-4


def handles(kp):
    return (kp.interpolation, kp.easing, kp.handle_left_type, tuple(kp.handle_left - kp.co),
            kp.handle_right_type, tuple(kp.handle_right - kp.co))


for index, keys in CHANNELS:
    first, last = keys[0][0], keys[-1][0]
    fc = action.fcurves.find("location", index=index)
    if fc is None:
        fc = action.fcurves.new(data_path="location", index=index, action_group="Object Transforms")
        fc.extrapolation = 'CONSTANT'
    points = fc.keyframe_points
    # The keys inside [first, last] make way. A user's key at either end lends the new end key
    # its outer side (left of the first, right of the last: interpolation, easing, handle) so the
    # motion into and out of the move stays what it was; an automatic handle is frozen where it
    # was (FREE), as Blender would otherwise recompute it from the new in-between keys.
    inside = [i for i, kp in enumerate(points) if first - EPS <= kp.co[0] <= last + EPS]
    # Blender recomputes automatic handles from their neighbours (and, with auto smoothing, along
    # the whole curve) when keys are added: the keys outside keep theirs exactly as they were.
    skip = set(inside)
    kept = {round(kp.co[0], 4): (tuple(kp.handle_left), tuple(kp.handle_right))
            for i, kp in enumerate(points) if i not in skip}
    at_first = next((handles(points[i]) for i in inside if abs(points[i].co[0] - first) <= EPS), None)
    at_last = next((handles(points[i]) for i in inside if abs(points[i].co[0] - last) <= EPS), None)
    for i in reversed(inside):
        points.remove(points[i], fast=True)
    base = len(points)
    points.add(len(keys))
    new = [points[base + j] for j in range(len(keys))]
    for kp, key in zip(new, keys):
        kp.co = (key[0], key[1])
        if FITTED:
            kp.interpolation = 'BEZIER'
            kp.handle_left_type = kp.handle_right_type = 'FREE'
            kp.handle_left = (key[2], key[3])
            kp.handle_right = (key[4], key[5])
        else:
            # Vector handles: not automatic, so they neither move with nor move the user's keys.
            kp.interpolation = 'LINEAR'
            kp.handle_left_type = kp.handle_right_type = 'VECTOR'
    if at_first is not None:
        new[0].handle_left_type = 'VECTOR' if at_first[2] == 'VECTOR' else 'FREE'
        new[0].handle_left = (new[0].co[0] + at_first[3][0], new[0].co[1] + at_first[3][1])
    if at_last is not None:
        new[-1].interpolation, new[-1].easing = at_last[0], at_last[1]
        new[-1].handle_right_type = 'VECTOR' if at_last[4] == 'VECTOR' else 'FREE'
        new[-1].handle_right = (new[-1].co[0] + at_last[5][0], new[-1].co[1] + at_last[5][1])
    fc.update()
    for kp in points:
        old = kept.get(round(kp.co[0], 4))
        if old is not None:
            kp.handle_left, kp.handle_right = old
)PY";
    // The F-curve the keys go to (a location script reads as it always did).
    const std::string path_literal = py_string(data_path);
    for (std::size_t at = 0; (at = script.find("\"location\"", at)) != std::string::npos; at += path_literal.size())
        script.replace(at, 10, path_literal);
    if (drives(r, Property::custom)) {
        // A custom property must exist before Blender can key it.
        const std::string anchor = "action = ob.animation_data.action\n";
        script.insert(script.find(anchor) + anchor.size(), "if " + py_string(r.target.custom_name) + " not in ob:\n    ob[" +
                                                              py_string(r.target.custom_name) + "] = float(CHANNELS[0][1][0][1])\n");
    }
    out += script;
    if (r.eased) {
        // Inner keys whose two handles share a slope become ALIGNED (they stay aligned when the
        // operator drags one); the rest keep FREE handles.
        out += "\nALIGNED = [\n" + aligned + "]\nfor index, frames in ALIGNED:\n"
               "    fc = action.fcurves.find(" + path_literal + ", index=index)\n"
               "    for kp in fc.keyframe_points:\n"
               "        if any(abs(kp.co[0] - f) <= EPS for f in frames):\n"
               "            kp.handle_left_type = kp.handle_right_type = 'ALIGNED'\n";
    }
    return out;
}

// Why a format cannot carry the channel asked for, or nullopt when it can.
std::optional<std::string> target_refusal(const std::string& format, const ExportRequest& r) {
    const std::string channel = "--channel " + (r.curve.channels() ? channel_name(r, 0) : std::string("?"));
    if (format == "gltf" || format == "glb") {
        if (drives(r, Property::custom))
            return "glTF animates only a node's translation, rotation and scale (and morph weights): the custom "
                   "property '" + r.target.custom_name + "' cannot be carried; use bpy, maya, usda or json";
        if (drives(r, Property::rotation) && (r.eased || r.fit))
            return "glTF rotations are quaternions, whose spline is not the ease of an angle: use --keys baked for "
                   "--channel rotation in glTF";
    }
    if (format == "chan" && (drives(r, Property::scale) || drives(r, Property::custom)))
        return "the Nuke .chan holds translation and rotation only; " + channel + " goes to bpy, maya, usda or json";
    if (format == "mot" && drives(r, Property::custom))
        return "a LightWave motion holds move, rotation and scale only; use lw-envelope for one custom channel";
    if (format == "ae" && drives(r, Property::custom))
        return "the After Effects keyframe text is written for Position, Rotation and Scale only (an effect "
               "property's layout is not sourced); " + channel + " goes to bpy, maya, usda or json";
    if (format == "ae-jsx" && drives(r, Property::custom))
        return "the After Effects script keys a layer's Position, Rotation or Scale only (no effect or custom "
               "property); " + channel + " goes to bpy, maya, usda or json";
    return std::nullopt;
}

}  // namespace

char axis_letter(int axis) { return "xyz"[std::clamp(axis, 0, 2)]; }

Expected<std::vector<int>> parse_axes(const std::optional<std::string>& text, int channels) {
    if (channels < 1 || channels > 3)
        return make_error("give 1 to 3 values per key (translation x, y, z); got " + std::to_string(channels));
    std::vector<int> axes;
    if (!text) {
        for (int c = 0; c < channels; ++c) axes.push_back(c);
        return axes;
    }
    std::set<int> seen;
    for (char ch : *text) {
        if (ch == ',' || ch == ' ') continue;
        const int a = ch == 'x' ? 0 : ch == 'y' ? 1 : ch == 'z' ? 2 : -1;
        if (a < 0) return make_error(std::string("--axis: '") + ch + "' is not x, y or z");
        if (!seen.insert(a).second) return make_error(std::string("--axis: ") + ch + " is given twice");
        axes.push_back(a);
    }
    if (static_cast<int>(axes.size()) != channels)
        return make_error("--axis names " + std::to_string(axes.size()) + " axes but --from/--to give " +
                          std::to_string(channels) + " value(s)");
    return axes;
}

Expected<ChannelChoice> parse_channel(const std::string& channel, const std::optional<std::string>& axis,
                                      int channels) {
    const std::string hint = " (use location, rotation or scale, optionally with .x/.y/.z, or a custom property name "
                             "of letters, digits and _)";
    const auto dot = channel.find('.');
    const std::string name = channel.substr(0, dot);
    std::optional<std::string> component;
    if (dot != std::string::npos) component = channel.substr(dot + 1);
    ChannelChoice out;
    if (name == "location" || name == "translation" || name == "translate")
        out.target.property = Property::location;
    else if (name == "rotation" || name == "rotate" || name == "rotation_euler")
        out.target.property = Property::rotation;
    else if (name == "scale")
        out.target.property = Property::scale;
    else {
        const bool identifier = !name.empty() && !std::isdigit(static_cast<unsigned char>(name[0])) &&
                                std::all_of(name.begin(), name.end(), [](char ch) {
                                    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_';
                                });
        if (!identifier || component) return make_error("--channel '" + channel + "' is not a channel" + hint);
        out.target.property = Property::custom;
        out.target.custom_name = name;
        if (axis) return make_error("--axis does not apply to the custom property '" + name + "' (it has one value)");
        if (channels != 1)
            return make_error("the custom property '" + name + "' takes one value; --from/--to give " +
                              std::to_string(channels));
        out.axes = {0};
        return out;
    }
    if (component) {
        if (*component != "x" && *component != "y" && *component != "z")
            return make_error("--channel '" + channel + "': the component must be x, y or z" + hint);
        if (axis) return make_error("--channel " + channel + " names the axis already; leave out --axis " + *axis);
        if (channels != 1)
            return make_error("--channel " + channel + " is one component; --from/--to give " + std::to_string(channels) +
                              " values (name the property alone, e.g. --channel " + name + ", for several)");
    } else if (out.target.property == Property::scale && channels == 1 && !axis) {
        return make_error("--channel scale with one value: name the component (scale.x) or give three values "
                          "(--from 1,1,1 --to 2,2,2) for a uniform scale");
    }
    auto axes = parse_axes(component ? component : axis, channels);
    if (!axes) return axes.error();
    out.axes = std::move(*axes);
    return out;
}

std::string channel_name(const ExportRequest& req, int channel) {
    if (drives(req, Property::custom)) return req.target.custom_name;
    const char* property = drives(req, Property::location) ? "location" : drives(req, Property::rotation) ? "rotation" : "scale";
    return std::string(property) + "." + axis_letter(req.axes[static_cast<std::size_t>(channel)]);
}

std::vector<EasedChannelKey> eased_channel_keys(const ExportRequest& req, int channel, double scale) {
    std::vector<EasedChannelKey> out;
    if (!req.eased) return out;
    const auto c = static_cast<std::size_t>(channel);
    const double xs = req.curve.keys.from[c], xe = req.curve.keys.to[c], rise = xe - xs;
    for (std::size_t i = 0; i < req.eased->keys.size(); ++i) {
        const EasedKey& k = req.eased->keys[i];
        double v = xs + rise * k.value;
        if (i == 0) v = xs;  // end keys carry the operator's values exactly
        if (i + 1 == req.eased->keys.size()) v = xe;
        out.push_back({req.curve.start_frame + k.frame, scale * v, k.in_frames, scale * rise * k.in_slope, k.out_frames,
                       scale * rise * k.out_slope});
    }
    return out;
}

std::vector<ChannelKey> channel_keys(const ExportRequest& req, int channel) {
    std::vector<ChannelKey> out;
    if (!req.fit) return out;
    const auto c = static_cast<std::size_t>(channel);
    const double xs = req.curve.keys.from[c], xe = req.curve.keys.to[c];
    for (std::size_t i = 0; i < req.fit->keys.size(); ++i) {
        const FitKey& k = req.fit->keys[i];
        double v = xs + (xe - xs) * k.value;
        if (i == 0) v = xs;  // end keys carry the operator's values exactly
        if (i + 1 == req.fit->keys.size()) v = xe;
        out.push_back({req.curve.start_frame + k.frame, v, (xe - xs) * k.slope});
    }
    return out;
}

const std::vector<ExportFormat>& export_formats() {
    constexpr auto kFree = HandleLength::free, kThird = HandleLength::third_of_span;
    static const std::vector<ExportFormat> list{
        {"gltf", ".gltf", "glTF 2.0, embedded buffer: a node with an animated translation, rotation or scale", true, kThird},
        {"glb", ".glb", "glTF 2.0 binary container (same content as gltf)", true, kThird},
        {"chan", ".chan", "Nuke-style channel file: frame tx ty tz rx ry rz per line (Blender add-on reads it)", false},
        {"houdini-chan", ".chan", "Houdini chan: one row per frame, one column per channel, no frame column", false},
        {"mot", ".mot", "LightWave motion file (LWMO 3), nine channels, one linear key per frame", false},
        {"lw-envelope", ".env", "LightWave envelope block of one channel (file header unsourced: see docs)", false},
        {"maya", ".anim", "Maya animImportExport .anim: a linear key per frame, or eased weighted tangents", false, kFree},
        {"usda", ".usda", "USD text layer, xformOp:translate time samples", false},
        {"ae", ".txt", "After Effects keyframe clipboard text (Transform > Position)", false},
        {"ae-jsx", ".jsx", "After Effects script that keys a property of the selected layer (eased: influence and speed)", false, kFree},
        {"bpy", ".py", "Blender Python script that keys a channel of the active object (location by default)", true, kFree},
        {"csv", ".csv", "CSV: frame, seconds, P and one column per channel", false},
        {"json", ".json", "JSON: samples, timing and (with --keys fit or eased) the fitted keys", true, kFree},
    };
    return list;
}

const ExportFormat* find_format(const std::string& name) {
    for (const ExportFormat& f : export_formats())
        if (f.name == name) return &f;
    return nullptr;
}

const ExportFormat* format_for_path(const std::string& path) {
    const std::string ext = std::filesystem::path(path).extension().string();
    if (ext == ".txt") return find_format("ae");
    for (const ExportFormat& f : export_formats())
        if (f.extension == ext) return &f;  // first match: .chan means the Nuke-style layout
    return nullptr;
}

Expected<std::string> render_export(const std::string& format, const ExportRequest& req) {
    const ExportFormat* f = find_format(format);
    if (!f) return make_error("unknown format '" + format + "' (see easecam export --list-formats)");
    if (req.fit && !f->fitted_keys)
        return make_error("format " + format + (f->eased_handles ? " takes baked or eased keys (--keys baked, --keys eased)"
                                                                 : " takes baked keys only (--keys baked)") +
                          "; fitted keys go to gltf, glb, bpy or json");
    if (req.eased && !f->eased_handles)
        return make_error("format " + format + " takes baked keys only (--keys baked): " +
                          (format == "ae" ? std::string("After Effects' keyframe clipboard text has no ease fields "
                                                        "(--format ae-jsx writes them)")
                                          : std::string("its keys carry no tangents")) +
                          "; eased keys go to gltf, glb, bpy, maya, ae-jsx or json (docs/exports.md)");
    if (req.eased && req.eased->handles != *f->eased_handles)
        return make_error("internal: eased keys fitted for other handles than format " + format + " takes");
    if (auto refusal = target_refusal(format, req)) return make_error(*refusal);
    if (static_cast<int>(req.axes.size()) != req.curve.channels())
        return make_error("internal: axes and channels differ");
    if (format == "gltf") return render_gltf(req, false);
    if (format == "glb") return render_gltf(req, true);
    if (format == "chan") return render_chan(req);
    if (format == "houdini-chan") return render_houdini_chan(req);
    if (format == "mot") return render_mot(req);
    if (format == "lw-envelope") return render_lw_envelope(req);
    if (format == "maya") return render_maya_anim(req);
    if (format == "usda") return render_usda(req);
    if (format == "ae") return render_ae(req);
    if (format == "ae-jsx") return render_ae_jsx(req);
    if (format == "bpy") return render_bpy(req);
    if (format == "csv") return render_csv(req);
    return render_json(req);
}

const std::vector<std::string>& maya_linear_units() {
    static const std::vector<std::string> units{"mm", "cm", "m", "km", "in", "ft", "yd", "mi"};
    return units;
}

std::vector<std::string> export_warnings(const std::string& format, const ExportRequest& r, double take_fps,
                                         bool fps_given) {
    std::vector<std::string> out;
    const double fps = r.curve.fps;
    const double first = r.curve.frame(0), last = r.curve.frame(r.curve.frames());
    const double seconds = (last - first) / fps;
    constexpr double kBlenderFps = 24;  // Blender's factory-default scene rate
    const bool seconds_based = format == "gltf" || format == "glb" || format == "mot" || format == "lw-envelope";
    if (fps_given && take_fps > 0 && std::abs(fps - take_fps) > 1e-9) {
        std::string w = fmt::format("--fps {:g} is not the take's {:g} fps: the keys are timed for a {:g} fps scene "
                                    "(frames {}..{}, {:.4g} s)",
                                    fps, take_fps, fps, frame_text(first), frame_text(last), seconds);
        if (!seconds_based && std::abs(fps - kBlenderFps) > 1e-9)
            w += fmt::format("; in Blender's default 24 fps scene those frames last {:.4g} s", (last - first) / kBlenderFps);
        out.push_back(w);
    }
    if (seconds_based && std::abs(fps - kBlenderFps) > 1e-9) {
        const auto at24 = [&](double f) { return frame_text(std::round(f / fps * kBlenderFps * 100) / 100); };
        out.push_back(fmt::format("{} stores seconds, which a reader turns into frames at its own scene rate: in "
                                  "Blender's default 24 fps scene these keys land on frames {}..{}, not {}..{}; set "
                                  "the scene to {:g} fps before importing, or export with --fps 24",
                                  format, at24(first), at24(last), frame_text(first), frame_text(last), fps));
    }
    return out;
}

}  // namespace easecam::host
