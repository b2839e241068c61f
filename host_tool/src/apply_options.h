// Options that apply a derived timing curve to keyframe values (SPEC eq. 4) and choose the keys
// written, shared by `easecam apply` and `easecam export`.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "curve_options.h"
#include "export_formats.h"

namespace easecam::host {

struct ApplyArgs {
    std::string from, to;               // "xs" or "x,y,z"
    std::optional<int> start;           // scene frame of the first key; unset: default_start_frame()
    std::optional<std::string> axis;    // components, e.g. "y" or "x,z"
    std::string channel = "location";   // what the keys drive: location, rotation.z, scale, a custom name
    std::string keys = "baked";         // baked | fit | eased
    double tolerance = 0.001;           // fit tolerance, fraction of the move
    std::string node = "easecam_mover";
};

// The first key's scene frame without --start (docs/cli.md, "The default --start"): 1, the first
// frame of a new scene in Blender, Maya, Houdini, Nuke and LightWave (and for `apply`, csv and
// json); 0 for After Effects, whose comps start at frame 0, and for glTF, whose clips start at 0 s.
int default_start_frame(const std::string& format);

// Adds --from --to --start --axis --channel --keys --tolerance --node.
void add_apply_options(CLI::App& cmd, ApplyArgs& args);

// The parameter curve (and fitted keys for --keys fit, eased keys with handles as `handles`
// allows for --keys eased) of a derived curve, for `format` (which only chooses the default
// --start).
Expected<ExportRequest> build_request(const DerivedCurve& curve, const ApplyArgs& args, const std::string& format,
                                      HandleLength handles = HandleLength::free);

}  // namespace easecam::host
