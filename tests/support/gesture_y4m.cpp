#include "support/gesture_y4m.h"

#include <cmath>

#include "easecam/common/y4m.h"

namespace easecam::synth {

void fps_ratio(double fps, int& num, int& den) {
    if (std::abs(fps - std::round(fps)) < 1e-9) {
        num = int(std::round(fps));
        den = 1;
    } else if (std::abs(fps * 1.001 - std::round(fps * 1.001)) < 1e-3) {
        num = int(std::round(fps * 1.001)) * 1000;
        den = 1001;
    } else {
        num = int(std::round(fps * 1000));
        den = 1000;
    }
}

Status write_gesture_y4m(const std::string& path, const Gesture& g) {
    media::Y4mInfo info;
    info.width = g.width;
    info.height = g.height;
    info.chroma = media::Chroma::kMono;
    fps_ratio(g.fps, info.fps_num, info.fps_den);
    auto writer = media::Y4mWriter::create(path, info);
    if (!writer) return writer.error();
    for (const Frame& f : g.frames)
        if (Status s = writer->write_frame(f); !s) return s;
    return writer->close();
}

}  // namespace easecam::synth
