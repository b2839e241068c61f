// The analysis choices shared by every command that runs algo/ on frames (extract, and the
// firmware-compatible re-analysis in curve): one parser, one set of flag names.
#pragma once

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "easecam/algo/analysis.h"
#include "easecam/common/expected.h"

namespace easecam::host {

struct EngineOptions {
    std::optional<int> ts;
    std::optional<int> te;
    std::string offset = "auto";  // "auto" or px/frame
    std::string marker;           // "X,Y" in pixels, empty = automatic
    std::string window;           // "WxH", empty = automatic
    std::string nbhd;             // "LxMxN", empty = 5x5x5
    int levels = 0;
    int speed_cell = 0;
    bool full_frame = false;
    bool no_illumination = false;
    std::string illumination = "affine";
    std::string flow = "patch";  // where the estimator is evaluated: patch or dense
    int threads = 0;             // threads for the engine's bands; 0 = one per core (BandWorkers::resolve)
};

// Adds --ts, --te, --offset, --marker, --window, --nbhd, --levels, --speed-cell, --full-frame,
// --illumination, --no-illumination, --flow and --threads to a command.
void add_engine_options(CLI::App& cmd, EngineOptions& o);

// Turns the options into an analysis configuration for frames of the given size.
Expected<algo::AnalysisConfig> make_analysis_config(const EngineOptions& o, int width, int height);

// Parses "AxB" (or "AxBxC" with three = true) of positive integers.
bool parse_dims(const std::string& s, int* out, int count);

}  // namespace easecam::host
