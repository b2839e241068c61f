// Sparklines of speed series for terminals (list, show, extract).
#pragma once

#include <string>
#include <vector>

#include "easecam/algo/analysis.h"

namespace easecam::host {

// The bins a sparkline draws: `values` cut into min(width, size) equal bins, each the bin's
// largest value (what the web page draws as bars).
std::vector<double> sparkline_bins(const std::vector<double>& values, int width);
// A sparkline (Unicode block characters) of values, `width` characters wide.
std::string sparkline(const std::vector<double>& values, int width = 60);
// The sparkline of an analysis' speed series (undefined speeds count as 0).
std::string sparkline(const algo::TakeAnalysis& a, int width = 60);

}  // namespace easecam::host
