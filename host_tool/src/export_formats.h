// Writers that turn a parameter curve (SPEC eq. 4) into the files animation packages load
// (docs/exports.md). Every writer renders the whole file into a string; the caller writes it.
// Values go unchanged into the named translation components of the file's own axes (no axis
// or unit conversion); times follow each format's own convention (frames or seconds).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "curve_apply.h"
#include "curve_fit.h"
#include "easecam/common/expected.h"

namespace easecam::host {

// What the keys drive (--channel): a transform property, one component per --from value
// (docs/exports.md, "Channels"), or a custom property of one value. Rotations are in degrees.
struct ChannelTarget {
    enum class Property { location, rotation, scale, custom };
    Property property = Property::location;
    std::string custom_name;  // for `custom`
};

struct ExportRequest {
    ParameterCurve curve;          // the baked curve: one sample per scene frame
    std::optional<CurveFit> fit;   // set for --keys fit: the fitted keys (normalised P)
    std::optional<EasedFit> eased; // set for --keys eased: keys whose handles carry the ease (P)
    ChannelTarget target;          // what the keys drive (default: location)
    std::vector<int> axes;         // component per channel: 0 = x, 1 = y, 2 = z
    std::string node = "easecam_mover";  // object / node / prim name
    std::string take_name;         // for comments
    int ae_width = 1920, ae_height = 1080;  // After Effects "Source Width/Height"
    // Maya .anim `linearUnit`: empty = no line, so animImport reads the values in the scene's
    // working unit (cm in a default scene); else mm|cm|m|km|in|ft|yd|mi, written as given.
    std::string maya_linear_unit;
};

struct ExportFormat {
    std::string name;        // --format value
    std::string extension;   // usual file extension, with the dot
    std::string description;
    bool fitted_keys;        // can carry fitted (Bezier/Hermite) keys, not only baked ones
    // What --keys eased writes: nullopt = baked only; else how long the format lets a handle be.
    std::optional<HandleLength> eased_handles = std::nullopt;
};
const std::vector<ExportFormat>& export_formats();
const ExportFormat* find_format(const std::string& name);
// The format an output file name implies (".gltf" -> gltf, ".mot" -> mot, ...), or nullptr.
const ExportFormat* format_for_path(const std::string& path);

// Parses --axis "y" / "x,z" (or nullopt: the first N of x, y, z) for N channels.
Expected<std::vector<int>> parse_axes(const std::optional<std::string>& text, int channels);
char axis_letter(int axis);

// Parses --channel ("location", "rotation.z", "scale", a custom property name) together with
// --axis for N channels: the target and the component of each channel.
struct ChannelChoice {
    ChannelTarget target;
    std::vector<int> axes;
};
Expected<ChannelChoice> parse_channel(const std::string& channel, const std::optional<std::string>& axis,
                                      int channels);
// "location.x", "rotation.z", "scale.y" or the custom name: what channel c drives.
std::string channel_name(const ExportRequest& req, int channel);

// An After Effects key side's temporal ease (KeyframeEase): speed in value units per second,
// influence in percent of the segment's duration (0.1..100). From a handle of `handle_frames`
// along `slope_per_frame` in a segment of `segment_frames` (0: no segment on that side).
struct AeEase {
    double speed, influence;
};
AeEase ae_ease(double handle_frames, double slope_per_frame, double segment_frames, double fps);

Expected<std::string> render_export(const std::string& format, const ExportRequest& req);

// The Maya linear units animImport accepts (short names), for --maya-linear-unit.
const std::vector<std::string>& maya_linear_units();

// What an operator must know before loading the file into a scene, one sentence each (no
// "warning:" prefix): `fps_given` when --fps was given, `take_fps` the take's own rate (0 when
// unknown). Says when --fps is not the take's rate, and, for formats that store seconds (gltf,
// glb, mot, lw-envelope), on which frames Blender's default 24 fps scene puts the keys.
std::vector<std::string> export_warnings(const std::string& format, const ExportRequest& req, double take_fps,
                                         bool fps_given);

// glTF 2.0 (export_gltf.cpp): embedded-buffer .gltf text or binary .glb bytes.
Expected<std::string> render_gltf(const ExportRequest& req, bool binary);

// Fitted keys in channel units: frame (scene frame), value, slope (units per frame).
struct ChannelKey {
    double frame, value, slope;
};
std::vector<ChannelKey> channel_keys(const ExportRequest& req, int channel);

// Eased keys in channel units: frame (scene frame), value, and each handle as its length in
// frames and its slope in units per frame. `scale` multiplies values and slopes (e.g. degrees
// to radians). The end keys carry the operator's values exactly.
struct EasedChannelKey {
    double frame, value, in_frames, in_slope, out_frames, out_slope;
};
std::vector<EasedChannelKey> eased_channel_keys(const ExportRequest& req, int channel, double scale = 1);

}  // namespace easecam::host
