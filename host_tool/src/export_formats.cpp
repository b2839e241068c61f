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
std::string frame_text(double f) {
    return std::abs(f - std::round(f)) < 1e-9 ? fmt::format("{}", static_cast<long long>(std::llround(f))) : g9(f);
}

// Translation (x, y, z) at sample k; components that are not exported stay 0.
std::array<double, 3> translation_at(const ExportRequest& r, int k) {
    std::array<double, 3> t{0, 0, 0};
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
    return fmt::format("easecam timing curve{}: translate {} from ({}) to ({}), frames {}..{} at {} fps",
                       r.take_name.empty() ? "" : " of take " + r.take_name, axes, from, to,
                       frame_text(r.curve.frame(0)), frame_text(r.curve.frame(r.curve.frames())),
                       g9(r.curve.fps));
}

// ---- CSV ----------------------------------------------------------------------------------
std::string render_csv(const ExportRequest& r) {
    std::string out = "frame,seconds,P";
    for (int a : r.axes) out += std::string(",") + axis_letter(a);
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
    for (int a : r.axes) names.push_back(std::string("translate.") + axis_letter(a));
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
    return j.dump(1) + "\n";
}

// ---- Nuke-style .chan: frame tx ty tz rx ry rz, one line per frame (formats.md §4.1) ------
std::string render_chan(const ExportRequest& r) {
    std::string out;
    for (int k = 0; k < r.curve.samples(); ++k) {
        const auto t = translation_at(r, k);
        out += frame_text(r.curve.frame(k)) + "\t" + g9(t[0]) + "\t" + g9(t[1]) + "\t" + g9(t[2]) +
               "\t0\t0\t0\n";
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

std::vector<std::pair<double, double>> channel_samples(const ExportRequest& r, int channel) {
    std::vector<std::pair<double, double>> vt;
    for (int k = 0; k < r.curve.samples(); ++k)
        vt.emplace_back(r.curve.values[static_cast<std::size_t>(k)][static_cast<std::size_t>(channel)],
                        r.curve.seconds(k));
    return vt;
}

// ---- LightWave motion file LWMO 3, nine channels (formats.md §1.2) ------------------------
std::string render_mot(const ExportRequest& r) {
    std::string out = "LWMO\n3\n\nNumChannels 9\n";
    for (int ch = 0; ch < 9; ++ch) {
        out += "Channel " + std::to_string(ch) + "\n";
        const int c = ch < 3 ? channel_of_axis(r, ch) : -1;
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
           (lu.empty() ? std::string("in the scene's working unit (no linearUnit line; cm in a default scene)")
                       : "in linearUnit " + lu + " (Maya converts them to the scene's unit)") +
           ". Select the target object, then File > Import (animImport).\n";
    out += "animVersion 1.1;\nmayaVersion 2024;\n";
    out += "timeUnit " + unit + ";\n" + (lu.empty() ? std::string() : "linearUnit " + lu + ";\n") + "angularUnit deg;\n";
    out += "startTime " + time_of(0) + ";\nendTime " + time_of(r.curve.frames()) + ";\n";
    for (int c = 0; c < r.curve.channels(); ++c) {
        const int axis = r.axes[static_cast<std::size_t>(c)];
        const char a = static_cast<char>(std::toupper(axis_letter(axis)));
        out += fmt::format("anim translate.translate{0} translate{0} {1} 0 1 {2};\n", a, r.node, axis);
        out += "animData {\n  input time;\n  output linear;\n  weighted 0;\n"
               "  preInfinity constant;\n  postInfinity constant;\n  keys {\n";
        for (int k = 0; k < r.curve.samples(); ++k)
            out += "    " + time_of(k) + " " +
                   g9(r.curve.values[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)]) +
                   " linear linear 1 1 0;\n";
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
    out += "def Xform \"" + r.node + "\"\n{\n    double3 xformOp:translate.timeSamples = {\n";
    for (int k = 0; k < r.curve.samples(); ++k) {
        const auto t = translation_at(r, k);
        out += "        " + frame_text(r.curve.frame(k)) + ": (" + exact(t[0]) + ", " + exact(t[1]) + ", " +
               exact(t[2]) + "),\n";
    }
    out += "    }\n    uniform token[] xformOpOrder = [\"xformOp:translate\"]\n}\n";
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
    if (together) {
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

// ---- Blender bpy script (formats.md §8.1) -------------------------------------------------
// The script is run inside the operator's shot, so it changes nothing but the channels it keys:
// no scene rate, no frame range, no keys outside the frames it writes (docs/exports.md, "Into
// an existing shot").
std::string render_bpy(const ExportRequest& r) {
    std::string out;
    out += "# " + summary_line(r) + "\n";
    out += "# Run in Blender (Scripting > Run Script, or blender --python FILE): keys location of the\n"
           "# active object (an Empty named '" + r.node + "' is made when none is active). Times are\n"
           "# scene frames. On each keyed location channel only the keys inside the written frames are\n"
           "# replaced; keys outside them, other channels and the scene (rate, frame range) stay as they\n"
           "# are. A scene rate other than the curve's is reported, not changed. Values go into\n"
           "# location[x/y/z] as given (Blender is Z-up, metres).\n";
    out += "import bpy\n\n";
    out += "FPS = " + exact(r.curve.fps) + "\n";
    out += "FRAME_START, FRAME_END = " + frame_text(r.curve.frame(0)) + ", " +
           frame_text(r.curve.frame(r.curve.frames())) + "\n";
    out += "CHANNELS = [\n";
    for (int c = 0; c < r.curve.channels(); ++c) {
        out += "    (" + std::to_string(r.axes[static_cast<std::size_t>(c)]) + ", [";
        if (r.fit) {
            // (frame, value, left handle frame, value, right handle frame, value)
            const auto keys = channel_keys(r, c);
            for (std::size_t i = 0; i < keys.size(); ++i) {
                const double left = i > 0 ? (keys[i].frame - keys[i - 1].frame) / 3 : 1.0 / 3;
                const double right = i + 1 < keys.size() ? (keys[i + 1].frame - keys[i].frame) / 3 : 1.0 / 3;
                out += "(" + exact(keys[i].frame) + ", " + exact(keys[i].value) + ", " +
                       exact(keys[i].frame - left) + ", " + exact(keys[i].value - keys[i].slope * left) + ", " +
                       exact(keys[i].frame + right) + ", " + exact(keys[i].value + keys[i].slope * right) + "), ";
            }
        } else {
            for (int k = 0; k < r.curve.samples(); ++k)
                out += "(" + frame_text(r.curve.frame(k)) + ", " +
                       exact(r.curve.values[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)]) + "), ";
        }
        out += "]),\n";
    }
    out += "]\nFITTED = " + std::string(r.fit ? "True" : "False") + "\n";
    out += "NODE = \"" + r.node + "\"\n\n";
    out += R"PY(scene = bpy.context.scene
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
    return out;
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
    static const std::vector<ExportFormat> list{
        {"gltf", ".gltf", "glTF 2.0, embedded buffer: a node with an animated translation", true},
        {"glb", ".glb", "glTF 2.0 binary container (same content as gltf)", true},
        {"chan", ".chan", "Nuke-style channel file: frame tx ty tz rx ry rz per line (Blender add-on reads it)", false},
        {"houdini-chan", ".chan", "Houdini chan: one row per frame, one column per channel, no frame column", false},
        {"mot", ".mot", "LightWave motion file (LWMO 3), nine channels, one linear key per frame", false},
        {"lw-envelope", ".env", "LightWave envelope block of one channel (file header unsourced: see docs)", false},
        {"maya", ".anim", "Maya animImportExport .anim, linear key per frame", false},
        {"usda", ".usda", "USD text layer, xformOp:translate time samples", false},
        {"ae", ".txt", "After Effects keyframe clipboard text (Transform > Position)", false},
        {"bpy", ".py", "Blender Python script that keys the active object's location", true},
        {"csv", ".csv", "CSV: frame, seconds, P and one column per channel", false},
        {"json", ".json", "JSON: samples, timing and (with --keys fit) the fitted keys", true},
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
        return make_error("format " + format + " takes baked keys only (--keys baked); fitted keys go to gltf, "
                          "glb, bpy or json");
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
