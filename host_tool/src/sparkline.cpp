#include "sparkline.h"

#include <algorithm>

#include "easecam/algo/fixed_point.h"

namespace easecam::host {

std::vector<double> sparkline_bins(const std::vector<double>& values, int width) {
    if (values.empty() || width <= 0) return {};
    const int n = static_cast<int>(values.size());
    const int cols = std::min(width, n);
    std::vector<double> bins(static_cast<std::size_t>(cols), 0.0);
    for (int c = 0; c < cols; ++c) {
        const int a = c * n / cols, b = std::max(a + 1, (c + 1) * n / cols);
        double m = 0;
        for (int i = a; i < b; ++i) m = std::max(m, values[static_cast<std::size_t>(i)]);
        bins[static_cast<std::size_t>(c)] = m;
    }
    return bins;
}

std::string sparkline(const std::vector<double>& values, int width) {
    static const char* kBars[] = {" ", "\u2581", "\u2582", "\u2583", "\u2584", "\u2585", "\u2586", "\u2587", "\u2588"};
    const std::vector<double> bins = sparkline_bins(values, width);
    if (bins.empty()) return {};
    const double peak = *std::max_element(bins.begin(), bins.end());
    std::string out;
    for (double v : bins) {
        const int level = peak > 0 ? static_cast<int>(v / peak * 8.0 + 0.5) : 0;
        out += kBars[std::clamp(level, 0, 8)];
    }
    return out;
}

std::string sparkline(const algo::TakeAnalysis& a, int width) {
    std::vector<double> v(static_cast<std::size_t>(a.frames), 0.0);
    for (int t = 0; t < a.frames; ++t)
        if (a.speed_valid[static_cast<std::size_t>(t)])
            v[static_cast<std::size_t>(t)] = static_cast<double>(a.speed_q8[static_cast<std::size_t>(t)]) / algo::kOneQ8;
    return sparkline(v, width);
}

}  // namespace easecam::host
