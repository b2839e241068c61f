// One export as `easecam export` makes it, from a loaded take to the file's bytes: the curve
// options, the key options and the format's own options, checked and rendered. The command
// line writes the bytes to -o; the web page (`easecam serve`) sends them as a download.
#pragma once

#include <string>
#include <vector>

#include "apply_options.h"
#include "curve_options.h"
#include "easecam/common/expected.h"
#include "export_formats.h"
#include "take_input.h"

namespace easecam::host {

struct ExportOptions {
    CurveChoices choices;
    ApplyArgs apply;
    std::string format;                     // a name of export_formats()
    std::string ae_size = "1920x1080";      // --ae-size WxH
    std::string maya_linear_unit = "scene"; // --maya-linear-unit
};

struct RenderedExport {
    const ExportFormat* format = nullptr;
    DerivedCurve curve;
    ExportRequest request;
    std::string bytes;                  // the whole file
    std::vector<std::string> warnings;  // export_warnings(), one sentence each
};

// "unknown --format 'gltff'; did you mean 'gltf'? (see --list-formats)".
std::string unknown_format_message(const std::string& name);

// Derives the take's curve with options.choices, builds the keys and renders the format. Every
// refusal is bad input (the command line's exit 2) with the message the command line prints.
Expected<RenderedExport> render_take_export(const TakeInput& take, const ExportOptions& options);

}  // namespace easecam::host
