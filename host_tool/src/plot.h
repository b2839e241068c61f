// The figures of the paper for one take or a few side by side (docs/cli.md "plot"): per take a
// column with the speed series (offset and segment marked), the timing curve p(i) (with a
// reference curve and its r when given) and the parameter curve. SVG or PNG through cairo.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "curve_apply.h"
#include "curve_compare.h"
#include "curve_options.h"
#include "easecam/common/expected.h"
#include "take_input.h"

namespace easecam::host {

struct PlotColumn {
    TakeInput take;
    DerivedCurve curve;
    std::optional<TimingCurve> reference;
    std::string reference_name;
    std::optional<Comparison> comparison;
    ParameterCurve parameter;   // the curve applied to the keys (default 0 -> 1)
};

// Writes the figure to `path`; the extension picks the backend (.svg or .png).
Status render_plot(const std::vector<PlotColumn>& columns, const std::string& path);

}  // namespace easecam::host
