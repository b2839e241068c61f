// The evaluation's figures. Charts go through the host tool's plotting code (render_plot: speed
// with offset and segments, timing curve with a reference and r, parameter curve); the one new
// figure is the marker track drawn over video frames (cairo), which is a picture, not a chart.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "easecam/algo/analysis.h"
#include "easecam/common/expected.h"

namespace easecam::eval {

// Writes `analysis` as `easecam extract --json` does (the file the plot reads back, as
// `easecam plot` would), to `json_path`.
Status write_analysis_json(const algo::TakeAnalysis& analysis, const algo::EngineConfig& engine, double fps,
                           const std::string& json_path);

// One column per entry: the take's speed series and the timing curve of `segment` (or the
// take's own segment), with `reference` (and its r, aligned at the start) when given.
struct PlotRequest {
    std::string analysis_json;
    std::string title;
    std::optional<std::pair<int, int>> segment;
    std::optional<double> offset;        // px/frame; default: the take's own
    std::vector<double> reference;
    std::string reference_name;
};
Status plot_takes(const std::vector<PlotRequest>& columns, const std::string& path);

// The marker track over frames `show` of the source: each panel is the frame (scaled to
// `panel_width`), the whole track of the marker (thin), the window at that frame and the marker.
Status render_track_figure(algo::FrameSource& source, const algo::TakeAnalysis& analysis,
                           const algo::EngineConfig& engine, const std::vector<int>& show, int panel_width,
                           const std::string& png_path);

}  // namespace easecam::eval
