// Instantiates the whole per-frame pipeline and the timing maths at the default capacities, so
// that scripts/check-algo-purity.sh compiles every header template with -mgeneral-regs-only.
// Never linked into a program.
#include "easecam/algo/analysis.h"
#include "easecam/algo/engine.h"
#include "easecam/algo/timing.h"

namespace easecam::algo {

Status purity_pipeline(SpeedEngine& engine, FrameSource& source, TakeAnalysis& out);
Status purity_pipeline(SpeedEngine& engine, FrameSource& source, TakeAnalysis& out) {
    AnalysisConfig config;
    config.engine.width = 160;
    config.engine.height = 120;
    FrameOutput frame_out;
    GrayFrame frame;
    if (Status s = source.frame(0, frame); !s) return s;
    if (Status s = engine.configure(config.engine); !s) return s;
    if (Status s = engine.push(frame, frame_out); !s) return s;
    if (Status s = analyse_take(engine, source, config, out); !s) return s;
    int32_t offset = 0;
    if (Status s = estimate_rest_offset(out.series(), offset); !s) return s;
    Segment seg;
    if (Status s = find_main_gesture(out.series(), offset, seg); !s) return s;
    return timing_curve(out.series(), offset, seg,
                        std::span<int32_t>(out.timing_q30.data(), static_cast<std::size_t>(seg.frames())));
}

}  // namespace easecam::algo
