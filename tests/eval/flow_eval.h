// Flow accuracy against third-party ground truth (Middlebury "other" 8-frame sequences,
// Yosemite): endpoint and angular error over the whole image and inside the window the default
// (window-mode) engine chose, for easecam's window and full-frame modes and the peers, with each
// method's time per frame measured in the same run.
//
// easecam's flow is at the centre of its 5-frame stencil: frame10 from frames 08..12 (Yosemite:
// yos9 from yos7..11). The ground truth is the forward flow frame10 -> frame11; for motion that
// is smooth in time the velocity at frame10 estimates the same thing (the data's SOURCE.md checks
// that the sequences are near constant-velocity there). The peers get frame10 and frame11.
#pragma once

#include <string>
#include <vector>

#include "easecam/algo/engine.h"
#include "easecam/common/expected.h"
#include "eval/dense_flow.h"

namespace easecam::eval {

struct FlowCase {
    std::string name;
    std::string frames_y4m;   // 5 frames, the ground truth belongs to the third
    std::string truth_flo;
    bool mask_sky = false;    // Yosemite: leave out the sky (ground truth exactly (1, 0) there)
    std::string centre_image; // the original of the centre frame, for the decoder cross-check
};

struct MethodFlow {
    std::string method;
    bool whole_valid = false;   // false: the method computes no flow outside its window
    FlowErrors whole, window;
    double ms_per_frame = 0;    // median over repetitions
};

struct FlowCaseResult {
    std::string name;
    int width = 0, height = 0;
    algo::Rect window;          // the default engine's window (automatic marker)
    bool window_placed = false;
    long masked_pixels = 0;     // pixels left out by the sky mask
    std::string decoder_check;  // ffmpeg's centre frame against OpenCV imread of the original
    double truth_mean_speed = 0, truth_max_speed = 0;
    std::vector<MethodFlow> methods;
};

// Runs every method on one case. `engine` is scratch. With `with_peers` false the OpenCV rows are
// left out.
Expected<FlowCaseResult> evaluate_flow_case(const FlowCase& c, algo::SpeedEngine& engine, bool with_peers, int reps);

}  // namespace easecam::eval
