// Writes a rendered gesture to a mono Y4M file: the recorded take that the synth tool, the
// simulation and the firmware tests play back.
#pragma once

#include <string>

#include "easecam/common/expected.h"
#include "support/synth.h"

namespace easecam::synth {

// The frame rate as a Y4M ratio: integers exactly, NTSC rates as N*1000/1001, others in 1/1000.
void fps_ratio(double fps, int& num, int& den);

// Writes every frame of `g` at g.fps; the error names the file.
Status write_gesture_y4m(const std::string& path, const Gesture& g);

}  // namespace easecam::synth
